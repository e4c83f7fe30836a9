"""Followers that see the ego's body in their lane.

SUMO places the ego with ``moveToXY`` on the lane of its centre, and its traffic follows only what is on its own
lane: an ego whose body reaches into the next lane (a lane change, a drift) is invisible to that lane's followers
until its centre crosses, and they drive into its side (the pre-trained learner's sideswipes on Town05: cars coming
up the lane it was changing into at 12-15 m/s). CARLA's traffic brakes for any vehicle whose box is on its path.
With ``world.followers_see_intrusion`` the session does the same: each step, on every other lane of the ego's edge
that its box reaches more than ``INTRUSION_M`` into, the vehicles behind its rear get the speed SUMO's Krauss model
would give them behind the ego as their leader, when that is slower than their own (``World._brake_followers``).
The geometry is here, pure; the session applies it.
"""

from __future__ import annotations

import math

import numpy as np

INTRUSION_M = 0.2  # the ego's box this far into a lane makes it that lane's leader
FOLLOWER_LOOK_M = 60.0  # the followers considered: this far behind the ego's rear along that lane


def polyline_position(shape: np.ndarray, x, y) -> tuple[np.ndarray, np.ndarray]:
    """(distance along ``shape``, signed lateral offset, left positive) of the nearest point of ``shape`` to each
    point (x, y); points beyond an end are measured on the end segment's line."""
    x, y = np.atleast_1d(np.asarray(x, np.float64)), np.atleast_1d(np.asarray(y, np.float64))
    a, b = shape[:-1], shape[1:]
    ab = b - a
    seg = np.hypot(ab[:, 0], ab[:, 1])
    seg2 = np.maximum(seg * seg, 1e-12)
    t = ((x[:, None] - a[:, 0]) * ab[:, 0] + (y[:, None] - a[:, 1]) * ab[:, 1]) / seg2
    tc = np.clip(t, 0.0, 1.0)
    d2 = (a[:, 0] + tc * ab[:, 0] - x[:, None]) ** 2 + (a[:, 1] + tc * ab[:, 1] - y[:, None]) ** 2
    k = np.argmin(d2, axis=1)
    n = len(seg)
    tk = t[np.arange(len(x)), k]
    tk = np.where((k == 0) & (tk < 0.0), tk, np.where((k == n - 1) & (tk > 1.0), tk, np.clip(tk, 0.0, 1.0)))
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    along = cum[k] + tk * seg[k]
    ux, uy = ab[k, 0] / np.maximum(seg[k], 1e-12), ab[k, 1] / np.maximum(seg[k], 1e-12)
    lateral = ux * (y - a[k, 1]) - uy * (x - a[k, 0])
    return along, lateral


def lane_reach(corners: np.ndarray, shape: np.ndarray, half_width: float) -> tuple[float, float]:
    """(how far a box, its 4 corners, reaches into the lane of centreline ``shape``; its rearmost point along that
    lane), from one projection. The reach is the lane's half width less the nearest corner's lateral distance from
    the centreline, or the whole width when corners lie on both sides of it (negative: clear of the lane); corners
    beyond the lane's ends do not count (-inf when none is within them)."""
    along, lat = polyline_position(shape, corners[:, 0], corners[:, 1])
    length = float(np.sum(np.hypot(*np.diff(shape, axis=0).T)))
    inside = (along >= 0.0) & (along <= length)
    rear = float(along.min())
    if not inside.any():
        return -math.inf, rear
    lat = lat[inside]
    if lat.min() < 0.0 < lat.max():
        return 2.0 * half_width, rear
    return float(half_width - np.abs(lat).min()), rear


def intrusion(corners: np.ndarray, shape: np.ndarray, half_width: float) -> float:
    """How far a box reaches into a lane (:func:`lane_reach`'s first figure)."""
    return lane_reach(corners, shape, half_width)[0]


def krauss_safe_speed(gap: float, leader_speed: float, decel: float, tau: float) -> float:
    """The speed SUMO's Krauss model allows a follower ``gap`` metres (net of its min gap) behind a leader at
    ``leader_speed``: it can still stop behind it braking at ``decel`` after ``tau`` seconds of reaction."""
    gap = max(gap, 0.0)
    bt = decel * tau
    return max(-bt + math.sqrt(bt * bt + leader_speed * leader_speed + 2.0 * decel * gap), 0.0)
