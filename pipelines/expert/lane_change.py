"""Constraint producer for the lane changes the route blends in and the merges it arrives through: wait while the lane joined has no gap.

Before the change starts, every vehicle in the target lane is predicted to the moment the ego's
side first reaches that lane and to the moment its centre crosses into it (SUMO's traffic sees
it there from then on); a follower must then still have ``lane_change_follower_gap_s`` plus the
room to brake to the ego's speed, a leader ``min_gap`` ahead. The ego waits with its centre half-way
to where its side enters the target lane, on a brisk change (shorter than about 23 m) earlier, where
its front is not yet there (SUMO puts the ego on the lane its front bumper is on), and on a change
that begins right at a merge, before the merge point while it can still stop there. Once committed the change goes on
(braking mid-change in front of a follower is what caused the rear-ends), with one exception: an
ego that is still slower than ``lane_change_recheck_speed`` with its centre not yet across (it
stopped behind a queue past its commit point and now restarts, or crawls) checks the target lane
again the same way before it moves on, and stops where it is while there is no gap. Until its centre
crosses, SUMO's traffic in the target lane does not see it, so holding there is safe and going on
is not (``A10KW_short_000``: ``car111`` came up the target lane at 14 m/s as the ego restarted).

Vehicles still on a lane that merges into the target lane (:class:`~pipelines.world.route.Merge`,
the other approach of the junction just passed, within ``merge_lookbehind_m`` of the merge point)
count as the target lane's followers: each is placed in the target lane as far before the merge point
as it still has to drive to it (``A10KW_long_001``: ``rampWest.9`` came up the ramp that feeds the
target lane at 11 m/s and hit the ego's rear as it changed lanes just past the merge). The same
check guards a merge the route arrives through (two lanes into the ego's own lane, where the other
approach does not yield to the route's): the ego then waits at the junction's stop line
(``Hazard.YIELD``) while a vehicle on the other approach would have no gap behind or ahead of it.
"""

from __future__ import annotations

import math

import numpy as np

from pipelines.expert.corridor import EgoOnRoute, RouteIndex
from pipelines.expert.decision import Constraint, Hazard
from pipelines.expert.envelope import time_to_cover
from pipelines.expert.params import ExpertParams
from pipelines.world.route import Merge, RoutePlan
from pipelines.world.state import ActorKind, Actors, WorldState


