"""A roof LiDAR ray-cast (numba, serial) against the ground, the static layout and every actor's box.

One full 360 degree sweep per frame, taken at the frame's instant (no motion
distortion): ``channels`` elevation rings evenly spaced between ``lower_fov_deg`` and
``upper_fov_deg``, ``azimuth_steps = points_per_second / (rotation_hz * channels)``
azimuths counter-clockwise from the ego's heading. The nearest hit along each ray wins
(occlusion); rays with no hit within ``range_m`` give no point.

Targets in analytic form (exact, and culled per object by azimuth/elevation window):
oriented boxes (actors, parked cars, poles, signal heads), building walls (vertical
segments) and roofs (polygons, only reachable from above), and the ground plane z=0.

Outputs: ``lidar_points`` (N, 4) float32 x, y, z (ego frame) and semantic class, only
when ``keep_points``; always ``lidar_bev``: InterFuser's two-height-bin histogram
(2, rows, cols) uint8 counts clipped at ``bev_hist_max``: bin 0 = points at most
``bev_split_height`` above the ground, bin 1 = above. Row 0 is the farthest ahead
(``bev_x_max``), column 0 the farthest left (``bev_y_max``): an image with the ego
heading up.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pipelines.sensors.base import Sensor, SensorError, TensorSpec, frame_label, require_map
from pipelines.sensors.params import LidarParams
from pipelines.sensors.scene import actor_sem, scene_actors, town_geometry
from pipelines.world.state import WorldState
from pipelines.world.static_map import StaticMap

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _az_window(amin, amax, step, A):
    """Azimuth index range [k0, k1] (may exceed A: take modulo) covering the angle interval."""
    k0 = int(math.floor(amin / step))
    k1 = int(math.ceil(amax / step))
    if k1 - k0 >= A:
        return 0, A - 1
    return k0, k1


@njit(cache=True)
def _wrap(a):
    return math.pi - ((math.pi - a) % (2.0 * math.pi))


@njit(cache=True)
def cast_rays(elev, az, zs, max_range, boxes, walls, roof_xy, roof_off, roof_h, roof_idx, ranges, labels):
    """Fill ``ranges`` (C, A) and ``labels`` (C, A) with the nearest hit of each ray.

    Geometry is relative to the sensor in x, y (sensor at the origin, height ``zs``);
    ``boxes`` (K, 8) cx, cy, yaw, length, width, z0, z1, sem; ``walls`` (W, 5) x0, y0,
    x1, y1, height; roofs: polygons ``roof_xy[roof_off[b]:roof_off[b+1]]`` at
    ``roof_h[b]`` for the buildings listed in ``roof_idx``. No hit: range = inf, label 0.
    """
    C = elev.shape[0]
    A = az.shape[0]
    step = TWO_PI / A
    ce = np.cos(elev)
    se = np.sin(elev)
    ca = np.cos(az)
    sa = np.sin(az)
    for c in range(C):
        t_ground = zs / -se[c] if se[c] < -1e-9 else np.inf
        for a in range(A):
            if t_ground <= max_range:
                ranges[c, a] = t_ground
                labels[c, a] = 2  # Sem.ROAD-level ground (refined by the caller)
            else:
                ranges[c, a] = np.inf
                labels[c, a] = 0
    # oriented boxes
    for b in range(boxes.shape[0]):
        cx, cy, yaw, ln, wd, z0, z1, lab = boxes[b]
        hl = 0.5 * ln
        hw = 0.5 * wd
        d = math.hypot(cx, cy)
        rad = math.hypot(hl, hw)
        dmin = d - rad
        if dmin > max_range:
            continue
        cyw = math.cos(yaw)
        syw = math.sin(yaw)
        if dmin <= 0.05:
            k0, k1 = 0, A - 1
            dmin = 0.05
        else:
            ac = math.atan2(cy, cx)
            lo = 1e9
            hi = -1e9
            for sx in (-1.0, 1.0):
                for sy in (-1.0, 1.0):
                    px = cx + cyw * sx * hl - syw * sy * hw
                    py = cy + syw * sx * hl + cyw * sy * hw
                    da = _wrap(math.atan2(py, px) - ac)
                    lo = min(lo, da)
                    hi = max(hi, da)
            k0, k1 = _az_window(ac + lo, ac + hi, step, A)
        dmax = d + rad
        e_lo = math.atan2(z0 - zs, dmin if z0 < zs else dmax)
        e_hi = math.atan2(z1 - zs, dmin if z1 > zs else dmax)
        for c in range(C):
            if elev[c] < e_lo - 1e-9 or elev[c] > e_hi + 1e-9:
                continue
            for kk in range(k0, k1 + 1):
                a = kk % A
                dx = ce[c] * ca[a]
                dy = ce[c] * sa[a]
                dz = se[c]
                # ray origin and direction in the box frame
                ox = cyw * (-cx) + syw * (-cy)
                oy = -syw * (-cx) + cyw * (-cy)
                lx = cyw * dx + syw * dy
                ly = -syw * dx + cyw * dy
                tmin = 0.0
                tmax = ranges[c, a]
                hit = True
                for axis in range(3):
                    if axis == 0:
                        o, dd, lo_, hi_ = ox, lx, -hl, hl
                    elif axis == 1:
                        o, dd, lo_, hi_ = oy, ly, -hw, hw
                    else:
                        o, dd, lo_, hi_ = zs, dz, z0, z1
                    if abs(dd) < 1e-12:
                        if o < lo_ or o > hi_:
                            hit = False
                            break
                    else:
                        t1 = (lo_ - o) / dd
                        t2 = (hi_ - o) / dd
                        if t1 > t2:
                            t1, t2 = t2, t1
                        if t1 > tmin:
                            tmin = t1
                        if t2 < tmax:
                            tmax = t2
                        if tmin > tmax:
                            hit = False
                            break
                if hit and tmin > 0.0 and tmin < ranges[c, a]:
                    ranges[c, a] = tmin
                    labels[c, a] = int(lab)
    # building walls: vertical segments from z=0 to their height
    for w in range(walls.shape[0]):
        x0, y0, x1, y1, h = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3], walls[w, 4]
        ex = x1 - x0
        ey = y1 - y0
        l2 = ex * ex + ey * ey
        if l2 < 1e-12:
            continue
        tproj = max(0.0, min(1.0, -(x0 * ex + y0 * ey) / l2))
        dmin = math.hypot(x0 + tproj * ex, y0 + tproj * ey)
        if dmin > max_range:
            continue
        dmax = max(math.hypot(x0, y0), math.hypot(x1, y1))
        if dmin < 0.05:
            k0, k1 = 0, A - 1
            dmin = 0.05
        else:
            a0 = math.atan2(y0, x0)
            da = _wrap(math.atan2(y1, x1) - a0)
            k0, k1 = _az_window(a0 + min(0.0, da), a0 + max(0.0, da), step, A)
        e_lo = math.atan2(-zs, dmin)
        e_hi = math.atan2(h - zs, dmin if h > zs else dmax)
        for kk in range(k0, k1 + 1):
            a = kk % A
            # 2-D: r * (ca, sa) = p0 + u * e
            den = ca[a] * ey - sa[a] * ex
            if abs(den) < 1e-12:
                continue
            r = (x0 * ey - y0 * ex) / den
            u = (x0 * sa[a] - y0 * ca[a]) / den
            if r <= 0.0 or u < 0.0 or u > 1.0:
                continue
            for c in range(C):
                if elev[c] < e_lo - 1e-9 or elev[c] > e_hi + 1e-9:
                    continue
                t = r / ce[c]
                if t >= ranges[c, a]:
                    continue
                z = zs + t * se[c]
                if z >= 0.0 and z <= h:
                    ranges[c, a] = t
                    labels[c, a] = 5  # Sem.BUILDING
    # roofs of buildings lower than the sensor
    for i in range(roof_idx.shape[0]):
        b = roof_idx[i]
        h = roof_h[b]
        s0 = roof_off[b]
        s1 = roof_off[b + 1]
        lo = 1e9
        hi = -1e9
        ac = math.atan2(roof_xy[s0, 1], roof_xy[s0, 0])
        for j in range(s0, s1):
            da = _wrap(math.atan2(roof_xy[j, 1], roof_xy[j, 0]) - ac)
            lo = min(lo, da)
            hi = max(hi, da)
        k0, k1 = _az_window(ac + lo, ac + hi, step, A)
        for c in range(C):
            if se[c] >= -1e-9:
                continue
            t = (zs - h) / -se[c]
            for kk in range(k0, k1 + 1):
                a = kk % A
                if t >= ranges[c, a]:
                    continue
                px = t * ce[c] * ca[a]
                py = t * ce[c] * sa[a]
                inside = False
                for j in range(s0, s1 - 1):
                    xa, ya = roof_xy[j, 0], roof_xy[j, 1]
                    xb, yb = roof_xy[j + 1, 0], roof_xy[j + 1, 1]
                    if (ya > py) != (yb > py):
                        if px < xa + (py - ya) * (xb - xa) / (yb - ya):
                            inside = not inside
                if inside:
                    ranges[c, a] = t
                    labels[c, a] = 5


@njit(cache=True)
def _bev_counts(ranges, dirs, mount, max_range, x_max, y_max, cell, split, rows, cols, counts):
    """Add each hit of ``ranges`` to ``counts`` (2, rows, cols), in bev_histogram's float32 arithmetic."""
    C, A = ranges.shape
    for c in range(C):
        for a in range(A):
            r = ranges[c, a]
            if not r <= max_range:
                continue
            x = np.float32(dirs[c, a, 0] * r + mount[0])
            y = np.float32(dirs[c, a, 1] * r + mount[1])
            z = np.float32(dirs[c, a, 2] * r + mount[2])
            i = int(math.floor((x_max - x) / cell))
            j = int(math.floor((y_max - y) / cell))
            if 0 <= i < rows and 0 <= j < cols:
                counts[1 if z > split else 0, i, j] += 1


