"""The libsumo World on a real tiny town: ego placement, privileged state, bit-exact save/restore, bad input."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from pipelines.world.network import NetworkError, plan_route, read_net
from pipelines.world.route import Route, RouteError, read_routes
from pipelines.world.session import EGO_ID, World
from pipelines.world.state import ActorKind, Actors, Control, ControlKind


@pytest.fixture()
def world_and_plan(mini_town, smoke_params):
    files, static_map, net = mini_town
    route = next(r for r in read_routes(files.routes) if r.kind == "short")
    plan = plan_route(net, route)
    with World(files, smoke_params.world, seed=3, static_map=static_map) as world:
        yield world, plan


def test_plan_follows_the_route_and_finds_its_stop_lines(mini_town):
    files, _, net = mini_town
    for route in read_routes(files.routes):
        plan = plan_route(net, route)
        steps = np.hypot(*np.diff(plan.points, axis=0).T)
        assert steps.max() < 1.5, "route polyline must be continuous"
        assert abs(plan.length - route.length_m) < 0.25 * route.length_m + 30
        assert all(0 < c.s < plan.length for c in plan.controls)
    short = next(r for r in read_routes(files.routes) if r.kind == "short")
    assert plan_route(net, short).controls, "a 300+ m route in a signalised grid crosses a controlled junction"


def test_ego_moves_by_our_model_and_sumo_agrees(world_and_plan):
    world, plan = world_and_plan
    import libsumo

    s0 = world.start(plan)
    assert s0.ego.speed == 0 and 0 < s0.ego.route_s < 4.0
    assert len(s0.actors) > 0 and s0.tls_states
    for _ in range(50):
        state = world.step(Control(throttle=0.5))
    assert state.ego.speed > 3.0
    # SUMO's ego sits where our model put it (front bumper = centre + half length along the heading)
    fx, fy = libsumo.vehicle.getPosition(EGO_ID)
    cx = state.ego.x + 0.5 * state.ego.length * math.cos(state.ego.yaw)
    cy = state.ego.y + 0.5 * state.ego.length * math.sin(state.ego.yaw)
    assert math.hypot(fx - cx, fy - cy) < 0.05
    assert libsumo.vehicle.getSpeed(EGO_ID) == pytest.approx(state.ego.speed, abs=1e-6)
    assert EGO_ID not in state.actors.ids
    assert abs(state.ego.lateral) < 1.0, "driving straight from a straight lane start stays on the route"


def test_state_holds_every_kind_and_live_controls(world_and_plan):
    world, plan = world_and_plan
    state = world.start(plan)
    for _ in range(100):
        state = world.step(Control())
    kinds = set(state.actors.kind.tolist())
    assert int(ActorKind.VEHICLE) in kinds
    assert state.actors.parked.any(), "parked cars of the layout are actors"
    assert np.all(state.actors.length > 0) and np.all(state.actors.width > 0)
    for c in state.controls:
        if c.kind == ControlKind.SIGNAL:
            assert c.state == state.tls_states[c.tls_id][c.link_index]


def test_selected_and_joined_actors_equal_checked_ones_column_for_column(world_and_plan):
    """select and concat skip the constructor's checks (their columns come from checked Actors): what they return
    is what the checked constructor builds from the same columns, on a real state's live and parked actors."""
    import dataclasses

    world, plan = world_and_plan
    state = world.start(plan)
    for _ in range(50):
        state = world.step(Control())
    a = state.actors
    parts = [a.select(a.parked), a.select(~a.parked), a.select(np.arange(len(a))[::-2]), a.select(np.zeros(len(a), bool))]
    parts.append(parts[0].concat(parts[1]))
    for got in parts:
        want = Actors(**{f.name: getattr(got, f.name) for f in dataclasses.fields(Actors)})
        for f in dataclasses.fields(Actors):
            assert np.array_equal(getattr(got, f.name), getattr(want, f.name)), f.name
            assert np.asarray(getattr(got, f.name)).dtype == np.asarray(getattr(want, f.name)).dtype, f.name
    joined = parts[-1]
    assert sorted(joined.ids) == sorted(a.ids) and len(parts[0]) > 0 and len(parts[1]) > 0


def test_checkpoint_then_restore_replays_bit_exactly(world_and_plan, tmp_path):
    world, plan = world_and_plan
    world.start(plan)
    for _ in range(30):
        world.step(Control(throttle=0.4))
    snap = world.checkpoint(tmp_path / "state.xml")
    first = [world.step(Control(throttle=0.3, steer=0.05)) for _ in range(40)]
    world.load_state(snap)
    again = [world.step(Control(throttle=0.3, steer=0.05)) for _ in range(40)]
    for a, b in zip(first, again):
        assert a.actors.ids == b.actors.ids
        assert np.array_equal(a.actors.x, b.actors.x) and np.array_equal(a.actors.speed, b.actors.speed)
        assert a.ego == b.ego and a.tls_states == b.tls_states


