"""Planar geometry of the world: oriented boxes, overlap tests, drivable area, stop lines.

Pure numpy (shapely only for the drivable-area check, whose geometry StaticMap
already builds). Conventions are those of :mod:`pipelines.world.state`: world
metres, yaw in radians CCW from +x, boxes centred on the actor's position.

Every "one against many" test takes column arrays for the many and returns a
boolean array, after a coarse bounding-circle prefilter so that exact tests run
only on the few candidates near the query box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipelines.world.state import EgoState

# corners in box units, counter-clockwise from front-left: (+x forward, +y left)
_UNIT_CORNERS = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]])


@dataclass(frozen=True)
class Box:
    """An oriented rectangle: centre, heading, length along the heading, width across it."""

    x: float
    y: float
    yaw: float
    length: float
    width: float

    @property
    def radius(self) -> float:
        """Radius of the circumscribed circle (for prefilters)."""
        return 0.5 * math.hypot(self.length, self.width)

    def corners(self) -> np.ndarray:
        return box_corners(self.x, self.y, self.yaw, self.length, self.width)

    def grown(self, margin: float) -> Box:
        """The box enlarged by ``margin`` on every side."""
        return Box(self.x, self.y, self.yaw, self.length + 2.0 * margin, self.width + 2.0 * margin)

    def overlaps(self, other: Box) -> bool:
        """Whether the two boxes overlap (touching counts)."""
        return bool(boxes_overlap(self, other.x, other.y, other.yaw, other.length, other.width)[0])

    @classmethod
    def of(cls, obj) -> Box:
        """Box of anything with x, y, yaw, length, width attributes (EgoState, a parked car row...)."""
        return cls(float(obj.x), float(obj.y), float(obj.yaw), float(obj.length), float(obj.width))


def box_corners(x, y, yaw, length, width) -> np.ndarray:
    """Corners of one or many oriented boxes: shape (..., 4, 2), counter-clockwise from front-left."""
    x, y, yaw, length, width = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x, y, yaw, length, width)))
    c, s = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
    lx = _UNIT_CORNERS[:, 0] * length[..., None]
    ly = _UNIT_CORNERS[:, 1] * width[..., None]
    return np.stack([x[..., None] + c * lx - s * ly, y[..., None] + s * lx + c * ly], axis=-1)


def _near(box: Box, x, y, radius) -> np.ndarray:
    """Coarse prefilter: circumscribed circles that touch."""
    reach = box.radius + np.asarray(radius, dtype=np.float64)
    return (np.asarray(x) - box.x) ** 2 + (np.asarray(y) - box.y) ** 2 <= reach ** 2


def boxes_overlap(box: Box, x, y, yaw, length, width) -> np.ndarray:
    """Does ``box`` overlap each of the boxes given by column arrays? Separating-axis test, touching counts."""
    x, y, yaw, length, width = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (x, y, yaw, length, width))
    out = np.zeros(x.shape, dtype=bool)
    cand = np.flatnonzero(_near(box, x, y, 0.5 * np.hypot(length, width)))
    if cand.size:
        out[cand] = box_pairs_overlap(box.x, box.y, box.yaw, box.length, box.width,
                                      x[cand], y[cand], yaw[cand], length[cand], width[cand])
    return out


def box_pairs_overlap(ax, ay, ayaw, al, aw, bx, by, byaw, bl, bw) -> np.ndarray:
    """Elementwise (broadcast) overlap of boxes a and b: separating-axis test, touching counts.

    Two rectangles are disjoint iff one of the four edge normals separates them; the test
    works in a's frame, where a's own half extents are the projections on its axes.
    """
    ax, ay, ayaw, al, aw, bx, by, byaw, bl, bw = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (ax, ay, ayaw, al, aw, bx, by, byaw, bl, bw)))
    c0, s0 = np.cos(ayaw), np.sin(ayaw)
    dx, dy = bx - ax, by - ay
    # centre offset and b's axes, in a's frame
    tx, ty = c0 * dx + s0 * dy, -s0 * dx + c0 * dy
    rel = byaw - ayaw
    cr, sr = np.cos(rel), np.sin(rel)
    hl, hw = 0.5 * bl, 0.5 * bw
    a_l, a_w = 0.5 * al, 0.5 * aw
    eps = 1e-9
    sep = np.abs(tx) > a_l + np.abs(cr) * hl + np.abs(sr) * hw + eps  # a's x axis
    sep |= np.abs(ty) > a_w + np.abs(sr) * hl + np.abs(cr) * hw + eps  # a's y axis
    # b's axes: u = (cr, sr), v = (-sr, cr)
    sep |= np.abs(cr * tx + sr * ty) > hl + np.abs(cr) * a_l + np.abs(sr) * a_w + eps
    sep |= np.abs(-sr * tx + cr * ty) > hw + np.abs(sr) * a_l + np.abs(cr) * a_w + eps
    return ~sep


def box_circles_overlap(box: Box, cx, cy, r) -> np.ndarray:
    """Does ``box`` overlap each circle (poles)? Exact: distance from the centre to the rectangle <= r."""
    cx, cy, r = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (cx, cy, r))
    c0, s0 = math.cos(box.yaw), math.sin(box.yaw)
    dx, dy = cx - box.x, cy - box.y
    lx, ly = c0 * dx + s0 * dy, -s0 * dx + c0 * dy
    ex = np.maximum(np.abs(lx) - 0.5 * box.length, 0.0)
    ey = np.maximum(np.abs(ly) - 0.5 * box.width, 0.0)
    return ex * ex + ey * ey <= r * r + 1e-12


def segments_intersect(p1, p2, q1, q2) -> np.ndarray:
    """Do segments p1-p2 and q1-q2 intersect (touching counts)? Broadcasts over leading axes of (..., 2) arrays."""
    p1, p2, q1, q2 = (np.asarray(v, dtype=np.float64) for v in (p1, p2, q1, q2))

    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    def on_seg(a, b, c):  # c collinear with a-b: is it within the segment's bounding box?
        return ((np.minimum(a[..., 0], b[..., 0]) - 1e-12 <= c[..., 0]) & (c[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + 1e-12)
                & (np.minimum(a[..., 1], b[..., 1]) - 1e-12 <= c[..., 1]) & (c[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + 1e-12))

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    proper = (((d1 > 0) & (d2 < 0)) | ((d1 < 0) & (d2 > 0))) & (((d3 > 0) & (d4 < 0)) | ((d3 < 0) & (d4 > 0)))
    tol = 1e-12
    touch = ((np.abs(d1) <= tol) & on_seg(q1, q2, p1)) | ((np.abs(d2) <= tol) & on_seg(q1, q2, p2)) \
        | ((np.abs(d3) <= tol) & on_seg(p1, p2, q1)) | ((np.abs(d4) <= tol) & on_seg(p1, p2, q2))
    return proper | touch


def points_in_polygon(points, polygon) -> np.ndarray:
    """Even-odd rule for (K, 2) points against one polygon (M, 2) (closed implicitly, any shape)."""
    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    poly = np.asarray(polygon, dtype=np.float64)
    a, b = poly, np.roll(poly, -1, axis=0)
    px, py = pts[:, 0:1], pts[:, 1:2]
    straddle = (a[:, 1] > py) != (b[:, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (straddle & (px < x_cross)).sum(axis=1) % 2 == 1


def box_polygon_overlap(box: Box, polygon) -> bool:
    """Does ``box`` overlap a simple polygon (convex or not, e.g. a building footprint)?

    They overlap iff an edge of one crosses an edge of the other, or one lies inside the other.
    """
    poly = np.asarray(polygon, dtype=np.float64)
    if len(poly) > 1 and np.allclose(poly[0], poly[-1]):
        poly = poly[:-1]
    if len(poly) < 3:
        raise ValueError(f"a polygon needs at least 3 distinct vertices, got {len(poly)}")
    corners = box.corners()
    be1, be2 = corners[:, None, :], np.roll(corners, -1, axis=0)[:, None, :]
    pe1, pe2 = poly[None, :, :], np.roll(poly, -1, axis=0)[None, :, :]
    if segments_intersect(be1, be2, pe1, pe2).any():
        return True
    if points_in_polygon(corners[:1], poly)[0]:  # box inside the polygon
        return True
    return bool(points_in_polygon(poly[:1], corners)[0])  # polygon inside the box


class PolygonSet:
    """Many static polygons (buildings) with precomputed bounding circles for the prefilter."""

    def __init__(self, polygons: list[np.ndarray]):
        self.polygons = [np.asarray(p, dtype=np.float64) for p in polygons]
        if self.polygons:
            self.cx = np.array([p[:, 0].mean() for p in self.polygons])
            self.cy = np.array([p[:, 1].mean() for p in self.polygons])
            self.r = np.array([np.sqrt(((p - p.mean(0)) ** 2).sum(1)).max() for p in self.polygons])
            self.lo = np.array([p.min(0) for p in self.polygons])
            self.hi = np.array([p.max(0) for p in self.polygons])
        else:
            self.cx = self.cy = self.r = np.zeros(0)
            self.lo = self.hi = np.zeros((0, 2))

    def __len__(self) -> int:
        return len(self.polygons)

    def overlapping(self, box: Box) -> np.ndarray:
        """Indices of the polygons ``box`` overlaps."""
        if not self.polygons:
            return np.zeros(0, dtype=np.int64)
        cand = np.flatnonzero(_near(box, self.cx, self.cy, self.r))
        if cand.size:  # axis-aligned bounds next: long buildings have large bounding circles
            c = box.corners()
            blo, bhi = c.min(0), c.max(0)
            cand = cand[np.all((self.lo[cand] <= bhi) & (self.hi[cand] >= blo), axis=1)]
        return np.array([i for i in cand if box_polygon_overlap(box, self.polygons[i])], dtype=np.int64)


@dataclass(frozen=True)
class Contacts:
    """What a box touches: indices of the actors, buildings (a :class:`PolygonSet`) and poles it overlaps."""

    actors: np.ndarray
    buildings: np.ndarray
    poles: np.ndarray

    def __bool__(self) -> bool:
        return bool(len(self.actors) or len(self.buildings) or len(self.poles))


def box_contacts(box: Box, actors, buildings: PolygonSet, poles: np.ndarray) -> Contacts:
    """Everything ``box`` overlaps: ``actors`` (columns ``x, y, yaw, length, width``, e.g. :class:`Actors`),
    ``buildings`` and ``poles`` (rows x, y, radius, ...). The scorer's contact test, and the recovery views' check
    that a shifted ego stands clear (with the clearance added to the box)."""
    hit_actors = np.flatnonzero(boxes_overlap(box, actors.x, actors.y, actors.yaw, actors.length, actors.width)) \
        if len(actors) else np.zeros(0, dtype=np.int64)
    hit_poles = np.zeros(0, dtype=np.int64)
    if len(poles):
        near = np.flatnonzero(_near(box, poles[:, 0], poles[:, 1], poles[:, 2]))
        if near.size:
            hit_poles = near[box_circles_overlap(box, poles[near, 0], poles[near, 1], poles[near, 2])]
    return Contacts(hit_actors, buildings.overlapping(box), hit_poles)


def footprint_outside_fraction(box: Box, drivable) -> float:
    """Share of the box's area outside a shapely area (``StaticMap.drivable``): 0 on the road, 1 fully off it."""
    from shapely.geometry import Polygon

    fp = Polygon(box.corners())
    if drivable.contains(fp):
        return 0.0
    return float(1.0 - fp.intersection(drivable).area / fp.area)


