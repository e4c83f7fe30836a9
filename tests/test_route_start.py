"""Routes a car can drive from end to end: the start/end rules (``pipelines.world.route_start``), the scenario's
departure edges, SUMO's own departure check, and the property over every network we have: each generated route
departs in SUMO (the 8 recipe maps and every car scenario eclipse-sumo ships under ``tools/game``)."""

from __future__ import annotations

import math
from collections import Counter
from functools import lru_cache
from pathlib import Path

import pytest

from pipelines.world.network import plan_route, read_net
from pipelines.world.params import RouteGenParams
from pipelines.world.route import Route
from pipelines.world.route_start import (DepartureCheck, end_edge_problem, fringe_edges, spawn_lane_index,
                                         start_hazards, start_refusal)
from pipelines.world.routes_gen import generate_routes
from pipelines.world.scenario import shipped_scenarios_dir

NODES = """<nodes>
    <node id="G" x="-100" y="0"/> <node id="A" x="0" y="0"/> <node id="B" x="100" y="0"/>
    <node id="C" x="100.6" y="0"/> <node id="D" x="200" y="0"/> <node id="E" x="200" y="100"/>
    <node id="F" x="0" y="100"/>
</nodes>
"""
# a one-way ring A-B-C-D-E-F-A with a stub B-C of a fraction of a metre (an OSM lane-count change) and a
# fringe edge G-A feeding it (nothing leads into G-A: traffic enters the network there)
EDGES = """<edges>
    <edge id="GA" from="G" to="A" numLanes="1" speed="13.89"/>
    <edge id="AB" from="A" to="B" numLanes="1" speed="13.89"/>
    <edge id="BC" from="B" to="C" numLanes="2" speed="13.89"/>
    <edge id="CD" from="C" to="D" numLanes="2" speed="13.89"/>
    <edge id="DE" from="D" to="E" numLanes="2" speed="13.89"/>
    <edge id="EF" from="E" to="F" numLanes="1" speed="13.89"/>
    <edge id="FA" from="F" to="A" numLanes="1" speed="13.89"/>
</edges>
"""
DEMAND = """<routes>
    <vType id="car" vClass="passenger"/>
    <route id="r_ring" edges="EF FA AB"/>
    <routeDistribution id="dist"><route edges="FA AB"/><route refId="r_ring"/></routeDistribution>
    <flow id="f_named" route="dist" begin="0" end="100" period="5"/>
    <trip id="t_from" depart="0" from="DE" to="EF"/>
    <vehicle id="v_inline" depart="0" departEdge="1"><route edges="GA AB BC"/></vehicle>
    <trip id="t_stop" depart="0"><stop busStop="bs"/></trip>
    <person id="p" depart="0"><walk edges="CD DE"/></person>
</routes>
"""
STOPS = """<additional><busStop id="bs" lane="CD_0" startPos="10" endPos="30"/></additional>"""


@pytest.fixture(scope="module")
def ring(tmp_path_factory):
    from tests.conftest import build_net

    d = tmp_path_factory.mktemp("ring")
    build_net(d, "ring", NODES, EDGES)
    (d / "demand.rou.xml").write_text(DEMAND)
    (d / "stops.add.xml").write_text(STOPS)
    return d, read_net(d / "ring.net.xml")


def _route(rid: str, *edges: str) -> Route:
    return Route(rid, "ring", "short", tuple(edges), 0.0, (0.0, 0.0), (0.0, 0.0))


def test_fringe_and_departure_edges(ring):
    from pipelines.world.scenario import departure_edges

    d, net = ring
    assert net.getEdge("BC").getLength() < 1.0  # the stub
    assert fringe_edges(net) == {"GA"}
    dep = departure_edges([d / "demand.rou.xml", d / "stops.add.xml"], net)
    # a route distribution's members (own and referenced), a trip's from, departEdge of an inline route, the
    # first stop of a trip with stops only; the person's walk is no vehicle
    assert dep == {"FA": "flow 'f_named'", "EF": "flow 'f_named'", "DE": "trip 't_from'", "AB": "vehicle 'v_inline'",
                   "CD": "trip 't_stop'"}
    hazards = start_hazards(net, dep)
    assert hazards["GA"].startswith("a fringe edge") and "flow 'f_named'" in hazards["FA"]


