"""Routes: the stored record (a sequence of edges) and the derived driving plan.

Route file format (``routes.json`` of a town, one file per town)::

    {"town": "Town01", "format": "cfd-routes/1",
     "routes": [{"id": "Town01_long_000", "town": "Town01", "kind": "long",
                 "edges": ["e1", "e2", ...], "length_m": 1734.2,
                 "start": [x, y], "goal": [x, y]}, ...]}

``kind`` is ``long`` (>= 1.5 km), ``short`` (300-600 m) or ``tiny`` (< 150 m), like
the leaderboard's route sets. The :class:`RoutePlan` is the geometry the ego drives:
the centre line through the chosen lanes and junction-internal lanes, with the stop
lines (signals, stop signs, yields) found on it.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from pipelines.files import atomic_path
from pipelines.world.state import ControlKind, wrap_angle

ROUTE_FORMAT = "cfd-routes/1"
ROUTE_KINDS = ("long", "short", "tiny")


class RouteError(ValueError):
    """A route that does not fit its network."""


@dataclass(frozen=True)
class Route:
    """One route: its town, kind, edges and length (the format of ``routes.json``)."""

    id: str
    town: str
    kind: str
    edges: tuple[str, ...]
    length_m: float
    start: tuple[float, float]
    goal: tuple[float, float]

    def to_json(self) -> dict:
        d = asdict(self)
        d["edges"] = list(self.edges)
        d["start"] = list(self.start)
        d["goal"] = list(self.goal)
        return d

    @classmethod
    def from_json(cls, d: dict) -> Route:
        return cls(d["id"], d["town"], d["kind"], tuple(d["edges"]), float(d["length_m"]),
                   tuple(d["start"]), tuple(d["goal"]))


def write_routes(path: Path, town: str, routes: list[Route]) -> None:
    """Write a town's routes as ``routes.json`` atomically."""
    doc = {"town": town, "format": ROUTE_FORMAT, "routes": [r.to_json() for r in routes]}
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(doc, indent=1))