def bev_from_ranges(ranges: np.ndarray, dirs: np.ndarray, mount: np.ndarray, p: LidarParams) -> np.ndarray:
    """The BEV histogram of a scan straight from its ranges: equal to bev_histogram of its points, without building them."""
    rows, cols = p.bev_shape
    counts = np.zeros((2, rows, cols), np.int64)
    f32 = np.float32
    _bev_counts(ranges, dirs, mount, p.range_m, f32(p.bev_x_max), f32(p.bev_y_max), f32(p.bev_cell_m),
                f32(p.bev_split_height), rows, cols, counts)
    return np.minimum(counts, p.bev_hist_max).astype(np.uint8)


def bev_histogram(points_xyz: np.ndarray, p: LidarParams) -> np.ndarray:
    """(2, rows, cols) uint8 counts (clipped) of points below / above ``bev_split_height``; np.bincount on a flat index."""
    rows, cols = p.bev_shape
    x, y, z = points_xyz[:, 0], points_xyz[:, 1], points_xyz[:, 2]
    r = np.floor((p.bev_x_max - x) / p.bev_cell_m).astype(np.int64)
    c = np.floor((p.bev_y_max - y) / p.bev_cell_m).astype(np.int64)
    ok = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
    b = (z > p.bev_split_height).astype(np.int64)
    flat = (b * rows + r) * cols + c
    counts = np.bincount(flat[ok], minlength=2 * rows * cols)
    return np.minimum(counts, p.bev_hist_max).astype(np.uint8).reshape(2, rows, cols)