def test_start_refusal_says_in_one_line_why_a_route_cannot_start(ring):
    from pipelines.world.scenario import departure_edges

    d, net = ring
    hazards = start_hazards(net, departure_edges([d / "demand.rou.xml"], net))
    p = RouteGenParams()
    assert start_refusal(net, _route("ok", "CD", "DE", "EF"), p, {}) is None
    cases = {
        "stub_start": (("BC", "CD", "DE"), "its first edge 'BC' is 0."),
        "stub_end": (("AB", "BC"), "its last edge 'BC' is 0."),
        "fringe": (("GA", "AB"), "its first edge 'GA' is a fringe edge"),
        "inserted": (("DE", "EF"), "its first edge 'DE' is an edge where the scenario inserts vehicles (trip 't_from')"),
        "unknown": (("CD", "XY"), "edge 'XY' is not in the network"),
        "disconnected": (("CD", "AB"), "no car connection from edge 'CD' to 'AB'"),
    }
    for rid, (edges, reason) in cases.items():
        why = start_refusal(net, _route(rid, *edges), p, hazards)
        assert why is not None and why.startswith(f"route {rid}") and reason in why and "\n" not in why, (rid, why)
    # without hazards given, the network's fringe edges are the hazards; the edge rule follows the params
    assert "fringe edge" in start_refusal(net, _route("f", "GA", "AB"), p)
    assert start_refusal(net, _route("s", "BC", "CD"), RouteGenParams(min_end_edge_m=0.0), {}) is None
    assert end_edge_problem(net, ("CD", "DE"), p) is None


def test_departure_check_is_sumos_own_verdict(ring):
    """SUMO refuses a departure on a lane the first edge does not have ('Invalid departLane definition', the
    issue's crash) and accepts the same route on its own lane; the check costs well under 10 ms a route."""
    import time

    d, net = ring
    with DepartureCheck(d / "ring.net.xml") as check:
        assert check.refusal(("CD", "DE"), 1) is None
        assert check.refusal(("AB", "BC"), 0) is None
        why = check.refusal(("AB", "BC"), 1)  # AB has one lane
        assert why is not None and "Invalid departLane definition for vehicle the ego" in why
        assert check.refusal(("CD", "DE"), 0) is None  # the vehicle of a refusal was not left behind
        t0 = time.perf_counter()
        for _ in range(50):
            assert check.refusal(("CD", "DE", "EF"), 0) is None
        assert (time.perf_counter() - t0) / 50 < 0.01
    assert check.checked == 54


def test_generated_routes_pass_the_rules_and_the_drops_are_counted(ring):
    from pipelines.world.scenario import departure_edges

    d, net = ring
    hazards = start_hazards(net, departure_edges([d / "stops.add.xml"], net))  # GA (fringe) only: no vehicle there
    assert set(hazards) == {"GA"}
    drops: Counter = Counter()
    routes, _ = generate_routes(net, "ring", {"tiny": 6, "short": 2}, seed=3, hazards=hazards,
                                net_path=d / "ring.net.xml", drops=drops)
    assert routes
    for r in routes:
        assert r.edges[0] not in hazards and r.edges[0] != "BC" and r.edges[-1] != "BC"
        assert start_refusal(net, r, RouteGenParams(), hazards) is None
    assert drops["start_hazard"] > 0 and drops["end_edge"] > 0
    # the rules off: the generator starts on the fringe edge and the stub again
    loose, _ = generate_routes(net, "ring", {"tiny": 12}, seed=3, params=RouteGenParams(min_end_edge_m=0.0), hazards={})
    assert {r.edges[0] for r in loose} & {"GA", "BC"}


# --------------------------------------------------------------------------- every network we have
RECIPES = ("Town01", "Town02", "Town03", "Town04", "Town05", "Mini01", "Mini02", "Mini03")
# a handful per network: the property is per route, and the generator's own SUMO check already ran on each
COUNTS = {"long": 1, "short": 3, "tiny": 3}


def _game_scenarios() -> list[str]:
    return sorted(str(p.relative_to(shipped_scenarios_dir())) for p in shipped_scenarios_dir().rglob("*.sumocfg"))


# The shipped scenarios with no car traffic to drive in (test_the_scenarios_left_out_have_no_car_traffic checks
# each, so a scenario is never left out silently)
NO_CAR_TRAFFIC = {"rail.sumocfg", "rail/test.sumocfg", "rail_demo.sumocfg", "racing/racing.sumocfg", "hiking/hiking.sumocfg"}


