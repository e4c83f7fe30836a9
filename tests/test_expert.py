"""The expert's decisions in hand-built situations, closed loop through the ego's kinematic model.

Each scenario builds a RoutePlan straight from a polyline (no SUMO), a WorldState by hand,
and steps the ego with VehicleModel at 10 Hz like the World session does.
"""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pytest

from pipelines.expert import ActionClass, Expert, ExpertMemory, ExpertParams, Hazard
from pipelines.params import ParamsError  # noqa: F401  (the params module must import cleanly)
from pipelines.world.kinematics import VehicleModel
from pipelines.world.route import LaneSpan, Route, RoutePlan
from pipelines.world.state import ActorKind, Actors, ControlKind, EgoState, TrafficControl, WorldState

DT = 0.1
VM = VehicleModel()


def plan_from_polyline(points, spans=None, route_id="test") -> RoutePlan:
    """A RoutePlan from a polyline resampled at ~1 m (one lane, no junction unless ``spans`` given)."""
    pts = np.asarray(points, dtype=np.float64)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    ss = np.linspace(0.0, s[-1], int(math.ceil(s[-1])) + 1)
    dense = np.stack([np.interp(ss, s, pts[:, 0]), np.interp(ss, s, pts[:, 1])], axis=1)
    route = Route(route_id, "Test", "short", ("e0",), float(ss[-1]), tuple(dense[0]), tuple(dense[-1]))
    spans = spans or [LaneSpan(0.0, float(ss[-1]), "e0_0", "e0", 0, 3.2, 13.89)]
    return RoutePlan(route, dense, ss, spans)


def straight_plan(length=400.0) -> RoutePlan:
    return plan_from_polyline([[0.0, 0.0], [length, 0.0]])


def l_plan(leg=60.0, radius=8.0) -> RoutePlan:
    """East for ``leg`` m, a left quarter circle of ``radius`` (a junction), then north."""
    a = np.linspace(-math.pi / 2, 0.0, 20)
    arc = np.stack([leg + radius * np.cos(a), radius + radius * np.sin(a)], axis=1)
    pts = np.concatenate([[[0.0, 0.0]], arc, [[leg + radius, radius + leg]]])
    plan = plan_from_polyline(pts)
    turn_len = 0.5 * math.pi * radius
    L = plan.length
    plan.spans = [LaneSpan(0.0, leg, "e0_0", "e0", 0, 3.2, 13.89),
                  LaneSpan(leg, leg + turn_len, ":J_0_0", ":J_0", 0, 3.2, 13.89, junction="J"),
                  LaneSpan(leg + turn_len, L, "e1_0", "e1", 0, 3.2, 13.89)]
    return plan


def ego_at(plan: RoutePlan, s: float, speed: float = 0.0) -> EgoState:
    x, y, h = plan.point_at(s)
    return EgoState(x=x, y=y, yaw=h, speed=speed, route_s=s)


def actors(*recs) -> Actors:
    return Actors.from_records([{"length": 4.5, "width": 1.8, "height": 1.5, "speed": 0.0, "yaw": 0.0, **r} for r in recs])


def signal(s: float, state: str) -> TrafficControl:
    return TrafficControl(ControlKind.SIGNAL, s, s, 0.0, 0.0, state, "J", tls_id="J", link_index=0)


def stop_sign(s: float) -> TrafficControl:
    return TrafficControl(ControlKind.STOP, s, s, 0.0, 0.0, "s", "J")


def drive(expert, plan, ego, seconds, actors_fn=None, controls_fn=None, memory=None):
    """Closed loop: expert -> VehicleModel -> project on the route, like World.step. Returns the trace."""
    memory = memory or ExpertMemory()
    trace = []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        acts = actors_fn(t) if actors_fn else Actors.empty()
        ctrls = controls_fn(t, ego) if controls_fn else ()
        state = WorldState(time=t, step=k, town="Test", ego=ego, actors=acts, controls=tuple(ctrls))
        action, memory = expert.act(state, plan, memory)
        trace.append((t, ego, action, memory))
        nxt = VM.step(ego, action.control, DT)
        s, lat = plan.project(nxt.x, nxt.y, s_hint=ego.route_s)
        ego = replace(nxt, route_s=s, lateral=lat)
    return ego, trace


@pytest.fixture(scope="module")
def expert():
    return Expert(ExpertParams())


def front(ego: EgoState) -> float:
    return ego.route_s + 0.5 * ego.length


