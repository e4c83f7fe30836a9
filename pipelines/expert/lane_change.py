"""Constraint producer for the lane changes the route blends in: wait before the change while the target lane has no gap.

Before the change starts, every vehicle in the target lane is predicted to the moment the ego's
side first reaches that lane and to the moment its centre crosses into it (SUMO's traffic sees
it there from then on); a follower must then still have ``lane_change_follower_gap_s`` plus the
room to brake to the ego's speed, a leader ``min_gap`` ahead. Once committed the change goes on
(braking mid-change in front of a follower is what caused the rear-ends), with one exception: an
ego that is still slower than ``lane_change_recheck_speed`` with its centre not yet across (it
stopped behind a queue past its commit point and now restarts, or crawls) checks the target lane
again the same way before it moves on, and stops where it is while there is no gap. Until its centre
crosses, SUMO's traffic in the target lane does not see it, so holding there is safe and going on
is not (``A10KW_short_000``: ``car111`` came up the target lane at 14 m/s as the ego restarted).
"""

from __future__ import annotations

import math

import numpy as np

from pipelines.expert.corridor import EgoOnRoute, RouteIndex
from pipelines.expert.decision import Constraint, Hazard
from pipelines.expert.envelope import time_to_cover
from pipelines.expert.params import ExpertParams
from pipelines.world.route import RoutePlan
from pipelines.world.state import ActorKind, WorldState


def lane_change_constraints(state: WorldState, plan: RoutePlan, index: RouteIndex, ego: EgoOnRoute, waiting_s0: float,
                            p: ExpertParams) -> tuple[list[Constraint], float]:
    """``([stop before the change], its start s)`` when the ego must wait before a lane change, else ``([], -inf)``.

    ``waiting_s0`` is the change the ego already waits before (the memory): it keeps waiting even
    where a late stop would otherwise count as "too late to wait".
    """
    if not (plan.lane_changes and len(state.actors)):
        return [], -math.inf
    e = ego.state
    A = state.actors
    s_c, v = ego.centre_s, ego.speed
    half = 0.5 * e.length
    s_f = s_c + half
    cos_same = math.cos(math.radians(p.same_direction_deg))
    for lc in plan.lane_changes:
        # the ego's side reaches the target lane at w_in of the blend: until then it is still in its
        # lane and can wait (half-way there), after that the change goes on
        w_in = max(0.5 - 0.5 * e.width / max(lc.offset, 1e-6), 0.0)
        s_wait = lc.s0 + 0.5 * w_in * (lc.s1 - lc.s0)
        s_mid = 0.5 * (lc.s0 + lc.s1)  # the ego's centre crosses into the target lane
        if s_c > s_wait + p.lane_change_commit_m:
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
        lo_s, hi_s = s_c - p.lane_change_lookbehind_m, lc.s1 + 10.0
        cand = (A.kind != int(ActorKind.PEDESTRIAN)) & ~A.parked \
            & ((A.x - e.x) ** 2 + (A.y - e.y) ** 2 < (hi_s - lo_s + 10.0) ** 2)
        rows = np.flatnonzero(cand)
        if not rows.size:
            continue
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
        in_lane = (np.abs(lat - lc.side * lc.offset * (1.0 - w)) < 0.5 * lc.to_width) & (cos_h > cos_same) \
            & (along > lo_s) & (along < hi_s)
        if not in_lane.any():
            continue
        # the ego, accelerating from its speed, when its side first reaches the target lane (intrusion)
        # and when its centre crosses into it (SUMO's traffic sees it there from then on); in between
        # a vehicle of that lane must not be beside it, so it must be on the same side at both times
        # (a moment already passed, mid-change, is now)
        checks = []
        for s_at in (lc.s0 + w_in * (lc.s1 - lc.s0), s_mid):
            s_at = max(s_at, s_c)
            d_at = s_at - s_c
            checks.append((float(time_to_cover(d_at, v, p.cruise_speed, p.max_accel)),
                           min(math.sqrt(v * v + 2.0 * p.max_accel * d_at), max(p.cruise_speed, v)), s_at))
        # a vehicle of the target lane must be clear behind or ahead of the ego already at the intrusion,
        # and at the crossing a follower must have its time gap plus the room to brake to our speed
        (t0, _v0, s0_), (t1, v1, s1_) = checks
        for q in np.flatnonzero(in_lane):
            r = rows[q]
            vr = max(float(A.speed[r] * cos_h[q]), 0.0)
            half_a = 0.5 * float(A.length[r])
            # gaps: how far its front is behind our rear / its rear ahead of our front, at both times
            behind0 = s0_ - half - (float(along[q]) + half_a + vr * t0)
            behind1 = s1_ - half - (float(along[q]) + half_a + vr * t1)
            ahead0 = float(along[q]) - half_a + vr * t0 - (s0_ + half)
            ahead1 = float(along[q]) - half_a + vr * t1 - (s1_ + half)
            need_follower = vr * p.lane_change_follower_gap_s \
                + max(vr - v1, 0.0) ** 2 / (2.0 * p.lane_change_follower_decel) + p.min_gap_vehicle_m
            need_leader = p.min_gap_vehicle_m + max(v1 - vr, 0.0) ** 2 / (2.0 * p.comfort_decel)
            ok = (behind0 >= p.min_gap_vehicle_m and behind1 >= need_follower) \
                or (ahead0 >= p.min_gap_vehicle_m and ahead1 >= need_leader)
            if not ok:
                return [Constraint(stop_front, 0.0, Hazard.LANE_CHANGE, A.ids[int(r)])], lc.s0
    return [], -math.inf
