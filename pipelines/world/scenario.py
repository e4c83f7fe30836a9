"""A SUMO scenario of the user's own (a ``.sumocfg``) as a town the ego can drive in, with its own traffic.

``read_scenario`` reads the configuration the way SUMO does: its net, route files (vehicles,
flows, trips, persons, person trips), additional files (signal programs, bus stops, vTypes,
polygons...) and begin time, every path relative to the ``.sumocfg``, plus its other
processing and routing options. ``build_scenario_town`` turns it into a town directory
(:class:`~pipelines.world.town.TownFiles` with a ``scenario.sumocfg``) that
:class:`~pipelines.world.session.World` starts with ``sumo -c``:

* the scenario's own demand stays as it is (``traffic="scenario"``), or is replaced by the
  towns' generated demand on the same network (``traffic="generated"``, to compare);
* the step length is ours (``world.step_length``, 0.1 s) whatever the scenario's, and the
  coupling options of the session (seed, collision handling, state saving) are ours too:
  :attr:`Scenario.overridden` lists what differs, and the results carry it;
* output options are dropped and output attributes of additional files (``file``, ``dest``
  of detectors, edge data, timed events) point at ``/dev/null``: a scenario never writes
  into its own directory (the shipped ones live inside the installed package);
* the static layout takes the scenario's building polygons (``<poly type="building...">``,
  in net or geo coordinates) where it has them, and generates buildings where it has none;
  poles and parked cars are always generated (no scenario format has them);
* the ego's route sets are the user's, or generated on the network in the towns' bands.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import os
import shutil
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pipelines.world.network import NetworkError

# sections of a configuration that are not the scenario's world: we write no output, report as we like
# and have no GUI; input and time are rewritten
_DROPPED_SECTIONS = {"output", "report", "gui_only", "input", "time"}
# options the session sets itself on the command line (World.sumo_args): the scenario's values are overridden
SESSION_OPTIONS = ("step-length", "seed", "route-steps", "collision.action", "pedestrian.striping.dawdling",
                   "save-state.transportables", "save-state.precision", "random")
# defaults of our towns, written only where the scenario does not set the option itself
TOWN_DEFAULTS = {"default.carfollowmodel": "Krauss", "ignore-route-errors": "true"}
# attributes of additional-file elements that name an output file
_OUTPUT_ATTRS = ("file", "dest", "output")
_DEMAND_TAGS = ("vehicle", "flow", "trip", "person", "personFlow")


class ScenarioError(NetworkError):
    """A .sumocfg that cannot be read or names a file that does not exist (the message names it)."""


@dataclass(frozen=True)
class Scenario:
    """A SUMO scenario as its .sumocfg names it: network, route and additional files, begin, options."""

    name: str
    path: Path
    net: Path
    route_files: tuple[Path, ...]
    additional_files: tuple[Path, ...]
    begin: str  # as written (SUMO reads seconds or h:m:s)
    step_length: float | None  # the scenario's own, None when it sets none (SUMO's default 1 s)
    options: dict[str, str] = field(default_factory=dict)  # other options kept (processing, routing, ...)

    @property
    def time_to_teleport(self) -> str:
        """SUMO's grid-lock teleport time as run: the scenario's, raised to the session's minimum so that the
        ego is never teleported (``session.TIME_TO_TELEPORT_S``); a scenario that turns teleports off keeps them off."""
        from pipelines.world.session import TIME_TO_TELEPORT_S

        own = self.options.get("time-to-teleport")
        if own is not None and float(own) <= 0:
            return own
        return f"{max(float(own) if own is not None else 0.0, TIME_TO_TELEPORT_S):g}"

    @property
    def overridden(self) -> dict[str, dict]:
        """Options of the scenario the session replaces: ``{option: {"scenario": its value, "used": ours}}``
        (the step length's "used" is filled in by the town build, which knows the world params)."""
        out = {"step-length": {"scenario": self.step_length if self.step_length is not None else 1.0}}
        for k in SESSION_OPTIONS:
            if k in self.options:
                out[k] = {"scenario": self.options[k]}
        own = self.options.get("time-to-teleport", "300")  # SUMO's default
        if own != self.time_to_teleport:
            out["time-to-teleport"] = {"scenario": own, "used": self.time_to_teleport}
        return out


def _split_files(value: str) -> list[str]:
    return [v for v in value.replace(",", " ").split() if v]


def read_scenario(path: Path) -> Scenario:
    """Read a .sumocfg: every file it names, resolved against its directory and checked to exist."""
    path = Path(path)
    if not path.exists():
        raise ScenarioError(f"scenario {path} does not exist")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise ScenarioError(f"scenario {path} is not valid XML: {e}") from None
    if root.tag not in ("configuration", "sumoConfiguration"):
        raise ScenarioError(f"scenario {path}: root element <{root.tag}>, expected <configuration> (a .sumocfg)")
    opts: dict[str, tuple[str, str]] = {}  # option -> (section, value)
    for section in root:
        if not isinstance(section.tag, str):
            continue
        if section.get("value") is not None:  # an option directly under the root
            opts[section.tag] = ("", section.get("value"))
            continue
        for opt in section:
            if isinstance(opt.tag, str) and opt.get("value") is not None:
                opts[opt.tag] = (section.tag, opt.get("value"))
    base = path.parent

    def files(*names: str) -> list[Path]:
        for n in names:
            if n in opts:
                return [(base / f).resolve() for f in _split_files(opts[n][1])]
        return []

    nets = files("net-file", "n")
    if not nets:
        raise ScenarioError(f"scenario {path} names no net-file")
    routes, adds = files("route-files", "r"), files("additional-files", "a")
    for f in [*nets, *routes, *adds]:
        if not f.exists():
            raise ScenarioError(f"scenario {path} names {f}, which does not exist")
    step = opts.get("step-length", ("", None))[1]
    kept = {k: v for k, (sec, v) in opts.items()
            if sec not in _DROPPED_SECTIONS and k not in ("net-file", "route-files", "additional-files", "n", "r", "a",
                                                          "begin", "b", "end", "e", "step-length")}
    return Scenario(path.name.split(".")[0], path.resolve(), nets[0], tuple(routes), tuple(adds),
                    opts.get("begin", opts.get("b", ("", "0")))[1], float(step) if step is not None else None, kept)


def _read_xml(path: Path) -> ET.Element:
    data = gzip.open(path).read() if str(path).endswith(".gz") else Path(path).read_bytes()
    try:
        return ET.fromstring(data)
    except ET.ParseError as e:
        raise ScenarioError(f"{path} is not valid XML: {e}") from None


def demand_counts(files) -> dict[str, int]:
    """How many vehicles, flows, trips, persons and person flows the files define (flows counted as elements)."""
    counts = dict.fromkeys(_DEMAND_TAGS, 0)
    for f in files:
        for el in _read_xml(f).iter():
            if el.tag in counts:
                counts[el.tag] += 1
    return counts


def sanitised_additional(path: Path) -> str | None:
    """The additional file's text with every output attribute pointing at /dev/null; None if it writes nothing."""
    root = _read_xml(path)
    changed = False
    for el in root.iter():
        for a in _OUTPUT_ATTRS:
            if el.get(a) is not None and el.tag not in ("include",):
                el.set(a, os.devnull)
                changed = True
    return ET.tostring(root, encoding="unicode") if changed else None


def scenario_cfg_xml(sc: Scenario, net: Path, route_files: list[Path], additional_files: list[Path]) -> str:
    """The configuration the session starts: the scenario's world with our files and no outputs."""
    opts = {**TOWN_DEFAULTS, **{k: v for k, v in sc.options.items() if k not in SESSION_OPTIONS},
            "time-to-teleport": sc.time_to_teleport}
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', f"<!-- {sc.path.name}, as cf-driver runs it -->", "<configuration>",
             "    <input>", f'        <net-file value="{net}"/>']
    if route_files:
        lines.append(f'        <route-files value="{",".join(map(str, route_files))}"/>')
    if additional_files:
        lines.append(f'        <additional-files value="{",".join(map(str, additional_files))}"/>')
    lines += ["    </input>", "    <time>", f'        <begin value="{sc.begin}"/>', "    </time>", "    <processing>"]
    lines += [f'        <{k} value="{_attr(v)}"/>' for k, v in sorted(opts.items())]
    lines += ["    </processing>", "    <report>", '        <xml-validation value="never"/>',
              '        <xml-validation.net value="never"/>', '        <xml-validation.routes value="never"/>', "    </report>",
              "</configuration>", ""]
    return "\n".join(lines)


