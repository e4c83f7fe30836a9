"""The privileged rule-based expert pi*: WorldState + RoutePlan -> ExpertAction.

In the spirit of the TransFuser/NEAT autopilot (docs/design.md, section 'Paper facts we honour'), extended so that it
does not cause junction collisions (docs/design.md, section 'libsumo session rules'):

* **lateral**: pure pursuit on a look-ahead point of the route polyline, measured from
  the rear axle of the ego's kinematic bicycle (the "angle to the next waypoints");
* **longitudinal**: a target speed, then a P controller on speed with an exact
  feed-forward through :class:`~pipelines.world.kinematics.VehicleModel` (no integrator,
  so the expert stays a pure function of state, route and memory);
* the **target speed** is the minimum of the cruise speed and a set of constraints, each
  "be at most ``v`` from route position ``s`` on" reached with a comfortable braking
  profile ``sqrt(v^2 + 2 b d)``:

  - route shape: lane speed limit, the junction cap inside junctions, the turn cap
    ``sqrt(a_lat / curvature)``;
  - signals (``WorldState.controls``): red -> stop before the line unless that needs more
    than ``red_commit_decel``; yellow -> stop only when it needs at most
    ``yellow_go_decel`` (otherwise go: it cannot stop comfortably);
  - stop signs: stop before the line until a full stop (< ``stop_sign_speed``) was made
    with the front within ``stop_zone_m`` of it, then treat the line as a yield;
  - leaders (vehicles and two-wheelers in the route corridor ahead moving our way, and in
    the hazard cone ``max(10 m, 3 v)`` within 30 deg straight ahead): time-gap following,
    stop ``min_gap`` behind a stopped one;
  - space-time conflicts: every other nearby actor (crossing or oncoming vehicles,
    two-wheelers, pedestrians) is extrapolated at constant velocity; if it will occupy the
    route corridor ahead at a time that overlaps the ego's own passage (ego modelled as
    accelerating from its current speed: "if I go now"), stop before the conflict point;
  - permissive links (lowercase ``g``, ``m``, ``o``, yield junctions, a stop sign already
    served): the same conflict test with a longer horizon and margin, and the stop point
    moved back to the stop line, so that the ego never enters in front of a foe with
    priority, and pedestrians on crossings are yielded to;
  - a blocked exit: a leader that will still occupy the space just beyond the next
    junction keeps the ego at the junction entry;
  - lane changes the route blends in (``RoutePlan.lane_changes``): before the change
    starts, every vehicle in the target lane is predicted to the moment the ego's centre
    crosses into that lane (the moment SUMO's traffic starts to see it there); a follower
    must then still have ``lane_change_follower_gap_s`` plus the room to brake to the
    ego's speed, a leader ``min_gap`` ahead, otherwise the ego waits before the change.
    Once committed the change goes on (braking mid-change in front of a follower is
    what caused the rear-ends), unless the ego is still slow (below
    ``lane_change_recheck_speed``, e.g. restarting from a stop behind a queue) with its
    centre not yet across: then the target lane is checked again and the ego holds while
    it has no gap. Vehicles still on a lane that merges into the target lane
    (``RoutePlan.merges``: the other approach of the junction just passed) count as its
    followers, placed as far before the merge point as they still have to drive to it;
    at a merge the route arrives through (another approach feeding the ego's own lane,
    one that does not yield to the route's) the same check keeps the ego at the stop line.

The only hidden state is :class:`ExpertMemory` (the stop-sign latch and the lane-change
or merge wait), passed in and returned explicitly; ``act`` never mutates its inputs. Anything derived
from the route alone (curvature caps, junction intervals) is cached per RoutePlan object.

The pieces, read top-down from :meth:`Expert.act`: :mod:`~pipelines.expert.corridor` (where the
ego is on its route, the next junction, the corridor ahead), the constraint producers
(:mod:`~pipelines.expert.controls` for signals and stop signs, :mod:`~pipelines.expert.actors`
for leaders, crossing traffic, pedestrians, cars beside and the cone,
:mod:`~pipelines.expert.lane_change`, the route end), :mod:`~pipelines.expert.envelope` (the
target speed and the planned speed profile) and :mod:`~pipelines.expert.controller`.
"""

from __future__ import annotations

import numpy as np

from pipelines.expert.actors import (beside_constraints, blocked_exit_constraints, cone_constraints, crossing_constraints,
                                     leader_constraints, track_actors)