def test_bad_controls_are_refused(world_and_plan):
    world, plan = world_and_plan
    world.start(plan)
    for bad in (Control(steer=float("nan")), Control(throttle=1.5), Control(brake=-0.1)):
        with pytest.raises(ValueError, match="control"):
            world.step(bad)


def test_route_with_unknown_edge_is_a_clear_error(mini_town):
    _, _, net = mini_town
    bad = Route("bad", "Mini01", "tiny", ("no_such_edge",), 10.0, (0, 0), (0, 0))
    with pytest.raises(RouteError, match="edge 'no_such_edge' is not in the network"):
        plan_route(net, bad)


def test_missing_or_corrupt_town_files_are_clear_errors(mini_town, tmp_path):
    files, _, _ = mini_town
    broken = tmp_path / "Broken"
    shutil.copytree(files.dir, broken)
    (broken / "net.net.xml").write_text("<net><edge id='a'")  # truncated XML
    with pytest.raises(NetworkError, match="net.net.xml is corrupt"):
        read_net(broken / "net.net.xml")
    (broken / "vehicles.rou.xml").unlink()
    from pipelines.world.town import TownFiles

    with pytest.raises(Exception, match="vehicles.rou.xml"):
        TownFiles(broken).validate()


MERGE_NODES = """<nodes>
    <node id="A" x="-100" y="0"/> <node id="R" x="-60" y="-60"/> <node id="J" x="0" y="0" type="priority"/>
    <node id="K" x="40" y="0" type="priority"/> <node id="M" x="100" y="-20"/> <node id="N" x="100" y="20"/>
</nodes>"""
MERGE_EDGES = """<edges>
    <edge id="AJ" from="A" to="J" numLanes="1" priority="3"/> <edge id="RJ" from="R" to="J" numLanes="1" priority="{ramp}"/>
    <edge id="JK" from="J" to="K" numLanes="{lanes}" priority="3"/>
    <edge id="KM" from="K" to="M" numLanes="1" priority="3"/> <edge id="KN" from="K" to="N" numLanes="1" priority="3"/>
</edges>"""
MERGE_CONNECTIONS = """<connections>
    <connection from="AJ" to="JK" fromLane="0" toLane="{main_to}"/> <connection from="RJ" to="JK" fromLane="0" toLane="0"/>
    <connection from="JK" to="KM" fromLane="0" toLane="0"/> <connection from="JK" to="KN" fromLane="{n_from}" toLane="0"/>
</connections>"""


def _merge_net(tmp_path, lanes: int, ramp_priority: int, k_x: float = 40.0):
    """A ramp (RJ, 45 degrees off) joining a main road (AJ) at J: on a two-lane JK the main road feeds the left lane and
    the ramp the right one (which alone leads on to KM, the route then changes lanes on JK, like A10KW's junction
    21432442); on a one-lane JK both feed the one lane."""
    from pipelines.world.maps import run_tool, sumo_binary

    (tmp_path / "m.nod.xml").write_text(MERGE_NODES.replace('<node id="K" x="40"', f'<node id="K" x="{k_x:g}"'))
    (tmp_path / "m.edg.xml").write_text(MERGE_EDGES.format(lanes=lanes, ramp=ramp_priority))
    (tmp_path / "m.con.xml").write_text(MERGE_CONNECTIONS.format(main_to=lanes - 1, n_from=lanes - 1))
    run_tool([sumo_binary("netconvert"), "-n", str(tmp_path / "m.nod.xml"), "-e", str(tmp_path / "m.edg.xml"),
              "-x", str(tmp_path / "m.con.xml"), "--no-turnarounds", "--no-warnings", "-o", str(tmp_path / "m.net.xml")],
             "netconvert")
    return read_net(tmp_path / "m.net.xml")


def _plan(net, *edges):
    return plan_route(net, Route("r", "M", "short", edges, 200.0, (0.0, 0.0), (0.0, 0.0)))


