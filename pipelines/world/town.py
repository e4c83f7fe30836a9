"""A drivable town directory from a map: the one entry point of the towns stage.

``build_town`` turns ``data/inputs/maps/<Town>.net.xml`` into ``data/towns/<Town>/``::

    net.net.xml        copy of the map
    layout.add.xml     buildings, poles, parked cars (SUMO polys; see pipelines.world.layout)
    vehicles.rou.xml   cars, motorcycles, bicycles with inline routes (pipelines.world.demand)
    persons.rou.xml    pedestrians with inline walks
    routes.json        long / short / tiny route sets (format in pipelines.world.route)
    summary.json       counts (junction types, km of road, layout, demand, routes) and the
                       sha256 of every other file, which ``TownFiles.validate`` checks

The directory is written under a temporary name and renamed into place when complete,
so a crash never leaves a half-built town behind. Same map, params and seed -> same bytes.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import time
import xml.etree.ElementTree as ET
import zlib
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pipelines.world.demand import generate_demand
from pipelines.world.layout import generate_layout, layout_xml
from pipelines.world.network import NetworkError, is_car_edge, read_net
from pipelines.world.params import TownsParams
from pipelines.world.route import ROUTE_KINDS, RouteError, read_routes, write_routes
from pipelines.world.routes_gen import generate_routes

SUMMARY_FORMAT = "cfd-town-summary/1"


class TownError(ValueError):
    """A town directory with a missing or corrupt file (the message names the file)."""


@dataclass(frozen=True)
class TownFiles:
    """Paths of a town directory's files."""

    dir: Path

    @property
    def net(self) -> Path:
        return self.dir / "net.net.xml"

    @property
    def layout(self) -> Path:
        return self.dir / "layout.add.xml"

    @property
    def vehicles(self) -> Path:
        return self.dir / "vehicles.rou.xml"

    @property
    def persons(self) -> Path:
        return self.dir / "persons.rou.xml"

    @property
    def routes(self) -> Path:
        return self.dir / "routes.json"

    @property
    def summary(self) -> Path:
        return self.dir / "summary.json"

    @property
    def scenario(self) -> Path:
        """A scenario town's SUMO configuration (``build_scenario_town``): the session starts it with ``-c``."""
        return self.dir / "scenario.sumocfg"

    def is_scenario(self) -> bool:
        return self.scenario.exists()

    def hashed(self) -> dict[str, Path]:
        if self.is_scenario():  # its traffic is the scenario's route files (or generated ones, listed in the cfg)
            return {"net": self.net, "layout": self.layout, "routes": self.routes, "scenario": self.scenario}
        return {"net": self.net, "layout": self.layout, "vehicles": self.vehicles, "persons": self.persons, "routes": self.routes}

    def validate(self, check_hashes: bool = True) -> None:
        """Raise TownError naming the first missing or corrupt file (XML that does not parse, wrong root,
        a routes file that does not read, or, with ``check_hashes``, bytes that differ from the summary's hash)."""
        if not self.dir.is_dir():
            raise TownError(f"town directory {self.dir} does not exist")
        roots = {"net": "net", "layout": "additional", "vehicles": "routes", "persons": "routes", "scenario": "configuration"}
        for key, path in {**self.hashed(), "summary": self.summary}.items():
            if not path.exists():
                raise TownError(f"town file {path} is missing")
            if path.stat().st_size == 0:
                raise TownError(f"town file {path} is corrupt: empty")
        try:
            summary = json.loads(self.summary.read_text())
            if summary.get("format") != SUMMARY_FORMAT:
                raise ValueError(f"format is {summary.get('format')!r}, expected {SUMMARY_FORMAT!r}")
            hashes = summary["sha256"]
        except (ValueError, KeyError, TypeError) as e:
            raise TownError(f"town file {self.summary} is corrupt: {e}") from None
        for key, path in self.hashed().items():
            if check_hashes and sha256(path) != hashes.get(key):
                raise TownError(f"town file {path} is corrupt: its sha256 differs from the one in {self.summary.name}")
            if key in roots:
                try:
                    root = ET.parse(path).getroot()
                except ET.ParseError as e:
                    raise TownError(f"town file {path} is corrupt: {e}") from None
                if root.tag != roots[key]:
                    raise TownError(f"town file {path} is corrupt: root element <{root.tag}>, expected <{roots[key]}>")
        try:
            read_routes(self.routes)
        except RouteError as e:
            raise TownError(str(e)) from None


