"""Every leaderboard rule on hand-built traces, then the runner in a real SUMO world."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from pipelines.leaderboard.criteria import StopSignCriterion, route_timeout_s
from pipelines.leaderboard.lanes import LaneLocator
from pipelines.leaderboard.outcome import (
    END_AGENT_ERROR, END_BLOCKED, END_COMPLETED, END_ROUTE_DEVIATION, END_TIMEOUT, Infraction, RouteOutcome,
)
from pipelines.leaderboard.params import CriteriaParams, EvaluateParams
from pipelines.leaderboard.runner import RouteCriteria
from pipelines.leaderboard.stop_lines import StopLine, town_lines_of
from pipelines.leaderboard.scoring import (
    global_record, infraction_penalty, per_km_lb1_formula, per_km_pooled, results_document, route_record, routes_table,
    summary_row,
)
from pipelines.world.geometry import points_in_polygon
from pipelines.world.route import LaneSpan, PlannedControl, Route, RoutePlan
from pipelines.world.state import ActorKind, Actors, ControlKind, EgoState, WorldState
from pipelines.world.static_map import LaneGeom, StaticMap

DT = 0.1
P = CriteriaParams()


# --------------------------------------------------------------------------- hand-built world
def straight_plan(length=200.0, controls=()) -> RoutePlan:
    """A route along +x on lane e0_0 (y = 0); the opposite lane -e0_0 runs along y = 3.2."""
    n = int(length) + 1
    pts = np.stack([np.linspace(0.0, length, n), np.zeros(n)], axis=1)
    route = Route("R0", "T", "short", ("e0",), length, (0.0, 0.0), (length, 0.0))
    spans = [LaneSpan(0.0, length, "e0_0", "e0", 0, 3.2, 13.9)]
    return RoutePlan(route, pts, np.linspace(0.0, length, n), spans, list(controls))


def test_projection_with_a_hint_past_either_end_of_the_route_goes_on_straight():
    """A hint far beyond the end (or before the start) searches the end segment, as a projection without one."""
    plan = straight_plan(100.0)
    for x, hint in ((130.0, 400.0), (-25.0, -300.0), (60.0, 60.0)):
        assert plan.project(x, 1.0, s_hint=hint) == pytest.approx(plan.project(x, 1.0))
        assert plan.project(x, 1.0) == pytest.approx((x, 1.0))


def road_map(length=200.0, buildings=(), poles=None) -> StaticMap:
    lanes = [LaneGeom("e0_0", "e0", "road", np.array([[-20.0, 0.0], [length + 20.0, 0.0]]), 3.2),
             LaneGeom("-e0_0", "-e0", "road", np.array([[length + 20.0, 3.2], [-20.0, 3.2]]), 3.2)]
    return StaticMap("T", lanes, {}, list(buildings), np.full(len(buildings), 5.0),
                     np.zeros((0, 4)) if poles is None else np.asarray(poles, float), np.zeros((0, 6)), [],
                     (-20, -20, length + 20, 20))


def ws(t, x, y=0.0, yaw=0.0, speed=5.0, actors=None, tls=None) -> WorldState:
    return WorldState(time=round(t, 6), step=int(round(t / DT)), town="T",
                      ego=EgoState(x=x, y=y, yaw=yaw, speed=speed), actors=actors or Actors.empty(), tls_states=tls or {})


def car(id_, x, y, yaw=0.0, kind=ActorKind.VEHICLE, length=4.5, width=1.8):
    return Actors.from_records([{"id": id_, "kind": int(kind), "x": x, "y": y, "yaw": yaw, "speed": 0.0,
                                 "length": length, "width": width, "height": 1.5}])


def at(plan, smap, x0: float, tls=None) -> RouteCriteria:
    """Criteria of a route whose ego has driven from the start to ``x0`` (2 m per step, ending at t = -0.1 s),
    so that a test can begin mid-route (the ego always starts at the route start)."""
    c = RouteCriteria(plan, smap, P, DT)
    xs = np.arange(0.0, x0, 2.0)
    for i, x in enumerate(xs):
        c.update(ws(-(len(xs) - i) * DT, float(x), speed=20.0, tls=tls))
    assert not c.ended and c.infractions == []
    return c


def drive(criteria: RouteCriteria, states) -> list[Infraction]:
    out = []
    for s in states:
        out += criteria.update(s)
        if criteria.ended:
            break
    return out


def cruise(x0=0.0, speed=5.0, t0=0.0, duration=10.0, **kw):
    n = int(round(duration / DT))
    return [ws(t0 + i * DT, x0 + speed * i * DT, speed=speed, **kw) for i in range(n + 1)]


def outcome(infractions=(), rc=100.0, reached=True, length=1000.0, end=END_COMPLETED, rid="r") -> RouteOutcome:
    return RouteOutcome(rid, "T", "long", length, list(infractions), rc, reached, end, 100.0)


def inf(kind, value=0.0):
    return Infraction(kind, 0.0, 0, 0.0, 0.0, kind, value=value)


# --------------------------------------------------------------------------- scoring rules
def test_multipliers_compose_by_product():
    o = outcome([inf("collisions_pedestrian"), inf("collisions_vehicle"), inf("collisions_vehicle"),
                 inf("collisions_layout"), inf("red_light"), inf("stop_infraction"), inf("outside_route_lanes", 10.0),
                 inf("route_dev"), inf("route_timeout"), inf("vehicle_blocked")])
    expected = 0.5 * 0.6 * 0.6 * 0.65 * 0.7 * 0.8 * 0.9  # the last three carry no multiplier
    assert infraction_penalty(o) == pytest.approx(expected)
    rec = route_record(o, 0)
    assert rec["scores"]["score_penalty"] == pytest.approx(expected)
    assert rec["scores"]["score_composed"] == pytest.approx(100.0 * expected)
    assert len(rec["infractions"]["collisions_vehicle"]) == 2
    assert infraction_penalty(outcome()) == 1.0


def test_route_record_status_and_ds():
    rec = route_record(outcome([inf("red_light")], rc=40.0, reached=False, end=END_TIMEOUT), 3)
    assert rec["status"] == "Failed - Agent timed out"
    assert rec["scores"]["score_route"] == 40.0
    assert rec["scores"]["score_composed"] == pytest.approx(28.0)
    assert route_record(outcome(rc=5.0, reached=False, end=END_BLOCKED), 0)["status"] == "Failed - Agent got blocked"
    assert route_record(outcome(rc=5.0, reached=False, end=END_ROUTE_DEVIATION), 0)["status"] == "Failed - Agent deviated from the route"
    assert route_record(outcome(), 0)["status"] == "Completed"


def test_per_km_pooled_and_lb1_formula():
    # route A: 2 km, RC 50 %, 1 vehicle collision; route B: 1 km, RC 100 %, 2 red lights
    a = route_record(outcome([inf("collisions_vehicle")], rc=50.0, reached=False, length=2000.0, end=END_TIMEOUT, rid="a"), 0)
    b = route_record(outcome([inf("red_light"), inf("red_light")], length=1000.0, rid="b"), 1)
    pooled = per_km_pooled([a, b])
    km = 0.5 * 2.0 + 1.0 * 1.0
    assert pooled["collisions_vehicle"] == pytest.approx(1 / km)
    assert pooled["red_light"] == pytest.approx(2 / km)
    assert pooled["collisions_pedestrian"] == 0.0
    lb1 = per_km_lb1_formula([a, b])  # sum of count / (RC[%] * km): 100x smaller here
    assert lb1["collisions_vehicle"] == pytest.approx(1 / (50.0 * 2.0))
    assert lb1["red_light"] == pytest.approx(2 / (100.0 * 1.0))
    g = global_record([a, b])
    assert g["scores"]["score_route"] == pytest.approx(75.0)
    assert g["scores"]["score_composed"] == pytest.approx((50 * 0.6 + 100 * 0.49) / 2)
    assert g["scores_std_dev"]["score_route"] == pytest.approx(np.std([50, 100], ddof=1))
    assert g["meta"]["km_driven"] == pytest.approx(2.0)
    assert g["status"] == "Failed" and g["meta"]["exceptions"] == [("a", 0, "Failed - Agent timed out")]
    # one route: leaderboard 1.0 writes the spread as the string "NaN"; the flat figures read it as a float NaN
    one = results_document([b], 1)
    assert one["_checkpoint"]["global_record"]["scores_std_dev"] == {k: "NaN" for k in ("score_composed", "score_route", "score_penalty")}
    assert math.isnan(summary_row(one)["DS_std"]) and summary_row(results_document([a, b], 2))["DS_std"] > 0


def test_per_km_with_nothing_driven_is_floored():
    r = route_record(outcome([inf("vehicle_blocked")], rc=0.0, reached=False, end=END_BLOCKED), 0)
    assert per_km_pooled([r])["vehicle_blocked"] == pytest.approx(1 / 0.001)


def test_results_document_layout():
    recs = [route_record(outcome(rid="a"), 0), route_record(outcome(rc=20.0, reached=False, end=END_AGENT_ERROR, rid="b"), 1)]
    doc = results_document(recs, total_routes=2, agent="x", town="T", route_set="long")
    cp = doc["_checkpoint"]
    assert cp["progress"] == [2, 2] and len(cp["records"]) == 2
    assert set(cp["global_record"]) >= {"route_id", "status", "infractions", "scores", "meta"}
    assert doc["entry_status"] == "Finished with agent errors" and doc["eligible"] is True
    assert len(doc["values"]) == len(doc["labels"]) == 12
    assert float(doc["values"][1]) == pytest.approx(60.0)
    partial = results_document(recs[:1], total_routes=2)
    assert partial["entry_status"] == "Finished with missing data" and partial["eligible"] is False
    df = routes_table(recs, "x")
    assert df.height == 2 and df["RC"].to_list() == [100.0, 20.0]


# --------------------------------------------------------------------------- criteria on traces
def test_route_completion_counts_100_only_past_99_pct_within_10m():
    plan = straight_plan(200.0)
    c = RouteCriteria(plan, road_map(), P, DT)
    # stop at 197.5 m: 98.75 %, not over 99 %, although within 10 m of the goal
    states = cruise(speed=5.0, duration=39.5)
    drive(c, states + [ws(states[-1].time + DT * i, 197.5, speed=0.0) for i in range(1, 5)])
    assert not c.ended and c.completion.percentage == pytest.approx(98.5, abs=0.6)
    # waypoint 198 passed: exactly 99 %, not over it
    c.update(ws(40.0, 198.5, speed=1.0))
    assert not c.ended and c.completion.percentage == pytest.approx(99.0)
    # waypoint 199 passed (99.5 %) within 10 m of the goal: 100 % and the route ends
    c.update(ws(40.1, 199.5, speed=1.0))
    assert c.ended and c.end == END_COMPLETED and c.completion.percentage == 100.0
    assert route_record(c.finish(), 0)["scores"]["score_route"] == 100.0


def test_route_completion_needs_the_goal_not_only_the_share():
    # a 2 km route: 99.5 % passed but 10 m short of the goal stays at 99.5 %
    plan = straight_plan(2000.0)
    c = RouteCriteria(plan, road_map(2000.0), P, DT)
    drive(c, cruise(speed=10.0, duration=198.9))
    assert c.completion.percentage > 99.0 and not c.ended
    c.update(ws(199.2, 1991.5, speed=10.0))
    assert c.ended and c.end == END_COMPLETED


def test_repeated_collision_with_one_actor_counts_once():
    plan = straight_plan(200.0)
    c = at(plan, road_map(), 50.0)
    # the ego pushes against a car ahead for 8 s (same actor, within 3 m): one collision
    other = car("v1", 54.0, 0.0)
    events = drive(c, [ws(i * DT, 50.0 + 0.01 * i, speed=0.1, actors=other) for i in range(80)])
    assert [e.kind for e in events] == ["collisions_vehicle"]
    # a pedestrian pushed along for 1 s: one collision too
    ped = car("p1", 100.0, 0.5, kind=ActorKind.PEDESTRIAN, length=0.3, width=0.5)
    c = at(plan, road_map(), 99.0)
    events = drive(c, [ws(8.0 + i * DT, 99.0 + 0.1 * i, speed=1.0, actors=ped) for i in range(10)])
    assert [e.kind for e in events] == ["collisions_pedestrian"]


def test_same_actor_hit_again_after_5s_and_3m_counts_again():
    plan = straight_plan(200.0)
    c = at(plan, road_map(), 50.0)
    c.update(ws(0.0, 50.0, actors=car("v1", 54.0, 0.0)))
    c.update(ws(1.0, 51.0, actors=car("v1", 55.0, 0.0)))  # within 5 s: same actor ignored
    c.update(ws(6.0, 60.0, actors=car("v1", 64.0, 0.0)))  # 6 s later, 10 m away: counts again
    kinds = [i.kind for i in c.infractions]
    assert kinds == ["collisions_vehicle", "collisions_vehicle"]


def test_another_actor_within_3m_counts_once():
    plan = straight_plan(200.0)
    c = at(plan, road_map(), 50.0)
    c.update(ws(0.0, 50.0, actors=car("v1", 54.0, 0.0)))
    c.update(ws(0.5, 51.0, actors=car("v2", 48.0, 0.0)))  # rear-ended by v2, 1 m from the first hit
    assert [i.kind for i in c.infractions] == ["collisions_vehicle"]


def test_two_wheelers_parked_cars_and_layout():
    plan = straight_plan(200.0)
    bld = np.array([[170.0, 0.5], [180.0, 0.5], [180.0, 10.0], [170.0, 10.0]])
    smap = road_map(buildings=[bld], poles=[[120.0, 1.2, 0.15, 6.0]])

    def first_hit(x, y=0.0, actors=None):
        c = at(plan, smap, x)
        c.update(ws(0.0, x, y=y, actors=actors))
        return [(i.kind, i.message.split(" and id")[0].split("type=")[1]) for i in c.infractions]

    assert first_hit(28.5, actors=car("b1", 30.0, 0.0, kind=ActorKind.BICYCLE, length=1.6, width=0.6)) == \
        [("collisions_vehicle", "vehicle.bicycle")]
    assert first_hit(28.5, actors=car("m1", 30.0, 0.0, kind=ActorKind.MOTORCYCLE, length=2.0, width=0.8)) == \
        [("collisions_vehicle", "vehicle.motorcycle")]
    parked = Actors.from_records([{"id": "parked_0", "kind": 0, "x": 80.0, "y": 1.5, "yaw": 0.0, "speed": 0.0,
                                   "length": 4.5, "width": 1.8, "height": 1.5, "parked": True}])
    assert first_hit(79.0, actors=parked) == [("collisions_vehicle", "vehicle.parked")]
    assert first_hit(120.0) == []  # the pole 1.2 m off the centre line: 0.95 m half width + 0.15 m radius miss it
    assert first_hit(120.0, y=0.2) == [("collisions_layout", "static.pole")]
    assert first_hit(168.0) == [("collisions_layout", "static.building")]  # the building front at y = 0.5


def signal_plan():
    line = PlannedControl(ControlKind.SIGNAL, 100.0, 100.0, 0.0, 0.0, "J1", "J1", 0, 3.2)
    return straight_plan(200.0, [line])


def test_red_light_crossed_at_green_is_not_an_infraction():
    c = at(signal_plan(), road_map(), 80.0)
    drive(c, cruise(x0=80.0, speed=10.0, duration=4.0, tls={"J1": "Gr"}))
    assert [i.kind for i in c.infractions] == []


def test_red_light_crossed_at_red_counts_once():
    c = at(signal_plan(), road_map(), 80.0)
    drive(c, cruise(x0=80.0, speed=10.0, duration=4.0, tls={"J1": "rG"}))
    assert [i.kind for i in c.infractions] == ["red_light"]
    # fast (18 m/s: the tail jumps 1.8 m per step, more than CARLA's tail segment) is still caught
    c = at(signal_plan(), road_map(), 80.0)
    drive(c, cruise(x0=80.0, speed=18.0, duration=3.0, tls={"J1": "r"}))
    assert [i.kind for i in c.infractions] == ["red_light"]


def test_a_line_the_plan_lists_twice_counts_once_per_crossing():
    """A route through the same junction twice lists its line twice (fokr_bs_demo's long routes); one crossing of
    it at red is one infraction, not one per step while the tail sweeps the line."""
    line = PlannedControl(ControlKind.SIGNAL, 100.0, 100.0, 0.0, 0.0, "J1", "J1", 0, 3.2)
    c = at(straight_plan(200.0, [line, line]), road_map(), 80.0)
    drive(c, cruise(x0=80.0, speed=2.0, duration=20.0, tls={"J1": "r"}))
    assert [i.kind for i in c.infractions] == ["red_light"]


def test_red_light_turning_red_after_the_tail_passed_is_not_an_infraction():
    c = at(signal_plan(), road_map(), 90.0)
    # green until the ego's tail (centre - 3.3 m) is past the line at x=100, then red
    states = [ws(i * DT, 90.0 + 1.0 * i, speed=10.0, tls={"J1": "G" if 90.0 + i < 104.5 else "r"}) for i in range(30)]
    drive(c, states)
    assert c.infractions == []


def test_red_light_counts_in_a_lane_the_route_does_not_use_and_off_the_route():
    """Leaderboard 1.0 checks every light of the world: a parallel lane's and a road beside the route's."""
    beside = StopLine("e0_1", 100.0, 3.2, 0.0, 3.2, "J1", (1,))  # the next lane of the same direction
    off = StopLine("f0_0", 100.0, 9.0, 0.0, 3.2, "J3", (0, 1))  # another road, 9 m off the route
    town = [StopLine("e0_0", 100.0, 0.0, 0.0, 3.2, "J1", (0, 1)), beside, off]  # the route's own line, as the net has it

    def run(y, tls):
        c = RouteCriteria(signal_plan(), road_map(), P, DT, stop_lines=town)
        drive(c, [ws(i * DT, 1.0 * i, y=y, speed=10.0, tls=tls) for i in range(130)])
        assert not c.ended
        return [(i.kind, i.actor) for i in c.infractions if i.kind == "red_light"]

    assert run(3.2, {"J1": "Gr"}) == [("red_light", "J1:1")]
    assert run(3.2, {"J1": "rG"}) == []  # that lane's own light is green
    assert run(9.0, {"J3": "rr"}) == [("red_light", "J3:0+1")]
    assert run(9.0, {"J3": "rG"}) == []  # off the route a lane is red only when every way out of it is
    # on the route the plan's link decides, once, however the net lists the lane's links
    assert run(0.0, {"J1": "rG"}) == [("red_light", "J1:0")]
    assert run(0.0, {"J1": "Gr"}) == []


def test_town_stop_lines_are_the_controlled_car_lanes_of_the_net(mini_town):
    net = mini_town[2]
    lines = town_lines_of(net)
    signals = [ln for ln in lines if ln.kind == ControlKind.SIGNAL]
    stops = [ln for ln in lines if ln.kind == ControlKind.STOP]
    assert signals and stops and all(ln.tls_id and ln.link_indices for ln in signals)
    for ln in lines:
        lane = net.getLane(ln.lane)
        assert lane.allows("passenger") and (ln.x, ln.y) == pytest.approx(lane.getShape()[-1])
        assert ln.shape[-1] == pytest.approx((ln.x, ln.y))
    for ln in signals:
        assert {c.getTLLinkIndex() for c in net.getLane(ln.lane).getOutgoing() if c.getTLSID()} >= set(ln.link_indices)
    for ln in stops:
        assert net.getNode(ln.junction).getType() in ("priority_stop", "allway_stop") and not ln.tls_id


def stop_plan():
    return straight_plan(200.0, [PlannedControl(ControlKind.STOP, 100.0, 100.0, 0.0, 0.0, "J2", "", -1, 3.2)])


def test_stop_sign_run_without_stopping():
    c = at(stop_plan(), road_map(), 70.0)
    drive(c, cruise(x0=70.0, speed=5.0, duration=10.0))
    assert [i.kind for i in c.infractions] == ["stop_infraction"]


def test_stop_sign_respected():
    c = at(stop_plan(), road_map(), 60.0)
    before = cruise(x0=80.0, speed=5.0, duration=3.0)  # to x = 95 (in the zone: 95..100)
    stop = [ws(3.0 + i * DT, 96.0, speed=0.0) for i in range(1, 20)]
    after = cruise(x0=96.0, speed=5.0, t0=5.0, duration=4.0)[1:]
    drive(c, before + stop + after)
    assert c.infractions == []


def test_stop_at_0_1_is_not_a_stop():
    c = at(stop_plan(), road_map(), 60.0)
    drive(c, cruise(x0=60.0, speed=10.0, duration=3.0)[:-1] + cruise(x0=90.0, speed=0.1, duration=3.0) + cruise(x0=90.3, speed=5.0, t0=3.1, duration=4.0))
    assert [i.kind for i in c.infractions] == ["stop_infraction"]


def test_stop_sign_counts_in_a_lane_the_route_does_not_use_and_off_the_route():
    beside = StopLine("e0_1", 100.0, 3.2, 0.0, 3.2, "", (), ControlKind.STOP, "J4", ((0.0, 3.2), (100.0, 3.2)))
    off = StopLine("f0_0", 100.0, 9.0, 0.0, 3.2, "", (), ControlKind.STOP, "J5", ((0.0, 9.0), (100.0, 9.0)))

    def run(y, stop_at=None):
        c = RouteCriteria(straight_plan(200.0), road_map(), P, DT, stop_lines=[beside, off])
        states = [ws(i * DT, 1.0 * i, y=y, speed=10.0) for i in range(130)]
        if stop_at is not None:  # a full stop in the zone: 1 s standing at x = stop_at
            k = int(stop_at)
            states = states[:k] + [ws(k * DT + j * DT, float(k), y=y, speed=0.0) for j in range(10)] + \
                [ws((k + 10 + j) * DT, k + 1.0 * j, y=y, speed=10.0) for j in range(1, 40)]
        drive(c, states)
        assert not c.ended
        return [i.actor for i in c.infractions if i.kind == "stop_infraction"]

    assert run(3.2) == ["J4"]
    assert run(9.0) == ["J5"]
    assert run(3.2, stop_at=97) == [] and run(9.0, stop_at=97) == []
    assert run(0.0) == []  # the route's own lane has no sign


def test_stop_zone_follows_a_curved_lane():
    """The zone lies along the sign's lane: a lane that bends into its line puts the zone round the bend."""
    arc = [(100.0 + 20.0 * math.sin(a), 20.0 - 20.0 * math.cos(a)) for a in np.linspace(0.0, math.pi / 2, 40)]
    (x1, y1), (x0, y0) = arc[-1], arc[-2]
    ln = StopLine("c0_0", x1, y1, math.atan2(y1 - y0, x1 - x0), 3.2, "", (), ControlKind.STOP, "J6", tuple(arc))
    zone = StopSignCriterion(straight_plan(200.0), P, [ln]).zones[0][4]
    # the lane's last 5 m before the line at (120, 20) run up along x = ~120; a straight 5 m box would lie along the chord
    assert points_in_polygon([[119.9, 17.5]], zone)[0] and not points_in_polygon([[117.0, 17.5]], zone)[0]


def test_timeout_ends_the_route_at_the_right_time():
    plan = straight_plan(200.0)
    assert route_timeout_s(200.0, P) == 165  # int(0.8 * 200 + 5)
    assert route_timeout_s(201.7, P) == 166  # int(166.36): the leaderboard truncates
    c = RouteCriteria(plan, road_map(), P, DT)
    t_end = None
    for i in range(2000):
        t = i * DT
        c.update(ws(t, 0.1 * t, speed=0.1))  # creeping at exactly 0.1 m/s: never blocked
        if c.ended:
            t_end = t
            break
    assert c.end == END_TIMEOUT and t_end == pytest.approx(165.0)
    rec = route_record(c.finish(), 0)
    assert rec["infractions"]["route_timeout"] == ["Route timeout."]
    assert rec["status"] == "Failed - Agent timed out"
    assert 0 < rec["scores"]["score_route"] < 10


def test_blocked_ends_the_route_after_180s():
    plan = straight_plan(1000.0)
    c = RouteCriteria(plan, road_map(1000.0), P, DT)
    drive(c, cruise(speed=5.0, duration=10.0))  # last moving at t = 10 s
    t_end = None
    for i in range(1, 3000):
        t = 10.0 + i * DT
        c.update(ws(t, 50.0, speed=0.05))
        if c.ended:
            t_end = t
            break
    assert c.end == END_BLOCKED and t_end == pytest.approx(190.1)  # strictly more than 180 s after t = 10 s
    rec = route_record(c.finish(), 0)
    assert len(rec["infractions"]["vehicle_blocked"]) == 1 and rec["status"] == "Failed - Agent got blocked"


def test_outside_route_lanes_share_and_factor():
    plan = straight_plan(200.0)
    c = RouteCriteria(plan, road_map(), P, DT)
    # 100 m on the lane, then 50 m 4.5 m to the right (beyond 1.6 + 1.3 from any lane), then back
    states = []
    t = 0.0
    for x in np.arange(0.0, 200.0, 0.5):
        y = -4.5 if 100.0 <= x < 150.0 else 0.0
        states.append(ws(t, float(x), y=y, speed=5.0))
        t += DT
    drive(c, states)
    o = c.finish()
    assert o.outside_lanes_pct == pytest.approx(25.0, abs=1.0)
    rec = route_record(o, 0)
    assert len(rec["infractions"]["outside_route_lanes"]) == 1
    assert rec["scores"]["score_penalty"] == pytest.approx(1 - o.outside_lanes_pct / 100)


def test_within_the_allowance_is_not_outside():
    c = RouteCriteria(straight_plan(200.0), road_map(), P, DT)
    drive(c, [ws(i * DT, 0.5 * i, y=-2.8, speed=5.0) for i in range(300)])  # 2.8 < 1.6 + 1.3
    assert c.finish().outside_lanes_pct == 0.0


def test_wrong_way_lane_counts_as_outside():
    c = RouteCriteria(straight_plan(200.0), road_map(), P, DT)
    # drive 100 m on the route lane, then 60 m in the opposite lane (y = 3.2, heading the other way), back
    states = [ws(i * DT, 0.5 * i, y=(3.2 if 100 <= 0.5 * i < 160 else 0.0), speed=5.0) for i in range(400)]
    drive(c, states)
    assert c.finish().outside_lanes_pct == pytest.approx(30.0, abs=1.5)


def test_route_deviation_over_30_pct_beyond_15m():
    plan = straight_plan(200.0)
    c = RouteCriteria(plan, road_map(), P, DT)
    # a parallel road 20 m to the left: progress made there is off route; > 60 m of it ends the route
    t_end_x = None
    for i in range(600):
        x = 0.5 * i
        c.update(ws(i * DT, x, y=(20.0 if x >= 10.0 else 0.0), speed=5.0))
        if c.ended:
            t_end_x = x
            break
    assert c.end == END_ROUTE_DEVIATION
    assert 70.0 <= t_end_x <= 72.0  # 10 m + just over 60 m (30 % of 200 m) off route
    assert route_record(c.finish(), 0)["status"] == "Failed - Agent deviated from the route"


def test_route_deviation_at_once_beyond_30m():
    c = RouteCriteria(straight_plan(200.0), road_map(), P, DT)
    c.update(ws(0.0, 0.0))
    c.update(ws(0.1, 5.0, y=31.0))
    assert c.end == END_ROUTE_DEVIATION


def test_lane_locator_finds_the_nearest_lane():
    loc = LaneLocator(road_map())
    hit = loc.nearest(50.0, 2.9)
    assert hit.lane == "-e0_0" and hit.distance == pytest.approx(0.3) and abs(hit.heading) == pytest.approx(math.pi)
    assert loc.nearest(50.0, 0.4).lane == "e0_0"
    assert loc.nearest(50.0, 500.0) is None


def test_params_validation():
    with pytest.raises(ValueError, match="net_path and routes_path"):
        EvaluateParams(net_path="x.net.xml")
    with pytest.raises(ValueError):
        CriteriaParams(route_deviation_max_pct=0)


# --------------------------------------------------------------------------- the runner in a real SUMO world
class RaisingAgent:
    name, track = "raising", "privileged"

    def __init__(self, after_calls=5):
        self.calls, self.after = 0, after_calls

    def setup(self, route):
        pass

    def run_step(self, obs):
        self.calls += 1
        if self.calls > self.after:
            raise RuntimeError("boom in the policy")
        from pipelines.world.state import Control
        return Control(0.0, 0.5, 0.0)

    def destroy(self):
        pass


class ReturningAgent(RaisingAgent):
    def __init__(self, control):
        super().__init__()
        self.control = control

    def run_step(self, obs):
        return self.control


@pytest.fixture(scope="module")
def tiny_route(mini_town):
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes

    files, static_map, net = mini_town
    routes = [r for r in read_routes(files.routes) if r.kind == "tiny"]
    return files, static_map, plan_route(net, routes[0])


def run_in_world(tiny_route, smoke_params, agent, **over):
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.session import World

    files, static_map, plan = tiny_route
    ep = EvaluateParams(**over)
    with World(files, smoke_params.world, seed=11, static_map=static_map) as world:
        return run_route(world, plan, agent, ep, smoke_params.world.step_length)


@pytest.mark.parametrize("agent, reason", [
    (RaisingAgent(after_calls=5), "RuntimeError: boom in the policy"),
    (ReturningAgent(__import__("pipelines.world.state", fromlist=["Control"]).Control(0.0, float("nan"), 0.0)), "non-finite"),
    (ReturningAgent(__import__("pipelines.world.state", fromlist=["Control"]).Control(1.5, 0.2, 0.0)), "out of range"),
    (ReturningAgent((0.0, 1.0, 0.0)), "not a Control"),
])
def test_bad_agent_fails_the_route_with_a_clear_reason(tiny_route, smoke_params, agent, reason):
    outcome, trace = run_in_world(tiny_route, smoke_params, agent)
    assert outcome.end == END_AGENT_ERROR and reason in outcome.failure_reason
    rec = route_record(outcome, 0)
    assert rec["status"] == "Failed - Agent crashed" and reason in rec["meta"]["failure_reason"]
    assert len(trace.ego["step"]) >= 1


def test_reference_agents_in_a_real_world(tiny_route, smoke_params):
    from pipelines.leaderboard.agents import ConstantSpeedAgent, StandStillAgent

    outcome, trace = run_in_world(tiny_route, smoke_params, ConstantSpeedAgent(speed=6.0))
    rec = route_record(outcome, 0)
    assert rec["scores"]["score_route"] == 100.0 and outcome.end == END_COMPLETED, rec
    assert max(trace.ego["speed"]) == pytest.approx(6.0, abs=0.5)
    outcome, _ = run_in_world(tiny_route, smoke_params, StandStillAgent())
    rec = route_record(outcome, 0)
    # a tiny route times out (0.8 s/m) before the 180 s block rule can fire
    assert rec["scores"]["score_route"] < 5.0 and outcome.end in (END_TIMEOUT, END_BLOCKED)
    assert outcome.duration_game == pytest.approx(min(route_timeout_s(tiny_route[2].length, P), 180.1), abs=0.15)


class CountingAgent(RaisingAgent):
    """Drives on at half throttle and notes the world step of every call (the route times out after ~20 s)."""

    def __init__(self, track):
        super().__init__()
        self.track, self.steps, self.route_hz = track, [], None

    def setup(self, route):
        self.route_hz = route.control_hz

    def run_step(self, obs):
        from pipelines.world.state import Control

        self.steps.append(obs.step if self.track == "sensors" else obs.state.step)
        return Control(0.0, 0.5, 0.0)


def test_the_learners_own_control_rate_calls_it_and_renders_its_sensors_only_every_other_step(tiny_route, smoke_params):
    """learner_control_hz 5 at a 10 Hz world: the sensors agent (and its sensor suite) every 2nd step, its route told
    5 Hz; a privileged agent under the same params keeps control_hz."""
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.session import World

    files, static_map, plan = tiny_route
    ep = EvaluateParams(control_hz=10.0, learner_control_hz=5.0)
    assert ep.control_hz_of("sensors") == 5.0 and ep.control_hz_of("privileged") == 10.0
    assert EvaluateParams().control_hz_of("sensors") == 10.0  # null: control_hz
    rendered = []
    for track in ("sensors", "privileged"):
        agent = CountingAgent(track)
        with World(files, smoke_params.world, seed=11, static_map=static_map) as world:
            run_route(world, plan, agent, ep, smoke_params.world.step_length,
                      sensor_suite=lambda state: rendered.append(state.step) or {})
        gaps = set(np.diff(agent.steps))
        assert len(agent.steps) > 20 and gaps == ({2} if track == "sensors" else {1}), (track, gaps)
        assert agent.route_hz == ep.control_hz_of(track)
    assert len(rendered) > 20 and set(np.diff(rendered)) == {2}  # only the sensors agent renders


class HoldingAgent(CountingAgent):
    """A sensors agent that can decide on its last perception: it records which control steps brought a frame."""

    holds_predictions = True

    def run_step(self, obs):
        self.fresh.append((obs.step, obs.fresh, bool(obs.sensors)))
        return super().run_step(obs)


def test_a_learner_perceiving_at_5_hz_is_controlled_every_step_and_rendered_every_other(tiny_route, smoke_params):
    """learner_perceive_every 2 with the learner's control at 10 Hz: the agent is called every step, told which calls
    bring a new frame; the sensors render only then, every 2nd step; an agent that cannot hold renders every call."""
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.session import World

    files, static_map, plan = tiny_route
    ep = EvaluateParams(control_hz=10.0, learner_perceive_every=2)
    assert ep.perception_period_steps(0.1) == 2 and EvaluateParams().perception_period_steps(0.1) == 1
    for agent_type, render_gap in ((HoldingAgent, 2), (CountingAgent, 1)):
        agent, rendered = agent_type("sensors"), []
        agent.fresh = []
        with World(files, smoke_params.world, seed=11, static_map=static_map) as world:
            run_route(world, plan, agent, ep, smoke_params.world.step_length,
                      sensor_suite=lambda state: rendered.append(state.step) or {"cam": np.zeros(1)})
        assert len(agent.steps) > 20 and set(np.diff(agent.steps)) == {1}
        assert len(rendered) > 10 and set(np.diff(rendered)) == {render_gap}, agent_type
        if agent_type is HoldingAgent:
            assert [s for s, fresh, _ in agent.fresh if fresh] == rendered
            assert all(fresh == has_sensors for _, fresh, has_sensors in agent.fresh)


def test_the_perception_period_counts_the_learners_own_control_steps():
    assert EvaluateParams(learner_control_hz=5.0, learner_perceive_every=2).perception_period_steps(0.1) == 4
    assert EvaluateParams(learner_perceive_every=3).perception_period_steps(0.1) == 3


def test_control_rate_must_divide_the_step_rate():
    from pipelines.leaderboard.runner import control_period_steps

    assert control_period_steps(10.0, 0.1) == 1 and control_period_steps(5.0, 0.1) == 2
    with pytest.raises(ValueError, match="does not divide"):
        control_period_steps(3.0, 0.1)


def test_route_file_with_unknown_edges_is_a_clear_error(mini_town):
    from pipelines.leaderboard.routes import parse_sumo_routes, plan_all
    from pipelines.world.route import RouteError

    files, _, net = mini_town
    edges = [e.getID() for e in net.getEdges() if e.getFunction() == "" and e.allows("passenger")]
    good = f'<routes><route id="a" edges="{edges[0]}"/><vehicle id="v" depart="0"><route edges="{edges[1]}"/></vehicle></routes>'
    routes = parse_sumo_routes(good, net, "Mini01")
    assert [r.id for r in routes] == ["Mini01_a", "Mini01_route_1"] and len(plan_all(net, routes)) == 2
    with pytest.raises(RouteError, match="'no_such_edge'"):
        parse_sumo_routes(f'<routes><route id="b" edges="{edges[0]} no_such_edge"/></routes>', net, "Mini01")
    with pytest.raises(RouteError, match="no <route"):
        parse_sumo_routes("<routes/>", net, "Mini01")
    with pytest.raises(RouteError, match="not valid XML"):
        parse_sumo_routes("<routes", net, "Mini01")


def left_turn_plan() -> RoutePlan:
    """60 m east, a left quarter turn of radius 10 m through junction J, then 60 m north."""
    a = np.stack([np.linspace(0, 60, 61), np.zeros(61)], 1)
    th = np.linspace(-np.pi / 2, 0, 17)[1:]
    b = np.stack([60 + 10 * np.cos(th), 10 + 10 * np.sin(th)], 1)
    c = np.stack([np.full(60, 70.0), np.linspace(11, 70, 60)], 1)
    pts = np.concatenate([a, b, c])
    s = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    s_a, s_b = 60.0, 60.0 + s[76] - s[60]
    spans = [LaneSpan(0, s_a, "e0_0", "e0", 0, 3.2, 13.9), LaneSpan(s_a, s_b, ":J_0_0", ":J_0", 0, 3.2, 13.9, "J"),
             LaneSpan(s_b, s[-1], "e1_0", "e1", 0, 3.2, 13.9)]
    return RoutePlan(Route("R", "T", "short", ("e0", "e1"), float(s[-1]), (0, 0), (70, 70)), pts, s, spans)


def test_route_targets_and_sensor_observation():
    from pipelines.leaderboard.agents import RoadOption, sensor_observation
    from pipelines.sensors.params import TargetsParams
    from pipelines.sensors.targets import route_keypoints

    plan, tp = left_turn_plan(), TargetsParams()
    kp = route_keypoints(plan, tp)
    cmds = [RoadOption(int(c)) for c in kp.command]
    assert cmds[:2] == [RoadOption.LEFT, RoadOption.LEFT] and cmds[-1] == RoadOption.LANEFOLLOW  # junction entry, exit
    np.testing.assert_allclose(kp.xy[-1], [70.0, 70.0], atol=1e-6)
    state = ws(0.0, 50.0)
    state = replace(state, ego=replace(state.ego, route_s=50.0))
    obs = sensor_observation(state, kp, tp)
    assert obs.command == RoadOption.LEFT and obs.target_point[0] > 0  # the junction entry, ahead
    assert obs.sensors == {} and obs.gnss.tolist() == [50.0, 0.0]


def test_training_targets_and_closed_loop_observation_agree_along_a_route():
    """The learner's target point and command in training (render) and in closed loop (runner) are one function."""
    from pipelines.leaderboard.agents import sensor_observation
    from pipelines.sensors.params import TargetsParams
    from pipelines.sensors.targets import LearnerTargets, route_keypoints

    plan, tp = left_turn_plan(), TargetsParams(target_spacing_m=20.0)
    targets, kp = LearnerTargets(tp), route_keypoints(plan, tp)
    seen = set()
    for s in np.arange(0.0, plan.length, 0.7):
        x, y, yaw = plan.point_at(float(s))
        e = EgoState(x=x + 0.3, y=y - 0.2, yaw=yaw + 0.05, speed=5.0, route_s=float(s))
        state = WorldState(time=s / 5.0, step=int(s * 2), town="T", ego=e, actors=Actors.empty())
        wp = np.stack([np.arange(1, 11, dtype=float), np.zeros(10)], 1)
        train = targets.compute(state, None, plan, wp, waypoint_frame="ego")
        obs = sensor_observation(state, kp, tp)
        np.testing.assert_allclose(obs.target_point, train["target_point"], atol=1e-4)
        assert int(obs.command) == train["command"]
        seen.add(train["command"])
    assert seen >= {1, 4}  # the turn and lane following both occurred
