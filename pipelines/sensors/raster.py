"""A pure numba triangle rasteriser: the camera's fallback where no EGL/GL library is present.

Triangles arrive in camera coordinates (X right, Y down, Z forward, metres), are clipped
at the near plane and filled with a depth buffer on 1/Z (exact for a pinhole camera),
sampling at pixel centres like OpenGL, so the two backends agree except on edge pixels.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _fill(px, py, iz, col, sem, fx, fy, cx, cy, min_iz, rgb_out, sem_out, zbuf):
    H, W = zbuf.shape
    us = np.empty(3)
    vs = np.empty(3)
    for k in range(3):
        us[k] = cx + fx * px[k] * iz[k]
        vs[k] = cy + fy * py[k] * iz[k]
    area = (us[1] - us[0]) * (vs[2] - vs[0]) - (us[2] - us[0]) * (vs[1] - vs[0])
    if abs(area) < 1e-12:
        return
    u0 = max(int(np.floor(min(us[0], us[1], us[2]) - 0.5)), 0)
    u1 = min(int(np.ceil(max(us[0], us[1], us[2]) - 0.5)), W - 1)
    v0 = max(int(np.floor(min(vs[0], vs[1], vs[2]) - 0.5)), 0)
    v1 = min(int(np.ceil(max(vs[0], vs[1], vs[2]) - 0.5)), H - 1)
    inv_area = 1.0 / area
    for v in range(v0, v1 + 1):
        yc = v + 0.5
        for u in range(u0, u1 + 1):
            xc = u + 0.5
            w0 = ((us[1] - xc) * (vs[2] - yc) - (us[2] - xc) * (vs[1] - yc)) * inv_area
            w1 = ((us[2] - xc) * (vs[0] - yc) - (us[0] - xc) * (vs[2] - yc)) * inv_area
            w2 = 1.0 - w0 - w1
            if w0 < 0.0 or w1 < 0.0 or w2 < 0.0:
                continue
            z = w0 * iz[0] + w1 * iz[1] + w2 * iz[2]
            if z > zbuf[v, u] and z >= min_iz:
                zbuf[v, u] = z
                rgb_out[v, u, 0] = col[0]
                rgb_out[v, u, 1] = col[1]
                rgb_out[v, u, 2] = col[2]
                sem_out[v, u] = sem


@njit(cache=True)
def rasterise(tris_cam, rgb, sem, fx, fy, cx, cy, near, far, rgb_out, sem_out, zbuf):
    """Draw ``tris_cam`` (M, 3, 3) into ``rgb_out`` (H, W, 3) uint8 / ``sem_out`` (H, W) uint8; ``zbuf`` holds 1/Z (0 = empty)."""
    H, W = zbuf.shape
    min_iz = 1.0 / far
    poly = np.empty((4, 3))
    px = np.empty(3)
    py = np.empty(3)
    iz = np.empty(3)
    for t in range(tris_cam.shape[0]):
        tri = tris_cam[t]
        zmax = max(tri[0, 2], tri[1, 2], tri[2, 2])
        if zmax <= near:
            continue
        if min(tri[0, 2], tri[1, 2], tri[2, 2]) > far:
            continue
        # cheap frustum rejection on the sides (all vertices beyond one side plane)
        out_l = out_r = out_t = out_b = 0
        for k in range(3):
            X, Y, Z = tri[k, 0], tri[k, 1], tri[k, 2]
            if fx * X < -cx * Z:
                out_l += 1
            if fx * X > (W - cx) * Z:
                out_r += 1
            if fy * Y < -cy * Z:
                out_t += 1
            if fy * Y > (H - cy) * Z:
                out_b += 1
        if out_l == 3 or out_r == 3 or out_t == 3 or out_b == 3:
            continue
        # Sutherland-Hodgman against Z >= near: a triangle becomes 3 or 4 vertices
        n = 0
        for k in range(3):
            a = tri[k]
            b = tri[(k + 1) % 3]
            ina = a[2] >= near
            inb = b[2] >= near
            if ina:
                poly[n, 0] = a[0]
                poly[n, 1] = a[1]
                poly[n, 2] = a[2]
                n += 1
            if ina != inb:
                s = (near - a[2]) / (b[2] - a[2])
                poly[n, 0] = a[0] + s * (b[0] - a[0])
                poly[n, 1] = a[1] + s * (b[1] - a[1])
                poly[n, 2] = near
                n += 1
        for f in range(1, n - 1):
            px[0] = poly[0, 0]
            py[0] = poly[0, 1]
            iz[0] = 1.0 / poly[0, 2]
            px[1] = poly[f, 0]
            py[1] = poly[f, 1]
            iz[1] = 1.0 / poly[f, 2]
            px[2] = poly[f + 1, 0]
            py[2] = poly[f + 1, 1]
            iz[2] = 1.0 / poly[f + 1, 2]
            _fill(px, py, iz, rgb[t], sem[t], fx, fy, cx, cy, min_iz, rgb_out, sem_out, zbuf)