@dataclass
class TownSummary:
    """What a built town holds: junction controls, road length, demand and route counts, file hashes."""

    town: str
    seed: int
    junctions: dict[str, int]  # control type -> count, over junctions where >= 3 roads meet
    road_km: float  # roads counted once whatever their direction and lanes
    car_edge_km: float  # directed car edges (a two-way street counts twice)
    layout: dict[str, int]  # buildings, poles, parked_cars
    demand: dict  # vehicles per vType, persons
    routes: dict[str, dict]  # kind -> count, requested, min/mean/max length (m)
    sha256: dict[str, str]
    build_s: float = field(default=0.0, compare=False)  # wall time, not written (files stay byte-identical)

    def to_json(self) -> dict:
        return {"format": SUMMARY_FORMAT, "town": self.town, "seed": self.seed, "junctions": self.junctions,
                "road_km": self.road_km, "car_edge_km": self.car_edge_km, "layout": self.layout, "demand": self.demand,
                "routes": self.routes, "sha256": self.sha256}


def town_seed(base_seed: int, town: str) -> int:
    """A seed per town from the stage seed (stable across processes and Python versions)."""
    return zlib.crc32(f"{base_seed}/{town}".encode()) & 0x7FFFFFFF


def sha256(path: Path) -> str:
    """SHA-256 of a file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def junction_counts(net) -> dict[str, int]:
    """Control types of the junctions where at least three car roads meet (as maps.junction_plan counts them)."""
    counts: Counter = Counter()
    for node in net.getNodes():
        roads = ({e.getFromNode().getID() for e in node.getIncoming() if is_car_edge(e)}
                 | {e.getToNode().getID() for e in node.getOutgoing() if is_car_edge(e)})
        if len(roads) >= 3:
            t = node.getType()
            counts["signal" if t.startswith("traffic_light") else t] += 1
    return {k: counts.get(k, 0) for k in ("signal", "allway_stop", "priority_stop", "priority")} | {
        k: v for k, v in sorted(counts.items()) if k not in ("signal", "allway_stop", "priority_stop", "priority")}


def road_lengths(net) -> tuple[float, float]:
    """(road km counting each street once, directed car-edge km)."""
    streets: dict[frozenset, float] = {}
    directed = 0.0
    for e in net.getEdges():
        if not is_car_edge(e):
            continue
        directed += e.getLength()
        key = frozenset((e.getFromNode().getID(), e.getToNode().getID()))
        streets[key] = max(streets.get(key, 0.0), e.getLength())
    return round(sum(streets.values()) / 1000, 3), round(directed / 1000, 3)


def _route_stats(routes, counts: dict[str, int]) -> dict[str, dict]:
    out = {}
    for kind in ROUTE_KINDS:
        lengths = [r.length_m for r in routes if r.kind == kind]
        out[kind] = {"count": len(lengths), "requested": int(counts.get(kind, 0)),
                     "min_m": min(lengths) if lengths else None,
                     "mean_m": round(sum(lengths) / len(lengths), 1) if lengths else None,
                     "max_m": max(lengths) if lengths else None}
    return out


def build_town(name: str, net_path: Path, towns_params: TownsParams, out_dir: Path) -> TownSummary:
    """Build the town directory ``out_dir`` from the map at ``net_path`` (atomically)."""
    t0 = time.perf_counter()
    net_path, out_dir = Path(net_path), Path(out_dir)
    net = read_net(net_path)  # NetworkError on a missing or corrupt map
    layout_params, route_params = towns_params.layout, towns_params.route_gen
    seed = town_seed(towns_params.seed, name)
    demand = towns_params.demand

    layout = generate_layout(net, seed, towns_params.poles_per_km, demand.parked_cars_per_km, towns_params.buildings, layout_params)
    counts = towns_params.route_counts(name)
    routes, _shortfall = generate_routes(net, name, counts, seed, route_params, net_path=net_path)
    vehicles_xml, persons_xml, demand_counts = generate_demand(net_path, demand, seed % 1_000_000)

    with _building(out_dir) as tmp:
        files = TownFiles(tmp)
        shutil.copyfile(net_path, files.net)
        files.layout.write_text(layout_xml(layout))
        files.vehicles.write_text(vehicles_xml)
        files.persons.write_text(persons_xml)
        write_routes(files.routes, name, routes)
        road_km, edge_km = road_lengths(net)
        summary = TownSummary(
            town=name, seed=seed, junctions=junction_counts(net), road_km=road_km, car_edge_km=edge_km,
            layout=layout.counts(), demand=demand_counts.to_json(), routes=_route_stats(routes, counts),
            sha256={k: sha256(p) for k, p in files.hashed().items()})
        files.summary.write_text(json.dumps(summary.to_json(), indent=1) + "\n")
        files.validate()
    summary.build_s = time.perf_counter() - t0
    return summary


@contextlib.contextmanager
def _building(out_dir: Path):
    """A fresh temporary directory beside ``out_dir`` to build a town in, swapped into place when the block ends
    and removed if it raises: a town directory is whole or absent."""
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_dir.parent / f".{out_dir.name}.tmp-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    try:
        yield tmp
        _swap_into_place(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _swap_into_place(tmp: Path, out_dir: Path) -> None:
    """Rename ``tmp`` to ``out_dir``; an existing ``out_dir`` is moved aside first and removed after."""
    old = None
    if out_dir.exists():
        old = out_dir.parent / f".{out_dir.name}.old-{os.getpid()}"
        if old.exists():
            shutil.rmtree(old)
        os.replace(out_dir, old)
    os.replace(tmp, out_dir)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def standing_start_hazards(cfg: Path, world_params) -> dict[str, str]:
    """The edges where a scenario town's traffic stands on the ego's start while ``World.start`` would wait for it
    (``route_start.standing_traffic_edges``, run on the session's own command line and seed)."""
    from pipelines.world.network import ROUTE_START_OFFSET_M
    from pipelines.world.route_start import standing_traffic_edges
    from pipelines.world.session import START_CLEAR_RADIUS_M, START_MAX_WAIT_S, scenario_sumo_args

    return standing_traffic_edges(scenario_sumo_args(cfg, world_params.step_length, world_params.seed),
                                  world_params.warmup_s, 2 * START_MAX_WAIT_S,
                                  ROUTE_START_OFFSET_M + world_params.ego_length + START_CLEAR_RADIUS_M)


def build_scenario_town(sc, towns_params: TownsParams, world_params, out_dir: Path, traffic: str = "scenario",
                        routes=None) -> dict:
    """A town directory for the SUMO scenario ``sc`` (:mod:`pipelines.world.scenario`), atomically.

    ``traffic="scenario"`` keeps the scenario's own route files as its traffic; ``"generated"`` replaces them
    by the towns' generated demand on the same network (its additional files, signal programs among them,
    stay). ``routes`` are the ego's (the user's); None generates route sets on the network in the towns'
    bands, none starting on a fringe edge or where the scenario inserts vehicles (``route_start``). The summary
    records the scenario, the options the session overrides and the demand it loads.
    """
    from pipelines.world.layout import Layout, network_areas
    from pipelines.world.scenario import (content_hash, copy_net, demand_counts, ego_vtype_xml, sanitised_additional,
                                          scenario_buildings, scenario_cfg_xml)

    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    seed = town_seed(towns_params.seed, sc.name)
    layout_params, route_params = towns_params.layout, towns_params.route_gen
    with _building(out_dir) as tmp:
        files = TownFiles(tmp)
        copy_net(sc.net, files.net)
        net = read_net(files.net)
        # layout: the scenario's buildings where it has them (those clear of every lane and junction), else generated
        own = scenario_buildings(sc, net)
        kept = []
        if own:
            import shapely
            from shapely.geometry import Polygon

            everything, _car = network_areas(net)
            shapely.prepare(everything)
            kept = [b for b in own if Polygon(b).is_valid and not everything.intersects(Polygon(b))]
        layout = generate_layout(net, seed, towns_params.poles_per_km, towns_params.demand.parked_cars_per_km,
                                 buildings=not own, params=layout_params)
        if own:
            layout = Layout([np.round(b, 2) for b in kept], [10.0] * len(kept), layout.poles, layout.parked)
        files.layout.write_text(layout_xml(layout))
        # additional files: the scenario's, output attributes pointed at /dev/null; the ego's vType
        adds = []
        for i, f in enumerate(sc.additional_files):
            text = sanitised_additional(f)
            if text is None:
                adds.append(f)
            else:
                copy = tmp / f"add{i}_{f.name.removesuffix('.gz')}"
                copy.write_text(text)
                adds.append(Path(copy.name))  # relative: SUMO resolves it against the .sumocfg
        (tmp / "ego.add.xml").write_text(ego_vtype_xml(world_params.ego_length, world_params.ego_width))
        adds.append(Path("ego.add.xml"))
        if traffic == "scenario":
            route_files = list(sc.route_files)
            demand = {"source": "scenario", **demand_counts([*sc.route_files, *sc.additional_files])}
        elif traffic == "generated":
            vehicles_xml, persons_xml, counts = generate_demand(files.net, towns_params.demand, seed % 1_000_000)
            files.vehicles.write_text(vehicles_xml)
            files.persons.write_text(persons_xml)
            route_files = [Path(files.vehicles.name), Path(files.persons.name)]
            demand = {"source": "generated", **counts.to_json(),
                      "scenario_additional": demand_counts(sc.additional_files)}
        else:
            raise ValueError(f"traffic must be 'scenario' or 'generated', not {traffic!r}")
        files.scenario.write_text(scenario_cfg_xml(sc, Path(files.net.name), route_files, adds))
        if routes is None:
            from pipelines.world.scenario import scenario_start_hazards

            counts = (towns_params.test_routes or towns_params.routes).model_dump()  # evaluated like the held-out town
            # no route starts on a fringe edge, where the scenario inserts its vehicles or where its traffic stands
            hazards = {**standing_start_hazards(files.scenario, world_params), **scenario_start_hazards(sc, net, traffic)}
            routes, _shortfall = generate_routes(net, sc.name, counts, seed, route_params, hazards=hazards,
                                                 net_path=files.net)
        else:
            counts = {}
        write_routes(files.routes, sc.name, routes)
        road_km, edge_km = road_lengths(net)
        summary = {
            "format": SUMMARY_FORMAT, "town": sc.name, "seed": seed, "junctions": junction_counts(net), "road_km": road_km,
            "car_edge_km": edge_km, "layout": {**layout.counts(), "buildings_from": "scenario" if own else "generated",
                                               "scenario_buildings": len(own)},
            "demand": demand, "routes": _route_stats(routes, counts),
            "scenario": {"path": str(sc.path), "net": str(sc.net), "route_files": [str(f) for f in sc.route_files],
                         "additional_files": [str(f) for f in sc.additional_files], "begin": sc.begin,
                         "traffic": traffic, "overridden": {**sc.overridden, "step-length": {
                             "scenario": sc.overridden["step-length"]["scenario"], "used": world_params.step_length}},
                         "content_sha256": content_hash(sc)},
            "sha256": {k: sha256(p) for k, p in files.hashed().items()}}
        files.summary.write_text(json.dumps(summary, indent=1) + "\n")
        files.validate()
    summary["build_s"] = round(time.perf_counter() - t0, 2)
    return summary


def read_summary(files: TownFiles) -> dict:
    """Read a town's ``summary.json``; a ``TownError`` when it is missing or corrupt."""
    try:
        return json.loads(files.summary.read_text())
    except (OSError, ValueError) as e:
        raise TownError(f"town file {files.summary} is missing or corrupt: {e}") from None


__all__ = ["TownFiles", "TownSummary", "TownError", "NetworkError", "build_town", "build_scenario_town", "town_seed", "read_summary"]
