"""The static map of a town: lanes, junctions, drivable area, buildings, poles, parked cars, signal heads.

Built from the town's network and its layout file (a SUMO additional file of
``<poly>`` elements typed ``building``, ``pole`` or ``parked_car``, each with a
``height`` param; parked cars also carry ``yaw``, ``length`` and ``width``).
Everything here is read-only truth shared by the criteria, the expert and the renderers.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from pipelines.world.network import CAR_CLASS, NetworkError, grade_separated_edges, read_net
from pipelines.world.state import ActorKind, Actors

SIGNAL_HEAD_HEIGHT = 3.0  # m, bottom of the lit lamp


@dataclass(frozen=True)
class LaneGeom:
    """One lane's geometry: its centre line, width and kind (road, internal, sidewalk, crossing, walking area)."""

    id: str
    edge: str
    kind: str  # road | internal | sidewalk | crossing | walkingarea
    shape: np.ndarray  # (N, 2) centre line
    width: float


@dataclass(frozen=True)
class SignalHead:
    """Where one signal head of a traffic light stands (for the renderers)."""

    tls_id: str
    link_index: int
    x: float
    y: float
    z: float
    yaw: float  # direction the lamp faces (towards approaching traffic)
    far_side: bool = False  # across the junction (seen from the stop line), not beside it


@dataclass
class StaticMap:
    """Everything of a town that does not move: lanes, junctions, buildings, poles, parked cars, signal heads."""

    town: str
    lanes: list[LaneGeom]
    junctions: dict[str, np.ndarray]  # junction id -> polygon (N, 2)
    buildings: list[np.ndarray]  # polygons (N, 2)
    building_heights: np.ndarray
    poles: np.ndarray  # (N, 4): x, y, radius, height
    parked: np.ndarray  # (N, 6): x, y, yaw, length, width, height
    signal_heads: list[SignalHead]
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax
    lane_index: dict[str, LaneGeom] = field(default_factory=dict)
    # edge -> the edges crossing it on another level (network.grade_separated_edges): a car on one is not
    # beside, behind or in the way of a car on the other
    separated_edges: dict[str, frozenset[str]] = field(default_factory=dict)

    def __post_init__(self):
        self.lane_index = {ln.id: ln for ln in self.lanes}

    @cached_property
    def drivable(self):
        """Union of car lanes (normal and internal) and junction areas, as a prepared shapely geometry."""
        import shapely
        from shapely.geometry import LineString, Polygon

        parts = [LineString(ln.shape).buffer(ln.width / 2.0, cap_style="flat") for ln in self.lanes
                 if ln.kind in ("road", "internal") and len(ln.shape) > 1]
        parts += [Polygon(p) for p in self.junctions.values() if len(p) >= 3]
        geom = shapely.union_all([p.buffer(0) for p in parts])
        shapely.prepare(geom)
        return geom

    @cached_property
    def static_obstacles(self) -> list[tuple[str, np.ndarray]]:
        """(kind, polygon) of everything a car can hit that is not an actor: buildings and poles."""
        out = [("building", b) for b in self.buildings]
        for x, y, r, _ in self.poles:
            a = np.linspace(0, 2 * np.pi, 8, endpoint=False)
            out.append(("pole", np.stack([x + r * np.cos(a), y + r * np.sin(a)], 1)))
        return out

    def parked_actors(self) -> Actors:
        """Parked cars as (static) vehicle actors, so observation, criteria and sensors see them (built once per map)."""
        return self._parked_actors

    @cached_property
    def _parked_actors(self) -> Actors:
        n = len(self.parked)
        if n == 0:
            return Actors.empty()
        p = self.parked
        return Actors(
            ids=tuple(f"parked_{i}" for i in range(n)), kind=np.full(n, int(ActorKind.VEHICLE), np.int8),
            x=p[:, 0].copy(), y=p[:, 1].copy(), yaw=p[:, 2].copy(), speed=np.zeros(n), length=p[:, 3].copy(),
            width=p[:, 4].copy(), height=p[:, 5].copy(), lane=("",) * n, parked=np.ones(n, bool),
        )