def read_routes(path: Path) -> list[Route]:
    """Read and check a ``routes.json``."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"route file {path} does not exist")
    try:
        doc = json.loads(path.read_text())
        if doc.get("format") != ROUTE_FORMAT:
            raise ValueError(f"format is {doc.get('format')!r}, expected {ROUTE_FORMAT!r}")
        return [Route.from_json(r) for r in doc["routes"]]
    except (ValueError, KeyError, TypeError) as e:
        raise RouteError(f"route file {path} is corrupt: {e}") from e


@dataclass(frozen=True)
class PlannedControl:
    """A stop line on the route (static part of :class:`~pipelines.world.state.TrafficControl`)."""

    kind: ControlKind
    s: float
    x: float
    y: float
    yaw: float
    junction: str
    tls_id: str
    link_index: int
    lane_width: float


@dataclass(frozen=True)
class LaneSpan:
    """A stretch of the route polyline driven on one SUMO lane."""

    s0: float
    s1: float
    lane: str  # SUMO lane id (internal junction lanes start with ':')
    edge: str
    lane_index: int
    width: float
    speed_limit: float
    junction: str = ""  # junction id when the lane is inside a junction


@dataclass(frozen=True)
class LaneChange:
    """Where the route polyline blends from the lane it arrives on to the lane it needs next.

    Between ``s0`` and ``s1`` the centre line moves ``offset`` metres to the ``side``
    (+1 left, -1 right); before ``s0`` the ``to_lane`` runs beside the route at that
    offset, after ``s1`` the route is on it.
    """

    s0: float
    s1: float
    from_lane: str
    to_lane: str
    side: int
    offset: float
    to_width: float


@dataclass(frozen=True)
class FeederLane:
    """A lane whose traffic reaches a :class:`Merge`: its centre line and how far its end lies before the merge point.

    ``to_merge`` runs along the lanes that follow it (the junction's internal lanes, for a lane
    further back the lanes between): a vehicle at position ``p`` along ``shape`` is
    ``to_merge + (length of shape - p)`` from the merge point.
    """

    lane: str  # SUMO lane id (a junction's internal lane, or a lane before the junction)
    shape: np.ndarray  # (N, 2) centre line
    to_merge: float  # m


@dataclass(frozen=True)
class Merge:
    """Where the traffic of other lanes joins a lane the route drives on or changes into: that lane's start.

    ``s`` is the route position of the joined ``lane``'s start (the merge point): from there on a
    vehicle of a :class:`FeederLane` is in that lane. ``lane_change`` says that the route changes
    into the joined lane (it is a :class:`LaneChange`'s ``to_lane``; SUMO's traffic there does not see
    the ego until its centre is across) rather than arriving on it through the junction
    ``junction``, whose entry (the route's stop line there) is at ``entry_s``. ``feeders`` go back
    ``network.MERGE_FEEDER_LOOKBACK_M`` along every lane that leads into the joined lane, except the
    route's own; for a merge the route arrives through, only the approaches within
    ``network.MERGE_APPROACH_DEG`` of the route's own whose links do not yield to the route's.
    """

    s: float
    lane: str
    junction: str
    entry_s: float
    lane_change: bool
    feeders: tuple[FeederLane, ...]


@dataclass
class RoutePlan:
    """A route as a polyline with arc lengths, its lane spans, planned controls, lane changes and merges."""

    route: Route
    points: np.ndarray  # (N, 2) polyline, ~1 m spacing
    s: np.ndarray  # (N,) cumulative distance
    spans: list[LaneSpan]
    controls: list[PlannedControl] = field(default_factory=list)
    lane_changes: list[LaneChange] = field(default_factory=list)
    merges: tuple[Merge, ...] = ()  # () on plans pickled before merges were planned

    def lateral_target_weight(self, s: float, change: LaneChange) -> float:
        """Share of ``change`` done at arc length ``s`` (0 before its start, 1 after its end)."""
        return float(min(max((s - change.s0) / max(change.s1 - change.s0, 1e-6), 0.0), 1.0))

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def heading(self) -> np.ndarray:
        d = np.diff(self.points, axis=0)
        h = np.arctan2(d[:, 1], d[:, 0])
        return np.concatenate([h, h[-1:]])

    def point_at(self, s: float) -> tuple[float, float, float]:
        """(x, y, heading) at arc length ``s`` (clamped to the route)."""
        s = min(max(s, 0.0), self.length)
        i = int(np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, len(self.s) - 2))
        seg = self.s[i + 1] - self.s[i]
        t = 0.0 if seg <= 0 else (s - self.s[i]) / seg
        p = self.points[i] + t * (self.points[i + 1] - self.points[i])
        d = self.points[i + 1] - self.points[i]
        return float(p[0]), float(p[1]), math.atan2(d[1], d[0])

    def points_at(self, s_values: np.ndarray) -> np.ndarray:
        s_values = np.clip(np.asarray(s_values, dtype=np.float64), 0.0, self.length)
        return np.stack([np.interp(s_values, self.s, self.points[:, 0]),
                         np.interp(s_values, self.s, self.points[:, 1])], axis=1)

    def span_at(self, s: float) -> LaneSpan:
        for sp in self.spans:
            if s < sp.s1:
                return sp
        return self.spans[-1]

    def project(self, x: float, y: float, s_hint: float | None = None, window: float = 30.0) -> tuple[float, float]:
        """Arc length and signed lateral offset (left positive) of the nearest point on the route.

        With ``s_hint`` only the part of the polyline within ``window`` metres of the
        hint is searched, so a route that passes the same place twice is tracked
        without jumping.
        """
        if s_hint is None:
            lo, hi = 0, len(self.s) - 1
        else:
            # a hint beyond either end still searches the end segment (the route goes on straight there)
            lo = min(max(int(np.searchsorted(self.s, s_hint - window)) - 1, 0), len(self.s) - 2)
            hi = max(min(int(np.searchsorted(self.s, s_hint + window)) + 1, len(self.s) - 1), lo + 1)
        a = self.points[lo:hi]
        b = self.points[lo + 1:hi + 1]
        ab = b - a
        l2 = np.maximum((ab ** 2).sum(1), 1e-12)
        p = np.array([x, y])
        t = np.clip(((p - a) * ab).sum(1) / l2, 0.0, 1.0)
        # past either end the route goes on straight: s runs below 0 / above the length, the offset stays lateral
        if hi == len(self.s) - 1:
            t[-1] = max(float(((p - a[-1]) * ab[-1]).sum() / l2[-1]), 0.0)
        if lo == 0:
            t[0] = min(float(((p - a[0]) * ab[0]).sum() / l2[0]), 1.0)
        proj = a + t[:, None] * ab
        d2 = ((proj - p) ** 2).sum(1)
        k = int(np.argmin(d2))
        s = float(self.s[lo + k] + t[k] * math.sqrt(l2[k]))
        cross = ab[k, 0] * (p[1] - a[k, 1]) - ab[k, 1] * (p[0] - a[k, 0])
        lat = math.sqrt(d2[k]) * (1.0 if cross >= 0 else -1.0)
        return s, lat

    def curvature_ahead(self, s: float, horizon: float) -> float:
        """Total absolute heading change (rad) over the next ``horizon`` metres."""
        ss = np.linspace(s, min(s + horizon, self.length), 12)
        pts = self.points_at(ss)
        d = np.diff(pts, axis=0)
        keep = (np.abs(d).sum(1) > 1e-6)
        if keep.sum() < 2:
            return 0.0
        h = np.arctan2(d[keep, 1], d[keep, 0])
        return float(np.abs(wrap_angle(np.diff(h))).sum())