@lru_cache(maxsize=1)
def _maps() -> Path:
    """Every recipe's map, built once per test process (the conftest builds four; the others are added)."""
    from pipelines.world.maps import build_map
    from pipelines.world.recipes import TOWN_RECIPES
    from tests.conftest import recipe_maps

    root = recipe_maps()
    for name in RECIPES:
        if not (root / f"{name}.net.xml").exists():
            build_map(TOWN_RECIPES[name], root / f"{name}.net.xml")
    return root


def _departs_like_the_ego(net_path: Path, net, routes) -> list[str]:
    """Each route's ego departed as ``World.start`` departs it (libsumo, the bare network): added at rest on the
    plan's spawn lane, moved to its spawn point with ``moveToXY(keepRoute=2)`` by its front bumper, one step.
    Returns the failures, one line each (SUMO's exception, not inserted, or on another edge than the first)."""
    from pipelines.world.maps import sumo_binary
    from pipelines.world.route_start import SPAWN_S
    from pipelines.world.session import EGO_TYPE
    from pipelines.world.state import sumo_angle_from_yaw
    from pipelines.world.sumo_import import libsumo

    ls = libsumo()
    ls.start([sumo_binary("sumo"), "-n", str(net_path), "--no-step-log", "true", "--no-warnings", "true",
              "--step-length", "0.1", "--collision.action", "none", "--xml-validation.net", "never"])
    failures = []
    try:
        ls.vehicletype.copy("DEFAULT_VEHTYPE", EGO_TYPE)
        ls.vehicletype.setVehicleClass(EGO_TYPE, "passenger")
        ls.vehicletype.setLength(EGO_TYPE, 4.6)
        ls.vehicletype.setWidth(EGO_TYPE, 1.9)
        for i, r in enumerate(routes):
            plan = plan_route(net, r)
            x, y, yaw = plan.point_at(SPAWN_S)
            vid = f"ego{i}"
            try:
                ls.route.add(f"ego_route{i}", list(r.edges))
                ls.vehicle.add(vid, f"ego_route{i}", typeID=EGO_TYPE, depart="now",
                               departLane=str(spawn_lane_index(plan)), departSpeed="0")
                fx, fy = x + 2.3 * math.cos(yaw), y + 2.3 * math.sin(yaw)
                ls.vehicle.moveToXY(vid, r.edges[0], plan.span_at(SPAWN_S).lane_index, fx, fy, sumo_angle_from_yaw(yaw),
                                    keepRoute=2)
                ls.simulationStep()
            except ls.TraCIException as e:
                failures.append(f"{r.id}: SUMO: {e}")
                continue
            if vid not in ls.vehicle.getIDList():
                failures.append(f"{r.id}: not inserted")
                continue
            if ls.vehicle.getRoadID(vid) != r.edges[0]:
                failures.append(f"{r.id}: on {ls.vehicle.getRoadID(vid)!r}, not its first edge {r.edges[0]!r}")
            ls.vehicle.remove(vid)
            ls.simulationStep()
    finally:
        ls.close()
    return failures


def _check_network(net_path: Path, net, name: str, hazards) -> None:
    params = RouteGenParams()
    routes, _ = generate_routes(net, name, COUNTS, seed=5, params=params, hazards=hazards, net_path=net_path)
    assert routes, f"{name}: no route generated"
    for r in routes:
        assert start_refusal(net, r, params, hazards) is None
    failures = _departs_like_the_ego(net_path, net, routes)
    assert not failures, f"{name}: " + "; ".join(failures)


@pytest.mark.parametrize("town", RECIPES)
def test_every_generated_route_departs_in_a_recipe_town(town):
    path = _maps() / f"{town}.net.xml"
    net = read_net(path)
    _check_network(path, net, town, start_hazards(net))


@pytest.mark.parametrize("cfg", [c for c in _game_scenarios() if c not in NO_CAR_TRAFFIC])
def test_every_generated_route_departs_in_a_shipped_scenario(cfg):
    from pipelines.world.network import cached_net
    from pipelines.world.scenario import departure_edges, no_car_traffic, read_scenario

    sc = read_scenario(shipped_scenarios_dir() / cfg)
    assert no_car_traffic(sc) is None, f"{cfg}: {no_car_traffic(sc)}; list it in NO_CAR_TRAFFIC"
    net = cached_net(str(sc.net))
    _check_network(sc.net, net, sc.name, start_hazards(net, departure_edges([*sc.route_files, *sc.additional_files], net)))