def _lane_kind(lane) -> str:
    eid = lane.getEdge().getID()
    func = lane.getEdge().getFunction()
    if func == "crossing":
        return "crossing"
    if func == "walkingarea":
        return "walkingarea"
    if lane.allows(CAR_CLASS):
        return "internal" if eid.startswith(":") else "road"
    return "sidewalk"


def _read_layout(path: Path):
    buildings, heights, poles, parked = [], [], [], []
    if not path.exists():
        raise NetworkError(f"layout file {path} does not exist")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise NetworkError(f"layout file {path} is corrupt: {e}") from e
    for poly in root.iter("poly"):
        params = {p.get("key"): p.get("value") for p in poly.iter("param")}
        shape = np.array([[float(v) for v in xy.split(",")] for xy in poly.get("shape").split()])
        kind = poly.get("type")
        h = float(params.get("height", 3.0))
        if kind == "building":
            buildings.append(shape)
            heights.append(h)
        elif kind == "pole":
            c = shape.mean(0)
            poles.append([c[0], c[1], float(params.get("radius", 0.15)), h])
        elif kind == "parked_car":
            c = shape.mean(0)
            parked.append([c[0], c[1], float(params["yaw"]), float(params["length"]), float(params["width"]), h])
    return buildings, np.array(heights), np.array(poles).reshape(-1, 4), np.array(parked).reshape(-1, 6)


NEAR_HEAD_KERB_M = 0.3  # a near head stands this far right of the carriageway's right edge
FAR_HEAD_BEYOND_M = 1.5  # a far-side head stands this far past the junction's far edge
FAR_HEAD_MAX_SHIFT_M = 6.0  # at most this far right of the approach lane's kerb to clear the carriageway


def signal_heads_of(net) -> list[SignalHead]:
    """Two heads per controlled car link, both facing the approaching traffic: one at the stop line, on the right
    kerb of the carriageway, and one on the far side of the junction, which a driver waiting at the line still sees
    (the near head is then beside or above the car, outside a 100-degree front view). A lane with another lane on
    its right has its near head at that kerb too, beside the others (``spread_signal_heads``): at its own right
    edge it stood on the lane divider, a pole in the road that the learner's map took for a pedestrian (Town05:
    39 of 137 links)."""
    heads = []
    car_lanes = _car_lane_segments(net)
    for tls in net.getTrafficLights():
        for in_lane, _out_lane, index in tls.getConnections():
            if not in_lane.allows(CAR_CLASS):
                continue
            shape = in_lane.getShape()
            (x0, y0), (x1, y1) = shape[-2], shape[-1]
            yaw = math.atan2(y1 - y0, x1 - x0)
            right = [ln for ln in in_lane.getEdge().getLanes()[: in_lane.getIndex()] if not _is_sidewalk(ln)]
            off = in_lane.getWidth() / 2.0 + sum(ln.getWidth() for ln in right) + NEAR_HEAD_KERB_M
            heads.append(SignalHead(tls.getID(), int(index), x1 + off * math.sin(yaw), y1 - off * math.cos(yaw),
                                    SIGNAL_HEAD_HEIGHT, yaw + math.pi))
            far = far_side_spot(car_lanes, in_lane, (x1, y1), yaw)
            if far is not None:
                heads.append(SignalHead(tls.getID(), int(index), far[0], far[1], SIGNAL_HEAD_HEIGHT, yaw + math.pi, True))
    return heads


def _is_sidewalk(lane) -> bool:
    """A lane only pedestrians may use (a sidewalk; a bicycle lane is part of the carriageway)."""
    return lane.allows("pedestrian") and not lane.allows(CAR_CLASS) and not lane.allows("bicycle")


