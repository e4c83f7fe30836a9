"""A SUMO scenario of the user's own (.sumocfg) in closed loop with its own traffic; user routes and trips; the
standing ego never hit by SUMO's traffic; one-line errors of the evaluate CLI. Real SUMO throughout."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from tests.conftest import REPO, build_net

ROUTES = """<routes>
    <vType id="scn_car" vClass="passenger" length="4.3" sigma="0"/>
    <route id="east" edges="A0B0 B0C0"/>
    <flow id="f" type="scn_car" route="east" begin="0" end="3600" period="4" departSpeed="max" departLane="best"/>
    <personFlow id="pf" begin="5" end="3600" period="20"><personTrip from="A2B2" to="C1C0"/></personFlow>
    <person id="p0" depart="12"><walk edges="A1B1 B1C1"/></person>
    <trip id="t0" type="scn_car" depart="13" from="A1B1" to="B1C1"/>
</routes>
"""
ADDITIONAL = """<additional>
    <vType id="bus_type" vClass="bus" length="12"/>
    <edgeData id="dump" file="edges_out.xml"/>
</additional>
"""
CFG = """<?xml version="1.0" encoding="UTF-8"?>
<configuration>
    <input>
        <net-file value="grid.net.xml"/>
        <route-files value="demand.rou.xml"/>
        <additional-files value="extra.add.xml"/>
    </input>
    <output><tripinfo-output value="tripinfo_out.xml"/></output>
    <time><begin value="10"/><end value="200"/><step-length value="0.5"/></time>
    <processing><time-to-teleport value="60"/></processing>
