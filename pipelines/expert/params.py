"""Parameters of the privileged rule-based expert (``expert`` section of params.yaml).

Every default is the production value. Speeds in m/s, distances in metres
(measured from the ego's front bumper unless said otherwise), times in seconds.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from pipelines.base import Strict


class ExpertParams(Strict):
    """Section ``expert``: target speeds, margins, horizons and controller gains of the rule-based expert."""

    # -- target speeds ------------------------------------------------------
    cruise_speed: float = Field(8.0, gt=0, le=20, description="target speed on a clear straight road")
    junction_speed: float = Field(5.5, gt=0, description="cap inside junctions (internal lanes)")
    max_lateral_accel: float = Field(2.0, gt=0, description="turn speed cap: v = sqrt(a_lat / curvature)")
    curvature_window_m: float = Field(4.0, gt=0, description="arc over which the route's curvature is measured")
    respect_speed_limit: bool = Field(True, description="never exceed the lane's speed limit")
    slow_ratio: float = Field(0.85, gt=0, lt=1, description="SLOW when the target is below this share of the cruise speed")

    # -- longitudinal control (P on speed + exact feed-forward through the vehicle model; no integrator) --
    speed_gain: float = Field(2.0, gt=0, description="desired accel = gain * (target - speed), 1/s")
    max_accel: float = Field(2.0, gt=0, description="planned acceleration cap, m/s^2")
    comfort_decel: float = Field(2.5, gt=0, description="braking profile towards stop points and slower zones, m/s^2")
    max_decel: float = Field(7.0, gt=0, description="emergency braking cap, m/s^2")
    anticipation_s: float = Field(0.3, ge=0, description="evaluate the speed envelope this far ahead (control latency)")
    final_approach_m: float = Field(2.0, ge=0, description="within this of a stop point brake with the exact v^2/2d")

    # -- lateral control (pure pursuit on a look-ahead point of the route) --
    lookahead_base_m: float = Field(2.5, gt=0)
    lookahead_gain_s: float = Field(0.6, ge=0, description="look-ahead grows with speed: base + gain * v")
    lookahead_max_m: float = Field(10.0, gt=0)

    # -- signals and stop signs -------------------------------------------
    stop_line_margin_m: float = Field(1.0, ge=0, description="front bumper stops this far before a stop line")
    yellow_go_decel: float = Field(3.5, gt=0, description="on yellow, go when stopping would need more than this, m/s^2")
    red_commit_decel: float = Field(7.0, gt=0, description="on red, go only when stopping would need more than this")
    stop_sign_speed: float = Field(0.1, gt=0, description="speed that counts as a full stop at a stop sign")
    stop_zone_m: float = Field(4.0, gt=0, description="a full stop counts with the front bumper this close before the line")

    # -- actors -----------------------------------------------------------
    corridor_length_m: float = Field(45.0, gt=5, description="route ahead searched for actors")
    corridor_margin_vehicle_m: float = Field(0.4, ge=0, description="lateral clearance to vehicles and two-wheelers")
    corridor_margin_pedestrian_m: float = Field(0.6, ge=0, description="lateral clearance to pedestrians")
    corridor_margin_parked_m: float = Field(0.15, ge=0, description="lateral clearance to parked cars at the kerb")
    same_direction_deg: float = Field(50.0, gt=0, lt=90, description="an actor within this of the route heading is a leader")
    min_gap_vehicle_m: float = Field(3.0, gt=0, description="standstill gap behind a leader or a vehicle obstacle")
    min_gap_pedestrian_m: float = Field(4.0, gt=0, description="standstill gap before a pedestrian")
    time_gap_s: float = Field(1.5, gt=0, description="following time gap behind a moving leader")
    cone_half_angle_deg: float = Field(30.0, gt=0, lt=90, description="hazard cone straight ahead (TransFuser/NEAT)")
    cone_min_m: float = Field(10.0, gt=0, description="cone length max(cone_min_m, cone_time_s * v)")
    cone_time_s: float = Field(3.0, gt=0)
    cone_max_turn_deg: float = Field(20.0, gt=0, description="the cone is off when the route turns more than this in the cone")

    # -- space-time conflicts (crossing traffic, pedestrians about to enter) --
    prediction_horizon_s: float = Field(3.5, gt=0, description="yield to a crossing actor entering the path within this")
    gate_horizon_s: float = Field(6.5, gt=0, description="longer horizon at permissive links (g, m, yield, served stop)")
    prediction_dt_s: float = Field(0.25, gt=0, le=1, description="sampling of the constant-velocity predictions")
    conflict_buffer_s: float = Field(1.5, ge=0, description="time margin between the ego and an actor at a conflict point")
    gate_buffer_s: float = Field(2.0, ge=0, description="time margin at permissive links")
    foe_accel: float = Field(3.0, ge=0, description="while yielding, moving vehicles are predicted to accelerate at this, m/s^2")
    foe_max_speed: float = Field(14.0, gt=0, description="... up to this speed")
    side_horizon_s: float = Field(2.5, ge=0, description="same-direction vehicles beside: box overlap checked this far ahead")
    moving_speed: float = Field(0.3, ge=0, description="actors slower than this are not extrapolated")
    junction_exit_clear_m: float = Field(2.0, ge=0, description="space needed beyond a junction's exit, besides the ego's length")
    blocked_horizon_s: float = Field(2.0, ge=0, description="a leader that will still be inside this space after this long blocks the exit")
    blocked_speed: float = Field(2.0, ge=0, description="... and is slower than this (a leader driving through is followed)")

    # -- lane changes the route blends in (RoutePlan.lane_changes) and merges (RoutePlan.merges): gap acceptance in the lane joined --
    lane_change_lookbehind_m: float = Field(70.0, gt=0, description="target-lane vehicles this far behind the ego are checked")
    lane_change_follower_gap_s: float = Field(1.0, ge=0, description="time gap the new follower must still have when the ego's centre crosses into its lane")
    lane_change_follower_decel: float = Field(3.0, gt=0, description="braking asked of the new follower to match the ego's speed, m/s^2")
    lane_change_commit_m: float = Field(1.0, ge=0, description="once the ego's centre is this far past its waiting point (half-way to where its side enters the target lane) the change goes on")
    lane_change_abort_decel: float = Field(3.5, gt=0, description="wait before the change only if that needs at most this, m/s^2")
    lane_change_recheck_speed: float = Field(2.0, ge=0, description="past the commit point but slower than this (restarting from a stop mid-change, a crawl) with its centre not yet across, the ego checks the target lane's gap again and stops (comfortably, where it is) while there is none; 0 turns the re-check off")
    merge_lookbehind_m: float = Field(80.0, ge=0, le=100.0, description="vehicles still on a lane that merges into the lane the route changes into (the other approach of the junction just passed), or into the lane it arrives on through a merge junction, count as that lane's followers when they are within this of the merge point along their lanes: placed that far before it, they must leave the gap a lane change needs, or the ego waits (before the change, or at the merge's stop line); at most the 100 m the route plan records feeder lanes for (network.MERGE_FEEDER_LOOKBACK_M); 0 turns it off")

    # -- output -------------------------------------------------------------
    n_waypoints: int = Field(10, ge=1)
    waypoint_dt_s: float = Field(0.5, gt=0, description="waypoints every 0.5 s (the 2 Hz data rate)")

    @model_validator(mode="after")
    def _consistent(self):
        if self.junction_speed > self.cruise_speed:
            raise ValueError(f"junction_speed ({self.junction_speed}) must not exceed cruise_speed ({self.cruise_speed})")
        if self.comfort_decel > self.max_decel:
            raise ValueError(f"comfort_decel ({self.comfort_decel}) must not exceed max_decel ({self.max_decel})")
        if self.gate_horizon_s < self.prediction_horizon_s:
            raise ValueError("gate_horizon_s must be at least prediction_horizon_s")
        if self.lookahead_max_m < self.lookahead_base_m:
            raise ValueError("lookahead_max_m must be at least lookahead_base_m")
        return self
