"""Flat-coloured triangle meshes and the primitives the scene is built from (boxes, bands, walls, polygons).

A :class:`Mesh` is what the camera draws: triangles in world coordinates (metres, z up
from the ground), a colour per triangle with a fixed sun baked in (:func:`shade`) and a
semantic class per triangle (:class:`~pipelines.sensors.scene.Sem`). The primitives turn
the town's polylines and polygons, and the actors' oriented boxes, into triangles;
:mod:`~pipelines.sensors.scene` assembles them into the static and the per-frame mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_LIGHT = np.array([0.35, 0.25, 0.90]) / np.linalg.norm([0.35, 0.25, 0.90])


@dataclass
class Mesh:
    """Flat-coloured triangles: ``tris`` (M, 3, 3) float64 world coordinates, ``rgb`` (M, 3) uint8 shaded, ``sem`` (M,) uint8."""

    tris: np.ndarray
    rgb: np.ndarray
    sem: np.ndarray

    @classmethod
    def empty(cls) -> Mesh:
        return cls(np.zeros((0, 3, 3)), np.zeros((0, 3), np.uint8), np.zeros(0, np.uint8))

    @classmethod
    def concat(cls, meshes: list[Mesh]) -> Mesh:
        meshes = [m for m in meshes if len(m.tris)]
        if not meshes:
            return cls.empty()
        return cls(np.concatenate([m.tris for m in meshes]), np.concatenate([m.rgb for m in meshes]),
                   np.concatenate([m.sem for m in meshes]))

    def __len__(self) -> int:
        return len(self.tris)


def shade(tris: np.ndarray, rgb) -> np.ndarray:
    """Bake a fixed sun into each triangle's colour (lambert on |normal|, so winding does not matter)."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    k = 0.55 + 0.45 * np.abs(n @ _LIGHT)
    rgb = np.broadcast_to(np.asarray(rgb, np.float64).reshape(-1, 3), (len(tris), 3))
    return np.clip(np.rint(rgb * k[:, None]), 0, 255).astype(np.uint8)


def flat_mesh(tris, rgb, sem, shaded=True) -> Mesh:
    """Triangles of one colour and class as a Mesh, shaded by the fixed sun unless ``shaded`` is false."""
    tris = np.asarray(tris, np.float64).reshape(-1, 3, 3)
    col = shade(tris, rgb) if shaded else np.broadcast_to(np.asarray(rgb, np.uint8).reshape(-1, 3), (len(tris), 3)).copy()
    return Mesh(tris, col, np.broadcast_to(np.asarray(sem, np.uint8), (len(tris),)).copy())


# ---------------------------------------------------------------------- primitives
# unit box [-0.5, 0.5]^2 x [0, 1]: 12 triangles
_C = np.array([[-.5, -.5, 0], [.5, -.5, 0], [.5, .5, 0], [-.5, .5, 0], [-.5, -.5, 1], [.5, -.5, 1], [.5, .5, 1], [-.5, .5, 1]])
_BOX_FACES = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5],
                       [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])
UNIT_BOX_TRIS = _C[_BOX_FACES]  # (12, 3, 3)
_n = np.cross(UNIT_BOX_TRIS[:, 1] - UNIT_BOX_TRIS[:, 0], UNIT_BOX_TRIS[:, 2] - UNIT_BOX_TRIS[:, 0])
UNIT_BOX_NORMALS = _n / np.linalg.norm(_n, axis=1, keepdims=True)  # axis-aligned: unchanged by the box's scaling


def box_triangles(cx, cy, yaw, length, width, z0, z1) -> np.ndarray:
    """Oriented boxes (arrays of n) -> (n*12, 3, 3) triangles."""
    cx, cy, yaw, length, width, z0, z1 = (np.atleast_1d(np.asarray(a, np.float64)) for a in (cx, cy, yaw, length, width, z0, z1))
    u = UNIT_BOX_TRIS[None]  # (1, 12, 3, 3)
    lx = u[..., 0] * length[:, None, None]
    ly = u[..., 1] * width[:, None, None]
    c, s = np.cos(yaw)[:, None, None], np.sin(yaw)[:, None, None]
    x = cx[:, None, None] + c * lx - s * ly
    y = cy[:, None, None] + s * lx + c * ly
    z = z0[:, None, None] + u[..., 2] * (z1 - z0)[:, None, None]
    return np.stack([x, y, z], -1).reshape(-1, 3, 3)


def box_mesh(cx, cy, yaw, length, width, z0, z1, rgb, sem) -> Mesh:
    """``rgb`` (n, 3) or (3,), ``sem`` (n,) or scalar: per box."""
    yaw = np.atleast_1d(np.asarray(yaw, np.float64))
    n = len(yaw)
    tris = box_triangles(cx, cy, yaw, length, width, z0, z1)
    # the same lambert as shade(), from the analytic face normals rotated by yaw (no cross products)
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    nx, ny, nz = UNIT_BOX_NORMALS[None, :, 0], UNIT_BOX_NORMALS[None, :, 1], UNIT_BOX_NORMALS[None, :, 2]
    k = 0.55 + 0.45 * np.abs((c * nx - s * ny) * _LIGHT[0] + (s * nx + c * ny) * _LIGHT[1] + nz * _LIGHT[2])
    rgb = np.broadcast_to(np.asarray(rgb, np.float64).reshape(-1, 3), (n, 3))
    col = np.clip(np.rint(rgb[:, None, :] * k[:, :, None]), 0, 255).astype(np.uint8).reshape(-1, 3)
    sem = np.repeat(np.broadcast_to(np.asarray(sem, np.uint8), (n,)), 12)
    return Mesh(tris, col, sem.copy())