</configuration>
"""


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    """A 3x3 grid with sidewalks and crossings, a demand of flows, a trip, a walk and a person flow, an additional
    file that would write an output, step length 0.5 s, begin 10 s, teleports after 60 s."""
    from pipelines.world.maps import run_tool, sumo_binary

    d = tmp_path_factory.mktemp("scenario")
    run_tool([sumo_binary("netgenerate"), "--grid", "--grid.number", "3", "--grid.length", "100", "--default.lanenumber", "1",
              "--sidewalks.guess", "--crossings.guess", "--walkingareas", "--no-turnarounds", "--no-warnings",
              "-o", str(d / "grid.net.xml")], "netgenerate")
    (d / "demand.rou.xml").write_text(ROUTES)
    (d / "extra.add.xml").write_text(ADDITIONAL)
    (d / "grid.sumocfg").write_text(CFG)
    return d


def _town(scenario, tmp_path, params, traffic="scenario", routes=None):
    from pipelines.world.scenario import read_scenario
    from pipelines.world.town import TownFiles, build_scenario_town

    summary = build_scenario_town(read_scenario(scenario / "grid.sumocfg"), params.towns, params.world, tmp_path / "grid",
                                  traffic=traffic, routes=routes)
    return TownFiles(tmp_path / "grid"), summary


def _ego_route(town_files):
    from pipelines.leaderboard.routes import parse_sumo_routes
    from pipelines.world.network import read_net

    net = read_net(town_files.net)
    return net, parse_sumo_routes('<routes><route id="ego" edges="A0B0"/></routes>', net, "grid")


def test_sumocfg_loads_with_its_own_flows_and_persons(scenario, tmp_path, smoke_params):
    import libsumo as ls

    from pipelines.world.network import plan_route
    from pipelines.world.session import World
    from pipelines.world.state import Control

    files, summary = _town(scenario, tmp_path, smoke_params)
    assert summary["demand"] == {"source": "scenario", "vehicle": 0, "flow": 1, "trip": 1, "person": 1, "personFlow": 1}
    sc = summary["scenario"]
    assert sc["overridden"]["step-length"] == {"scenario": 0.5, "used": smoke_params.world.step_length}
    assert sc["overridden"]["time-to-teleport"] == {"scenario": "60", "used": "300"}
    assert summary["layout"]["buildings_from"] == "generated"
    # ego routes generated on the network in the towns' bands (a 3x3 grid of 100 m holds no long route)
    assert summary["routes"]["tiny"]["count"] > 0 and summary["routes"]["long"]["count"] == 0
    net, (route,) = _ego_route(files)
    with World(files, smoke_params.world, seed=1) as world:
        world.start(plan_route(net, route))
        assert ls.simulation.getDeltaT() == pytest.approx(smoke_params.world.step_length)
        assert ls.simulation.getTime() >= 10.0 + smoke_params.world.warmup_s  # the scenario's begin, then our warm-up
        for _ in range(50):
            world.step(Control(0.0, 0.0, 1.0))
        vehicles, persons = world.population()
        ids = set(ls.vehicle.getIDList()) - {"ego"}
        people = set(ls.person.getIDList())
    assert vehicles == len(ids) > 0 and persons == len(people) > 0
    assert all(v.startswith("f.") or v == "t0" for v in ids)  # the scenario's own traffic, none generated
    assert all(p == "p0" or p.startswith("pf.") for p in people)
    assert not (scenario / "tripinfo_out.xml").exists() and not (scenario / "edges_out.xml").exists()


def test_generated_traffic_replaces_the_scenarios_demand(scenario, tmp_path, smoke_params):
    import libsumo as ls

    from pipelines.world.network import plan_route
    from pipelines.world.session import World
    from pipelines.world.state import Control

    files, summary = _town(scenario, tmp_path, smoke_params, traffic="generated")
    assert summary["demand"]["source"] == "generated"
    net, (route,) = _ego_route(files)
    with World(files, smoke_params.world, seed=1) as world:
        world.start(plan_route(net, route))
        world.step(Control(0.0, 0.0, 1.0))
        ids = set(ls.vehicle.getIDList()) - {"ego"}
        assert "bus_type" in ls.vehicletype.getIDList()  # the scenario's additional files stay
    assert ids and not any(v.startswith("f.") for v in ids)


def test_standing_ego_is_never_hit_by_the_traffic_it_holds_back(scenario, tmp_path, smoke_params):
    """The ego stands at the start of the lane the scenario's flow departs on: SUMO holds the flow back behind it.
    Before the fix SUMO teleported the waiting ego after time-to-teleport (here the scenario's 60 s; the towns' 120 s),
    the held-back car was inserted into its place in that step, and the next moveToXY put the ego on top of it."""
    from pipelines.leaderboard.agents import StandStillAgent
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.network import plan_route
    from pipelines.world.session import TIME_TO_TELEPORT_S, World

    assert TIME_TO_TELEPORT_S > smoke_params.evaluate.criteria.blocked_s  # a route ends before SUMO could teleport the ego
    files, _ = _town(scenario, tmp_path, smoke_params)
    net, (route,) = _ego_route(files)
    with World(files, smoke_params.world, seed=1) as world:
        outcome, _trace = run_route(world, plan_route(net, route), StandStillAgent(), smoke_params.evaluate,
                                    smoke_params.world.step_length)
        held_back = [v for v in __import__("libsumo").simulation.getPendingVehicles() if v.startswith("f.")]
    assert outcome.duration_game > 65.0  # it stood past the scenario's own teleport time (60 s)
    assert held_back  # the flow waited to be inserted behind the standing ego all along
    assert [i.message for i in outcome.infractions if i.kind.startswith("collisions")] == []


def test_town_session_never_teleports_the_ego_within_a_route(smoke_params):
    from pipelines.world.session import TIME_TO_TELEPORT_S, World

    args = World.__new__(World)
    args.town = type("T", (), {"is_scenario": lambda self: False, "net": "n", "vehicles": "v", "persons": "p"})()
    args.params, args.seed = smoke_params.world, 0
    argv = args.sumo_args()
    assert float(argv[argv.index("--time-to-teleport") + 1]) == TIME_TO_TELEPORT_S > smoke_params.evaluate.criteria.blocked_s


def test_trip_is_routed_for_cars_only(mini_town):
    """A trip's shortest path over every edge runs through walking areas; the car path never does."""
    from pipelines.leaderboard.routes import parse_sumo_routes
    from pipelines.world.network import is_car_edge, plan_route

    _, _, net = mini_town
    cars = sorted(e.getID() for e in net.getEdges() if is_car_edge(e))
    trap = None
    for a in cars:
        for b in cars:
            path, _ = net.getShortestPath(net.getEdge(a), net.getEdge(b))
            if path and any(not is_car_edge(e) for e in path):
                trap = (a, b)
                break
        if trap:
            break
    assert trap is not None, "no trip whose unrestricted shortest path leaves the car network: the test shows nothing"
    xml = f'<routes><trip id="t" from="{trap[0]}" to="{trap[1]}"/></routes>'
    try:
        routes = parse_sumo_routes(xml, net, "Mini01")
    except Exception as e:  # noqa: BLE001 - a route out of every band is a clear error, not a walking area
        assert "band" in str(e), e
        return
    (r,) = routes
    assert r.edges[0] == trap[0] and r.edges[-1] == trap[1] and all(is_car_edge(net.getEdge(e)) for e in r.edges)
    plan_route(net, r)


