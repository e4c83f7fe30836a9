"""Every collision and every early end explains itself: causes on hand-built states, then blocked and crashed
routes in a real SUMO world, their fields asserted in the route's results."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipelines.leaderboard.explain import crash_message, decisions_before, geometry
from pipelines.leaderboard.outcome import (
    END_AGENT_ERROR, END_BLOCKED, END_SIMULATION_ERROR, Infraction, RouteOutcome,
)
from pipelines.leaderboard.params import CriteriaParams, EvaluateParams
from pipelines.leaderboard.scoring import crashed_outcome, route_record, routes_table
from pipelines.world.state import ActorKind, Actors, Control, WorldState
from tests.test_leaderboard import DT, at, car, road_map, straight_plan, ws


def crash_into(actors, x=50.0, speed=6.0, smap=None, debug=()) -> Infraction:
    """The collision of an ego at ``x`` (heading +x) with ``actors``: its infraction with the cause."""
    c = at(straight_plan(), smap or road_map(), x)
    new = c.update(ws(0.0, x, speed=speed, actors=actors), debug)
    hits = [i for i in new if i.kind.startswith("collisions_")]
    assert len(hits) == 1, new
    return hits[0]


@pytest.mark.parametrize("actors, partner, geom, contact", [
    (car("c", 54.0, 0.0), "car", "rear_end", "front"),  # the ego's front into the back of a car going its way
    (car("c", 46.0, 0.0), "car", "hit_from_behind", "rear"),
    (car("c", 54.0, 0.0, yaw=np.pi), "car", "head_on", "front"),
    (car("c", 53.0, 0.0, yaw=np.pi / 2), "car", "side", "front"),  # crossing its path
    (car("c", 50.0, 1.8), "car", "sideswipe", "left"),
    (car("c", 55.5, 0.0, length=10.0, width=2.5), "truck_bus", "rear_end", "front"),
    (car("m", 52.8, 0.0, kind=ActorKind.MOTORCYCLE, length=2.0, width=0.8), "two_wheeler", "rear_end", "front"),
    (car("p", 52.5, 0.3, kind=ActorKind.PEDESTRIAN, length=0.5, width=0.5), "pedestrian", "front", "front"),
])
def test_a_collision_says_its_partner_and_geometry(actors, partner, geom, contact):
    i = crash_into(actors)
    c = i.cause
    assert (c["partner"], c["geometry"], c["contact"]) == (partner, geom, contact), c
    assert c["partner_id"] == i.actor and c["ego_speed"] == 6.0 and c["in_junction"] is False
    assert c["route_turn"] == "straight" and c["ego_lane"] == "e0_0"


def test_parked_cars_poles_and_buildings():
    parked = Actors.from_records([{"id": "pk", "kind": 0, "x": 50.0, "y": -1.7, "yaw": 0.0, "speed": 0.0, "length": 4.5,
                                   "width": 1.8, "height": 1.5, "parked": True}])
    assert crash_into(parked).cause["partner"] == "parked_car"
    pole = crash_into(Actors.empty(), smap=road_map(poles=[[52.5, 0.0, 0.2, 6.0]]))
    assert (pole.cause["partner"], pole.cause["geometry"], pole.kind) == ("pole", "front", "collisions_layout")
    wall = np.array([[51.0, -0.7], [53.0, -0.7], [53.0, -5.0], [51.0, -5.0]])
    b = crash_into(Actors.empty(), smap=road_map(buildings=[wall]))
    assert (b.cause["partner"], b.cause["contact"], b.cause["geometry"]) == ("building", "right", "side")
    assert b.cause["partner_at_ego"] == [1.0, -0.7]  # the building's nearest point, 0.7 m to the ego's right


def test_geometry_table():
    assert geometry("front", "car", 10.0) == "rear_end" and geometry("front", "car", -170.0) == "head_on"
    assert geometry("left", "car", 90.0) == "side" and geometry("right", "car", 180.0) == "sideswipe"
    assert geometry("rear", "pole", None) == "rear"


class Objects:  # a stand-in for the controller's MapObjects (ego frame)
    def __init__(self, xy):
        xy = np.asarray(xy, float).reshape(-1, 2)
        self.x, self.y = xy[:, 0], xy[:, 1]
        self.yaw, self.length, self.width = np.zeros(len(xy)), np.full(len(xy), 4.5), np.full(len(xy), 1.8)

    def __len__(self):
        return len(self.x)


def learner_records(objects_xy, reason="waypoints", n=20):
    """``n`` decisions 0.1 s apart before t = 0 while a car stands 8 m ahead of an ego at x = 42 (at x = 50 at t = 0)."""
    blocker = car("c", 50.0 + 4.0, 0.0)
    recs = []
    for k in range(n):
        t = -(n - k) * DT
        st = WorldState(time=round(t, 6), step=k, town="T", ego=ws(0, 42.0 + 0.4 * k).ego, actors=blocker)
        true_x = 54.0 - st.ego.x
        recs.append((st, {"reason": reason, "desired_speed": 6.0 if reason != "object" else 1.0, "waypoint_speed": 6.0,
                          "conflict_distance": None, "n_objects": len(objects_xy),
                          "objects": Objects([(true_x + dx, dy) for dx, dy in objects_xy]),
                          "waypoints": np.array([[1.0 * j, 0.0] for j in range(1, 11)])}))
    return blocker, recs


def test_the_learner_saw_it_or_missed_it():
    blocker, missed = learner_records([(0.0, 9.0)])  # its one object 9 m to the side of the car
    c = crash_into(blocker, debug=missed).cause["agent"]
    assert c["partner_predicted"] is False and c["records"] == 20 and c["waypoints_through_partner"] is True
    assert c["reasons"] == {"waypoints": 20} and c["speed_capped"] is False and c["last"]["reason"] == "waypoints"
    blocker, seen = learner_records([(0.5, 0.3)], reason="object")
    c = crash_into(blocker, debug=seen).cause["agent"]
    assert c["partner_predicted"] is True and c["partner_predicted_share"] == 1.0 and c["nearest_object_m"]["min"] < 1.0
    assert c["speed_capped"] is True and c["capped_by"] == "object"


def test_the_map_is_not_asked_about_a_pole():
    _, recs = learner_records([(0.0, 9.0)])
    c = crash_into(Actors.empty(), smap=road_map(poles=[[52.5, 0.0, 0.2, 6.0]]), debug=recs).cause
    assert c["agent"]["partner_predicted"] is None and c["agent"]["reasons"] == {"waypoints": 20}


def test_only_the_last_two_seconds_count_and_the_expert_says_its_hazard():
    _, recs = learner_records([(0.0, 9.0)], n=40)
    assert decisions_before(recs, "c", 0.0)["records"] == 20
    st = recs[-1][0]
    said = decisions_before([(st, {"hazard": "vehicle", "hazard_actor": "c", "hazard_distance": 3.0, "target_speed": 0.0})],
                            "c", 0.0)
    assert said["hazard"] == "vehicle" and said["partner_was_hazard"] is True


def test_causes_and_explanations_round_trip_and_old_results_still_load():
    i = crash_into(car("c", 54.0, 0.0))
    o = RouteOutcome("r", "T", "short", 200.0, [i], 25.0, False, END_BLOCKED, 200.0,
                     explanation={"end": END_BLOCKED, "summary": "blocked"})
    back = RouteOutcome.from_json(json.loads(json.dumps(o.to_json())))
    assert back.to_json() == o.to_json() and back.infractions[0].cause == i.cause
    rec = route_record(back, 0)
    assert rec["infractions"]["collisions_vehicle"] == [i.message]  # leaderboard 1.0's messages, unchanged
    assert rec["meta"]["collisions"][0]["geometry"] == "rear_end" and rec["meta"]["end_cause"]["summary"] == "blocked"
    assert routes_table([rec], "a")["end_cause"].to_list() == ["blocked"]
    old = o.to_json()
    old.pop("explanation")
    old["infractions"][0].pop("cause")
    legacy = RouteOutcome.from_json(old)
    assert legacy.explanation == {} and legacy.infractions[0].cause == {} and "end_cause" not in route_record(legacy, 0)["meta"]
    assert hash(i) == hash(legacy.infractions[0])  # the cause is not part of an infraction's identity


def test_a_crashed_simulation_says_sumos_message_in_one_line():
    from pipelines.world.route import Route

    tb = ("WorkerFailed: RuntimeError: TraCIException: Vehicle 'ego' has no valid route (Invalid departLane definition "
          "for vehicle 'ego'.)\nTraceback (most recent call last):\n  File \"flows/isolated.py\", line 23, in main\n")
    reason = "simulation failed 2 time(s): " + " | ".join([tb, tb])
    o = crashed_outcome(Route("R", "T", "short", ("e",), 100.0, (0, 0), (1, 1)), reason)
    one = "simulation failed 2 time(s): TraCIException: Vehicle 'ego' has no valid route (Invalid departLane definition " \
          "for vehicle 'ego'.)"
    assert o.failure_reason == one and "\n" not in o.failure_reason
    e = route_record(o, 0)["meta"]["end_cause"]
    assert e["end"] == END_SIMULATION_ERROR and e["message"] == one and "Traceback" in e["detail"]
    assert e["summary"].startswith("the simulation crashed at 0.0 % of the route: simulation failed 2 time(s): TraCIException")
    assert crash_message("WorkerDied: worker process for f died (exit code -9)") == "worker process for f died (exit code -9)"


# --------------------------------------------------------------------------- blocked and crashed in a real world
class Holding:
    """The expert, with the world edited at its first decision by ``edit(libsumo, plan)``."""

    name, track = "expert", "privileged"

    def __init__(self, edit):
        from pipelines.leaderboard.agents import ExpertAgent

        self.inner, self.edit, self.done = ExpertAgent(), edit, False

    def setup(self, route):
        self.inner.setup(route)
        self.plan = route.plan

    def run_step(self, obs):
        if not self.done:
            from pipelines.world.sumo_import import libsumo

            self.edit(libsumo(), obs.plan)
            self.done = True
        return self.inner.run_step(obs)

    def debug_record(self):
        return self.inner.debug_record()

    def destroy(self):
        pass


def run_held(mini_town, smoke_params, edit, route_filter, blocked_s=25.0):
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes
    from pipelines.world.session import World

    files, static_map, net = mini_town
    route = next(r for r in read_routes(files.routes) if route_filter(r, net))
    plan = plan_route(net, route)
    ep = EvaluateParams(criteria=CriteriaParams(blocked_s=blocked_s))
    with World(files, smoke_params.world, seed=3, static_map=static_map) as world:
        outcome, _ = run_route(world, plan, Holding(edit), ep, smoke_params.world.step_length)
    return outcome, route_record(outcome, 0)


def _first_tls_on(plan):
    return next((c for c in plan.controls if c.tls_id), None)


def test_a_route_blocked_behind_a_held_red_says_so(mini_town, smoke_params):
    from pipelines.world.network import plan_route

    def has_tls(r, net):
        return r.kind in ("tiny", "short") and _first_tls_on(plan_route(net, r)) is not None

    held_line = []

    def hold_red(ls, plan):
        held_line.append(_first_tls_on(plan))
        tls = held_line[0].tls_id
        ls.trafficlight.setRedYellowGreenState(tls, "r" * len(ls.trafficlight.getRedYellowGreenState(tls)))

    outcome, rec = run_held(mini_town, smoke_params, hold_red, has_tls)
    assert outcome.end == END_BLOCKED and rec["status"] == "Failed - Agent got blocked"
    e = rec["meta"]["end_cause"]
    assert e["end"] == END_BLOCKED and e["standing_s"] > 25.0 and e["ego_speed"] < 0.1
    q = e["queue"]
    w = q["head_waits_for"]
    assert w["what"] == "red_light" and w["program"] == "online" and set(w["signal_state"]) == {"r"}, q
    # the ego's own light is read from its route's line, not from the route SUMO holds for it
    assert w["seen_from"] == "route" and (w["tls"], w["link"]) == (held_line[0].tls_id, held_line[0].link_index)
    assert -1.0 < w["distance_m"] < 5.0
    assert e["agent_last"]["hazard"] == "red_light" and e["agent_last"]["hazard_actor"] == w["tls"]
    held = e["agent_while_standing_s"]
    assert next(iter(held)) == "red_light" and held["red_light"] > 20.0 and "while standing: red_light" in e["summary"]
    assert q["jam"]["jammed"] is False and q["jam"]["time_to_teleport_s"] is not None
    assert "blocked at" in e["summary"] and f"red light {w['tls']}" in e["summary"] and "red_light" in e["summary"]


def test_a_route_blocked_behind_a_standing_car_names_the_car(mini_town, smoke_params):
    def long_first_edge(r, net):
        return r.kind in ("tiny", "short") and net.getEdge(r.edges[0]).getLength() > 60.0

    def park_a_car(ls, plan):
        edge = plan.route.edges[0]
        ls.route.add("blocker_route", [edge])
        ls.vehicle.add("blocker", "blocker_route", depart="now", departPos=str(min(45.0, ls.lane.getLength(f"{edge}_0") - 5)),
                       departLane="best", departSpeed="0")
        ls.vehicle.setSpeedMode("blocker", 0)
        ls.vehicle.setSpeed("blocker", 0.0)

    outcome, rec = run_held(mini_town, smoke_params, park_a_car, long_first_edge)
    e = rec["meta"]["end_cause"]
    assert outcome.end == END_BLOCKED and e["queue"]["vehicles_ahead"] >= 1, e
    assert e["queue"]["chain"][0]["id"] == "blocker" and e["queue"]["chain"][0]["speed"] == 0.0
    assert e["agent_last"]["hazard"] == "vehicle" and e["agent_last"]["hazard_actor"] == "blocker"
    assert "1 vehicle(s) ahead in a queue, its head blocker (0.0 m/s" in e["summary"], e["summary"]
    assert e["queue"]["jam"]["head_waiting_s"] > 25.0


def test_an_agent_that_crashes_says_where_in_one_line(mini_town, smoke_params):
    from tests.test_leaderboard import RaisingAgent

    from pipelines.leaderboard.runner import run_route
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes
    from pipelines.world.session import World

    files, static_map, net = mini_town
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "tiny"))
    with World(files, smoke_params.world, seed=11, static_map=static_map) as world:
        outcome, _ = run_route(world, plan, RaisingAgent(after_calls=5), EvaluateParams(), smoke_params.world.step_length)
    e = route_record(outcome, 0)["meta"]["end_cause"]
    assert e["end"] == END_AGENT_ERROR and e["message"] == "agent failed at t=0.5 s: RuntimeError: boom in the policy"
    assert e["time"] == 0.5 and "x" in e and e["summary"].startswith("the agent crashed at")


def test_a_collision_picture_draws_the_learners_map_and_waypoints_over_the_truth(tmp_path):
    from pipelines.leaderboard.replay import collision_figure

    blocker, recs = learner_records([(0.0, 9.0)])
    i = crash_into(blocker, debug=recs)
    contact = WorldState(time=0.0, step=20, town="T", ego=ws(0, 50.0).ego, actors=blocker)
    fig = collision_figure([(i, [*recs, (contact, None)])], road_map(), straight_plan(), "learner | R0")
    axes = fig.get_axes()
    assert len(axes) == 3 and axes[0].get_title().startswith("t-2.0 s") and axes[2].get_title().startswith("t+0.0 s")
    assert "waypoints:" in axes[0].get_title() and "rear-end with a car" in axes[0].get_ylabel() and "map missed it" in axes[0].get_ylabel()
    orange = [c for c in axes[0].collections if len(c.get_edgecolors()) and tuple(c.get_edgecolors()[0][:3]) ==
              pytest.approx((0xf5 / 255, 0x79 / 255, 0.0), abs=0.01)]
    assert len(orange) == 1 and len(orange[0].get_paths()) == 1  # the one predicted object, 9 m beside the car
    fig.savefig(tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_an_agent_standing_for_nothing_is_told_apart_from_a_queue(mini_town, smoke_params):
    from pipelines.leaderboard.agents import StandStillAgent
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes
    from pipelines.world.session import World

    files, static_map, net = mini_town
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "tiny"))
    ep = EvaluateParams(criteria=CriteriaParams(blocked_s=15.0))
    with World(files, smoke_params.world, seed=11, static_map=static_map) as world:
        outcome, _ = run_route(world, plan, StandStillAgent(), ep, smoke_params.world.step_length)
    e = outcome.explanation
    assert outcome.end == END_BLOCKED and e["queue"]["vehicles_ahead"] == 0 and "agent_last" not in e
    assert e["queue"]["head_waits_for"]["what"] == "nothing_found" and "the agent stood of its own accord" in e["summary"]


def test_the_vehicle_the_expert_stood_for_is_described_where_the_leader_chain_misses_it(mini_town, smoke_params):
    """A vehicle on another road (SUMO's leader chain from the ego never reaches it) is described with its own queue
    and what that queue's head waits for; one behind the ego is said to wait for the ego; a parked car of the layout,
    no SUMO vehicle, adds nothing."""
    from pipelines.leaderboard.explain import queue_words, sumo_queue
    from pipelines.report.scenarios import scenario_block
    from pipelines.world.network import car_lanes, plan_route
    from pipelines.world.route import read_routes
    from pipelines.world.session import EGO_ID, World
    from pipelines.world.sumo_import import libsumo

    files, static_map, net = mini_town
    route = next(r for r in read_routes(files.routes) if r.kind in ("tiny", "short")
                 and net.getEdge(r.edges[0]).getLength() > 80.0)
    other = next(e for e in sorted(net.getEdges(), key=lambda e: e.getID()) if e.getID() not in route.edges
                 and e.getFunction() == "" and car_lanes(e) and e.getLength() > 60.0)
    ls = libsumo()

    def stand(vid: str, edge: str, pos: float) -> None:
        ls.route.add(f"{vid}_route", [edge])
        ls.vehicle.add(vid, f"{vid}_route", depart="now", departPos=str(pos), departLane=str(car_lanes(net.getEdge(edge))[0].getIndex()),
                       departSpeed="0")
        ls.vehicle.setSpeedMode(vid, 0)
        ls.vehicle.setSpeed(vid, 0.0)

    with World(files, smoke_params.world, seed=3, static_map=static_map) as world:
        world.start(plan_route(net, route))
        for _ in range(40):  # the ego drives off its start, leaving room behind it
            state = world.step(Control(throttle=0.6))
        for _ in range(20):
            state = world.step(Control(brake=1.0))
        stand("lead", other.getID(), 40.0)
        stand("blocker", other.getID(), 28.0)
        stand("follower", route.edges[0], 1.0)
        for _ in range(3):
            state = world.step(Control(brake=1.0))
        assert state.ego.speed < 0.1 and {"lead", "blocker", "follower"} <= set(ls.vehicle.getIDList())
        q = sumo_queue(EGO_ID, "blocker")
        behind_ego = sumo_queue(EGO_ID, "follower")["hazard_vehicle"]
        assert "hazard_vehicle" not in sumo_queue(EGO_ID, "parked_3") and "hazard_vehicle" not in sumo_queue(EGO_ID)
    h = q["hazard_vehicle"]
    assert (h["id"], h["lane"], h["speed"], h["head"], h["waits_on_ego"]) == \
        ("blocker", car_lanes(other)[0].getID(), 0.0, "lead", False), h
    assert [c["id"] for c in h["chain"]] == ["lead"] and h["distance_m"] > 5.0 and h["jammed"] is False
    words = queue_words(q)
    assert "the vehicle it stood for, blocker (" in words and "stands 1 vehicle(s) behind lead, which waits for" in words
    assert behind_ego["waits_on_ego"] is True and "waits in turn for the ego" in queue_words({**q, "hazard_vehicle": behind_ego})
    rec = {"route_id": "r", "meta": {"end_cause": {"end": "vehicle_blocked", "queue": q}}}
    assert scenario_block(rec) is None  # a queue standing for nothing SUMO shows: not the scenario's by any rule
    jammed = {**q, "hazard_vehicle": {**h, "jammed": True}}
    assert "(blocker) stands in a queue SUMO deems jammed" in scenario_block({"route_id": "r", "meta": {"end_cause": {
        "end": "vehicle_blocked", "queue": jammed}}})
    mutual = {**q, "hazard_vehicle": {**behind_ego, "jammed": True}}
    assert scenario_block({"route_id": "r", "meta": {"end_cause": {"end": "vehicle_blocked", "queue": mutual}}}) is None