def test_plan_finds_the_lanes_merging_into_a_lane_change_target(tmp_path):
    """The route leaves the merge junction in the left lane and changes to the right one, which the ramp feeds:
    the ramp's lane and its junction lane are the target lane's feeders, the route's own lanes are not."""
    net = _merge_net(tmp_path, lanes=2, ramp_priority=1)
    plan = _plan(net, "AJ", "JK", "KM")
    (lc,) = plan.lane_changes
    assert (lc.from_lane, lc.to_lane) == ("JK_1", "JK_0")
    (m,) = plan.merges
    assert m.lane == "JK_0" and m.lane_change and m.junction == "J"
    feeders = {f.lane: f for f in m.feeders}
    route_lanes = {sp.lane for sp in plan.spans}
    assert "RJ_0" in feeders and not route_lanes & set(feeders)
    (internal,) = [f for f in m.feeders if f.lane.startswith(":J_")]
    assert internal.to_merge == 0.0 and feeders["RJ_0"].to_merge > 1.0
    # the merge point is where JK begins on the route: its end, the junction's exit; the change starts after it
    jk = next(sp for sp in plan.spans if sp.edge == "JK")
    j_exit = max(sp.s1 for sp in plan.spans if sp.junction == "J")
    assert j_exit - 0.01 < m.s <= jk.s0 and m.s <= lc.s0 and m.entry_s < m.s
    x, y, _ = plan.point_at(m.s)
    x0, y0 = net.getLane("JK_1").getShape()[0]  # the lane the route arrives on, beside the target lane's start
    assert math.hypot(x - x0, y - y0) < 0.5


def test_generated_routes_need_no_lane_change_too_short_to_make(tmp_path):
    """JK of a few metres, as A10KW's 7.8 m weave: the main road's tiny route onto JK would have to change lanes
    within it; the generator drops such a candidate (and keeps it with the check off). The start/end rules are
    off here (AJ is a fringe edge, JK shorter than ``min_end_edge_m``): this is the lane-change rule alone."""
    from pipelines.world.params import RouteGenParams
    from pipelines.world.routes_gen import generate_routes

    net = _merge_net(tmp_path, lanes=2, ramp_priority=1, k_x=12.0)
    assert min(c.s1 - c.s0 for c in _plan(net, "AJ", "JK").lane_changes) < 10.0

    def changes(params):
        routes, _ = generate_routes(net, "M", {"tiny": 10}, seed=1, params=params, hazards={})
        return routes, [c.s1 - c.s0 for r in routes for c in _plan(net, *r.edges).lane_changes]

    routes, lengths = changes(RouteGenParams(min_lane_change_m=10.0, min_end_edge_m=0.0))
    assert routes and all(x >= 10.0 for x in lengths)
    assert ("AJ", "JK") not in {r.edges for r in routes}
    unchecked, lengths = changes(RouteGenParams(min_lane_change_m=0.0, min_end_edge_m=0.0))
    assert ("AJ", "JK") in {r.edges for r in unchecked} and min(lengths) < 10.0


def test_plan_finds_a_merge_into_its_own_lane_only_where_the_other_approach_does_not_yield(tmp_path):
    """One lane after J: arriving from the ramp (the minor road) the main road's lane is a feeder of the ego's own
    lane; arriving on the main road, the ramp's traffic yields to it (SUMO's link priorities) and nothing is."""
    net = _merge_net(tmp_path, lanes=1, ramp_priority=1)
    from_ramp = _plan(net, "RJ", "JK", "KM")
    (m,) = from_ramp.merges
    assert m.lane == "JK_0" and not m.lane_change and "AJ_0" in {f.lane for f in m.feeders}
    assert not _plan(net, "AJ", "JK", "KM").merges


BIKE_NODES = """<nodes>
    <node id="S" x="0" y="-60"/> <node id="J" x="0" y="0" type="priority"/> <node id="E" x="80" y="0"/>
</nodes>"""
BIKE_EDGES = """<edges>
    <edge id="SJ" from="S" to="J" numLanes="1" allow="passenger bicycle"/>
    <edge id="JE" from="J" to="E" numLanes="2">
        <lane index="0" allow="bicycle" width="1.5"/> <lane index="1" allow="passenger" width="3.2"/>
    </edge>
</edges>"""


