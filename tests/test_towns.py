"""The town build: determinism, layout placement, route sets, demand, clear errors on bad files."""

from __future__ import annotations

import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

from pipelines.world.params import TownsParams
from pipelines.world.layout import _box, generate_layout
from pipelines.world.maps import sumo_binary
from pipelines.world.network import NetworkError, plan_route, read_net
from pipelines.world.route import read_routes
from pipelines.world.routes_gen import generate_routes
from pipelines.world.static_map import load_static_map
from pipelines.world.town import TownError, TownFiles, build_town

from .conftest import recipe_maps

TOWN = "Mini01"
RANGES = {"long": (1500.0, float("inf")), "short": (300.0, 600.0), "tiny": (0.0, 150.0)}


def _params(seed: int = 7, **routes) -> TownsParams:
    return TownsParams.model_validate(dict(
        train=["Mini01", "Mini02"], test="Mini03", seed=seed,
        demand=dict(cars_per_hour=900, motorcycles_per_hour=90, bicycles_per_hour=90, pedestrians_per_hour=300,
                    parked_cars_per_km=12, duration_s=900),
        routes={"long": 1, "short": 3, "tiny": 3, **routes}))


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("towns")
    summary = build_town(TOWN, recipe_maps() / f"{TOWN}.net.xml", _params(), root / "a" / TOWN)
    return root, summary, TownFiles(root / "a" / TOWN)


@pytest.fixture(scope="module")
def static_map(built):
    files = built[2]
    return load_static_map(TOWN, files.net, files.layout)


def test_build_is_complete(built):  # its speed: bench/towns.py
    _, summary, files = built
    files.validate()
    for p in (files.net, files.layout, files.vehicles, files.persons, files.routes, files.summary):
        assert p.stat().st_size > 0
    assert summary.layout["buildings"] > 10 and summary.layout["parked_cars"] > 5 and summary.layout["poles"] > 3
    assert summary.junctions["signal"] >= 1 and summary.road_km > 0.5
    assert {k: v["count"] for k, v in summary.routes.items()} == {"long": 1, "short": 3, "tiny": 3}
    assert not list(files.dir.parent.glob(".*tmp*")), "temporary build directory left behind"


def test_same_seed_same_bytes_other_seed_differs(built):
    root, _, files = built
    again = build_town(TOWN, recipe_maps() / f"{TOWN}.net.xml", _params(), root / "b" / TOWN)
    for name in ("net.net.xml", "layout.add.xml", "vehicles.rou.xml", "persons.rou.xml", "routes.json", "summary.json"):
        assert (files.dir / name).read_bytes() == (root / "b" / TOWN / name).read_bytes(), name
    assert again.sha256 == built[1].sha256
    other = build_town(TOWN, recipe_maps() / f"{TOWN}.net.xml", _params(seed=8), root / "c" / TOWN)
    assert other.sha256["layout"] != again.sha256["layout"]
    assert other.sha256["vehicles"] != again.sha256["vehicles"]


def test_rebuild_replaces_existing_town_atomically(built):
    root, _, files = built
    target = root / "d" / TOWN
    shutil.copytree(files.dir, target)
    (target / "stale.txt").write_text("from an older build")
    build_town(TOWN, recipe_maps() / f"{TOWN}.net.xml", _params(), target)
    assert not (target / "stale.txt").exists()
    TownFiles(target).validate()


def _sidewalk_area(static_map):
    parts = []
    for ln in static_map.lanes:
        if ln.kind in ("sidewalk", "crossing") and len(ln.shape) > 1:
            parts.append(LineString(ln.shape).buffer(ln.width / 2, cap_style="flat"))
        elif ln.kind == "walkingarea" and len(ln.shape) >= 3:
            parts.append(Polygon(ln.shape).buffer(0))
    return shapely.union_all(parts)