def _attr(v: str) -> str:
    return v.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")


def ego_vtype_xml(length: float, width: float) -> str:
    """The ego's vType as an additional file: a scenario's DEFAULT_VEHTYPE may be a distribution (bs3d's is)."""
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<additional>\n'
            f'    <vType id="ego_type" vClass="passenger" length="{length}" width="{width}" minGap="0.5" sigma="0" '
            'carFollowModel="Krauss"/>\n</additional>\n')


def scenario_buildings(sc: Scenario, net) -> list[np.ndarray]:
    """Building footprints of the scenario's additional files (``<poly type="building...">``), in net coordinates."""
    out = []
    for f in sc.additional_files:
        root = _read_xml(f)
        for poly in root.iter("poly"):
            if not (poly.get("type") or "").startswith("building") or not poly.get("shape"):
                continue
            pts = [tuple(float(v) for v in xy.split(",")[:2]) for xy in poly.get("shape").split()]
            if poly.get("geo") in ("1", "true"):
                pts = [net.convertLonLat2XY(lon, lat) for lon, lat in pts]
            shape = np.array(pts, np.float64)
            if len(shape) > 1 and np.allclose(shape[0], shape[-1]):
                shape = shape[:-1]
            if len(shape) >= 3:
                out.append(shape)
    return out