# ---------------------------------------------------------------------------- basic driving
def test_clear_road_reaches_and_holds_target_speed(expert):
    plan = straight_plan()
    ego, trace = drive(expert, plan, ego_at(plan, 1.0), 25.0)
    speeds = np.array([e.speed for _, e, _, _ in trace])
    cruise = expert.params.cruise_speed
    assert speeds[-100:].min() > cruise - 0.15 and speeds.max() < cruise + 0.15
    assert abs(ego.lateral) < 0.05 and abs(ego.yaw) < 0.01
    last = trace[-1][2]
    assert last.action_class == ActionClass.GO and last.hazard == Hazard.NONE
    # 10 waypoints every 0.5 s at cruise: 4 m apart, straight ahead
    assert last.waypoints.shape == (10, 2)
    assert np.allclose(np.diff(last.waypoints[:, 0]), 0.5 * cruise, atol=0.05)
    assert np.allclose(last.waypoints[:, 1], 0.0, atol=0.05)


def test_follows_an_l_shaped_route_slower_in_the_turn(expert):
    plan = l_plan()
    ego, trace = drive(expert, plan, ego_at(plan, 1.0), 30.0)
    assert ego.route_s > plan.length - 40
    lat = np.array([abs(e.lateral) for _, e, _, _ in trace])
    assert lat.max() < 0.6, f"left the lane in the turn: max lateral {lat.max():.2f} m"
    in_turn = [e.speed for _, e, _, _ in trace if 62 < e.route_s < 70]
    assert in_turn and max(in_turn) < expert.params.junction_speed + 0.1
    assert any(a.hazard in (Hazard.TURN, Hazard.JUNCTION) and a.action_class == ActionClass.SLOW for _, _, a, _ in trace)
    assert abs(ego.yaw - math.pi / 2) < 0.05


# ---------------------------------------------------------------------------- signals
def test_red_signal_stops_before_the_line(expert):
    plan = straight_plan()
    line = 60.0
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, speed=8.0), 20.0, controls_fn=lambda t, e: [signal(line, "r")])
    assert front(ego) < line, f"front at {front(ego):.2f} m, line at {line} m"
    assert front(ego) > line - 3.0
    assert ego.speed < 0.05
    assert max(front(e) for _, e, _, _ in trace) < line
    last = trace[-1][2]
    assert last.action_class == ActionClass.STOP and last.hazard == Hazard.RED_LIGHT and last.hazard_actor == "J"
    assert last.control.brake > 0 and last.control.throttle == 0
    assert np.all(last.waypoints[:, 0] < line - ego.route_s)


def test_red_turning_green_goes_and_green_does_not_stop(expert):
    plan = straight_plan()
    line = 60.0
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, speed=8.0), 20.0,
                       controls_fn=lambda t, e: [signal(line, "r" if t < 10 else "G")])
    assert front(ego) > line + 20 and ego.speed > 6.0
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, speed=8.0), 12.0, controls_fn=lambda t, e: [signal(line, "G")])
    assert min(e.speed for _, e, _, _ in trace) > 7.8
    assert all(a.hazard != Hazard.RED_LIGHT for _, _, a, _ in trace)


def test_a_red_with_the_front_over_the_line_and_the_tail_not_holds_until_green(expert):
    """fokr_bs_demo_long_000: the expert stood behind a leader with its front 1 m over the line, the light turned
    red, and it drove on when the leader left: the tail crossed at red. It now holds while the tail point has not
    crossed; at speed, when stopping before it would need more than ``red_commit_decel``, it goes on."""
    plan = straight_plan()
    line = 60.0
    standing = ego_at(plan, line + 1.0 - 2.3, speed=0.0)  # front 1 m over the line (half length 2.3 m)
    ego, trace = drive(expert, plan, standing, 10.0, controls_fn=lambda t, e: [signal(line, "r" if t < 6 else "G")])
    held = [e for _, e, _, _ in trace[:60]]
    assert max(e.route_s for e in held) - standing.route_s < 0.05
    assert trace[10][2].hazard == Hazard.RED_LIGHT and trace[10][2].action_class == ActionClass.STOP
    assert ego.route_s > standing.route_s + 3.0  # green: it goes
    moving = ego_at(plan, line + 1.0 - 2.3, speed=8.0)  # 8 m/s, the tail point 3.1 m before the line: 10 m/s^2, goes
    a, _ = expert.act(WorldState(0.0, 0, "Test", moving, Actors.empty(), (signal(line, "r"),)), plan)
    assert a.hazard != Hazard.RED_LIGHT and a.action_class == ActionClass.GO
    tail_over = ego_at(plan, line + 2.0, speed=0.0)  # the tail point is past the line: the red is behind it
    a, _ = expert.act(WorldState(0.0, 0, "Test", tail_over, Actors.empty(), (signal(line, "r"),)), plan)
    assert a.hazard != Hazard.RED_LIGHT


