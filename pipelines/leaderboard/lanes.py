"""The lane nearest to a point, as CARLA's ``map.get_waypoint(project_to_road=True)`` finds it, and a
route as CARLA's list of waypoints.

:class:`LaneLocator` hashes the town's car lanes (normal and junction-internal) into a
grid once; the outside-route-lanes criterion (:mod:`pipelines.leaderboard.criteria`)
asks it every step for the lane under the ego. One locator can serve every route of a
town (``run_route(locator=...)``). :class:`RouteWaypoints` is the route plan as the
1 m waypoints that CARLA's route criteria walk along.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipelines.world.route import RoutePlan
from pipelines.world.static_map import StaticMap


@dataclass(frozen=True)
class LaneHit:
    """The lane nearest to a point: its ids, whether it is inside a junction, distance and heading."""

    lane: str
    edge: str
    in_junction: bool
    distance: float  # from the query point to the lane centre line
    heading: float  # lane direction at the nearest point
    width: float


class LaneLocator:
    """Nearest car lane (normal or junction-internal) to a point: CARLA's ``map.get_waypoint(project_to_road)``.

    Lane centre lines are cut into segments of at most ``max_segment`` metres and
    hashed by midpoint into square cells; a query scans the 3x3 cells around the
    point, so every lane within ``cell`` metres is found (farther ones are not
    needed: the off-road allowance is a few metres).
    """

    def __init__(self, static_map: StaticMap, cell: float = 8.0, max_segment: float = 2.0):
        a_list, b_list, lane_of = [], [], []
        self.lanes = [ln for ln in static_map.lanes if ln.kind in ("road", "internal") and len(ln.shape) > 1]
        for li, ln in enumerate(self.lanes):
            pts = np.asarray(ln.shape, dtype=np.float64)
            for p, q in zip(pts[:-1], pts[1:]):
                n = max(int(math.ceil(math.hypot(*(q - p)) / max_segment)), 1)
                t = np.linspace(0.0, 1.0, n + 1)[:, None]
                seg = p + t * (q - p)
                a_list.append(seg[:-1])
                b_list.append(seg[1:])
                lane_of.append(np.full(n, li))
        self.cell = float(cell)
        if a_list:
            self.a = np.concatenate(a_list)
            self.b = np.concatenate(b_list)
            self.lane_of = np.concatenate(lane_of)
        else:
            self.a = self.b = np.zeros((0, 2))
            self.lane_of = np.zeros(0, dtype=np.int64)
        keys = np.floor(0.5 * (self.a + self.b) / self.cell).astype(np.int64)
        order = np.lexsort((keys[:, 1], keys[:, 0]))
        self._grid: dict[tuple[int, int], np.ndarray] = {}
        if len(order):
            k = keys[order]
            brk = np.flatnonzero(np.any(np.diff(k, axis=0) != 0, axis=1)) + 1
            for chunk in np.split(order, brk):
                self._grid[(int(keys[chunk[0], 0]), int(keys[chunk[0], 1]))] = chunk

    def nearest(self, x: float, y: float) -> LaneHit | None:
        ix, iy = int(math.floor(x / self.cell)), int(math.floor(y / self.cell))
        parts = [self._grid[k] for k in ((ix + dx, iy + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)) if k in self._grid]
        if not parts:
            return None
        idx = np.concatenate(parts)
        a, b = self.a[idx], self.b[idx]
        ab = b - a
        p = np.array([x, y])
        t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0.0, 1.0)
        d2 = ((a + t[:, None] * ab - p) ** 2).sum(1)
        k = int(np.argmin(d2))
        ln = self.lanes[int(self.lane_of[idx[k]])]
        return LaneHit(ln.id, ln.edge, ln.kind == "internal", math.sqrt(d2[k]), math.atan2(ab[k, 1], ab[k, 0]), ln.width)


class RouteWaypoints:
    """The route as CARLA's 1 m waypoints: positions, forward vectors and accumulated metres."""

    def __init__(self, plan: RoutePlan):
        self.points = np.asarray(plan.points, dtype=np.float64)
        h = plan.heading()
        self.dir = np.stack([np.cos(h), np.sin(h)], axis=1)
        self.accum = np.asarray(plan.s, dtype=np.float64)
        self.n = len(self.points)

    def passed(self, i: int, x: float, y: float) -> bool:
        """Whether (x, y) is beyond waypoint ``i`` along the route's direction there (CARLA's dot-product test)."""
        return (x - self.points[i, 0]) * self.dir[i, 0] + (y - self.points[i, 1]) * self.dir[i, 1] > 0