from pipelines.expert.controller import desired_accel, pedals, pure_pursuit_steer
from pipelines.expert.controls import control_constraints, served_stop_line, yielding_inside
from pipelines.expert.corridor import Corridor, EgoOnRoute, RouteIndex
from pipelines.expert.decision import (ActionClass, Constraint, ExpertAction, ExpertMemory, Hazard, STOP_CLASS_SPEED,
                                       action_class)
from pipelines.expert.envelope import binding_constraint, planned_waypoints, route_end_constraint
from pipelines.expert.lane_change import lane_change_constraints
from pipelines.expert.params import ExpertParams
from pipelines.world.kinematics import VehicleModel
from pipelines.world.route import RoutePlan
from pipelines.world.state import Control, WorldState

__all__ = ["ActionClass", "Constraint", "Expert", "ExpertAction", "ExpertMemory", "Hazard", "STOP_CLASS_SPEED"]


class Expert:
    """``Expert(params).act(state, plan, memory) -> (ExpertAction, ExpertMemory)``."""

    def __init__(self, params: ExpertParams | None = None, vehicle: VehicleModel | None = None):
        self.params = params or ExpertParams()
        self.vehicle = vehicle or VehicleModel()
        self._t = np.arange(0.0, self.params.gate_horizon_s + 1e-9, self.params.prediction_dt_s)  # prediction times
        self._index_cache: dict[int, tuple[RoutePlan, RouteIndex]] = {}

    def act(self, state: WorldState, plan: RoutePlan, memory: ExpertMemory | None = None
            ) -> tuple[ExpertAction, ExpertMemory]:
        """The expert's decision in ``state`` on ``plan``, and its memory for the next call."""
        p = self.params
        memory = memory or ExpertMemory()
        route = self._index(plan)
        ego = EgoOnRoute.of(state.ego)
        corridor = Corridor.ahead(plan, route, ego.centre_s, p.corridor_length_m)
        junction = route.next_junction(ego.front_s)

        # constraints, in the order that breaks ties: controls, actors, blocked exit, lane change, route end
        served_s = served_stop_line(state.controls, ego, memory.stop_served_s, p)
        constraints, gate_s = control_constraints(state.controls, ego, served_s, p)
        yield_inside = gate_s is None and yielding_inside(state.controls, ego, junction)
        tracks = track_actors(state, ego, corridor, self._t, gate_s is not None or yield_inside, p)
        leaders = leader_constraints(tracks, p) if tracks is not None else []
        if tracks is not None:
            constraints += leaders
            constraints += crossing_constraints(tracks, ego, corridor, gate_s, junction, yield_inside, p)
            constraints += beside_constraints(tracks, ego, p)
            constraints += cone_constraints(tracks, ego, corridor, p)
        constraints += blocked_exit_constraints(leaders, junction, state.controls, ego, p)
        waits, wait_s0 = lane_change_constraints(state, plan, route, ego, memory.lane_change_wait_s0, p)
        constraints += waits
        constraints.append(route_end_constraint(plan, ego))

        # the speed envelope, the controller, the planned waypoints
        binding = binding_constraint(corridor, constraints, ego, p)
        a_des = desired_accel(binding, ego, p)
        throttle, brake = pedals(a_des, ego.speed, self.vehicle)
        steer = pure_pursuit_steer(ego, plan, p, self.vehicle)
        waypoints = planned_waypoints(ego, plan, corridor, constraints, binding.target, p)
        action = ExpertAction(
            waypoints=waypoints, target_speed=float(binding.target),
            control=Control(steer=steer, throttle=throttle, brake=brake),
            action_class=action_class(binding.target, binding.ends_in_stop, p.cruise_speed, p.slow_ratio),
            hazard=binding.hazard, hazard_actor=binding.actor,
            hazard_distance=float(binding.s - ego.front_s if binding.hazard != Hazard.NONE else np.inf),
            desired_accel=a_des)
        return action, memory.updated(served_s, wait_s0)

    def __call__(self, state: WorldState, plan: RoutePlan, memory: ExpertMemory | None = None):
        """Same as :meth:`act`."""
        return self.act(state, plan, memory)

    def _index(self, plan: RoutePlan) -> RouteIndex:
        """The plan's :class:`RouteIndex`, cached per plan object."""
        hit = self._index_cache.get(id(plan))
        if hit is not None and hit[0] is plan:
            return hit[1]
        index = RouteIndex.build(plan, self.params)
        if len(self._index_cache) > 16:
            self._index_cache.clear()
        self._index_cache[id(plan)] = (plan, index)
        return index