def test_yellow_stops_when_comfortable_and_goes_when_too_close(expert):
    plan = straight_plan()
    far = WorldState(0.0, 0, "Test", ego_at(plan, 14.0, 8.0), Actors.empty(), (signal(30.0, "y"),))
    a, _ = expert.act(far, plan)  # 12.7 m before its stop point: ~2.5 m/s^2 stops it
    assert a.hazard == Hazard.YELLOW_LIGHT and a.target_speed < 8.0 and a.control.brake > 0
    close = WorldState(0.0, 0, "Test", ego_at(plan, 24.0, 8.0), Actors.empty(), (signal(30.0, "y"),))
    a, _ = expert.act(close, plan)  # 3.7 m from the line at 8 m/s: stopping needs ~9 m/s^2
    assert a.hazard != Hazard.YELLOW_LIGHT and a.action_class == ActionClass.GO


def test_stop_sign_full_stop_then_go(expert):
    plan = straight_plan()
    line = 50.0
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, speed=8.0), 25.0, controls_fn=lambda t, e: [stop_sign(line)])
    assert front(ego) > line + 20, "never went on after the stop"
    before = [(e, a) for _, e, a, _ in trace if front(e) < line]
    stopped = [e for e, _ in before if e.speed < expert.params.stop_sign_speed and front(e) > line - expert.params.stop_zone_m]
    assert stopped, "no full stop within the stop zone"
    assert any(a.hazard == Hazard.STOP_SIGN and a.action_class == ActionClass.STOP for e, a in before)
    served = [m.stop_served_s for _, _, _, m in trace]
    assert served[0] == -math.inf and served[-1] == line


def test_a_served_stop_sign_is_latched_in_the_memory(expert):
    plan = straight_plan()
    state = WorldState(0.0, 0, "Test", ego_at(plan, 47.0, 0.0), Actors.empty(), (stop_sign(50.0),))
    a_fresh, m1 = expert.act(state, plan, ExpertMemory())
    assert m1.stop_served_s == 50.0  # standing in the zone serves it
    a_served, m2 = expert.act(state, plan, m1)
    assert a_served.hazard != Hazard.STOP_SIGN and a_served.control.throttle > 0
    assert m2 == m1


# ---------------------------------------------------------------------------- actors
def test_pedestrian_on_the_path_yields(expert):
    plan = straight_plan()
    ped = {"id": "p0", "kind": int(ActorKind.PEDESTRIAN), "x": 40.0, "y": 0.5, "length": 0.5, "width": 0.6,
           "yaw": math.pi / 2, "speed": 0.0}
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 12.0, actors_fn=lambda t: actors(ped))
    assert ego.speed < 0.05
    assert front(ego) < 40.0 - 0.3 - 2.0
    assert trace[-1][2].hazard == Hazard.PEDESTRIAN and trace[-1][2].hazard_actor == "p0"


def test_pedestrian_about_to_cross_is_yielded_to_then_passed(expert):
    plan = straight_plan()
    # walks north across the road at x = 45, from the kerb at y = -6, 1.3 m/s
    def peds(t):
        return actors({"id": "walker", "kind": int(ActorKind.PEDESTRIAN), "x": 45.0, "y": -6.0 + 1.3 * t,
                       "length": 0.5, "width": 0.6, "yaw": math.pi / 2, "speed": 1.3})
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 25.0, actors_fn=peds)
    min_clear = min(
        math.hypot(e.x - 45.0, e.y - (-6.0 + 1.3 * t)) for t, e, _, _ in trace)
    assert min_clear > 3.0, f"came within {min_clear:.2f} m of the pedestrian"
    assert any(a.hazard == Hazard.PEDESTRIAN for _, _, a, _ in trace)
    assert front(ego) > 70.0, "did not go on once the pedestrian had crossed"