def far_side_spot(car_lanes: np.ndarray, in_lane, stop_xy, yaw: float) -> tuple[float, float] | None:
    """Where the far-side head of an approach stands: straight ahead past the junction, right of the approach
    road's kerb line, off every car lane; where car lanes fill that side within ``FAR_HEAD_MAX_SHIFT_M`` (the far
    kerb of a T-junction, a skewed exit: 60 of the recipe towns' links had no head a driver at the line could see),
    left of the approach lane's line as far; None where neither side has such a spot."""
    node = in_lane.getEdge().getToNode()
    ux, uy = math.cos(yaw), math.sin(yaw)
    depth = _ray_exit(node.getShape(), stop_xy, (ux, uy))
    if depth is None:
        return None
    lanes = in_lane.getEdge().getLanes()
    kerb = in_lane.getWidth() / 2.0 + sum(ln.getWidth() for ln in lanes[: in_lane.getIndex()])
    ax, ay = stop_xy[0] + ux * (depth + FAR_HEAD_BEYOND_M), stop_xy[1] + uy * (depth + FAR_HEAD_BEYOND_M)
    for side, start in ((1.0, kerb), (-1.0, in_lane.getWidth() / 2.0)):  # right of the travel direction, then left
        shift = start + 0.5
        while shift <= start + FAR_HEAD_MAX_SHIFT_M:
            x, y = ax + side * shift * uy, ay - side * shift * ux
            if not _on_car_lane(car_lanes, x, y):
                return x, y
            shift += 0.5
    return None


def _ray_exit(polygon, origin, direction) -> float | None:
    """The farthest distance along the ray at which it crosses the polygon's boundary (None: it never does)."""
    ox, oy = origin
    dx, dy = direction
    best = None
    pts = list(polygon)
    for (px, py), (qx, qy) in zip(pts, pts[1:] + pts[:1]):
        ex, ey = qx - px, qy - py
        den = dx * ey - dy * ex
        if abs(den) < 1e-12:
            continue
        t = ((px - ox) * ey - (py - oy) * ex) / den
        u = ((px - ox) * dy - (py - oy) * dx) / den
        if t > 0 and 0.0 <= u <= 1.0 and (best is None or t > best):
            best = t
    return best


def _car_lane_segments(net) -> np.ndarray:
    """(S, 5) x0, y0, x1, y1, half width of every segment of every lane cars may drive (junctions included)."""
    rows = []
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            if lane.allows(CAR_CLASS):
                pts = lane.getShape()
                rows += [(a[0], a[1], b[0], b[1], lane.getWidth() / 2.0) for a, b in zip(pts, pts[1:])]
    return np.array(rows, np.float64).reshape(-1, 5)


def _on_car_lane(segments: np.ndarray, x: float, y: float, margin: float = 0.4) -> bool:
    p0, p1 = segments[:, 0:2], segments[:, 2:4]
    d = p1 - p0
    t = np.clip(((x - p0[:, 0]) * d[:, 0] + (y - p0[:, 1]) * d[:, 1]) / np.maximum((d * d).sum(1), 1e-12), 0.0, 1.0)
    dist = np.hypot(p0[:, 0] + t * d[:, 0] - x, p0[:, 1] + t * d[:, 1] - y)
    return bool(np.any(dist < segments[:, 4] + margin))


def load_static_map(town: str, net_path: Path, layout_path: Path, net=None) -> StaticMap:
    """Read a town's static map from its network and layout files."""
    net = net or read_net(net_path)
    lanes = []
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            lanes.append(LaneGeom(lane.getID(), edge.getID(), _lane_kind(lane), np.array(lane.getShape(), dtype=np.float64), lane.getWidth()))
    junctions = {n.getID(): np.array(n.getShape(), dtype=np.float64) for n in net.getNodes() if len(n.getShape()) >= 3}
    buildings, heights, poles, parked = _read_layout(Path(layout_path))
    (xmin, ymin), (xmax, ymax) = net.getBBoxXY()
    return StaticMap(town, lanes, junctions, buildings, heights, poles, parked, signal_heads_of(net), (xmin, ymin, xmax, ymax),
                     separated_edges=grade_separated_edges(net))