class Lidar(Sensor):
    """The LiDAR: rays cast against the scene's actors, buildings and ground, as points and a BEV histogram."""

    name = "lidar"

    def __init__(self, params: LidarParams):
        self.params = params
        p = params
        self.elev = np.radians(np.linspace(p.lower_fov_deg, p.upper_fov_deg, p.channels)) if p.channels > 1 \
            else np.radians(np.array([p.lower_fov_deg]))
        A = p.azimuth_steps
        self.az = np.arange(A) * (TWO_PI / A)
        ce, se = np.cos(self.elev)[:, None], np.sin(self.elev)[:, None]
        # unit ray directions (C, A, 3), computed once: points are range * direction + mount
        self.dirs = np.ascontiguousarray(np.stack(np.broadcast_arrays(ce * np.cos(self.az)[None], ce * np.sin(self.az)[None], se), -1))
        self.mount = np.array([p.x, p.y, p.z])
        # the BEV reads only hits inside its rectangle: its farthest corner from the sensor (plus a metre, far beyond
        # float32 rounding), as a range along the steepest ray; casting no farther leaves every BEV cell as it was
        corners = np.array([(x, y) for x in (p.bev_x_min, p.bev_x_max) for y in (p.bev_y_min, p.bev_y_max)]) - self.mount[:2]
        self.bev_range = min(p.range_m, (float(np.hypot(corners[:, 0], corners[:, 1]).max()) + 1.0) / float(np.cos(self.elev).min()))

    def spec(self) -> dict[str, TensorSpec]:
        rows, cols = self.params.bev_shape
        out = {"lidar_bev": TensorSpec((2, rows, cols), "uint8")}
        if self.params.keep_points:
            out["lidar_points"] = TensorSpec((-1, 4), "float32")  # variable number of points
        return out

    def scan(self, state: WorldState, static_map: StaticMap, max_range: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Ranges (C, A) float64 (inf = no hit) and semantic labels (C, A) uint8, of hits up to ``max_range``
        (default ``range_m``; a shorter one may also miss, or report, hits beyond it)."""
        static_map = require_map(state, static_map)
        p = self.params
        max_range = p.range_m if max_range is None else min(max_range, p.range_m)
        geom = town_geometry(static_map)
        e = state.ego
        c, s = math.cos(e.yaw), math.sin(e.yaw)
        sx, sy = e.x + c * p.x - s * p.y, e.y + s * p.x + c * p.y
        if not (math.isfinite(sx) and math.isfinite(sy)):
            raise SensorError(f"frame {frame_label(state)}: ego pose is not finite")
        reach = max_range + 15.0

        def to_sensor(x, y):
            dx, dy = np.asarray(x) - sx, np.asarray(y) - sy
            return c * dx + s * dy, -s * dx + c * dy

        parts = []
        act = scene_actors(state, static_map)
        if len(act):
            near = np.hypot(act.x - sx, act.y - sy) <= reach
            a = act.select(near)
            ax, ay = to_sensor(a.x, a.y)
            parts.append(np.stack([ax, ay, a.yaw - e.yaw, a.length, a.width, np.zeros(len(a)), a.height,
                                   actor_sem(a.kind).astype(np.float64)], 1))
        if len(geom.boxes):
            b = geom.boxes[np.hypot(geom.boxes[:, 0] - sx, geom.boxes[:, 1] - sy) <= reach]
            bx, by = to_sensor(b[:, 0], b[:, 1])
            parts.append(np.stack([bx, by, b[:, 2] - e.yaw, b[:, 3], b[:, 4], b[:, 5], b[:, 6], b[:, 7]], 1))
        boxes = np.ascontiguousarray(np.concatenate(parts)) if parts else np.zeros((0, 8))
        w = geom.walls
        if len(w):
            mid = geom.wall_mid
            w = w[np.hypot(mid[:, 0] - sx, mid[:, 1] - sy) - geom.wall_half <= max_range]
            x0, y0 = to_sensor(w[:, 0], w[:, 1])
            x1, y1 = to_sensor(w[:, 2], w[:, 3])
            walls = np.ascontiguousarray(np.stack([x0, y0, x1, y1, w[:, 4]], 1))
        else:
            walls = np.zeros((0, 5))
        roof_idx = np.zeros(0, np.int64)
        roof_xy = np.zeros((0, 2))
        if len(geom.roof_heights):
            low = (geom.roof_heights < p.z) & (np.hypot(geom.roof_centre[:, 0] - sx, geom.roof_centre[:, 1] - sy)
                                               - geom.roof_radius <= max_range)
            roof_idx = np.flatnonzero(low).astype(np.int64)
            if len(roof_idx):
                rx, ry = to_sensor(geom.roof_xy[:, 0], geom.roof_xy[:, 1])
                roof_xy = np.ascontiguousarray(np.stack([rx, ry], 1))
            else:
                roof_xy = np.zeros((len(geom.roof_xy), 2))
        C, A = len(self.elev), len(self.az)
        ranges = np.empty((C, A))
        labels = np.empty((C, A), np.uint8)
        cast_rays(self.elev, self.az, p.z, max_range, boxes, walls, roof_xy, geom.roof_offsets, geom.roof_heights,
                  roof_idx, ranges, labels)
        return ranges, labels

    def points(self, state: WorldState, static_map: StaticMap) -> np.ndarray:
        """(N, 4) float32: x, y, z in the ego frame (z above ground) and the semantic class of the hit."""
        ranges, labels = self.scan(state, static_map)
        hit = ranges <= self.params.range_m
        out = np.empty((int(hit.sum()), 4), np.float32)
        out[:, :3] = self.dirs[hit] * ranges[hit][:, None] + self.mount
        out[:, 3] = labels[hit]
        return out

    def render(self, state: WorldState, static_map: StaticMap) -> dict[str, np.ndarray]:
        if self.params.keep_points:
            pts = self.points(state, static_map)
            return {"lidar_bev": bev_histogram(pts, self.params), "lidar_points": pts}
        ranges, _ = self.scan(state, static_map, max_range=self.bev_range)  # the BEV alone: no farther than it reads
        return {"lidar_bev": bev_from_ranges(ranges, self.dirs, self.mount, self.params)}