def test_slower_leader_keeps_distance_over_a_minute(expert):
    plan = straight_plan(900.0)
    v_lead = 4.0

    def lead(t):
        return actors({"id": "lead", "kind": int(ActorKind.VEHICLE), "x": 30.0 + v_lead * t, "y": 0.0, "speed": v_lead})

    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 60.0, actors_fn=lead)
    gaps = np.array([(30.0 + v_lead * t - 2.25) - (e.x + 0.5 * e.length) for t, e, _, _ in trace])
    assert gaps.min() > expert.params.min_gap_vehicle_m - 0.3, f"gap fell to {gaps.min():.2f} m"
    speeds = np.array([e.speed for _, e, _, _ in trace])
    assert abs(speeds[-100:].mean() - v_lead) < 0.2
    want = expert.params.min_gap_vehicle_m + expert.params.time_gap_s * v_lead
    assert abs(gaps[-100:].mean() - want) < 1.5
    assert trace[-1][2].hazard == Hazard.VEHICLE and trace[-1][2].action_class == ActionClass.SLOW


def test_stops_behind_a_stopped_leader(expert):
    plan = straight_plan()
    car = {"id": "parked_queue", "kind": int(ActorKind.VEHICLE), "x": 50.0, "y": 0.0}
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 20.0, actors_fn=lambda t: actors(car))
    gap = (50.0 - 2.25) - front(ego)
    assert ego.speed < 0.05 and expert.params.min_gap_vehicle_m - 0.3 < gap < expert.params.min_gap_vehicle_m + 1.5
    assert trace[-1][2].action_class == ActionClass.STOP


def test_oncoming_and_parallel_traffic_do_not_stop_it(expert):
    plan = straight_plan()

    def traffic(t):
        return actors({"id": "oncoming", "kind": int(ActorKind.VEHICLE), "x": 120.0 - 8.0 * t, "y": 3.2,
                       "yaw": math.pi, "speed": 8.0},
                      {"id": "beside", "kind": int(ActorKind.VEHICLE), "x": 5.0 + 8.0 * t, "y": -3.2, "speed": 8.0},
                      {"id": "parked", "kind": int(ActorKind.VEHICLE), "x": 40.0, "y": -2.6, "width": 1.8,
                       "parked": True})
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 10.0, actors_fn=traffic)
    assert min(e.speed for _, e, _, _ in trace) > 7.8


def test_route_lane_change_falls_in_behind_a_slower_car_beside(expert):
    """The route blends one lane to the right (like plan_route's lane changes) past a slower car in that lane."""
    from pipelines.world.geometry import Box, boxes_overlap

    xs = np.arange(0.0, 301.0)
    ys = -3.2 * np.clip((xs - 30.0) / 40.0, 0.0, 1.0)
    plan = plan_from_polyline(np.stack([xs, ys], axis=1))
    v_car = 6.0

    def car(t):  # in the right lane, ahead of the ego at the start, slower: beside it just as the route drifts over
        return actors({"id": "slow", "kind": int(ActorKind.VEHICLE), "x": 10.0 + v_car * t, "y": -3.2, "speed": v_car})

    # (without the side check the ego sideswipes it: 13 frames of overlap with these numbers)
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 25.0, actors_fn=car)
    for t, e, _, _ in trace:
        c = car(t)
        assert not boxes_overlap(Box.of(e), c.x, c.y, c.yaw, c.length, c.width)[0], f"side collision at t={t:.1f}"
    assert any(a.hazard == Hazard.VEHICLE and a.hazard_actor == "slow" for _, _, a, _ in trace)
    assert ego.x < 10.0 + v_car * 25.0  # ended up behind it


def _right_lane_change_plan():
    """The route blends one lane to the right between x = 30 and x = 55 (25 m, like plan_route), recorded as a LaneChange."""
    from pipelines.world.route import LaneChange

    xs = np.arange(0.0, 401.0)
    ys = -3.2 * np.clip((xs - 30.0) / 25.0, 0.0, 1.0)
    plan = plan_from_polyline(np.stack([xs, ys], axis=1))
    s0 = float(np.interp(30.0, plan.points[:, 0], plan.s))
    s1 = float(np.interp(55.0, plan.points[:, 0], plan.s))
    plan.lane_changes = [LaneChange(s0, s1, "e0_1", "e0_0", -1, 3.2, 3.2)]
    return plan