def test_a_right_turn_onto_a_road_with_a_bicycle_lane_is_planned_along_the_car_lane(tmp_path):
    """SJ's one lane (cars and bicycles) connects to JE's bicycle lane first and its car lane second (fkk_in's
    right turns): the planned path turns into the car lane and keeps to it, never along the bicycle lane."""
    from tests.conftest import build_net

    net = read_net(build_net(tmp_path, "bike", BIKE_NODES, BIKE_EDGES))
    first = net.getLane("SJ_0").getOutgoing()[0]
    assert first.getTo().getID() == "JE" and first.getToLane().getID() == "JE_0", "the bicycle connection comes first"
    plan = _plan(net, "SJ", "JE")
    assert not plan.lane_changes
    assert [sp.lane for sp in plan.spans if sp.edge == "JE"] == ["JE_1"]
    car, bike = (np.array(net.getLane(lane).getShape()) for lane in ("JE_1", "JE_0"))
    tail = plan.points[plan.s > plan.s[-1] - 40.0]  # the path's last 40 m, on JE
    assert np.abs(tail[:, 1] - car[:, 1].mean()).max() < 0.05
    assert np.abs(tail[:, 1] - bike[:, 1].mean()).min() > 2.0


def test_a_start_in_a_motorway_stream_waits_for_a_gap_the_traffic_behind_can_stop_in():
    """The ramp scenario's motorway cars rear-ended an ego inserted at rest in front of them: a vehicle heading into
    the start must be able to stop short of it (reaction, then START_EMERGENCY_DECEL); one standing, moving away or
    passing in the next lane does not hold the start."""
    from pipelines.world.geometry import Box
    from pipelines.world.session import START_EMERGENCY_DECEL, START_REACTION_S, World

    ego = Box(0.0, 0.0, 0.0, 4.6, 1.9)
    v = 27.0  # a motorway's 97 km/h
    need = v * START_REACTION_S + v * v / (2.0 * START_EMERGENCY_DECEL)  # 62 m
    def behind(gap, lateral=0.0, speed=v, yaw=0.0):
        return Box(-(gap + 0.5 * (4.6 + 4.5)), lateral, yaw, 4.5, 1.8), speed
    assert not World._stops_short_of(behind(need - 1.0), ego)
    assert World._stops_short_of(behind(need + 1.0), ego)
    assert World._stops_short_of(behind(5.0, speed=0.0), ego)  # standing: the covered test's business
    assert World._stops_short_of(behind(5.0, lateral=3.5), ego)  # in the next lane
    assert World._stops_short_of(behind(5.0, yaw=math.pi), ego)  # driving away from the start
    slow = 8.0
    assert World._stops_short_of(behind(slow * START_REACTION_S + slow * slow / (2 * START_EMERGENCY_DECEL) + 0.5, speed=slow), ego)


def test_a_start_a_standing_truck_covers_is_refused_in_one_line(world_and_plan):
    """A 12 m truck standing with its front 9 m ahead of a point covers it (the ramp scenario inserted the ego on
    top of one in its off-ramp queue): the start waits, and one still covered is refused naming the truck."""
    from pipelines.world.geometry import Box
    from pipelines.world.session import START_CLEAR_GAP_M, START_CLEAR_RADIUS_M, SimulationError

    world, plan = world_and_plan
    import libsumo

    world.start(plan)
    edge = plan.route.edges[-1]
    lane = f"{edge}_{plan.span_at(plan.length - 1.0).lane_index}"
    libsumo.vehicletype.copy("DEFAULT_VEHTYPE", "truck12")
    libsumo.vehicletype.setLength("truck12", 12.0)
    libsumo.route.add("truck_route", [edge])
    libsumo.vehicle.add("truck", "truck_route", typeID="truck12", depart="now", departPos="30", departSpeed="0",
                        departLane=lane.rsplit("_", 1)[1])
    libsumo.vehicle.setSpeedMode("truck", 0)
    libsumo.vehicle.setSpeed("truck", 0.0)
    world.advance(Control(brake=1.0))
    fx, fy = libsumo.vehicle.getPosition("truck")
    yaw = math.radians(90.0 - libsumo.vehicle.getAngle("truck"))
    behind = Box(fx - 9.0 * math.cos(yaw), fy - 9.0 * math.sin(yaw), yaw, 4.9, 2.0)  # under the truck's rear half
    clear = Box(fx - 20.0 * math.cos(yaw), fy - 20.0 * math.sin(yaw), yaw, 4.9, 2.0)  # 8 m behind its rear
    assert math.hypot(behind.x - fx, behind.y - fy) > START_CLEAR_RADIUS_M  # the old radius rule saw nothing
    from pipelines.world.session import _vehicle_box

    truck = _vehicle_box("truck")
    assert truck[0].length == 12.0 and truck[1] == 0.0
    assert not world._clear_of(truck, behind, behind.grown(START_CLEAR_GAP_M))
    assert world._clear_of(truck, clear, clear.grown(START_CLEAR_GAP_M))
    with pytest.raises(SimulationError, match=r"its start stayed covered for 2 s by .* 'truck' \(0\.0 m/s on lane") as refused:
        world._wait_for_clear_start(behind, max_wait_s=1.0)
    # the scenario suite reads this message to count the route apart (pipelines/report/scenarios.py)
    from pipelines.report.scenarios import scenario_block

    crashed = {"route_id": "r", "meta": {"end_cause": {"end": "simulation_error", "message": str(refused.value)}}}
    assert scenario_block(crashed) == "the scenario's traffic covered the route's start for 2 s (truck)"