def footprint_on_drivable(box: Box, drivable, tolerance: float = 0.0) -> bool:
    """Is the whole footprint inside the drivable area (allowing ``tolerance`` of its area outside)?"""
    return footprint_outside_fraction(box, drivable) <= tolerance


def signed_distance_along(x, y, x0: float, y0: float, yaw0: float):
    """Signed distance of points past the line through (x0, y0) normal to heading ``yaw0``: > 0 beyond it."""
    return (np.asarray(x, dtype=np.float64) - x0) * math.cos(yaw0) + (np.asarray(y, dtype=np.float64) - y0) * math.sin(yaw0)


def stop_line_segment(x0: float, y0: float, yaw0: float, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    """End points of a stop line of half width ``half_width`` across heading ``yaw0`` at (x0, y0)."""
    nx, ny = -math.sin(yaw0), math.cos(yaw0)
    return (np.array([x0 + half_width * nx, y0 + half_width * ny]),
            np.array([x0 - half_width * nx, y0 - half_width * ny]))


def crosses_stop_line(p_from, p_to, x0: float, y0: float, yaw0: float, half_width: float) -> bool:
    """Does the motion p_from -> p_to cross the stop line forwards (from before it to at/after it)?"""
    d0 = float(signed_distance_along(p_from[0], p_from[1], x0, y0, yaw0))
    d1 = float(signed_distance_along(p_to[0], p_to[1], x0, y0, yaw0))
    if not (d0 < 0.0 <= d1):
        return False
    a, b = stop_line_segment(x0, y0, yaw0, half_width)
    return bool(segments_intersect(np.asarray(p_from, float), np.asarray(p_to, float), a, b))


def reframe(x, y, pose_from: tuple[float, float, float], pose_to: tuple[float, float, float]):
    """Points (arrays) in the body frame of ``pose_from`` (x forward, y left) -> the body frame of ``pose_to``;
    poses are world (x, y, yaw). Add ``pose_from[2] - pose_to[2]`` to a heading given in the first frame."""
    wx, wy = EgoState(*pose_from, speed=0.0).to_world(x, y)
    return EgoState(*pose_to, speed=0.0).to_ego(wx, wy)