def test_user_routes_are_banded_like_the_towns(mini_town):
    from pipelines.leaderboard.routes import kind_of_length, parse_sumo_routes
    from pipelines.world.params import RouteGenParams
    from pipelines.world.route import RouteError

    p = RouteGenParams()
    assert kind_of_length(p.long_range_m[0]) == "long" and kind_of_length(p.short_range_m[0]) == "short"
    assert kind_of_length(100.0) == "tiny" and kind_of_length(1000.0) is None and kind_of_length(200.0) is None
    _, _, net = mini_town
    with pytest.raises(RouteError, match="traffic demand"):
        parse_sumo_routes('<routes><flow id="f" from="a" to="b" begin="0" end="9" period="1"/></routes>', net, "Mini01")
    with pytest.raises(RouteError, match="traffic demand"):
        parse_sumo_routes('<routes><person id="p" depart="0"><walk edges="a"/></person></routes>', net, "Mini01")


def test_cli_errors_are_one_line(scenario, capsys):
    """Through run_cli, as ``python -m flows.evaluate`` runs main (one case through a real subprocess below)."""
    import flows.evaluate as fe
    from flows.common import run_cli

    cfg = str(scenario / "grid.sumocfg")
    for args, needle in ((("--net", cfg, "--routes", cfg), "--scenario"),
                         (("--net", cfg), "--scenario"),
                         (("--agents", "expret", "--no-mlflow"), "expret"),
                         (("--scenario", str(scenario / "missing.sumocfg")), "does not exist"),
                         (("--scenario", cfg, "--routes", str(scenario / "demand.rou.xml")), "scenario's own route files")):
        with pytest.raises(SystemExit) as exit_:
            run_cli(fe.main, list(args))
        err = capsys.readouterr().err
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert exit_.value.code == 2 and len(lines) == 1, (args, err)
        assert lines[0].startswith("error: ") and needle in lines[0], (args, err)


def test_cli_bad_agent_name_is_one_line_from_the_shell():
    import os

    proc = subprocess.run([sys.executable, "-m", "flows.evaluate", "--agents", "expret", "--no-mlflow"], capture_output=True,
                          text=True, cwd=REPO, env={**os.environ, "PREFECT_SERVER_ANALYTICS_ENABLED": "false"}, timeout=300)
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and "pyarrow" not in ln]
    assert proc.returncode == 2 and len(lines) == 1 and "expret" in lines[0] and "Traceback" not in proc.stderr, proc.stderr


def test_user_town_is_keyed_by_content(tmp_path, smoke_params):
    import shutil

    import flows.evaluate as fe
    from pipelines.leaderboard.targets import user_town_dir
    from tests.conftest import recipe_maps

    net = tmp_path / "my.net.xml"
    shutil.copyfile(recipe_maps() / "Mini01.net.xml", net)
    d1 = user_town_dir(net, smoke_params.towns, fe.town_roots())
    moved = tmp_path / "elsewhere" / "my.net.xml"
    moved.parent.mkdir()
    shutil.copyfile(net, moved)
    assert user_town_dir(moved, smoke_params.towns, fe.town_roots()) == d1  # the same network elsewhere: the same town
    net.write_text(net.read_text().replace('speed="13.89"', 'speed="8.33"', 1))  # edited in place
    assert user_town_dir(net, smoke_params.towns, fe.town_roots()) != d1


BRIDGE_NODES = """<nodes>
    <node id="A" x="-200" y="0"/> <node id="B" x="200" y="0"/> <node id="C" x="0" y="-150"/> <node id="D" x="0" y="150"/>
</nodes>"""
BRIDGE_EDGES = """<edges>
    <edge id="AB" from="A" to="B" numLanes="1" speed="13.89"/> <edge id="CD" from="C" to="D" numLanes="1" speed="13.89"/>
</edges>"""
BRIDGE_DEMAND = """<routes>
    <route id="north" edges="CD"/>
    <flow id="over" route="north" begin="0" end="3600" period="2.5" departSpeed="max"/>
</routes>"""
BRIDGE_CFG = """<configuration>
    <input><net-file value="bridge.net.xml"/><route-files value="demand.rou.xml"/></input>
    <time><end value="600"/></time>
</configuration>"""