@pytest.mark.parametrize("cfg", sorted(NO_CAR_TRAFFIC))
def test_the_scenarios_left_out_have_no_car_traffic(cfg):
    from pipelines.world.scenario import no_car_traffic, read_scenario

    why = no_car_traffic(read_scenario(shipped_scenarios_dir() / cfg))
    assert why is not None and ("hiking" in cfg) == why.startswith("no vehicle departs"), (cfg, why)


def test_a_users_routes_in_a_scenario_refused_one_line_each(ring, tmp_path):
    """What the CLI refuses before any route runs (its wiring is flows/evaluate's): a user's routes in a scenario,
    every one that cannot start named with its reason, the others passed."""
    from pipelines.world.route_start import refusals
    from pipelines.world.scenario import read_scenario, scenario_start_hazards

    d, net = ring
    (d / "ring.sumocfg").write_text('<configuration><input><net-file value="ring.net.xml"/>'
                                    '<route-files value="demand.rou.xml"/><additional-files value="stops.add.xml"/>'
                                    '</input></configuration>')
    sc = read_scenario(d / "ring.sumocfg")
    routes = [_route("mine_ok", "CD", "DE"), _route("mine_stub", "BC", "CD"), _route("mine_busy", "DE", "EF")]
    # the stop's bus departs on CD only with the scenario's own traffic; generated traffic keeps its additional files
    own, generated = scenario_start_hazards(sc, net), scenario_start_hazards(sc, net, traffic="generated")
    assert set(refusals(net, routes, RouteGenParams(), own)) == {"mine_ok", "mine_stub", "mine_busy"}
    out = refusals(net, routes, RouteGenParams(), generated)
    assert set(out) == {"mine_stub"} and out["mine_stub"].startswith("route mine_stub cannot start: its first edge 'BC'")


def test_cli_refuses_a_users_route_that_cannot_start_in_one_line(ring, tmp_path, capsys):
    """``flows.evaluate --net ... --routes ...`` with a route whose first edge is the 0.6 m stub: refused before
    any town is built or route runs, one line naming the route and the reason (not a crash scored 0)."""
    import flows.evaluate as fe
    from flows.common import run_cli

    d, _ = ring
    routes = tmp_path / "mine.rou.xml"
    routes.write_text('<routes><route id="mine_stub" edges="BC CD DE EF"/><route id="mine_ok" edges="CD DE EF"/></routes>')
    with pytest.raises(SystemExit) as exit_:
        run_cli(fe.main, ["--net", str(d / "ring.net.xml"), "--routes", str(routes), "--no-mlflow",
                          "--out", str(tmp_path / "eval")])
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert exit_.value.code == 2 and len(lines) == 1, lines
    assert "1 of 2 routes cannot start: route ring_mine_stub cannot start: its first edge 'BC'" in lines[0], lines[0]
    assert not (tmp_path / "eval").exists()


def test_an_edge_where_traffic_stands_on_the_start_is_found_by_running_the_town(ring, tmp_path):
    """A car standing on the first metres of CD (the ramp scenario's off-ramp queue stood on 8 of its 24 generated
    starts) makes CD a start hazard; one standing at the far end of DE, clear of the spawn, does not."""
    from pipelines.world.maps import sumo_binary
    from pipelines.world.route_start import standing_traffic_edges

    d, _net = ring
    (tmp_path / "standing.rou.xml").write_text("""<routes>
    <vType id="car" vClass="passenger"/>
    <trip id="at_start" type="car" depart="0" from="CD" to="EF"><stop lane="CD_0" endPos="9" duration="1000"/></trip>
    <trip id="at_end" type="car" depart="0" from="DE" to="EF"><stop lane="DE_0" endPos="95" duration="1000"/></trip>
</routes>""")
    cmd = [sumo_binary("sumo"), "-n", str(d / "ring.net.xml"), "-r", str(tmp_path / "standing.rou.xml"),
           "--step-length", "0.1", "--no-step-log", "true", "--no-warnings", "true"]
    found = standing_traffic_edges(cmd, warmup_s=10.0, window_s=20.0, span_m=14.6)
    assert set(found) == {"CD"}
    assert found["CD"].startswith("an edge where the town's traffic stands on the ego's start (first at_start; in 100 %")
    assert standing_traffic_edges(cmd, warmup_s=10.0, window_s=20.0, span_m=3.0) == {}  # its rear is 4 m in
