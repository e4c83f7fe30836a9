"""Static layout of a town: building footprints, poles and parked cars, as SUMO ``<poly>``.

Everything is placed from the road network by a seeded draw, street by street:

* **buildings** face the street: rectangles whose front is ``building_setback_m`` behind
  the outer edge of each sidewalk, rejected when they touch any lane (road, internal,
  sidewalk, crossing, walking area) or junction grown by the setback, or another building;
* **parked cars** stand in rows beside the rightmost car lane of some roads (over the
  sidewalk's kerb side, never in the car lane: SUMO traffic does not see them), not within
  ``parked_junction_clearance_m`` of a junction, with gaps between them so that the
  paper's occluded-pedestrian case (someone stepping out between parked cars) can arise;
* **poles** stand on the kerb side of sidewalks at ``poles_per_km``, not near the sidewalk
  ends (where the crossings are) and not inside a parked car.

The file format is what :func:`pipelines.world.static_map._read_layout` reads: ``type`` is
``building``, ``pole`` or ``parked_car``; every poly has a ``height`` param, poles a
``radius``, parked cars ``yaw``, ``length`` and ``width``. Polygon vertices are not
repeated, so their mean is the centre of a pole or a parked car.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipelines.files import atomic_path
from pipelines.world.network import car_lanes, is_car_edge
from pipelines.world.params import LayoutParams

PARKED_CAR_SIZES = ((4.0, 1.75), (4.4, 1.8), (4.7, 1.85), (4.9, 1.9))  # length, width (m)
PARKED_KERB_MARGIN = 0.15  # m between the car lane's edge and a parked car's side
_ROUND = 2  # decimals written to the file; placement checks use the rounded shapes


@dataclass(frozen=True)
class Layout:
    """A town's static layout: buildings, poles and parked cars."""

    buildings: list[np.ndarray]  # polygons (N, 2)
    building_heights: list[float]
    poles: np.ndarray  # (N, 4): x, y, radius, height
    parked: np.ndarray  # (N, 6): x, y, yaw, length, width, height

    def counts(self) -> dict[str, int]:
        return {"buildings": len(self.buildings), "poles": int(len(self.poles)), "parked_cars": int(len(self.parked))}


def _frame_at(shape: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """Point and unit tangent at arc length ``s`` along a polyline."""
    seg = np.diff(shape, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1))
    t = seg[i] / max(seg_len[i], 1e-9)
    return shape[i] + t * (s - cum[i]), t


def _right(t: np.ndarray) -> np.ndarray:
    return np.array([t[1], -t[0]])