def test_traffic_on_a_bridge_over_the_route_is_not_in_the_egos_world(tmp_path, smoke_params):
    """CD crosses the ego's road AB with no junction (a bridge, as A10KW's motorway over its primary road, where
    the expert stopped for the motorway's cars and was charged a collision with one passing overhead): its cars
    never enter the ego's WorldState, so the expert drives on under them without a collision."""
    import libsumo

    from pipelines.leaderboard.agents import ExpertAgent
    from pipelines.leaderboard.routes import parse_sumo_routes
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.network import grade_separated_edges, plan_route, read_net
    from pipelines.world.scenario import read_scenario
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles, build_scenario_town

    d = tmp_path / "bridge"
    d.mkdir()
    build_net(d, "bridge", BRIDGE_NODES, BRIDGE_EDGES)
    (d / "demand.rou.xml").write_text(BRIDGE_DEMAND)
    (d / "bridge.sumocfg").write_text(BRIDGE_CFG)
    assert grade_separated_edges(read_net(d / "bridge.net.xml")) == {"AB": frozenset({"CD"}), "CD": frozenset({"AB"})}
    build_scenario_town(read_scenario(d / "bridge.sumocfg"), smoke_params.towns, smoke_params.world, tmp_path / "town")
    files = TownFiles(tmp_path / "town")
    net = read_net(files.net)
    (route,) = parse_sumo_routes('<routes><route id="ego" edges="AB"/></routes>', net, "bridge")

    seen, overhead = set(), []

    class Watching(ExpertAgent):
        def run_step(self, obs):
            seen.update(i for i in obs.state.actors.ids if i.startswith("over"))
            e = obs.state.ego
            overhead.extend(v for v in libsumo.vehicle.getIDList()
                            if v.startswith("over") and math.dist(libsumo.vehicle.getPosition(v), (e.x, e.y)) < 15.0)
            return super().run_step(obs)

    with World(files, smoke_params.world, seed=1) as world:
        outcome, _ = run_route(world, plan_route(net, route), Watching(smoke_params.expert), smoke_params.evaluate,
                               smoke_params.world.step_length)
    assert overhead  # cars passed over the ego within 15 m: without the bridge rule they are in its state
    assert not seen
    assert outcome.target_reached and not [i for i in outcome.infractions if i.kind.startswith("collisions")]


def test_results_are_named_after_the_scenario_not_a_generic_file_name(tmp_path):
    from types import SimpleNamespace

    from pipelines.leaderboard.params import EvaluateParams
    from pipelines.leaderboard.targets import _scenario_cache_name, scenario_name, scenario_town_name

    for rel, name in (("bs3d/run.sumocfg", "bs3d"), ("cologne/sumo/osm.sumocfg", "cologne"), ("a/Simulation.sumocfg", "a"),
                      ("grid6/grid6.sumocfg", "grid6"), ("x/my_city.sumocfg", "my_city")):
        assert scenario_name(tmp_path / rel) == name, rel

    def ep(**kw):
        return SimpleNamespace(**{"name": None, "scenario_path": tmp_path / "bs3d" / "run.sumocfg",
                                  "scenario_traffic": "scenario", **kw})

    assert scenario_town_name(ep()) == "bs3d" and scenario_town_name(ep(scenario_traffic="generated")) == "bs3d_generated"
    assert scenario_town_name(ep(name="braunschweig")) == "braunschweig"
    assert _scenario_cache_name(ep()) == "run"  # built towns keep their cache folder
    p = EvaluateParams(scenario_path=tmp_path / "bs3d" / "run.sumocfg", name="braunschweig")
    assert scenario_town_name(p) == "braunschweig"
    with pytest.raises(ValueError):
        EvaluateParams(name="../elsewhere")


def test_the_name_flag_names_a_towns_results(tmp_path, smoke_params, monkeypatch):
    from flows.evaluate import main

    monkeypatch.setattr("flows.evaluate.evaluate", lambda profile, **kw: kw)
    got = {}
    monkeypatch.setattr("flows.evaluate.print_board", lambda board: got.update(board))
    main(["--agents", "expert", "--name", "mini_check", "--no-mlflow"])
    assert got["name"] == "mini_check"


def test_the_name_is_the_targets_and_the_town_stays_the_town(mini_town, smoke_params, tmp_path):
    from pipelines.leaderboard.params import EvaluateParams
    from pipelines.leaderboard.targets import TownRoots, resolve_routes

    files, _, _ = mini_town
    roots = TownRoots(files.dir.parent, tmp_path, "code")
    named = resolve_routes(smoke_params, EvaluateParams(town="Mini01", name="mini_check"), roots)
    plain = resolve_routes(smoke_params, EvaluateParams(town="Mini01"), roots)
    assert (named.name, plain.name) == ("mini_check", "Mini01") and named.town_dir == plain.town_dir == files.dir
    assert [r.id for r in named.routes] == [r.id for r in plain.routes]
