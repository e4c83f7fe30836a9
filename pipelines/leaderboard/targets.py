"""What an evaluation drives: a town of the towns stage, a user's network with its routes, or a SUMO scenario.

Every route is planned on its network here, before any route runs, so a route naming an edge the
network does not have stops the evaluation with one line. A user's network or scenario gets a town
of its own under :attr:`TownRoots.user_towns`, cached by a hash of the contents of every file it is
built from (an edited network or demand builds a new one), of the params that shape it and of the
code that builds it (:data:`TOWN_CODE`). The caller gives the directories and the code's fingerprint.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import NamedTuple

from pipelines.files import fingerprint

# the code that builds a user's town: part of its cache key, so a fix to the layout or routes rebuilds it
TOWN_CODE = ("pipelines/world/layout.py", "pipelines/world/town.py", "pipelines/world/scenario.py",
             "pipelines/world/routes_gen.py", "pipelines/world/route_start.py", "pipelines/world/demand.py",
             "pipelines/world/session.py")  # the session: its start rules and command line pick a scenario's start edges


class TownRoots(NamedTuple):
    """Where towns are: the towns stage's, and those built for users' networks and scenarios."""

    towns: Path  # data/towns
    user_towns: Path  # data/eval/_towns, shared by every output root
    code: str  # the fingerprint of TOWN_CODE's sources


class Target(NamedTuple):
    """The town an evaluation drives in and its routes (every one planned)."""

    name: str
    town_dir: Path
    routes: list


def _require(*paths) -> None:
    for p in paths:
        if p is not None and not Path(p).exists():
            raise FileNotFoundError(f"evaluate: {p} does not exist")


def _check_ego_routes(sc, routes_path) -> None:
    """The ego's routes are not one of the scenario's own route files (those are its traffic)."""
    from pipelines.world.route import RouteError

    if routes_path is not None and Path(routes_path).resolve() in sc.route_files:
        raise RouteError(f"evaluate: {routes_path} is one of the scenario's own route files (its traffic), "
                         "not ego routes: give a separate route or trip file, or none to generate the ego's routes")


def refuse_unstartable_routes(params, ep) -> None:
    """A user's route that cannot start (a stub first edge, a fringe edge, where the scenario inserts its cars)
    is refused before any route runs, with one line naming it and why, instead of a crash scored 0."""
    from pipelines.world.network import read_net
    from pipelines.world.params import RouteGenParams
    from pipelines.world.route import RouteError
    from pipelines.world.route_start import refusals, start_hazards
    from pipelines.world.scenario import copy_net, read_scenario, scenario_start_hazards

    if ep.routes_path is None or (ep.net_path is None and ep.scenario_path is None):
        return
    with tempfile.TemporaryDirectory(prefix="cfd-net-") as tmp:
        if ep.scenario_path is not None:
            sc = read_scenario(Path(ep.scenario_path))
            copy_net(sc.net, Path(tmp) / "net.net.xml")
            name, net = sc.name, read_net(Path(tmp) / "net.net.xml")
            hazards = scenario_start_hazards(sc, net, ep.scenario_traffic)
        else:
            name, net = Path(ep.net_path).name.split(".")[0], read_net(Path(ep.net_path))
            hazards = start_hazards(net)
        routes = user_routes(Path(ep.routes_path), net, name, params.towns)
    refused = refusals(net, routes, getattr(params.towns, "route_gen", None) or RouteGenParams(), hazards)
    if refused:
        raise RouteError(f"evaluate: {len(refused)} of {len(routes)} routes cannot start: " + "; ".join(refused.values()))


def check_inputs(ep, params=None) -> None:
    """The files the evaluation is given exist and are what they are given as (a .sumocfg is a scenario, not a
    network), and, given ``params``, a user's routes can start."""
    from pipelines.world.network import check_not_a_config
    from pipelines.world.scenario import read_scenario

    _require(ep.net_path, ep.routes_path, ep.scenario_path)
    if ep.net_path is not None:
        check_not_a_config(Path(ep.net_path))
    if ep.scenario_path is not None:
        _check_ego_routes(read_scenario(Path(ep.scenario_path)), ep.routes_path)
    if params is not None:
        refuse_unstartable_routes(params, ep)


def resolve_routes(params, ep, roots: TownRoots) -> Target:
    """The town and routes to evaluate: the scenario's, the user's network's or a town of the towns stage; the target's
    name (what the results are named after) is ``ep.name`` when given."""
    from pipelines.leaderboard.routes import plan_all
    from pipelines.world.network import read_net
    from pipelines.world.route import read_routes
    from pipelines.world.town import TownFiles, build_town

    refuse_unstartable_routes(params, ep)  # also when the flow runs without check_inputs (a deployment)
    if ep.scenario_path is not None:
        return resolve_scenario(params, ep, roots)
    if ep.net_path is not None:
        net_path, routes_path = Path(ep.net_path), Path(ep.routes_path)
        _require(net_path, routes_path)
        name = net_path.name.split(".")[0]
        net = read_net(net_path)  # a .sumocfg given as the network: a NetworkError saying to use --scenario
        routes = user_routes(routes_path, net, name, params.towns)
        plan_all(net, routes)  # a route naming edges not in the network fails here, before any route runs
        town_dir = user_town_dir(net_path, params.towns, roots)
        if not (town_dir / "summary.json").exists():
            build_town(name, net_path, params.towns, town_dir)  # layout and traffic for the user's network
        return Target(ep.name or name, town_dir, routes)
    name = ep.town or params.towns.test
    files = TownFiles(roots.towns / name)
    if not files.routes.exists():
        raise FileNotFoundError(f"town {name}: {files.routes} does not exist (run the towns stage first)")
    routes = read_routes(files.routes)
    plan_all(read_net(files.net), routes)
    return Target(ep.name or name, files.dir, routes)


