"""Seeded traffic demand of a town: SUMO ``randomTrips.py`` trips routed by ``duarouter``.

Vehicles (cars of a few sizes, motorcycles, bicycles) go to ``vehicles.rou.xml`` and
pedestrians (persons with walks, which SUMO routes over sidewalks, walking areas and the
crossings) to ``persons.rou.xml``, each with its routes inline and the vTypes it uses, so
a session can load them as additional files (docs/design.md, section 'Bit-exact replay with saveState and loadState': it wants
routes as additional files or ``--route-steps 0``). Every vType has ``sigma="0"`` (no driver
imperfection). Insertion rates are the per-hour figures of ``DemandParams`` over
``duration_s``; trips that cannot be routed are dropped by duarouter (the summary counts
what is left). SUMO's generated-on header is removed so the same seed gives the same bytes.

Pedestrians walk only where a lane is theirs and not the cars' (sidewalks, footpaths, walking
areas, crossings): on a network whose road lanes also admit pedestrians (an OSM import without
sidewalks along some roads), their trips are drawn and routed on a copy of it with pedestrians
taken off every lane that cars may use, so no walker is sent down a car lane. The recipe towns
have no such lane; their demand is routed on the network itself.

Bicycles ride on the road lanes (the maps have no bike lanes; car lanes allow bicycles).
Mid-block crossings (a pedestrian stepping out between parked cars) are not generated
here: SUMO's persons only cross on crossings and walking areas; the counterfactual step
places such pedestrians itself.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from pipelines.world.params import DemandParams
from pipelines.world.maps import normalise_sumo_header, run_tool, sumo_binary, sumo_tool
from pipelines.world.network import read_net

# id, vClass, length, width, height, maxSpeed (m/s), accel, decel, minGap, share within the car mix
CAR_TYPES = (("car_small", 3.9, 1.70, 1.45, 0.30), ("car_medium", 4.6, 1.85, 1.50, 0.50), ("car_large", 5.0, 2.00, 1.75, 0.20))

VTYPES_XML = """<?xml version="1.0" encoding="UTF-8"?>
<additional>
    <vTypeDistribution id="car">
{cars}
    </vTypeDistribution>
    <vType id="motorcycle" vClass="motorcycle" length="2.2" width="0.8" height="1.5" maxSpeed="20.0" accel="3.5" decel="6.0" minGap="2.0" sigma="0"/>
    <vType id="bicycle" vClass="bicycle" length="1.8" width="0.65" height="1.7" maxSpeed="5.5" accel="1.2" decel="3.0" minGap="1.0" latAlignment="right" sigma="0"/>
    <vType id="ped" vClass="pedestrian" length="0.4" width="0.6" height="1.75" sigma="0"/>