def _check_layout(static_map):
    drivable = static_map.drivable
    walk = _sidewalk_area(static_map)
    for b in static_map.buildings:
        poly = Polygon(b)
        assert poly.is_valid and poly.area > 20
        assert drivable.distance(poly) > 2.5, "building within 2.5 m of a car lane or junction"
        assert walk.distance(poly) > 2.5, "building within 2.5 m of a sidewalk or crossing"
    polys = [Polygon(b) for b in static_map.buildings]
    tree = shapely.STRtree(polys)
    for i, p in enumerate(polys):
        hits = [j for j in tree.query(p, predicate="intersects") if j != i]
        assert not hits, f"buildings {i} and {hits} overlap"
    junctions = shapely.union_all([Polygon(p).buffer(0) for p in static_map.junctions.values()])
    for x, y, yaw, length, width, _h in static_map.parked:
        box = Polygon(_box(np.array([x, y]), yaw, length, width))
        assert drivable.intersection(box).area < 1e-6, f"parked car at ({x:.1f}, {y:.1f}) is in a car lane"
        assert drivable.distance(box) < 0.5, "parked car is not at the kerb"
        assert junctions.distance(box) > 14.0, f"parked car at ({x:.1f}, {y:.1f}) within 14 m of a junction"
    crossings = shapely.union_all([LineString(ln.shape).buffer(ln.width / 2, cap_style="flat")
                                   for ln in static_map.lanes if ln.kind == "crossing"])
    for x, y, r, _h in static_map.poles:
        disc = Point(x, y).buffer(r)
        assert not drivable.intersects(disc) and not crossings.intersects(disc)
        assert drivable.distance(disc) < 1.0, "pole is not at the kerb"


def test_layout_keeps_off_roads_and_sidewalks(static_map):
    assert len(static_map.buildings) and len(static_map.parked) and len(static_map.poles)
    _check_layout(static_map)


def test_layout_on_a_spider_town_with_angled_streets(tmp_path):
    from pipelines.world.layout import write_layout

    net_path = recipe_maps() / "Mini02.net.xml"
    layout = generate_layout(read_net(net_path), seed=3, poles_per_km=10, parked_cars_per_km=20)
    path = write_layout(tmp_path / "layout.add.xml", layout)
    sm = load_static_map("Mini02", net_path, path)
    assert len(sm.buildings) == len(layout.buildings) and len(sm.parked) == len(layout.parked) > 0
    np.testing.assert_allclose(sm.parked, layout.parked, atol=1e-6)
    np.testing.assert_allclose(sm.poles[:, :2], layout.poles[:, :2], atol=0.01)
    _check_layout(sm)


def test_no_buildings_when_switched_off():
    layout = generate_layout(read_net(recipe_maps() / "Mini01.net.xml"), seed=3, poles_per_km=0, parked_cars_per_km=0, buildings=False)
    assert layout.counts() == {"buildings": 0, "poles": 0, "parked_cars": 0}


def test_routes_in_range_plannable_unique(built):
    files = built[2]
    net = read_net(files.net)
    routes = read_routes(files.routes)
    assert len({r.edges for r in routes}) == len(routes) and len({r.id for r in routes}) == len(routes)
    for r in routes:
        lo, hi = RANGES[r.kind]
        plan = plan_route(net, r)
        assert lo <= r.length_m < hi, (r.id, r.length_m)
        assert abs(plan.length - r.length_m) < 0.1
        assert np.allclose(plan.points[0], r.start, atol=0.01) and np.allclose(plan.points[-1], r.goal, atol=0.01)
        for a, b in zip(r.edges, r.edges[1:]):
            ea, eb = net.getEdge(a), net.getEdge(b)
            assert not (ea.getFromNode() is eb.getToNode() and ea.getToNode() is eb.getFromNode()), f"U-turn in {r.id}"


@pytest.mark.parametrize("town", ["Mini02", "Mini03", "Town02"])
def test_route_sets_of_other_topologies(town):
    net = read_net(recipe_maps() / f"{town}.net.xml")
    routes, shortfall = generate_routes(net, town, {"long": 2, "short": 4, "tiny": 4}, seed=11)
    assert shortfall == {}
    assert [r.kind for r in routes] == ["long"] * 2 + ["short"] * 4 + ["tiny"] * 4
    for r in routes:
        lo, hi = RANGES[r.kind]
        assert lo <= plan_route(net, r).length < hi + 0.05
    if town in ("Mini02", "Town02"):  # short ring segments: tiny routes cross a junction
        assert all(len(r.edges) >= 2 for r in routes if r.kind == "tiny")