def user_town_dir(net_path: Path, towns_params, roots: TownRoots) -> Path:
    """The cached town of a user's network: keyed by the network file's contents and the towns params, not its path."""
    key = fingerprint(file_digest(net_path), towns_params.model_dump(mode="json"), roots.code)
    return roots.user_towns / f"{Path(net_path).name.split('.')[0]}-{key}"


def file_digest(path: Path) -> str:
    """The SHA-256 of a file's contents: what a user's town is keyed by, not the file's path."""
    from pipelines.sensors.dataset import file_sha256

    return file_sha256(Path(path))


def user_routes(routes_path: Path, net, name: str, towns_params) -> list:
    """The user's ego routes: routes.json as written, a SUMO route / trip file banded like the towns' sets."""
    from pipelines.leaderboard.routes import parse_sumo_routes
    from pipelines.world.params import RouteGenParams
    from pipelines.world.route import read_routes

    if routes_path.suffix == ".json":
        return read_routes(routes_path)
    bands = getattr(towns_params, "route_gen", None) or RouteGenParams()
    return parse_sumo_routes(routes_path.read_text(), net, name, source=str(routes_path), params=bands)


# .sumocfg names that say nothing of the scenario (OSM web wizard's osm.sumocfg, run.sumocfg, ...): its folder names it
GENERIC_SCENARIO_NAMES = frozenset({"run", "osm", "simulation", "sim", "scenario", "config", "configuration", "sumo",
                                    "default", "main", "test", "input", "map", "net", "network"})


def scenario_name(path) -> str:
    """A scenario's name: its .sumocfg's name, or, when that is generic (:data:`GENERIC_SCENARIO_NAMES`), the name of
    the nearest folder above it that is not (``bs3d/sumo/run.sumocfg`` -> ``bs3d``)."""
    path = Path(path).resolve()
    name = path.name.split(".")[0]
    if name.lower() not in GENERIC_SCENARIO_NAMES:
        return name
    for folder in path.parents:
        if folder.name and folder.name.lower() not in GENERIC_SCENARIO_NAMES:
            return folder.name
    return name


def _traffic_suffix(ep) -> str:
    return "" if ep.scenario_traffic == "scenario" else "_generated"


def scenario_town_name(ep) -> str:
    """What a scenario's results, replays and MLflow runs are named after: ``ep.name`` (``--name``) when given, else
    :func:`scenario_name` (with the generated demand instead of its own: ``<name>_generated``). The scenario's path
    and content hash stay in the results' ``scenario`` block."""
    if ep.name:
        return ep.name
    return scenario_name(ep.scenario_path) + _traffic_suffix(ep)


def _scenario_cache_name(ep) -> str:
    """The cached town's folder prefix: the .sumocfg's own name, as before names followed the folder (caches kept)."""
    return Path(ep.scenario_path).name.split(".")[0] + _traffic_suffix(ep)


def resolve_scenario(params, ep, roots: TownRoots) -> Target:
    """The town and routes of a SUMO scenario: its own traffic, the user's ego routes or generated ones."""
    from pipelines.leaderboard.routes import plan_all
    from pipelines.world.network import read_net
    from pipelines.world.route import read_routes
    from pipelines.world.scenario import content_hash, copy_net, read_scenario
    from pipelines.world.town import TownFiles, build_scenario_town

    sc = read_scenario(Path(ep.scenario_path))
    routes = None
    routes_digest = None
    if ep.routes_path is not None:
        routes_path = Path(ep.routes_path)
        _require(routes_path)
        _check_ego_routes(sc, routes_path)
        routes_digest = file_digest(routes_path)
        with tempfile.TemporaryDirectory(prefix="cfd-net-") as tmp:
            net_copy = Path(tmp) / "net.net.xml"
            copy_net(sc.net, net_copy)
            routes = user_routes(routes_path, read_net(net_copy), sc.name, params.towns)
    key = content_hash(sc, ep.scenario_traffic, routes_digest, params.towns.model_dump(mode="json"),
                       params.world.model_dump(mode="json", include={"ego_length", "ego_width", "step_length"}), roots.code)
    town_dir = roots.user_towns / f"{_scenario_cache_name(ep)}-{key}"
    files = TownFiles(town_dir)
    if not files.summary.exists():
        build_scenario_town(sc, params.towns, params.world, town_dir, traffic=ep.scenario_traffic, routes=routes)
    routes = read_routes(files.routes)
    plan_all(read_net(files.net), routes)
    return Target(scenario_town_name(ep), town_dir, routes)


def select_routes(routes, ep) -> dict[str, list]:
    """The route sets to drive: ``{kind: routes}`` for each of ``ep.route_kinds`` the town has, capped per kind."""
    out = {}
    for kind in ep.route_kinds:
        rs = [r for r in routes if r.kind == kind]
        if ep.max_routes_per_kind:
            rs = rs[: ep.max_routes_per_kind]
        if rs:
            out[kind] = rs
    return out


def scenario_info(town_dir: Path) -> dict:
    """What the results say of a scenario: its file, traffic (its own or generated), demand, layout source and the
    options the session overrides (the step length among them)."""
    summary = json.loads((Path(town_dir) / "summary.json").read_text())
    sc = summary["scenario"]
    return {"path": sc["path"], "traffic": sc["traffic"], "begin": sc["begin"], "overridden": sc["overridden"],
            "demand": summary["demand"], "layout": summary["layout"], "content_sha256": sc["content_sha256"],
            "note": f"run at step length {sc['overridden']['step-length']['used']} s, overriding the scenario's "
                    f"{sc['overridden']['step-length']['scenario']} s"}