def test_route_lane_change_waits_for_a_car_approaching_in_the_target_lane(expert):
    """A fast car comes up from behind in the target lane and does not react (SUMO cannot see the ego there
    until its centre is across): the ego must hold its lane until the car has passed, then change."""
    from pipelines.world.geometry import Box, boxes_overlap

    plan = _right_lane_change_plan()
    v_car = 13.0

    def car(t):  # 45 m behind the ego's start, in the right lane, 13 m/s: level with the ego around the change
        return actors({"id": "fast", "kind": int(ActorKind.VEHICLE), "x": -45.0 + v_car * t, "y": -3.2, "speed": v_car})

    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 6.0), 25.0, actors_fn=car)
    for t, e, _, _ in trace:
        c = car(t)
        assert not boxes_overlap(Box.of(e), c.x, c.y, c.yaw, c.length, c.width)[0], f"collision at t={t:.1f}"
        if e.y < -1.0:  # the ego's side is in the target lane: the car must be past it by then
            assert c.x - 0.5 * c.length[0] > e.x + 0.5 * e.length, f"moved over beside / in front of the car at t={t:.1f}"
    assert any(a.hazard == Hazard.LANE_CHANGE and a.hazard_actor == "fast" for _, _, a, _ in trace)
    # the wait is the memory's second part: held while waiting, cleared once the change goes on
    waits = [m.lane_change_wait_s0 for _, _, a, m in trace if a.hazard == Hazard.LANE_CHANGE]
    assert waits and all(w == plan.lane_changes[0].s0 for w in waits) and trace[-1][3].lane_change_wait_s0 == -math.inf
    assert abs(ego.y + 3.2) < 0.2 and ego.x > 150.0, "did not complete the change and drive on"

    # the same car far behind (100 m more): a safe gap, the ego changes at once without waiting
    def far(t):
        return actors({"id": "fast", "kind": int(ActorKind.VEHICLE), "x": -145.0 + v_car * t, "y": -3.2, "speed": v_car})

    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 6.0), 10.0, actors_fn=far)
    assert not any(a.hazard == Hazard.LANE_CHANGE for _, _, a, _ in trace)
    assert ego.y < -3.0


def test_route_lane_change_does_not_brake_for_a_follower_once_under_way(expert):
    """Committed to the change, a car appearing behind in the target lane is not braked for (that is how the ego
    got rear-ended on Town05_long_001): the ego keeps its speed and finishes the change."""
    plan = _right_lane_change_plan()
    # the ego is past its waiting point (its side about to enter the target lane) when a car shows up 12 m behind
    ego0 = ego_at(plan, 36.0, 8.0)
    car = lambda t: actors({"id": "late", "kind": int(ActorKind.VEHICLE), "x": 36.0 - 12.0 + 12.0 * t, "y": -3.2,
                            "speed": 12.0})
    ego, trace = drive(expert, plan, ego0, 1.5, actors_fn=car)
    assert min(e.speed for _, e, _, _ in trace) > 7.5
    assert not any(a.hazard_actor == "late" for _, _, a, _ in trace)


def test_route_lane_change_rechecks_the_target_lane_when_restarting_mid_change(expert):
    """Stopped past its commit point behind a queue (A10KW_short_000, generated traffic): when the queue moves the
    ego must check the target lane again before it goes on into it, and wait for a car coming up that lane from
    behind (the car does not react: SUMO sees the ego on its old lane until its centre is across)."""
    from pipelines.world.geometry import Box, boxes_overlap

    plan = _right_lane_change_plan()
    ego0 = ego_at(plan, 36.0, 0.0)  # committed (past its waiting point), still wholly clear of a car in the target lane
    v_car = 14.0

    def traffic(t):
        # the queue's last car stands in the old lane ahead of the ego until t = 3 s, then drives off;
        # car111 comes up the target lane from 60 m behind at 14 m/s, level with the ego about when it would cross
        lead_x = 44.0 + (0.0 if t < 3.0 else min(0.5 * 3.0 * (t - 3.0) ** 2, 200.0))
        lead_v = 0.0 if t < 3.0 else min(3.0 * (t - 3.0), 20.0)
        return actors({"id": "queue", "kind": int(ActorKind.VEHICLE), "x": lead_x, "y": 0.0, "speed": lead_v},
                      {"id": "car111", "kind": int(ActorKind.VEHICLE), "x": -40.0 + v_car * t, "y": -3.2, "speed": v_car})

    ego, trace = drive(expert, plan, ego0, 15.0, actors_fn=traffic)
    for t, e, _, _ in trace:
        c = traffic(t)
        hit = boxes_overlap(Box.of(e), c.x, c.y, c.yaw, c.length, c.width)
        assert not hit.any(), f"collision with {c.ids[int(np.argmax(hit))]} at t={t:.1f}"
        if e.y - 0.5 * e.width < -3.2 + 0.5 * 1.8:  # the ego's side reaches a car centred in the target lane
            assert c.x[1] - 0.5 * c.length[1] > e.x + 0.5 * e.length, f"moved over in front of car111 at t={t:.1f}"
    assert any(a.hazard == Hazard.LANE_CHANGE and a.hazard_actor == "car111" for _, _, a, _ in trace)
    assert abs(ego.y + 3.2) < 0.2 and ego.x > 60.0, "did not complete the change and drive on"