def content_hash(sc: Scenario, *extra) -> str:
    """sha256 over the bytes of every file of the scenario (and ``extra`` values): the cache key of its town."""
    h = hashlib.sha256()
    for f in (sc.path, sc.net, *sc.route_files, *sc.additional_files):
        h.update(str(f.name).encode())
        h.update(Path(f).read_bytes())
    h.update(json.dumps(extra, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


def copy_net(src: Path, dst: Path) -> None:
    """The network as plain XML (a .net.xml.gz is decompressed)."""
    if str(src).endswith(".gz"):
        with gzip.open(src) as fi, open(dst, "wb") as fo:
            shutil.copyfileobj(fi, fo)
    else:
        shutil.copyfile(src, dst)


_VEHICLE_DEMAND = ("vehicle", "flow", "trip")
_STOPPING_PLACES = ("busStop", "trainStop", "containerStop", "parkingArea", "chargingStation")


def departure_edges(files, net) -> dict[str, str]:
    """Edges where the vehicles of a scenario's route and additional files depart: edge -> what departs there.

    A vehicle, flow or trip departs on the edge ``departEdge`` picks of its route (the first by default), on
    its ``from`` edge, on a source edge of its ``fromTaz`` or on an edge leaving its ``fromJunction``; its route
    is inline, or named by ``route`` (a route or a route distribution, every member counted). Every
    ``departPos`` counts (SUMO may insert it anywhere on the edge); persons are not vehicles and do not count.
    """
    roots = [_read_xml(f) for f in files]
    routes: dict[str, list[tuple[str, ...]]] = {}
    tazs: dict[str, set[str]] = {}
    places: dict[str, str] = {}  # stopping place id -> its lane
    for root in roots:
        for el in root.iter():
            if el.tag in _STOPPING_PLACES and el.get("id") and el.get("lane"):
                places[el.get("id")] = el.get("lane")
            if el.tag == "route" and el.get("id") and el.get("edges"):
                routes.setdefault(el.get("id"), []).append(tuple(el.get("edges").split()))
            elif el.tag == "taz" and el.get("id"):
                srcs = tazs.setdefault(el.get("id"), set())
                srcs.update((el.get("edges") or "").split())
                srcs.update(s.get("id") for s in el.iter("tazSource") if s.get("id"))
    for root in roots:  # route distributions, once every route is known
        for el in root.iter("routeDistribution"):
            if el.get("id"):
                members = [tuple(r.get("edges").split()) for r in el.iter("route") if r.get("edges")]
                members += [e for r in el.iter("route") if not r.get("edges") and r.get("refId") for e in routes.get(r.get("refId"), [])]
                routes.setdefault(el.get("id"), []).extend(members)
    out: dict[str, str] = {}

    def add(edge: str, el: ET.Element) -> None:
        if edge and net.hasEdge(edge) and edge not in out:
            out[edge] = f"{el.tag} {el.get('id', '?')!r}"

    for root in roots:
        for el in root.iter():
            if el.tag not in _VEHICLE_DEMAND:
                continue
            if el.get("from"):
                add(el.get("from"), el)
                continue
            if el.get("fromTaz"):
                for e in sorted(tazs.get(el.get("fromTaz"), ())):
                    add(e, el)
                continue
            if el.get("fromJunction"):
                node = net.getNode(el.get("fromJunction")) if net.hasNode(el.get("fromJunction")) else None
                for e in node.getOutgoing() if node is not None else ():
                    add(e.getID(), el)
                continue
            own = [tuple(r.get("edges").split()) for r in el.iter("route") if r.get("edges")]
            paths = own or routes.get(el.get("route") or "", [])
            if not paths:  # a trip with stops only (a taxi, a DRT bus): it departs at its first stop
                for stop in el.iter("stop"):
                    lane = stop.get("lane") or next((places[stop.get(k)] for k in _STOPPING_PLACES if stop.get(k) in places), "")
                    edge = stop.get("edge") or lane.rpartition("_")[0]
                    if edge:
                        paths = [(edge,)]
                        break
            de = el.get("departEdge")
            for path in paths:
                if not path:
                    continue
                if de is None or de == "random":
                    add(path[0], el) if de is None else [add(e, el) for e in path]
                else:
                    try:
                        add(path[min(int(de), len(path) - 1)], el)
                    except ValueError:
                        add(path[0], el)
    return out


def scenario_start_hazards(sc: Scenario, net, traffic: str = "scenario") -> dict[str, str]:
    """The edges no ego route may start on in scenario ``sc`` (``route_start.start_hazards``): the network's fringe
    edges and where the scenario's vehicles depart: its route and additional files with its own traffic
    (``traffic="scenario"``), its additional files only when the towns' generated demand replaces its routes."""
    from pipelines.world.route_start import start_hazards

    files = [*sc.route_files, *sc.additional_files] if traffic == "scenario" else list(sc.additional_files)
    return start_hazards(net, departure_edges(files, net))


def shipped_scenarios_dir() -> Path:
    """The real scenarios eclipse-sumo ships (``sumo/tools/game``): networks, demand and signal programs no one here wrote."""
    import sumo

    return Path(sumo.SUMO_HOME) / "tools" / "game"


def no_car_traffic(sc: Scenario) -> str | None:
    """Why the ego cannot drive among scenario ``sc``'s traffic (no edge a car may drive, or no vehicle departs:
    a walkers' game), or None when it can."""
    from pipelines.world.network import cached_net, is_car_edge

    net = cached_net(str(sc.net))
    if not any(is_car_edge(e) for e in net.getEdges()):
        return "its network has no edge a car may drive"
    if not departure_edges([*sc.route_files, *sc.additional_files], net):
        return "no vehicle departs (its demand is persons only)"
    return None