def test_demand_types_and_rates(built):
    files = built[2]
    vroot = ET.parse(files.vehicles).getroot()
    types = {t.get("id"): t for t in vroot.iter("vType")}
    assert all(t.get("sigma") == "0" for t in types.values())
    assert {types[t].get("vClass") for t in types} == {"passenger", "motorcycle", "bicycle"}
    vehicles = list(vroot.iter("vehicle"))
    departs = [float(v.get("depart")) for v in vehicles]
    assert departs == sorted(departs) and max(departs) <= 900
    assert all(v.find("route") is not None for v in vehicles), "routes must be inline"
    cars = sum(types[v.get("type")].get("vClass") == "passenger" for v in vehicles)
    assert 150 <= cars <= 225  # 900/h over 900 s, minus unroutable trips
    proot = ET.parse(files.persons).getroot()
    persons = list(proot.iter("person"))
    assert 50 <= len(persons) <= 75 and all(p.find("walk") is not None for p in persons)
    assert all(t.get("sigma") == "0" for t in proot.iter("vType"))


def test_sumo_runs_the_town(built):
    files = built[2]
    proc = subprocess.run([sumo_binary("sumo"), "-n", str(files.net), "-a",
                           ",".join(str(p) for p in (files.layout, files.vehicles, files.persons)),
                           "--end", "120", "--no-step-log", "--duration-log.statistics"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-500:]
    assert "Error" not in proc.stderr
    inserted = [ln for ln in proc.stdout.splitlines() if "Inserted:" in ln]
    assert inserted and int(inserted[0].split()[1]) > 10


def test_missing_or_corrupt_map_is_a_clear_error(tmp_path):
    with pytest.raises(NetworkError, match="does not exist"):
        build_town(TOWN, tmp_path / "nope.net.xml", _params(), tmp_path / "out")
    bad = tmp_path / "bad.net.xml"
    bad.write_text((recipe_maps() / f"{TOWN}.net.xml").read_text()[:5000])
    with pytest.raises(NetworkError, match="corrupt"):
        build_town(TOWN, bad, _params(), tmp_path / "out")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", ["net.net.xml", "layout.add.xml", "vehicles.rou.xml", "persons.rou.xml", "routes.json", "summary.json"])
def test_validate_names_missing_and_corrupt_files(built, tmp_path, name):
    target = tmp_path / TOWN
    shutil.copytree(built[2].dir, target)
    files = TownFiles(target)
    text = (target / name).read_text()
    (target / name).write_text(text[: len(text) // 2])
    with pytest.raises(TownError, match=f"{name}.* corrupt") as e:
        files.validate()
    assert "\n" not in str(e.value)
    (target / name).unlink()
    with pytest.raises(TownError, match=f"{name} is missing"):
        files.validate()


def test_pedestrians_walk_only_where_cars_do_not_drive(tmp_path):
    """A grid whose edges along one street have no sidewalk and road lanes that admit pedestrians (as an OSM
    import): the generated walkers never walk such an edge; the recipe towns' networks serve as they are."""
    from pipelines.world.demand import generate_demand, lanes_shared_with_cars, walkways_net
    from pipelines.world.maps import run_tool
    from pipelines.world.params import DemandParams

    no_sidewalk = ["A1B1", "B1A1", "B1C1", "C1B1"]  # the middle street, the shortest way across the grid
    run_tool([sumo_binary("netgenerate"), "--grid", "--grid.number", "3", "--grid.length", "100",
              "--default.lanenumber", "1", "--no-turnarounds", "--no-warnings", "-o", str(tmp_path / "raw.net.xml")],
             "netgenerate")
    run_tool([sumo_binary("netconvert"), "-s", str(tmp_path / "raw.net.xml"), "--sidewalks.guess",
              "--sidewalks.guess.exclude", ",".join(no_sidewalk), "--crossings.guess", "--walkingareas",
              "--no-turnarounds", "--no-warnings", "-o", str(tmp_path / "grid.net.xml")], "netconvert")
    net_path = tmp_path / "grid.net.xml"
    shared_edges = {lane.rsplit("_", 1)[0] for lane in lanes_shared_with_cars(read_net(net_path))}
    assert set(no_sidewalk) <= shared_edges  # walkable by SUMO's persons unless the demand keeps them off

    demand = DemandParams.model_validate(dict(cars_per_hour=0, motorcycles_per_hour=0, bicycles_per_hour=0,
                                              pedestrians_per_hour=2000, parked_cars_per_km=0, duration_s=600))
    _, persons_xml, counts = generate_demand(net_path, demand, seed=3)
    walked = [e for w in ET.fromstring(persons_xml.encode()).iter("walk") for e in w.get("edges").split()]
    assert counts.persons > 100 and walked
    assert not set(walked) & shared_edges
    assert not walkways_net(recipe_maps() / f"{TOWN}.net.xml", tmp_path / "unused.net.xml")
    assert not (tmp_path / "unused.net.xml").exists()