def _overlaps(ego: EgoState, acts: Actors) -> bool:
    from pipelines.world.geometry import Box, boxes_overlap

    return bool(boxes_overlap(Box.of(ego), acts.x, acts.y, acts.yaw, acts.length, acts.width).any())


def _ramp_merge_plan():
    """A10KW's junction 21432442 in small: the route leaves a merge junction (the merge point at x = 28) in the left lane
    and changes at once (x = 30 to 36) to the right lane, which a ramp feeds, coming up 40 degrees off from the right."""
    from pipelines.world.route import FeederLane, LaneChange, Merge

    xs = np.arange(0.0, 401.0)
    ys = -3.2 * np.clip((xs - 30.0) / 6.0, 0.0, 1.0)
    plan = plan_from_polyline(np.stack([xs, ys], axis=1))
    s_at = lambda x: float(np.interp(x, plan.points[:, 0], plan.s))
    plan.lane_changes = [LaneChange(s_at(30.0), s_at(36.0), "e1_1", "e1_0", -1, 3.2, 3.2)]
    merge = (28.0, -3.2)
    a = math.radians(40.0)
    ramp = np.array([[merge[0] - 80.0 * math.cos(a), merge[1] - 80.0 * math.sin(a)], merge])  # its junction lane ends at x = 28
    plan.merges = (Merge(s_at(28.0), "e1_0", "J", s_at(22.0), True, (FeederLane("ramp_0", ramp, 0.0),)),)
    return plan, merge, a


def test_route_lane_change_waits_for_a_car_merging_into_the_target_lane(expert):
    """A10KW_long_001: ``rampWest.9`` came up the ramp from behind at 11 m/s and hit the ego's rear as it changed into the
    lane the ramp feeds, just past the merge. A car on a lane that merges into the target lane is a follower there: the
    ego must wait before the change until it has passed (the car does not react: SUMO sees the ego on its old lane)."""
    plan, (mx, my), a = _ramp_merge_plan()
    v_car, d0 = 11.0, 40.0  # 40 m up the ramp at the start: at the merge point at 3.6 s

    def car(t):
        d = v_car * t - d0  # past the merge point (> 0): on in the target lane
        if d < 0:
            return actors({"id": "rampWest.9", "kind": int(ActorKind.VEHICLE), "x": mx + d * math.cos(a),
                           "y": my + d * math.sin(a), "yaw": a, "speed": v_car, "lane": "ramp_0"})
        return actors({"id": "rampWest.9", "kind": int(ActorKind.VEHICLE), "x": mx + d, "y": my, "speed": v_car,
                       "lane": "e1_0"})

    ego, trace = drive(expert, plan, ego_at(plan, 12.0, 4.0), 20.0, actors_fn=car)
    hits = [t for t, e, _, _ in trace if _overlaps(e, car(t))]
    assert not hits, f"collision from t={hits[0]:.1f} to {hits[-1]:.1f} s"
    for t, e, _, _ in trace:
        c = car(t)
        if e.y - 0.5 * e.width < -1.6:  # the ego's side is in the target lane: the car must be past it by then
            assert c.x[0] - 0.5 * c.length[0] > e.x + 0.5 * e.length, f"moved over in front of the merging car at t={t:.1f}"
    assert any(a.hazard == Hazard.LANE_CHANGE and a.hazard_actor == "rampWest.9" for _, _, a, _ in trace)
    # the change begins right at the merge: it waits before the merge point (a merging car may need the ego's lane)
    at_merge = next(e for t, e, _, _ in trace if v_car * t >= d0)
    assert front(at_merge) < plan.merges[0].s, "waited across the start of the lane it leaves"
    assert abs(ego.y + 3.2) < 0.2 and ego.x > 100.0, "did not complete the change and drive on"


