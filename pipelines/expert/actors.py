"""Constraint producers for the other road users: leaders, crossing traffic and pedestrians, cars beside, the cone.

Every nearby actor is first predicted at constant velocity over the expert's time grid and
expressed in the corridor's frame (:class:`Tracks`: route position ``along``, signed lateral
offset ``lat``, its half extents along and across the route); each producer then reads the
tracks and returns its constraints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipelines.expert.corridor import Corridor, EgoOnRoute, Junction
from pipelines.expert.decision import ACTOR_HAZARD, Constraint, Hazard
from pipelines.expert.envelope import time_to_cover
from pipelines.expert.params import ExpertParams
from pipelines.world.state import ActorKind, TrafficControl, WorldState


@dataclass(frozen=True)
class Tracks:
    """The nearby actors, predicted at constant velocity over ``t`` and placed in the corridor's frame.

    Row ``r`` is actor ``ids[r]``; columns of the (N, K) arrays are the times ``t``.
    """

    ids: list[str]
    t: np.ndarray  # (K,) prediction times, s
    x: np.ndarray  # (N,) now
    y: np.ndarray
    yaw: np.ndarray
    speed: np.ndarray
    length: np.ndarray
    width: np.ndarray
    kind: np.ndarray  # (N,) ActorKind as int64
    parked: np.ndarray  # (N,) bool
    is_ped: np.ndarray
    moving: np.ndarray  # faster than moving_speed
    along: np.ndarray  # (N, K) route position of the centre
    lat: np.ndarray  # (N, K) left of the route polyline, m
    ext_lon: np.ndarray  # (N, K) half extent along the route
    ext_lat: np.ndarray  # (N, K) half extent across the route
    margin: np.ndarray  # (N,) lateral clearance the ego keeps from it
    inside: np.ndarray  # (N, K) in the corridor
    cos0: np.ndarray  # (N,) cos of its heading relative to the route, now
    same: np.ndarray  # (N,) moving our way (within same_direction_deg)
    leader: np.ndarray  # (N,) in the corridor now, our way, not a pedestrian

    @property
    def inside_now(self) -> np.ndarray:
        """In the corridor at t = 0."""
        return self.inside[:, 0]


def track_actors(state: WorldState, ego: EgoOnRoute, corridor: Corridor, t_grid: np.ndarray, yielding: bool,
                 p: ExpertParams) -> Tracks | None:
    """Predict the actors that can reach the corridor within the horizon (None: nobody can).

    The horizon is ``gate_horizon_s`` while yielding (at or inside a permissive junction), where
    foes with priority may also accelerate up to ``foe_max_speed``; ``prediction_horizon_s`` otherwise.
    """
    A = state.actors
    if not len(A):
        return None
    dx = A.x - ego.state.x
    dy = A.y - ego.state.y
    reach = p.corridor_length_m + A.speed * p.gate_horizon_s + 6.0
    near = np.flatnonzero(dx * dx + dy * dy < reach * reach)
    if not near.size:
        return None
    cor = corridor.points
    t = t_grid if yielding else t_grid[t_grid <= p.prediction_horizon_s + 1e-9]
    K = len(t)
    # coarse prefilter: the swept segment of each actor (now -> end of horizon) must touch the
    # corridor's bounding box grown by the widest clearance
    spd_all = A.speed[near]
    mov_all = spd_all > p.moving_speed
    reach_t = np.where(mov_all, np.maximum(spd_all, p.foe_max_speed if yielding else 0.0) * t[-1], 0.0)
    yaw_all = A.yaw[near]
    x0, y0 = A.x[near], A.y[near]
    x1, y1 = x0 + reach_t * np.cos(yaw_all), y0 + reach_t * np.sin(yaw_all)
    grow = 0.5 * ego.state.width + 4.0
    bx0, by0 = cor.min(axis=0) - grow
    bx1, by1 = cor.max(axis=0) + grow
    keep = (np.maximum(x0, x1) > bx0) & (np.minimum(x0, x1) < bx1) & (np.maximum(y0, y1) > by0) & (np.minimum(y0, y1) < by1)
    if not keep.any():
        return None
    near = near[keep]
    x, y, yaw, spd = x0[keep], y0[keep], yaw_all[keep], spd_all[keep]
    L, W = A.length[near], A.width[near]
    kind = A.kind[near].astype(np.int64)
    parked = A.parked[near]
    is_ped = kind == int(ActorKind.PEDESTRIAN)
    moving = mov_all[keep]
    # constant-velocity predictions (N, K); actors standing still are projected once and repeated
    px = np.repeat(x[:, None], K, axis=1)
    py = np.repeat(y[:, None], K, axis=1)
    j = np.empty((len(near), K), dtype=np.int64)
    mv = np.flatnonzero(moving)
    st = np.flatnonzero(~moving)
    if mv.size:
        v0 = spd[mv][:, None]
        travel = v0 * t[None, :]
        if yielding and p.foe_accel > 0:
            # a foe with priority may be pulling away from a queue: assume it accelerates (motor vehicles;
            vc = np.maximum(v0, p.foe_max_speed)
            t_acc = np.minimum(t[None, :], (vc - v0) / p.foe_accel)
            acc = v0 * t_acc + 0.5 * p.foe_accel * t_acc ** 2 + vc * (t[None, :] - t_acc)
            # pedestrians and bicycles are not: a cyclist does not reach foe_max_speed (a left turn across a
            # stream of bicycles predicted at 14 m/s never found a gap: Town05_long_002 blocked for 180 s)
            slow_kind = is_ped[mv] | (kind[mv] == int(ActorKind.BICYCLE))
            travel = np.where(slow_kind[:, None], travel, acc)
        px[mv] += np.cos(yaw[mv])[:, None] * travel
        py[mv] += np.sin(yaw[mv])[:, None] * travel
        d2 = (px[mv, :, None] - cor[:, 0]) ** 2 + (py[mv, :, None] - cor[:, 1]) ** 2  # (n, K, M)
        j[mv] = np.argmin(d2, axis=-1)
    if st.size:
        d2 = (x[st, None] - cor[:, 0]) ** 2 + (y[st, None] - cor[:, 1]) ** 2
        j[st] = np.argmin(d2, axis=-1)[:, None]
    tx, ty = corridor.tangent[j, 0], corridor.tangent[j, 1]
    rx, ry = px - cor[j, 0], py - cor[j, 1]
    along = corridor.s[j] + rx * tx + ry * ty
    lat = tx * ry - ty * rx
    dyaw = yaw[:, None] - corridor.heading[j]
    ca, sa = np.abs(np.cos(dyaw)), np.abs(np.sin(dyaw))
    ext_lon = 0.5 * L[:, None] * ca + 0.5 * W[:, None] * sa
    ext_lat = 0.5 * L[:, None] * sa + 0.5 * W[:, None] * ca
    margin = np.where(is_ped, p.corridor_margin_pedestrian_m,
                      np.where(parked, p.corridor_margin_parked_m, p.corridor_margin_vehicle_m))
    inside = (np.abs(lat) < 0.5 * ego.state.width + ext_lat + margin[:, None]) & (along > ego.centre_s) \
        & (along - ext_lon < corridor.end)
    cos0 = np.cos(dyaw[:, 0])
    same = cos0 > math.cos(math.radians(p.same_direction_deg))
    leader = inside[:, 0] & same & ~is_ped
    return Tracks([A.ids[int(i)] for i in near], t, x, y, yaw, spd, L, W, kind, parked, is_ped, moving, along, lat,
                  ext_lon, ext_lat, margin, inside, cos0, same, leader)


def leader_constraints(tr: Tracks, p: ExpertParams) -> list[Constraint]:
    """Leaders in the corridor: time-gap following from their rear at their speed along the route."""
    out = []
    for r in np.flatnonzero(tr.leader):
        rear = float(tr.along[r, 0] - tr.ext_lon[r, 0])
        vl = max(float(tr.speed[r] * tr.cos0[r]), 0.0)
        out.append(Constraint(rear, vl, ACTOR_HAZARD[int(tr.kind[r])], tr.ids[r], follow=True, gap=p.min_gap_vehicle_m))
    return out


def crossing_constraints(tr: Tracks, ego: EgoOnRoute, corridor: Corridor, gate_s: float | None,
                         junction: Junction | None, yield_inside: bool, p: ExpertParams) -> list[Constraint]:
    """Space-time conflicts: stop before the point where a crossing or oncoming actor or a pedestrian meets the path.

    Everything else that is or will be in the corridor, if its passage overlaps the ego's own
    ("if I go now": accelerating from its speed). Vehicles moving our way beside us (adjacent lane) are
    skipped: a straight extrapolation along a curve is not a cut-in. At a permissive link (``gate_s``) or
    inside a junction entered through one (``yield_inside``) the test has a longer horizon and margin, and
    the stop point moves back to the stop line: the ego never enters in front of a foe with priority.
    """
    yielding = gate_s is not None or yield_inside
    t, K = tr.t, len(tr.t)
    inside, in_now = tr.inside, tr.inside_now
    cand = inside.any(axis=1) & ~tr.leader & (~tr.same | tr.is_ped | in_now)
    if not cand.any():
        return []
    s_c, s_f, v = ego.centre_s, ego.front_s, ego.speed
    rows = np.flatnonzero(cand)
    ins = inside[rows]
    k_in = np.argmax(ins, axis=1)
    kk = np.arange(K)[None, :]
    out_after = (kk >= k_in[:, None]) & ~ins
    has_exit = out_after.any(axis=1)
    t_in = t[k_in]
    t_out = np.where(has_exit, t[np.argmax(out_after, axis=1)], np.inf)
    first_run = (kk >= k_in[:, None]) & np.where(has_exit[:, None], kk < np.argmax(out_after, axis=1)[:, None], True)
    lo = np.where(first_run, tr.along[rows] - tr.ext_lon[rows], np.inf).min(axis=1)
    hi = np.where(first_run, tr.along[rows] + tr.ext_lon[rows], -np.inf).max(axis=1)
    vmax_in = p.cruise_speed
    # the ego clears no faster than the route's caps (turns) ahead let it
    vmax_out = max(min(p.junction_speed, float(corridor.cap[corridor.s >= s_c].min(initial=p.junction_speed))), 2.0)
    t_e_in = time_to_cover(lo - s_f, v, vmax_in, p.max_accel)
    t_e_out = time_to_cover(hi - s_f + ego.state.length, v, vmax_out, p.max_accel)
    gated = np.zeros(len(rows), dtype=bool)
    if gate_s is not None:
        region_end = (junction.exit_s if junction is not None and junction.exit_s > gate_s else gate_s + 15.0) + 10.0
        gated = (lo > gate_s - 3.0) & (lo < region_end)
    elif yield_inside:
        gated = lo < junction.exit_s + 10.0
    horizon = np.where(gated, p.gate_horizon_s, p.prediction_horizon_s)
    buf = np.where(gated, p.gate_buffer_s, p.conflict_buffer_s)
    # where it first touches the path must be ahead of the front bumper (the path it then sweeps may
    # run back past us: a foe crossing diagonally in front)
    entry = tr.along[rows, k_in] - tr.ext_lon[rows, k_in]
    conflict = (t_in <= horizon) & (t_e_in < t_out + buf) & (t_e_out > t_in - buf) & (entry > s_f - 0.5)
    out = []
    for q in np.flatnonzero(conflict):
        r = rows[q]
        if gated[q] and gate_s is None and yielding and p.foe_accel > 0 and tr.moving[r] and not tr.is_ped[r]:
            # already past a permissive line, inside the junction: stopping here can leave the ego in the
            # foe's swept path (SUMO's left-turn wait points are too tight for our boxes: Town05_long_003).
            # If the ego clears before the foe arrives at its present speed, clearing is the safer move.
            t_i = float(t_in[q])
            v0 = float(tr.speed[r])
            vc = max(v0, p.foe_max_speed)
            t_a = min(t_i, (vc - v0) / p.foe_accel)
            dist_in = v0 * t_a + 0.5 * p.foe_accel * t_a * t_a + vc * (t_i - t_a)
            if tr.kind[r] == int(ActorKind.BICYCLE):
                dist_in = v0 * t_i  # predicted at constant speed already
            if float(t_e_out[q]) + p.conflict_buffer_s < dist_in / max(v0, 1e-3):
                continue
        gap = p.min_gap_pedestrian_m if tr.is_ped[r] else p.min_gap_vehicle_m
        stop = float(lo[q]) - gap
        hz = ACTOR_HAZARD[int(tr.kind[r])]
        if gated[q]:
            if gate_s is not None:
                stop = min(stop, gate_s - p.stop_line_margin_m)
            hz = Hazard.YIELD
        elif not in_now[r] and stop < s_f and t_in[q] > 0.0:
            # it has not reached the path yet and we cannot stop before its entry: the earlier
            # stop we can still make is right here (a crossing actor is gone in a few seconds)
            stop = s_f
        out.append(Constraint(stop, 0.0, hz, tr.ids[r]))
    return out


def beside_constraints(tr: Tracks, ego: EgoOnRoute, p: ExpertParams) -> list[Constraint]:
    """Fall in behind a vehicle beside us (outside the corridor now) that the ego's own path sweeps into.

    Checked within ``side_horizon_s``, time-synchronously against the ego moving on at its speed (e.g. a
    lane change the route blends in). Vehicles wholly behind are left out: braking in front of a follower
    is how the ego got rear-ended; the gap check before a lane change keeps followers clear instead.
    """
    width, length = ego.state.width, ego.state.length
    lat, along, ext_lon = tr.lat, tr.along, tr.ext_lon
    thr = 0.5 * width + tr.ext_lat + tr.margin[:, None]
    side = tr.same & ~tr.leader & ~tr.is_ped & ~tr.parked & (np.abs(lat[:, 0]) >= thr[:, 0]) \
        & (along[:, 0] + ext_lon[:, 0] > ego.centre_s - 0.5 * length) & (along[:, 0] < ego.front_s + 30.0)
    if not side.any():
        return []
    ks = tr.t <= p.side_horizon_s + 1e-9
    rows = np.flatnonzero(side)
    s_ego_t = ego.centre_s + ego.speed * tr.t[ks]
    hit = (np.abs(lat[rows][:, ks]) < thr[rows][:, ks]) \
        & (np.abs(along[rows][:, ks] - s_ego_t[None, :]) < 0.5 * length + ext_lon[rows][:, ks] + 1.0)
    out = []
    for q in np.flatnonzero(hit.any(axis=1)):
        r = rows[q]
        out.append(Constraint(float(along[r, 0] - ext_lon[r, 0]), max(float(tr.speed[r] * tr.cos0[r]), 0.0),
                              ACTOR_HAZARD[int(tr.kind[r])], tr.ids[r], follow=True, gap=p.min_gap_vehicle_m))
    return out


def cone_constraints(tr: Tracks, ego: EgoOnRoute, corridor: Corridor, p: ExpertParams) -> list[Constraint]:
    """The hazard cone straight ahead (TransFuser/NEAT): ``max(10 m, 3 v)`` within the half angle.

    Pedestrians in it are stopped for, vehicles moving our way followed. Off in turns, where the
    corridor is the better test and the cone would point off the road.
    """
    s_c, v = ego.centre_s, ego.speed
    cor_s, cor_h = corridor.s, corridor.heading
    cone_len = max(p.cone_min_m, p.cone_time_s * v)
    turn = abs(float(np.unwrap(cor_h[[0, min(int(np.searchsorted(cor_s, s_c + cone_len)), len(cor_h) - 1)]])[1]
                     - cor_h[0]))
    if turn >= math.radians(p.cone_max_turn_deg):
        return []
    e = ego.state
    L, W = tr.length, tr.width
    ex, ey = e.to_ego(tr.x, tr.y)
    dy_e = tr.yaw - e.yaw
    ce, se = np.cos(dy_e), np.abs(np.sin(dy_e))
    e_lon = 0.5 * L * np.abs(ce) + 0.5 * W * se
    e_lat = 0.5 * L * se + 0.5 * W * np.abs(ce)
    front = ex - 0.5 * e.length - e_lon
    tan_cone = math.tan(math.radians(p.cone_half_angle_deg))
    cos_same = math.cos(math.radians(p.same_direction_deg))
    in_cone = (front > -0.5) & (front < cone_len) & (np.abs(ey) < tan_cone * np.maximum(ex, 0.0) + 1.0) \
        & (np.abs(ey) < 0.5 * e.width + e_lat + tr.margin) & (tr.is_ped | (ce > cos_same)) & ~tr.parked
    out = []
    for r in np.flatnonzero(in_cone & ~tr.leader):
        if tr.is_ped[r]:
            out.append(Constraint(ego.front_s + float(front[r]) - p.min_gap_pedestrian_m, 0.0, Hazard.PEDESTRIAN,
                                  tr.ids[r]))
        else:
            out.append(Constraint(ego.front_s + float(front[r]), max(float(tr.speed[r] * ce[r]), 0.0),
                                  ACTOR_HAZARD[int(tr.kind[r])], tr.ids[r], follow=True, gap=p.min_gap_vehicle_m))
    return out


def blocked_exit_constraints(leaders: list[Constraint], junction: Junction | None, controls: list[TrafficControl],
                             ego: EgoOnRoute, p: ExpertParams) -> list[Constraint]:
    """Do not enter a junction it cannot clear: a leader that will still stand just beyond its exit.

    ``leaders`` are the leader constraints (rear route position, speed along the route, actor id);
    the ego is kept at the junction entry (its first stop line).
    """
    s_f = ego.front_s
    if not (junction is not None and junction.entry_s > s_f - 0.5 and junction.entry_s - s_f < p.corridor_length_m
            and leaders):
        return []
    need = junction.exit_s + ego.state.length + p.junction_exit_clear_m
    entry = junction.entry_s
    for c in controls:
        if c.junction == junction.id and abs(c.s - junction.entry_s) < 15.0:
            entry = min(entry, float(c.s))
    for lead in leaders:
        rear, vl = lead.s, lead.v
        if entry < rear < need and vl < p.blocked_speed and rear + vl * p.blocked_horizon_s < need:
            return [Constraint(entry - p.stop_line_margin_m, 0.0, Hazard.JUNCTION_BLOCKED, lead.actor)]
    return []