@pytest.fixture(scope="module")
def two_lane_town(tmp_path_factory, smoke_params):
    """A 400 x 300 m ring of two car lanes and a sidewalk each way: (TownFiles, its one short route's plan)."""
    from tests.conftest import build_net

    from pipelines.world.town import TownFiles, build_town

    d = tmp_path_factory.mktemp("ring")
    nodes = '<nodes><node id="A" x="0" y="0"/><node id="B" x="400" y="0"/><node id="C" x="400" y="300"/>' \
            '<node id="D" x="0" y="300"/></nodes>'
    edges = "<edges>" + "".join(f'<edge id="{a}{b}" from="{a}" to="{b}" numLanes="2" speed="13.89" sidewalkWidth="2.0"/>'
                                for a, b in ("AB", "BC", "CD", "DA")) + "</edges>"
    build_town("Ring2", build_net(d, "Ring2", nodes, edges), smoke_params.towns, d / "Ring2")
    files = TownFiles(d / "Ring2")
    route = next(r for r in read_routes(files.routes) if r.kind == "short")
    return files, plan_route(read_net(files.net), route)


@pytest.mark.parametrize("see", [False, True])
def test_followers_in_a_lane_the_egos_body_reaches_into_brake_for_it_with_the_option(two_lane_town, smoke_params, see):
    """SUMO keeps the ego on the lane of its centre: a car coming up the next lane at 13 m/s drives through an ego
    whose body reaches 0.65 m into that lane. With ``world.followers_see_intrusion`` it follows the ego instead."""
    from dataclasses import replace

    import libsumo

    files, plan = two_lane_town
    with World(files, smoke_params.world.model_copy(update={"followers_see_intrusion": see}), seed=1) as world:
        world.start(plan)
        x, y, _ = plan.point_at(150.0)  # on AB_1; AB_2 is 3.2 m to its left
        world.ego = replace(world.ego, x=x, y=y + 1.3, yaw=0.0, speed=5.0, route_s=150.0)
        libsumo.vehicle.add("f", "ego_route", depart="now", departLane="2", departPos="110", departSpeed="13")
        gaps, speeds = [], []
        for _ in range(60):
            world.ego = replace(world.ego, y=y + 1.3, yaw=0.0, speed=5.0)
            world.advance(Control())
            assert libsumo.vehicle.getLaneID(EGO_ID) == "AB_1"
            gaps.append(world.ego.x - 0.5 * world.ego.length - libsumo.vehicle.getPosition("f")[0])
            speeds.append(libsumo.vehicle.getSpeed("f"))
    if see:
        assert min(gaps) > 8.0 and speeds[-1] < 8.0  # it closed to a safe gap and slowed towards the ego's 5 m/s
    else:
        assert min(gaps) < -5.0 and min(speeds[10:]) > 13.0  # it drove on through the ego's body


def test_the_queue_ahead_of_the_ego_starts_at_the_car_ahead_on_its_route(two_lane_town, smoke_params):
    """SUMO's getLeader for the freely placed ego returned a car far behind it (a negative gap) and missed one
    standing on its lane 13 m ahead: the end cause's queue takes its first hop from the route instead."""
    from dataclasses import replace

    import libsumo

    from pipelines.leaderboard.runner import route_leader, world_queue

    files, plan = two_lane_town
    with World(files, smoke_params.world, seed=1) as world:
        world.start(plan)
        x, y, _ = plan.point_at(300.0)
        world.ego = replace(world.ego, x=x, y=y, yaw=0.0, speed=0.0, route_s=300.0)
        libsumo.vehicle.add("lead", "ego_route", depart="now", departLane="1", departPos="320", departSpeed="0")
        libsumo.vehicle.setSpeedMode("lead", 0)
        libsumo.vehicle.setSpeed("lead", 0.0)
        for _ in range(10):
            world.advance(Control(brake=1.0))
        lead, gap = route_leader(world)
        assert lead == "lead" and 8.0 < gap < 16.0
        q = world_queue(world)
        assert q["vehicles_ahead"] >= 1 and q["chain"][0]["id"] == "lead" and q["chain"][0]["speed"] == 0.0, q