def test_a_brisk_lane_change_waits_with_its_front_out_of_the_target_lane(expert):
    """SUMO puts the ego on the lane its front bumper is on. On a brisk change (5 m for 3.2 m across) an ego waiting
    with its centre half-way to where its side enters the target lane has its front across the lane boundary: SUMO's
    traffic there sees it in that lane. It waits where its front is not yet that far."""
    from pipelines.world.route import LaneChange

    xs = np.arange(0.0, 401.0)
    plan = plan_from_polyline(np.stack([xs, -3.2 * np.clip((xs - 40.0) / 5.0, 0.0, 1.0)], axis=1))
    plan.lane_changes = [LaneChange(40.0, float(np.interp(45.0, plan.points[:, 0], plan.s)), "e0_1", "e0_0", -1, 3.2, 3.2)]

    def car(t):  # comes up the target lane at 12 m/s from 35 m behind, level with the ego about when it would change
        return actors({"id": "fast", "kind": int(ActorKind.VEHICLE), "x": -15.0 + 12.0 * t, "y": -3.2, "speed": 12.0})

    ego, trace = drive(expert, plan, ego_at(plan, 20.0, 5.0), 15.0, actors_fn=car)
    assert not [t for t, e, _, _ in trace if _overlaps(e, car(t))]
    assert any(a.hazard == Hazard.LANE_CHANGE and a.hazard_actor == "fast" for _, _, a, _ in trace)
    # until the car is past, the ego's front corner on the target lane's side stays in its own lane (y > -1.6)
    corner = [float(e.to_world(0.5 * e.length, -0.5 * e.width)[1]) for t, e, _, _ in trace
              if car(t).x[0] - 2.25 < e.x + 0.5 * e.length]
    assert min(corner) > -1.6, f"its front corner went {-1.6 - min(corner):.2f} m into the target lane beside the car"
    assert abs(ego.y + 3.2) < 0.2 and ego.x > 60.0, "did not complete the change and drive on"


def test_merge_into_its_own_lane_yields_to_a_car_on_the_other_approach(expert):
    """The route comes up a ramp (40 degrees off, a yield line 8 m before the merge point) into the one lane of the main
    road, and a car comes along the main road, which has priority, at 11 m/s: it is no crossing traffic (it moves the
    ego's way) nor in the ego's path yet, but a follower of the lane both join. The ego waits at the line while the car
    would come up behind or beside it, then merges behind it."""
    from pipelines.world.route import FeederLane, LaneSpan, Merge

    a = math.radians(40.0)
    plan = plan_from_polyline([[-70.0 * math.cos(a), -70.0 * math.sin(a)], [0.0, 0.0], [300.0, 0.0]])
    s_m = 70.0  # the merge point, (0, 0)
    plan.spans = [LaneSpan(0.0, s_m - 8.0, "ramp_0", "ramp", 0, 3.2, 13.89),
                  LaneSpan(s_m - 8.0, s_m, ":J_0_0", ":J_0", 0, 3.2, 13.89, junction="J"),
                  LaneSpan(s_m, plan.length, "e1_0", "e1", 0, 3.2, 13.89)]
    plan.merges = (Merge(s_m, "e1_0", "J", s_m - 8.0, False,
                         (FeederLane("main_0", np.array([[-100.0, 0.0], [-8.0, 0.0]]), 8.0),
                          FeederLane(":J_1_0", np.array([[-8.0, 0.0], [0.0, 0.0]]), 0.0))),)
    line = TrafficControl(ControlKind.YIELD, s_m - 8.0, -8.0 * math.cos(a), -8.0 * math.sin(a), a, "m", "J")

    def car(t):
        x = -80.0 + 11.0 * t  # at the merge point at 7.3 s
        return actors({"id": "main", "kind": int(ActorKind.VEHICLE), "x": x, "y": 0.0, "speed": 11.0,
                       "lane": "main_0" if x < -8.0 else (":J_1_0" if x < 0.0 else "e1_0")})

    ego, trace = drive(expert, plan, ego_at(plan, 20.0, 6.0), 18.0, actors_fn=car, controls_fn=lambda t, e: [line])
    hits = [t for t, e, _, _ in trace if _overlaps(e, car(t))]
    assert not hits, f"collision from t={hits[0]:.1f} to {hits[-1]:.1f} s"
    for t, e, _, _ in trace:
        if front(e) > s_m:  # in the lane both join: behind the car
            assert car(t).x[0] - 2.25 > 0.0, f"merged in front of the car at t={t:.1f}"
    assert any(a.hazard == Hazard.YIELD and a.hazard_actor == "main" for _, _, a, _ in trace)
    assert ego.x > 40.0, "did not merge and drive on"


