"""The speed envelope: the target speed under every constraint, and the speed profile the waypoints follow.

A constraint "be at most ``v`` from route position ``s`` on" allows ``sqrt(v^2 + 2 b d)`` at a
distance ``d`` before ``s`` (a comfortable braking profile, ``b = comfort_decel``); a moving
leader allows the lesser of that and its time gap. The envelope is the minimum over the route
shape's caps and every constraint; the one that sets it is the binding constraint.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

from pipelines.expert.corridor import Corridor, EgoOnRoute
from pipelines.expert.decision import Constraint, Hazard
from pipelines.expert.params import ExpertParams
from pipelines.world.route import RoutePlan


def time_to_cover(d, v0: float, vmax: float, accel: float):
    """Seconds for the ego front to advance ``d`` metres, accelerating at ``accel`` from ``v0`` up to ``vmax``."""
    a = accel
    d = np.maximum(np.asarray(d, dtype=np.float64), 0.0)
    vmax = max(vmax, v0, 0.5)
    t1 = (vmax - v0) / a
    d1 = v0 * t1 + 0.5 * a * t1 * t1
    t_acc = (np.sqrt(v0 * v0 + 2.0 * a * d) - v0) / a
    return np.where(d <= d1, t_acc, t1 + (d - d1) / vmax)


def route_end_constraint(plan: RoutePlan, ego: EgoOnRoute) -> Constraint:
    """Stop at the route end, the centre 1 m past it.

    The leaderboard completes a route only past 99 % of its length, which on a 100 m tiny route is its last metre.
    """
    return Constraint(plan.length + ego.half_length + 1.0, 0.0, Hazard.ROUTE_END, "")


@dataclass(frozen=True)
class Binding:
    """The target speed and the constraint that sets it (``hazard`` NONE: the cruise speed)."""

    target: float  # m/s, >= 0
    hazard: Hazard
    actor: str
    s: float  # route position of the binding constraint (inf: none)
    ends_in_stop: bool  # the binding constraint ends at standstill (stop line, stopped leader, crossing actor)


def binding_constraint(corridor: Corridor, constraints: list[Constraint], ego: EgoOnRoute, p: ExpertParams) -> Binding:
    """The lowest speed the route shape ahead and the constraints allow, looking ``anticipation_s`` ahead.

    On a tie the first wins: the route shape, then the constraints in the order given.
    """
    b = p.comfort_decel
    s_c, v = ego.centre_s, ego.speed
    look = ego.front_s + v * p.anticipation_s
    target, hazard, hazard_actor, hazard_s, bind_stop = p.cruise_speed, Hazard.NONE, "", math.inf, False
    # route shape
    j_lo = int(np.searchsorted(corridor.s, s_c))
    if j_lo < len(corridor.s):
        ss = corridor.s[j_lo:]
        caps = corridor.cap[j_lo:]
        env = np.sqrt(caps * caps + 2.0 * b * np.maximum(ss - (s_c + v * p.anticipation_s), 0.0))
        j = int(np.argmin(env))
        if env[j] < target:
            target, hazard, hazard_s = float(env[j]), Hazard(int(corridor.cap_reason[j_lo + j])), float(ss[j]) + ego.half_length
    for c in constraints:
        if c.follow:
            d = c.s - look
            if d <= c.gap:
                va = 0.0
            else:
                va = min(math.sqrt(c.v * c.v + 2.0 * b * (d - c.gap)), (d - c.gap) / p.time_gap_s)
        else:
            va = c.v if look >= c.s else math.sqrt(c.v * c.v + 2.0 * b * (c.s - look))
        if va < target:
            target, hazard, hazard_actor, hazard_s = va, c.hazard, c.actor, c.s
            bind_stop = c.v < 0.5
    return Binding(max(target, 0.0), hazard, hazard_actor, hazard_s, bind_stop)


def planned_waypoints(ego: EgoOnRoute, plan: RoutePlan, corridor: Corridor, constraints: list[Constraint],
                      target: float, p: ExpertParams) -> np.ndarray:
    """Integrate the planned speed profile (the envelope of every constraint) and sample the route, in the ego frame.

    ``n_waypoints`` points ``waypoint_dt_s`` apart; the first step holds ``target``, the rest follow the envelope
    within ``max_accel`` / ``max_decel``.
    """
    half_len = ego.half_length
    b = p.comfort_decel
    s_c, v = ego.state.route_s, ego.speed
    cor_s = corridor.s
    grid = cor_s[cor_s >= s_c - 1e-9]
    caps = corridor.cap[len(cor_s) - len(grid):]
    if len(grid) == 0:
        grid, caps = np.array([s_c]), np.array([0.0])
    # envelope of the route shape on the grid: min over points ahead of sqrt(cap^2 + 2 b ds)
    ds = grid[None, :] - grid[:, None]
    env = np.where(ds >= 0, np.sqrt(caps[None, :] ** 2 + 2.0 * b * np.maximum(ds, 0.0)), np.inf).min(axis=1)
    env = np.minimum(env, p.cruise_speed)
    if constraints:
        cs = np.array([c.s - (c.gap if c.follow else 0.0) for c in constraints]) - half_len
        cv = np.array([c.v for c in constraints])
        lim = np.sqrt(cv[:, None] ** 2 + 2.0 * b * np.maximum(cs[:, None] - grid[None, :], 0.0))
        env = np.minimum(env, lim.min(axis=0))
    n = p.n_waypoints
    sub = 2
    dt = p.waypoint_dt_s / sub
    gl, el = grid.tolist(), env.tolist()
    g1 = gl[-1]
    xs = np.empty(n)
    pos, vel = s_c, v
    first = True
    for k in range(n):
        for _ in range(sub):
            if first:
                cap = target
                first = False
            elif pos >= g1:
                cap = el[-1]
            else:
                i = bisect_right(gl, pos)
                if i == 0:
                    cap = el[0]
                else:
                    w = (pos - gl[i - 1]) / max(gl[i] - gl[i - 1], 1e-9)
                    cap = el[i - 1] + w * (el[i] - el[i - 1])
            nv = min(vel + p.max_accel * dt, cap)
            nv = max(nv, vel - p.max_decel * dt, 0.0)
            pos += 0.5 * (vel + nv) * dt
            vel = nv
        xs[k] = pos
    pts = plan.points_at(xs)
    wx, wy = ego.state.to_ego(pts[:, 0], pts[:, 1])
    return np.stack([wx, wy], axis=1)