def _row_norms(v: np.ndarray, keepdims: bool = False) -> np.ndarray:
    """np.linalg.norm(v, axis=1) by its own expression (same values), without its dispatch: towns build thousands of
    small polylines."""
    return np.sqrt(np.add.reduce(v * v, axis=1, keepdims=keepdims))


def _vertex_normals(shape: np.ndarray) -> np.ndarray:
    d = shape[1:] - shape[:-1]
    d /= np.maximum(_row_norms(d, keepdims=True), 1e-12)
    t = np.concatenate([d[:1], d[:-1] + d[1:], d[-1:]])
    t /= np.maximum(_row_norms(t, keepdims=True), 1e-12)
    normal = np.empty_like(t)  # the left normal
    normal[:, 0], normal[:, 1] = -t[:, 1], t[:, 0]
    return normal


def strip_triangles(shape: np.ndarray, left: float, right: float, z: float) -> np.ndarray:
    """A flat band along a polyline from ``right`` to ``left`` metres off its centre (left positive)."""
    shape = dedupe(shape)
    if len(shape) < 2:
        return np.zeros((0, 3, 3))
    nrm = _vertex_normals(shape)
    a, b = shape + nrm * left, shape + nrm * right
    m = len(shape) - 1
    out = np.empty((2 * m, 3, 3))  # (a_i, b_i, b_i+1) for every segment, then (a_i, b_i+1, a_i+1)
    out[:, :, 2] = z
    out[:m, 0, :2], out[:m, 1, :2], out[:m, 2, :2] = a[:-1], b[:-1], b[1:]
    out[m:, 0, :2], out[m:, 1, :2], out[m:, 2, :2] = a[:-1], b[1:], a[1:]
    return out


def wall_triangles(line: np.ndarray, z0: float, z1: float) -> np.ndarray:
    """Vertical quads along a polyline from z0 to z1."""
    line = np.asarray(line, np.float64)
    if len(line) < 2:
        return np.zeros((0, 3, 3))
    p, q = line[:-1], line[1:]
    n = len(p)
    out = np.empty((2 * n, 3, 3))  # (p low, q low, q high) for every segment, then (p low, q high, p high)
    out[:n, 0, :2], out[:n, 1, :2], out[:n, 2, :2] = p, q, q
    out[n:, 0, :2], out[n:, 1, :2], out[n:, 2, :2] = p, q, p
    out[:n, 0, 2], out[:n, 1, 2], out[:n, 2, 2] = z0, z0, z1
    out[n:, 0, 2], out[n:, 1, 2], out[n:, 2, 2] = z0, z1, z1
    return out


def dedupe(shape: np.ndarray) -> np.ndarray:
    """A polyline without its repeated consecutive points."""
    shape = np.asarray(shape, np.float64)
    if len(shape) < 2:
        return shape
    keep = np.concatenate([[True], _row_norms(shape[1:] - shape[:-1]) > 1e-6])
    return shape[keep]


def triangulate_polygon(poly: np.ndarray, z: float) -> np.ndarray:
    """Triangles covering a (possibly concave) polygon at height z."""
    import shapely
    from shapely.geometry import Polygon

    poly = dedupe(poly)
    if len(poly) < 3:
        return np.zeros((0, 3, 3))
    geom = Polygon(poly).buffer(0)
    if geom.is_empty or geom.area < 1e-6:
        return np.zeros((0, 3, 3))
    out = []
    for tri in shapely.get_parts(shapely.constrained_delaunay_triangles(geom)):
        xy = np.asarray(tri.exterior.coords)[:3]
        out.append(np.hstack([xy, np.full((3, 1), z)]))
    return np.array(out).reshape(-1, 3, 3)


def dashed(shape: np.ndarray, on: float = 3.0, off: float = 4.5) -> list[np.ndarray]:
    """Cut a polyline into dashes of ``on`` metres every ``on + off`` metres."""
    shape = dedupe(shape)
    if len(shape) < 2:
        return []
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(shape, axis=0), axis=1))])
    out = []
    t = 0.0
    while t + 0.5 < s[-1]:
        ts = np.linspace(t, min(t + on, s[-1]), 3)
        out.append(np.stack([np.interp(ts, s, shape[:, 0]), np.interp(ts, s, shape[:, 1])], 1))
        t += on + off
    return out


def offset_line(shape: np.ndarray, off: float) -> np.ndarray:
    """A polyline moved ``off`` metres to its left (negative: right)."""
    shape = dedupe(shape)
    return shape + _vertex_normals(shape) * off if len(shape) >= 2 else shape