def test_crossing_vehicle_is_yielded_to_at_a_permissive_link(expert):
    """Foe with priority from the right, at a yield junction: wait at the line, then go after it passed."""
    plan = straight_plan()
    line = 40.0
    # foe drives north along x = 45 from y = -40 at 10 m/s: at the crossing at t = 4 s
    def foe(t):
        return actors({"id": "foe", "kind": int(ActorKind.VEHICLE), "x": 45.0, "y": -40.0 + 10.0 * t,
                       "yaw": math.pi / 2, "speed": 10.0})
    ctrl = TrafficControl(ControlKind.YIELD, line, line, 0.0, 0.0, "m", "J")
    ego, trace = drive(expert, plan, ego_at(plan, 20.0, 6.0), 14.0, actors_fn=foe, controls_fn=lambda t, e: [ctrl])
    boxes_min = min(max(abs(e.x - 45.0) - 0.5 * e.length - 0.9, abs(e.y - (-40.0 + 10.0 * t)) - 0.5 * e.width - 2.25)
                    for t, e, _, _ in trace)
    assert boxes_min > 1.0, f"boxes came within {boxes_min:.2f} m"
    t_cross = [t for t, e, _, _ in trace if front(e) > line]
    assert t_cross and t_cross[0] > 3.5, "entered before the foe passed"
    assert any(a.hazard == Hazard.YIELD and a.hazard_actor == "foe" for _, _, a, _ in trace)
    assert front(ego) > 60


def test_does_not_enter_a_junction_with_a_blocked_exit(expert):
    plan = l_plan()
    # a stopped car just beyond the junction exit, on the route
    jx, jy, _ = plan.point_at(60.0 + 0.5 * math.pi * 8.0 + 4.0)
    car = {"id": "queue", "kind": int(ActorKind.VEHICLE), "x": jx, "y": jy, "yaw": math.pi / 2}
    ego, trace = drive(expert, plan, ego_at(plan, 1.0, 8.0), 20.0, actors_fn=lambda t: actors(car))
    assert front(ego) < 60.0 and ego.speed < 0.05
    assert trace[-1][2].hazard == Hazard.JUNCTION_BLOCKED and trace[-1][2].hazard_actor == "queue"


# ---------------------------------------------------------------------------- purity, speed
def test_act_is_pure(expert):
    plan = l_plan()
    acts = actors({"id": "a", "kind": int(ActorKind.VEHICLE), "x": 30.0, "y": 0.0, "speed": 3.0},
                  {"id": "p", "kind": int(ActorKind.PEDESTRIAN), "x": 55.0, "y": -3.0, "yaw": math.pi / 2,
                   "speed": 1.2, "length": 0.5, "width": 0.6})
    state = WorldState(1.0, 10, "Test", ego_at(plan, 10.0, 6.0), acts, (stop_sign(58.0),))
    before_state = copy.deepcopy(state)
    before_points = plan.points.copy()
    mem = ExpertMemory(12.5)
    a1, m1 = expert.act(state, plan, mem)
    a2, m2 = Expert(ExpertParams()).act(state, plan, mem)  # a fresh expert: no cache effects
    a3, m3 = expert.act(state, plan, mem)
    for a in (a2, a3):
        assert np.array_equal(a.waypoints, a1.waypoints) and a.control == a1.control
        assert (a.target_speed, a.action_class, a.hazard, a.hazard_actor) == (a1.target_speed, a1.action_class, a1.hazard, a1.hazard_actor)
    assert m1 == m2 == m3 == mem
    assert np.array_equal(plan.points, before_points)
    for col in ("x", "y", "yaw", "speed"):
        assert np.array_equal(getattr(state.actors, col), getattr(before_state.actors, col))
    assert state.ego == before_state.ego and state.controls == before_state.controls


def test_controls_are_valid_and_params_validate():
    with pytest.raises(ValueError, match="junction_speed"):
        ExpertParams(cruise_speed=5.0, junction_speed=6.0)
    with pytest.raises(ValueError):
        ExpertParams(bogus=1.0)
    e = Expert()
    plan = straight_plan()
    rng = np.random.default_rng(0)
    n = 150
    acts = Actors(ids=tuple(f"v{i}" for i in range(n)), kind=rng.integers(0, 4, n).astype(np.int8),
                  x=rng.uniform(-50, 150, n), y=rng.uniform(-30, 30, n), yaw=rng.uniform(-math.pi, math.pi, n),
                  speed=rng.uniform(0, 12, n), length=np.full(n, 4.5), width=np.full(n, 1.8), height=np.full(n, 1.5),
                  lane=("",) * n, parked=np.zeros(n, bool))
    for s in (1.0, 30.0, 90.0):
        a, _ = e.act(WorldState(0.0, 0, "Test", ego_at(plan, s, 5.0), acts, (signal(s + 20, "g"),)), plan)
        a.control.validated()
        assert np.all(np.isfinite(a.waypoints)) and math.isfinite(a.target_speed)