def _along_polyline(shape: np.ndarray, x: float, y: float) -> tuple[float, float]:
    """(position of the nearest point of ``shape`` to (x, y) along it, the length of ``shape``)."""
    a, b = shape[:-1], shape[1:]
    ab = b - a
    seg = np.hypot(ab[:, 0], ab[:, 1])
    t = np.clip(((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / np.maximum(seg * seg, 1e-12), 0.0, 1.0)
    d2 = (a[:, 0] + t * ab[:, 0] - x) ** 2 + (a[:, 1] + t * ab[:, 1] - y) ** 2
    k = int(np.argmin(d2))
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    return float(cum[k] + t[k] * seg[k]), float(cum[-1])


def merging_vehicles(A: Actors, merge: Merge, p: ExpertParams) -> list[tuple[int, float, float]]:
    """The vehicles on ``merge``'s feeder lanes, placed in the lane they join: ``(actor row, route position, speed)``.

    The route position is that of the vehicle's centre as if it were in the joined lane already,
    as far before the merge point as it still has to drive to it (along its lanes); its speed is
    its speed along its lane. Vehicles farther than ``merge_lookbehind_m`` from the merge point are
    left out, and so are vehicles standing (slower than ``moving_speed``) with their front not yet
    at it: they are neither in the joined lane nor moving into it.
    """
    if len(A) == 0 or not merge.feeders:
        return []
    feeders = {f.lane: f for f in merge.feeders}
    out = []
    for r, lane in enumerate(A.lane):
        f = feeders.get(lane)
        if f is None or A.parked[r] or A.kind[r] == int(ActorKind.PEDESTRIAN) or len(f.shape) < 2:
            continue
        pos, length = _along_polyline(f.shape, float(A.x[r]), float(A.y[r]))
        to_go = f.to_merge + max(length - pos, 0.0)
        if to_go > p.merge_lookbehind_m or (A.speed[r] < p.moving_speed and to_go > 0.5 * float(A.length[r])):
            continue
        out.append((r, merge.s - to_go, float(A.speed[r])))
    return out


def _crossing_times(s_in: float, s_mid: float, s_c: float, v: float, p: ExpertParams) -> list[tuple[float, float, float]]:
    """``(time, speed, centre position)`` of the ego, accelerating from its speed, when its side first reaches the
    lane joined (``s_in``) and when its centre is across (``s_mid``); a moment already passed is now."""
    checks = []
    for s_at in (s_in, s_mid):
        s_at = max(s_at, s_c)
        d_at = s_at - s_c
        checks.append((float(time_to_cover(d_at, v, p.cruise_speed, p.max_accel)),
                       min(math.sqrt(v * v + 2.0 * p.max_accel * d_at), max(p.cruise_speed, v)), s_at))
    return checks


def _gap_ok(along: float, vr: float, half_a: float, checks, half: float, p: ExpertParams) -> bool:
    """Whether a vehicle of the lane joined, centre at ``along`` moving on at ``vr``, leaves the ego its gap.

    It must be clear behind or ahead of the ego already when the ego's side enters that lane, and when
    the ego's centre is across a follower must have its time gap plus the room to brake to the ego's
    speed, a leader ``min_gap`` plus the room for the ego to brake to its speed.
    """
    (t0, _v0, s0_), (t1, v1, s1_) = checks
    # gaps: how far its front is behind our rear / its rear ahead of our front, at both times
    behind0 = s0_ - half - (along + half_a + vr * t0)
    behind1 = s1_ - half - (along + half_a + vr * t1)
    ahead0 = along - half_a + vr * t0 - (s0_ + half)
    ahead1 = along - half_a + vr * t1 - (s1_ + half)
    need_follower = vr * p.lane_change_follower_gap_s \
        + max(vr - v1, 0.0) ** 2 / (2.0 * p.lane_change_follower_decel) + p.min_gap_vehicle_m
    need_leader = p.min_gap_vehicle_m + max(v1 - vr, 0.0) ** 2 / (2.0 * p.comfort_decel)
    return (behind0 >= p.min_gap_vehicle_m and behind1 >= need_follower) \
        or (ahead0 >= p.min_gap_vehicle_m and ahead1 >= need_leader)


def lane_change_constraints(state: WorldState, plan: RoutePlan, index: RouteIndex, ego: EgoOnRoute, waiting_s0: float,
                            p: ExpertParams) -> tuple[list[Constraint], float]:
    """``([stop before the change or merge], its key)`` when the ego must wait, else ``([], -inf)``.

    The key is a lane change's start s, or a merge's s for a merge the route arrives through.
    ``waiting_s0`` is the key the ego already waits before (the memory): it keeps waiting even
    where a late stop would otherwise count as "too late to wait".
    """
    merges = plan.merges
    if not ((plan.lane_changes or merges) and len(state.actors)):
        return [], -math.inf
    out = _lane_changes(state, plan, index, ego, waiting_s0, merges, p)
    if out[0]:
        return out
    return _arrival_merges(state, ego, waiting_s0, merges, p)


def _lane_changes(state: WorldState, plan: RoutePlan, index: RouteIndex, ego: EgoOnRoute, waiting_s0: float,
                  merges: tuple[Merge, ...], p: ExpertParams) -> tuple[list[Constraint], float]:
    """The wait before the route's lane changes (see the module's docstring)."""
    e = ego.state
    A = state.actors
    s_c, v = ego.centre_s, ego.speed
    half = 0.5 * e.length
    s_f = s_c + half
    cos_same = math.cos(math.radians(p.same_direction_deg))
    for lc in plan.lane_changes:
        # the ego's side reaches the target lane at w_in of the blend: until then it is still in its
        # lane and can wait (half-way there), after that the change goes on. Its front leads: on a
        # brisk change it waits where its front is not yet at w_in (SUMO places the ego on the lane
        # its front bumper is on: on A10KW_long_001's 4.8 m change an ego waiting with its front
        # across was seen in the target lane, and rampWest.9, braking for it there, changed lanes
        # into the ego's real one)
        w_in = max(0.5 - 0.5 * e.width / max(lc.offset, 1e-6), 0.0)
        s_wait = min(lc.s0 + 0.5 * w_in * (lc.s1 - lc.s0), lc.s0 + w_in * (lc.s1 - lc.s0) - half)
        # traffic joining the target lane at its start (a merge just passed): its vehicles are the target lane's
        joins = [m for m in merges if m.lane_change and m.lane == lc.to_lane and m.s <= lc.s0 + 1e-6]
        merge = max(joins, key=lambda m: m.s) if joins else None
        s_mid = 0.5 * (lc.s0 + lc.s1)  # the ego's centre crosses into the target lane
        stop_front = None
        if merge is not None and s_wait - half < merge.s + p.min_gap_vehicle_m:
            # a change that begins right at the merge: waiting at s_wait the ego would stand across the start of
            # the lane it leaves, which the merging traffic may need (A10KW_long_001: rampWest.9, bound for the
            # ego's lane, stood at the end of the 8 m target lane waiting for the ego to clear it while the ego
            # waited for it there): it waits before the merge point instead while it can still stop there
            s_early = merge.s - p.stop_line_margin_m - half
            d_stop = s_early - s_c
            if d_stop > p.corridor_length_m:
                break
            if s_c <= s_early + p.lane_change_commit_m and (
                    abs(waiting_s0 - lc.s0) < 1e-6 or v <= 1.0
                    or v * v / (2.0 * max(d_stop, 0.01)) <= p.lane_change_abort_decel):
                stop_front = s_early + half
        if stop_front is not None:
            pass  # waits before the merge point
        elif s_c > s_wait + p.lane_change_commit_m:
            if s_c >= s_mid or v >= p.lane_change_recheck_speed:
                continue  # under way: it goes on
            # committed but slow and not yet across (a restart from a stop mid-change): check again, and
            # if there is no gap stop comfortably where it is
            stop_front = s_f + v * v / (2.0 * p.comfort_decel)
        else:
            stop_front = s_wait + half
            d_stop = stop_front - s_f
            if d_stop > p.corridor_length_m:
                break
            waiting = abs(waiting_s0 - lc.s0) < 1e-6
            if not waiting and v > 1.0 and v * v / (2.0 * max(d_stop, 0.01)) > p.lane_change_abort_decel:
                continue  # a late surprise: stopping half-way would be worse than going
        # the target lane's vehicles: (actor row, route position of the centre, speed along the route)
        lo_s, hi_s = s_c - p.lane_change_lookbehind_m, lc.s1 + 10.0
        in_lane: list[tuple[int, float, float]] = []
        cand = (A.kind != int(ActorKind.PEDESTRIAN)) & ~A.parked \
            & ((A.x - e.x) ** 2 + (A.y - e.y) ** 2 < (hi_s - lo_s + 10.0) ** 2)
        rows = np.flatnonzero(cand)
        if rows.size:
            k0 = max(int(np.searchsorted(plan.s, lo_s)) - 1, 0)
            k1 = min(int(np.searchsorted(plan.s, hi_s)) + 2, len(plan.s))
            pts, ss, tan = plan.points[k0:k1], plan.s[k0:k1], index.tangent[k0:k1]
            d2 = (A.x[rows, None] - pts[:, 0]) ** 2 + (A.y[rows, None] - pts[:, 1]) ** 2
            j = np.argmin(d2, axis=1)
            rx, ry = A.x[rows] - pts[j, 0], A.y[rows] - pts[j, 1]
            along = ss[j] + rx * tan[j, 0] + ry * tan[j, 1]
            lat = tan[j, 0] * ry - tan[j, 1] * rx
            w = np.clip((along - lc.s0) / max(lc.s1 - lc.s0, 1e-6), 0.0, 1.0)
            cos_h = np.cos(A.yaw[rows] - index.heading[k0 + j])
            here = (np.abs(lat - lc.side * lc.offset * (1.0 - w)) < 0.5 * lc.to_width) & (cos_h > cos_same) \
                & (along > lo_s) & (along < hi_s)
            in_lane = [(int(rows[q]), float(along[q]), max(float(A.speed[rows[q]] * cos_h[q]), 0.0))
                       for q in np.flatnonzero(here)]
        # and the vehicles still on a lane that merges into the target lane at its start, as its followers
        if merge is not None:
            in_lane += [c for c in merging_vehicles(A, merge, p) if c[1] > lo_s]
        if not in_lane:
            continue
        # the ego, accelerating from its speed, when its side first reaches the target lane (intrusion)
        # and when its centre crosses into it (SUMO's traffic sees it there from then on); in between
        # a vehicle of that lane must not be beside it, so it must be on the same side at both times
        checks = _crossing_times(lc.s0 + w_in * (lc.s1 - lc.s0), s_mid, s_c, v, p)
        for r, along_r, vr in in_lane:
            if not _gap_ok(along_r, vr, 0.5 * float(A.length[r]), checks, half, p):
                return [Constraint(stop_front, 0.0, Hazard.LANE_CHANGE, A.ids[r])], lc.s0
    return [], -math.inf


def _arrival_merges(state: WorldState, ego: EgoOnRoute, waiting_s0: float, merges: tuple[Merge, ...],
                    p: ExpertParams) -> tuple[list[Constraint], float]:
    """The wait at the stop line of a merge junction the route arrives through into a lane another approach feeds.

    The ego's front enters the joined lane at the merge point and SUMO's traffic sees it there once
    its centre is across; the other approach's vehicles must leave it the gap a lane change needs. Past
    its stop line (plus ``lane_change_commit_m``) the ego goes on, unless it is slower than
    ``lane_change_recheck_speed`` with its front not yet at the merge point: then it stops where it is.
    """
    A = state.actors
    s_c, v = ego.centre_s, ego.speed
    half = ego.half_length
    s_f = ego.front_s
    for m in merges:
        if m.lane_change or s_f >= m.s:
            continue
        stop_line = m.entry_s - p.stop_line_margin_m
        if s_f > stop_line + p.lane_change_commit_m:
            if v >= p.lane_change_recheck_speed:
                continue  # under way into the merge: it goes on
            stop_front = s_f + v * v / (2.0 * p.comfort_decel)
        else:
            stop_front = stop_line
            d_stop = stop_front - s_f
            if d_stop > p.corridor_length_m:
                break
            waiting = abs(waiting_s0 - m.s) < 1e-6
            if not waiting and v > 1.0 and v * v / (2.0 * max(d_stop, 0.01)) > p.lane_change_abort_decel:
                continue  # a late surprise: stopping at the line would be worse than going
        merging = [c for c in merging_vehicles(A, m, p) if c[1] > s_c - p.lane_change_lookbehind_m]
        if not merging:
            continue
        checks = _crossing_times(m.s - half, m.s, s_c, v, p)
        for r, along_r, vr in merging:
            if not _gap_ok(along_r, vr, 0.5 * float(A.length[r]), checks, half, p):
                return [Constraint(stop_front, 0.0, Hazard.YIELD, A.ids[r])], m.s
    return [], -math.inf