def _box(centre: np.ndarray, yaw: float, length: float, width: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    f, l = np.array([c, s]) * length / 2, np.array([-s, c]) * width / 2
    return np.round(np.stack([centre + f + l, centre - f + l, centre - f - l, centre + f - l]), _ROUND)


def _lane_area(lane):
    from shapely.geometry import LineString, Polygon

    shape = lane.getShape()
    if lane.getEdge().getFunction() == "walkingarea" and len(shape) >= 3:
        return Polygon(shape).buffer(0)
    if len(shape) < 2:
        return None
    return LineString(shape).buffer(lane.getWidth() / 2.0, cap_style="flat")


def network_areas(net):
    """(everything: every lane and junction area, car: car lanes + junctions) as shapely geometries."""
    import shapely
    from shapely.geometry import Polygon

    every, car = [], []
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            a = _lane_area(lane)
            if a is None or a.is_empty:
                continue
            every.append(a)
            if lane.allows("passenger") and edge.getFunction() in ("", "internal"):
                car.append(a)
    junctions = [Polygon(n.getShape()).buffer(0) for n in net.getNodes() if len(n.getShape()) >= 3]
    every += junctions
    car += junctions
    return shapely.union_all(every), shapely.union_all(car)


def _kerb_edges(net) -> list:
    """Car edges with their sidewalk (lane 0 when it is pedestrian-only), sorted by id for determinism."""
    out = []
    for e in sorted((e for e in net.getEdges() if is_car_edge(e)), key=lambda e: e.getID()):
        side = e.getLanes()[0]
        out.append((e, side if (side.allows("pedestrian") and not side.allows("passenger")) else None))
    return out


def _place_buildings(net, rng: random.Random, p: LayoutParams, everything) -> tuple[list[np.ndarray], list[float]]:
    import shapely
    from shapely.geometry import Polygon

    keepout = everything.buffer(p.building_setback_m - 0.05)
    shapely.prepare(keepout)
    accepted: list = []  # shapely polygons
    polys, heights = [], []
    for edge, side in _kerb_edges(net):
        lane = side or car_lanes(edge)[0]
        shape = np.array(lane.getShape(), dtype=np.float64)
        length = float(np.hypot(*np.diff(shape, axis=0).T).sum())
        offset = lane.getWidth() / 2.0 + p.building_setback_m
        s = rng.uniform(*p.building_gap_m)
        while True:
            w = rng.uniform(*p.building_frontage_m)
            d = rng.uniform(*p.building_depth_m)
            h = round(rng.uniform(*p.building_height_m), 1)
            if s + w > length:
                break
            a, t = _frame_at(shape, s)
            b, _ = _frame_at(shape, s + w)
            n = _right(t)
            corners = np.round(np.stack([a + n * offset, b + n * offset, b + n * (offset + d), a + n * (offset + d)]), _ROUND)
            poly = Polygon(corners)
            gap = p.building_gap_m[0]
            if not keepout.intersects(poly) and not any(o.distance(poly) < gap for o in accepted if o.bounds[0] - gap < poly.bounds[2]
                                                        and o.bounds[2] + gap > poly.bounds[0] and o.bounds[1] - gap < poly.bounds[3]
                                                        and o.bounds[3] + gap > poly.bounds[1]):
                accepted.append(poly)
                polys.append(corners)
                heights.append(h)
            s += w + rng.uniform(*p.building_gap_m)
    return polys, heights


def _place_parked(net, rng: random.Random, p: LayoutParams, per_km: float, car_area) -> np.ndarray:
    """Rows of parked cars beside the rightmost car lane until ``per_km`` per km of kerb is reached."""
    from shapely.geometry import Polygon

    edges = [e for e, _ in _kerb_edges(net)]
    kerb_km = sum(car_lanes(e)[0].getLength() for e in edges) / 1000.0
    target = int(round(per_km * kerb_km))
    order = list(edges)
    rng.shuffle(order)
    cars: list[list[float]] = []
    for edge in order:
        if len(cars) >= target:
            break
        lane = car_lanes(edge)[0]
        shape = np.array(lane.getShape(), dtype=np.float64)
        length = float(np.hypot(*np.diff(shape, axis=0).T).sum())
        lo, hi = p.parked_junction_clearance_m, length - p.parked_junction_clearance_m
        if hi - lo < 2 * PARKED_CAR_SIZES[-1][0]:
            continue
        s = rng.uniform(lo, lo + 0.3 * (hi - lo))
        n_row = rng.randint(*p.parked_row_cars)
        for _ in range(n_row):
            if len(cars) >= target:
                break
            car_len, car_w = PARKED_CAR_SIZES[rng.randrange(len(PARKED_CAR_SIZES))]
            if s + car_len > hi:
                break
            centre_s = s + car_len / 2
            c, t = _frame_at(shape, centre_s)
            centre = c + _right(t) * (lane.getWidth() / 2 + PARKED_KERB_MARGIN + car_w / 2)
            centre = np.round(centre, _ROUND)
            yaw = round(math.atan2(t[1], t[0]), 6)
            box = _box(centre, yaw, car_len, car_w)
            if car_area.intersection(Polygon(box)).area <= 1e-6 and _straight(shape, centre_s, car_len):
                cars.append([float(centre[0]), float(centre[1]), yaw, car_len, car_w, round(rng.uniform(1.45, 1.65), 2)])
            s += car_len + rng.uniform(*p.parked_gap_m)
    return np.array(cars, dtype=np.float64).reshape(-1, 6)


PARKED_MAX_BEND_DEG = 10.0  # the lane may turn at most this much over a parked car's length and as much either side


def _straight(shape: np.ndarray, s: float, length: float) -> bool:
    """Whether the lane runs straight beside a parked car centred at ``s``: a car beside a bend stands in the path
    a car takes round it (an OSM track of A10KW turns 80 degrees in one vertex; the expert stopped for the car there).
    The recipe towns' lanes are straight between junctions, so no car of theirs is affected."""
    _, t0 = _frame_at(shape, max(s - length, 0.0))
    _, t1 = _frame_at(shape, s + length)
    return float(np.dot(t0, t1)) >= math.cos(math.radians(PARKED_MAX_BEND_DEG))


def _place_poles(net, rng: random.Random, p: LayoutParams, per_km: float, car_area, parked: np.ndarray) -> np.ndarray:
    from shapely.geometry import Point, Polygon

    if per_km <= 0:
        return np.zeros((0, 4))
    spacing = 1000.0 / per_km
    parked_polys = [Polygon(_box(r[:2], r[2], r[3], r[4])).buffer(0.2) for r in parked]
    poles = []
    for edge, side in _kerb_edges(net):
        if side is None:
            continue
        shape = np.array(side.getShape(), dtype=np.float64)
        length = float(np.hypot(*np.diff(shape, axis=0).T).sum())
        lo, hi = p.pole_end_clearance_m, length - p.pole_end_clearance_m
        s = lo + rng.uniform(0, spacing)
        while s < hi:
            c, t = _frame_at(shape, s)
            # kerb side of the sidewalk: towards the road (left of the sidewalk's direction)
            centre = np.round(c - _right(t) * (side.getWidth() / 2 - p.pole_radius_m - 0.15), _ROUND)
            disc = Point(centre).buffer(p.pole_radius_m)
            if not car_area.intersects(disc) and not any(pp.intersects(disc) for pp in parked_polys):
                poles.append([float(centre[0]), float(centre[1]), p.pole_radius_m, p.pole_height_m])
            s += spacing * rng.uniform(0.8, 1.2)
    return np.array(poles, dtype=np.float64).reshape(-1, 4)


def generate_layout(net, seed: int, poles_per_km: float, parked_cars_per_km: float, buildings: bool = True,
                    params: LayoutParams = LayoutParams()) -> Layout:
    """Seeded static layout of a network (same net, seed and params -> same layout)."""
    import shapely

    everything, car_area = network_areas(net)
    shapely.prepare(car_area)
    rng = random.Random(seed)
    # each kind gets its own stream so that e.g. turning buildings off leaves poles and cars alone
    b_rng, c_rng, p_rng = (random.Random(rng.getrandbits(64)) for _ in range(3))
    polys, heights = _place_buildings(net, b_rng, params, everything) if buildings else ([], [])
    parked = _place_parked(net, c_rng, params, parked_cars_per_km, car_area)
    poles = _place_poles(net, p_rng, params, poles_per_km, car_area, parked)
    return Layout(polys, heights, poles, parked)


def _shape_attr(points: np.ndarray) -> str:
    return " ".join(f"{x:.2f},{y:.2f}" for x, y in points)


def layout_xml(layout: Layout) -> str:
    """The layout as a SUMO additional file (loadable by sumo ``-a`` and by ``load_static_map``)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<additional>"]
    for i, (poly, h) in enumerate(zip(layout.buildings, layout.building_heights)):
        lines.append(f'    <poly id="building_{i}" type="building" color="160,150,140" fill="1" layer="-1" '
                     f'shape="{_shape_attr(poly)}">')
        lines.append(f'        <param key="height" value="{h:.1f}"/>')
        lines.append("    </poly>")
    a = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    for i, (x, y, r, h) in enumerate(layout.poles):
        ring = np.stack([x + r * np.cos(a), y + r * np.sin(a)], 1)
        lines.append(f'    <poly id="pole_{i}" type="pole" color="60,60,60" fill="1" layer="1" shape="{_shape_attr(ring)}">')
        lines.append(f'        <param key="height" value="{h:.2f}"/>')
        lines.append(f'        <param key="radius" value="{r:.3f}"/>')
        lines.append("    </poly>")
    for i, (x, y, yaw, ln, w, h) in enumerate(layout.parked):
        box = _box(np.array([x, y]), yaw, ln, w)
        lines.append(f'    <poly id="parked_{i}" type="parked_car" color="70,90,200" fill="1" layer="1" shape="{_shape_attr(box)}">')
        lines.append(f'        <param key="height" value="{h:.2f}"/>')
        lines.append(f'        <param key="yaw" value="{yaw:.6f}"/>')
        lines.append(f'        <param key="length" value="{ln:.2f}"/>')
        lines.append(f'        <param key="width" value="{w:.2f}"/>')
        lines.append("    </poly>")
    lines.append("</additional>")
    return "\n".join(lines) + "\n"


def write_layout(path: Path, layout: Layout) -> Path:
    """Write a layout as SUMO polygons (an additional file) atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(layout_xml(layout))
    return path