</additional>
"""

# (class key in DemandParams, trip prefix, vType id, randomTrips edge permission, min trip distance m)
VEHICLE_CLASSES = (("cars_per_hour", "car", "car", "passenger", 200.0),
                   ("motorcycles_per_hour", "moto", "motorcycle", "motorcycle", 200.0),
                   ("bicycles_per_hour", "bike", "bicycle", "bicycle", 100.0))


@dataclass(frozen=True)
class DemandCounts:
    """How many vehicles (by type) and persons a generated demand holds."""

    vehicles: dict[str, int]  # vType id -> number of vehicles (cars by size)
    persons: int

    def to_json(self) -> dict:
        return {"vehicles": dict(sorted(self.vehicles.items())), "persons": self.persons}


def vtypes_xml() -> str:
    """The vehicle types of the demand (three car sizes, motorcycle, bicycle) as SUMO XML."""
    cars = "\n".join(f'        <vType id="{i}" vClass="passenger" length="{ln}" width="{w}" height="{h}" minGap="2.5" '
                     f'accel="2.6" decel="4.5" sigma="0" probability="{p}"/>' for i, ln, w, h, p in CAR_TYPES)
    return VTYPES_XML.format(cars=cars)


def _sumo_env() -> dict:
    import sumo

    # randomTrips validates trips with duarouter, which it finds through SUMO_HOME
    return {**os.environ, "SUMO_HOME": sumo.SUMO_HOME}


def _random_trips(net_path: Path, out: Path, vtypes: Path, seed: int, prefix: str, per_hour: float, duration_s: float,
                  extra: list[str]) -> None:
    args = [sys.executable, sumo_tool("randomTrips.py"), "-n", str(net_path), "-a", str(vtypes), "-o", str(out),
            "--seed", str(seed), "--prefix", prefix, "-b", "0", "-e", f"{duration_s:.1f}",
            "--insertion-rate", f"{per_hour:.6f}", "--random-depart", *extra]
    # cwd: randomTrips leaves a by-product routes.rou.xml in its working directory
    proc = subprocess.run(args, capture_output=True, text=True, env=_sumo_env(), cwd=str(Path(out).parent))
    if proc.returncode != 0:
        raise RuntimeError(f"randomTrips.py ({prefix}) failed (exit {proc.returncode}): {proc.stderr.strip()[-800:]}")
    _drop_vtypes(out)


def _drop_vtypes(trips: Path) -> None:
    """Remove the vTypes randomTrips copies into its trips when it replaces them by duarouter's validated ones
    (some trips unroutable): the vTypes file defines them, and duarouter refuses a type defined twice."""
    tree = ET.parse(trips)
    root = tree.getroot()
    vtypes = root.findall("vType")
    if vtypes:
        for v in vtypes:
            root.remove(v)
        tree.write(trips, encoding="UTF-8", xml_declaration=True)


def _duarouter(net_path: Path, trips: list[Path], vtypes: Path, out: Path, seed: int) -> str:
    run_tool([sumo_binary("duarouter"), "-n", str(net_path), "--route-files", ",".join(str(t) for t in trips),
              "--additional-files", str(vtypes), "-o", str(out), "--seed", str(seed), "--ignore-errors", "true",
              "--no-step-log", "true", "--no-warnings", "true", "--write-license", "false"], "duarouter")
    return normalise_sumo_header(out.read_text())


def _tokens(value: str | None) -> list[str]:
    return value.split() if value else []


def lanes_shared_with_cars(net) -> set[str]:
    """The ids of the lanes of a sumolib network that admit both pedestrians and passenger cars."""
    return {ln.getID() for e in net.getEdges(withInternal=True) for ln in e.getLanes()
            if ln.allows("pedestrian") and ln.allows("passenger")}


def walkways_net(net_path: Path, out: Path) -> bool:
    """Write to ``out`` the network with pedestrians taken off every lane that cars may use; False (nothing
    written) if no lane admits both, so the network itself serves."""
    shared = lanes_shared_with_cars(read_net(net_path))
    if not shared:
        return False
    tree = ET.parse(net_path)
    for lane in tree.getroot().iter("lane"):
        if lane.get("id") not in shared:
            continue
        allow = _tokens(lane.get("allow"))
        if allow and "all" not in allow:
            lane.set("allow", " ".join(c for c in allow if c != "pedestrian"))
        else:
            lane.attrib.pop("allow", None)
            lane.set("disallow", " ".join([*_tokens(lane.get("disallow")), "pedestrian"]))
    tree.write(out, encoding="UTF-8", xml_declaration=True)
    return True


def generate_demand(net_path: Path, demand: DemandParams, seed: int) -> tuple[str, str, DemandCounts]:
    """(vehicles.rou.xml text, persons.rou.xml text, counts) for the network at ``net_path``."""
    net_path = Path(net_path).resolve()
    with tempfile.TemporaryDirectory(prefix="cfd-demand-") as tmp:
        tmp = Path(tmp)
        vtypes = tmp / "vtypes.add.xml"
        vtypes.write_text(vtypes_xml())
        trips = []
        for k, (key, prefix, vtype, permission, min_dist) in enumerate(VEHICLE_CLASSES):
            rate = getattr(demand, key)
            if rate <= 0:
                continue
            out = tmp / f"{prefix}.trips.xml"
            _random_trips(net_path, out, vtypes, seed + 1000 * k, prefix, rate, demand.duration_s,
                          ["--edge-permission", permission, "--min-distance", f"{min_dist}",
                           "-t", f'type="{vtype}" departLane="best" departSpeed="max"'])
            trips.append(out)
        vehicles = _routes_or_empty(net_path, trips, vtypes, tmp / "vehicles.rou.xml", seed)
        persons = ""
        if demand.pedestrians_per_hour > 0:
            walk_net = tmp / "walkways.net.xml"
            walk_net = walk_net if walkways_net(net_path, walk_net) else net_path
            out = tmp / "ped.trips.xml"
            _random_trips(walk_net, out, vtypes, seed + 7000, "ped", demand.pedestrians_per_hour, demand.duration_s,
                          ["--pedestrians", "--min-distance", "60", "--max-distance", "700", "-t", 'type="ped"'])
            persons = _routes_or_empty(walk_net, [out], vtypes, tmp / "persons.rou.xml", seed)
        else:
            persons = _routes_or_empty(net_path, [], vtypes, tmp / "persons.rou.xml", seed)
    return vehicles, persons, count_demand(vehicles, persons)


def _routes_or_empty(net_path: Path, trips: list[Path], vtypes: Path, out: Path, seed: int) -> str:
    if not trips:
        return '<?xml version="1.0" encoding="UTF-8"?>\n<routes>\n</routes>\n'
    return _duarouter(net_path, trips, vtypes, out, seed)


def count_demand(vehicles_xml: str, persons_xml: str) -> DemandCounts:
    """Count the vehicles by type and the persons of generated demand files."""
    root = ET.fromstring(vehicles_xml.encode())
    by_type = Counter(v.get("type") for v in root.iter("vehicle"))
    persons = sum(1 for _ in ET.fromstring(persons_xml.encode()).iter("person"))
    return DemandCounts(dict(by_type), persons)
