"""The privileged rule-based expert pi*: WorldState + RoutePlan -> ExpertAction.

In the spirit of the TransFuser/NEAT autopilot (DESIGN section 2), extended so that it
does not cause junction collisions (DESIGN section 7):

* **lateral**: pure pursuit on a look-ahead point of the route polyline, measured from
  the rear axle of the ego's kinematic bicycle (the "angle to the next waypoints");
* **longitudinal**: a target speed, then a P controller on speed with an exact
  feed-forward through :class:`~pipelines.world.kinematics.VehicleModel` (no integrator,
  so the expert stays a pure function of state, route and memory);
* the **target speed** is the minimum of the cruise speed and a set of constraints, each
  "be at most ``v`` from route position ``s`` on" reached with a comfortable braking
  profile ``sqrt(v^2 + 2 b d)``:

  - route shape: lane speed limit, the junction cap inside junctions, the turn cap
    ``sqrt(a_lat / curvature)``;
  - signals (``WorldState.controls``): red -> stop before the line unless that needs more
    than ``red_commit_decel``; yellow -> stop only when it needs at most
    ``yellow_go_decel`` (otherwise go: it cannot stop comfortably);
  - stop signs: stop before the line until a full stop (< ``stop_sign_speed``) was made
    with the front within ``stop_zone_m`` of it, then treat the line as a yield;
  - leaders (vehicles and two-wheelers in the route corridor ahead moving our way, and in
    the hazard cone ``max(10 m, 3 v)`` within 30 deg straight ahead): time-gap following,
    stop ``min_gap`` behind a stopped one;
  - space-time conflicts: every other nearby actor (crossing or oncoming vehicles,
    two-wheelers, pedestrians) is extrapolated at constant velocity; if it will occupy the
    route corridor ahead at a time that overlaps the ego's own passage (ego modelled as
    accelerating from its current speed: "if I go now"), stop before the conflict point;
  - permissive links (lowercase ``g``, ``m``, ``o``, yield junctions, a stop sign already
    served): the same conflict test with a longer horizon and margin, and the stop point
    moved back to the stop line, so that the ego never enters in front of a foe with
    priority, and pedestrians on crossings are yielded to;
  - a blocked exit: a leader that will still occupy the space just beyond the next
    junction keeps the ego at the junction entry;
  - lane changes the route blends in (``RoutePlan.lane_changes``): before the change
    starts, every vehicle in the target lane is predicted to the moment the ego's centre
    crosses into that lane (the moment SUMO's traffic starts to see it there); a follower
    must then still have ``lane_change_follower_gap_s`` plus the room to brake to the
    ego's speed, a leader ``min_gap`` ahead, otherwise the ego waits before the change.
    Once committed the change goes on (braking mid-change in front of a follower is
    what caused the rear-ends).

The only hidden state is :class:`ExpertMemory` (the stop-sign latch), passed in and
returned explicitly; ``act`` never mutates its inputs. Anything derived from the route
alone (curvature caps, junction intervals) is cached per RoutePlan object.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from pipelines.expert.params import ExpertParams
from pipelines.world.kinematics import VehicleModel
from pipelines.world.route import RoutePlan
from pipelines.world.state import ActorKind, Control, ControlKind, WorldState


class ActionClass(IntEnum):
    """The student's discrete action.

    * ``STOP``: target speed below ``STOP_CLASS_SPEED``, or the binding constraint ends at
      standstill (stop line, stopped leader, crossing actor) and already slows the ego
      below ``slow_ratio * cruise_speed`` (braking to stop);
    * ``SLOW``: target speed below ``slow_ratio * cruise_speed`` for any other reason
      (turn, junction, moving leader, speed limit);
    * ``GO``: otherwise.
    """

    GO = 0
    SLOW = 1
    STOP = 2


STOP_CLASS_SPEED = 1.0  # m/s


class Hazard(IntEnum):
    """Why the target speed is what it is (the binding constraint)."""

    NONE = 0
    RED_LIGHT = 1
    YELLOW_LIGHT = 2
    STOP_SIGN = 3
    YIELD = 4  # a foe with priority (vehicle or pedestrian) at a permissive link
    VEHICLE = 5
    PEDESTRIAN = 6
    TWO_WHEELER = 7
    JUNCTION_BLOCKED = 8
    TURN = 9
    JUNCTION = 10
    SPEED_LIMIT = 11
    ROUTE_END = 12
    LANE_CHANGE = 13  # no safe gap in the lane the route changes to: wait before the change


_ACTOR_HAZARD = {int(ActorKind.VEHICLE): Hazard.VEHICLE, int(ActorKind.MOTORCYCLE): Hazard.TWO_WHEELER,
                 int(ActorKind.BICYCLE): Hazard.TWO_WHEELER, int(ActorKind.PEDESTRIAN): Hazard.PEDESTRIAN}


@dataclass(frozen=True)
class ExpertMemory:
    """The expert's only state between calls: the stop-sign latch and the lane-change wait.

    ``stop_served_s`` is the route position (arc length) of the last stop-sign line at
    which the ego made its full stop; stop lines at or before it are treated as yields.
    Route positions only grow along a route, so one number is enough.
    """

    stop_served_s: float = -math.inf
    # start (arc length) of the route's lane change the ego decided to wait before: once waiting it
    # keeps waiting until the target lane has a gap (the "too late to wait" exception no longer applies)
    lane_change_wait_s0: float = -math.inf


@dataclass(frozen=True)
class ExpertAction:
    waypoints: np.ndarray  # (n_waypoints, 2) ego frame (x forward, y left), every waypoint_dt_s
    target_speed: float  # m/s
    control: Control
    action_class: ActionClass
    hazard: Hazard
    hazard_actor: str  # actor id for actor hazards; tls id / junction id for controls; "" otherwise
    hazard_distance: float  # front bumper to the binding constraint's point along the route, m (inf: none)
    desired_accel: float  # m/s^2 the longitudinal controller asks for


@dataclass(frozen=True)
class _PlanIndex:
    tangent: np.ndarray  # (N, 2) unit tangents (chord-smoothed)
    heading: np.ndarray  # (N,)
    cap: np.ndarray  # (N,) speed cap of the route shape at each point
    cap_reason: np.ndarray  # (N,) Hazard of the cap
    junction_s0: np.ndarray  # entry / exit arc lengths of the junctions crossed, in order
    junction_s1: np.ndarray
    junction_id: tuple[str, ...]


@dataclass
class _Constraint:
    s: float  # route position (of the ego's front bumper) from which the speed is limited
    v: float  # the limit from there on
    hazard: Hazard
    actor: str
    follow: bool = False  # a moving leader: time-gap law instead of the braking envelope
    gap: float = 0.0  # standstill gap for a follow constraint


class Expert:
    """``Expert(params).act(state, plan, memory) -> (ExpertAction, ExpertMemory)``."""

    def __init__(self, params: ExpertParams | None = None, vehicle: VehicleModel | None = None):
        self.params = params or ExpertParams()
        self.vehicle = vehicle or VehicleModel()
        p = self.params
        self._t = np.arange(0.0, p.gate_horizon_s + 1e-9, p.prediction_dt_s)
        self._cos_same = math.cos(math.radians(p.same_direction_deg))
        self._tan_cone = math.tan(math.radians(p.cone_half_angle_deg))
        self._index_cache: dict[int, tuple[RoutePlan, _PlanIndex]] = {}

    # ------------------------------------------------------------------ plan
    def _index(self, plan: RoutePlan) -> _PlanIndex:
        hit = self._index_cache.get(id(plan))
        if hit is not None and hit[0] is plan:
            return hit[1]
        idx = self._build_index(plan)
        if len(self._index_cache) > 16:
            self._index_cache.clear()
        self._index_cache[id(plan)] = (plan, idx)
        return idx

    def _build_index(self, plan: RoutePlan) -> _PlanIndex:
        p = self.params
        pts, s = plan.points, plan.s
        n = len(s)
        if n < 2:
            raise ValueError(f"route {plan.route.id}: the plan has {n} point(s); at least 2 are needed")
        half = 0.5 * p.curvature_window_m
        lo = np.clip(np.searchsorted(s, s - half, side="left"), 0, n - 1)
        hi = np.clip(np.searchsorted(s, s + half, side="right") - 1, 0, n - 1)
        # chords over the window: robust to the tiny segments where lane pieces join
        tan = pts[hi] - pts[lo]
        norm = np.hypot(tan[:, 0], tan[:, 1])
        tan = tan / np.maximum(norm, 1e-9)[:, None]
        heading = np.arctan2(tan[:, 1], tan[:, 0])
        a = pts - pts[lo]
        b = pts[hi] - pts
        la, lb = np.hypot(a[:, 0], a[:, 1]), np.hypot(b[:, 0], b[:, 1])
        ang = np.abs(np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(1)))
        ok = (la > 0.3) & (lb > 0.3)
        kappa = np.where(ok, ang / np.maximum(0.5 * (la + lb), 1e-6), 0.0)
        cap = np.full(n, p.cruise_speed)
        reason = np.full(n, int(Hazard.NONE), dtype=np.int8)
        v_turn = np.sqrt(p.max_lateral_accel / np.maximum(kappa, 1e-9))
        m = v_turn < cap
        cap[m], reason[m] = v_turn[m], int(Hazard.TURN)
        j0, j1, jid = [], [], []
        for sp in plan.spans:
            inside = (s >= sp.s0 - 1e-6) & (s <= sp.s1 + 1e-6)
            if sp.junction:
                m = inside & (cap > p.junction_speed)
                cap[m], reason[m] = p.junction_speed, int(Hazard.JUNCTION)
                if jid and jid[-1] == sp.junction and abs(j1[-1] - sp.s0) < 1.0:
                    j1[-1] = sp.s1
                else:
                    j0.append(sp.s0)
                    j1.append(sp.s1)
                    jid.append(sp.junction)
            if p.respect_speed_limit and sp.speed_limit > 0:
                m = inside & (cap > sp.speed_limit)
                cap[m], reason[m] = sp.speed_limit, int(Hazard.SPEED_LIMIT)
        return _PlanIndex(tan, heading, cap, reason, np.array(j0), np.array(j1), tuple(jid))

    # ------------------------------------------------------------------ helpers
    def _time_to_cover(self, d, v0: float, vmax: float):
        """Seconds for the ego front to advance ``d`` metres, accelerating from ``v0`` up to ``vmax``."""
        a = self.params.max_accel
        d = np.maximum(np.asarray(d, dtype=np.float64), 0.0)
        vmax = max(vmax, v0, 0.5)
        t1 = (vmax - v0) / a
        d1 = v0 * t1 + 0.5 * a * t1 * t1
        t_acc = (np.sqrt(v0 * v0 + 2.0 * a * d) - v0) / a
        return np.where(d <= d1, t_acc, t1 + (d - d1) / vmax)

    # ------------------------------------------------------------------ main
    def act(self, state: WorldState, plan: RoutePlan, memory: ExpertMemory | None = None
            ) -> tuple[ExpertAction, ExpertMemory]:
        p = self.params
        memory = memory or ExpertMemory()
        idx = self._index(plan)
        ego = state.ego
        v = max(float(ego.speed), 0.0)
        s_c = float(ego.route_s)
        half_len = 0.5 * ego.length
        s_f = s_c + half_len
        b = p.comfort_decel
        constraints: list[_Constraint] = []

        # corridor: the route polyline from just behind the ego to corridor_length ahead
        n_pts = len(plan.s)
        i0 = max(int(np.searchsorted(plan.s, s_c - 1.0)) - 1, 0)
        i1 = min(int(np.searchsorted(plan.s, s_c + p.corridor_length_m)) + 2, n_pts)
        cor = plan.points[i0:i1]
        cor_s = plan.s[i0:i1]
        cor_t = idx.tangent[i0:i1]
        cor_h = idx.heading[i0:i1]
        cor_end = float(cor_s[-1])

        # ---- stop-sign latch (the only memory) ----------------------------
        served = memory.stop_served_s
        for c in state.controls:
            is_stop = c.kind == ControlKind.STOP or (c.kind == ControlKind.SIGNAL and c.state == "s")
            if is_stop and v < p.stop_sign_speed and -0.5 <= c.s - s_f <= p.stop_zone_m:
                served = max(served, float(c.s))

        # ---- controls: signals, stop signs, yields ------------------------
        gate_s = None  # stop line of the nearest permissive link ahead
        for c in sorted(state.controls, key=lambda c: c.s):
            d_line = c.s - s_f
            if d_line < 0.0 or d_line > p.corridor_length_m:
                continue  # passed (front over the line) or too far
            stop_s = c.s - p.stop_line_margin_m
            d_stop = max(stop_s - s_f, 0.01)
            st = c.state
            if c.kind == ControlKind.SIGNAL and st in ("r", "u"):
                if v * v / (2.0 * max(d_line, 0.01)) <= p.red_commit_decel:
                    constraints.append(_Constraint(stop_s, 0.0, Hazard.RED_LIGHT, c.tls_id))
            elif c.kind == ControlKind.SIGNAL and st in ("y", "Y"):
                if v * v / (2.0 * d_stop) <= p.yellow_go_decel:
                    constraints.append(_Constraint(stop_s, 0.0, Hazard.YELLOW_LIGHT, c.tls_id))
            elif c.kind == ControlKind.STOP or (c.kind == ControlKind.SIGNAL and st == "s"):
                if c.s > served + 0.5:
                    constraints.append(_Constraint(stop_s, 0.0, Hazard.STOP_SIGN, c.junction))
                elif gate_s is None:
                    gate_s = float(c.s)
            elif c.kind == ControlKind.YIELD or st in ("g", "m", "o", "=", "w"):
                if gate_s is None:
                    gate_s = float(c.s)
            # G / O: priority, nothing to do beyond the actor checks

        # ---- next junction ahead (for the gate region and the blocked exit) ----
        jn = None
        if len(idx.junction_s0):
            k = int(np.searchsorted(idx.junction_s1, s_f))
            if k < len(idx.junction_s0):
                jn = (float(idx.junction_s0[k]), float(idx.junction_s1[k]), idx.junction_id[k])

        # inside a junction entered through a permissive link or a stop sign: still yielding to foes
        yield_inside = False
        if gate_s is None and jn is not None and jn[0] <= s_f + 0.5:
            for c in state.controls:
                if c.s <= s_f and c.junction == jn[2] and (
                        c.kind in (ControlKind.STOP, ControlKind.YIELD) or c.state in ("g", "m", "o", "=", "w", "s")):
                    yield_inside = True

        # ---- actors -------------------------------------------------------
        A = state.actors
        leaders: list[tuple[float, float, str]] = []  # (rear s, along-route speed, id)
        if len(A):
            dx = A.x - ego.x
            dy = A.y - ego.y
            reach = p.corridor_length_m + A.speed * p.gate_horizon_s + 6.0
            near = np.flatnonzero(dx * dx + dy * dy < reach * reach)
            if near.size:
                self._actor_constraints(state, near, cor, cor_s, cor_t, cor_h, cor_end, s_c, s_f, v, gate_s, jn,
                                        yield_inside, idx.cap[i0:i1], constraints, leaders)

        # ---- blocked junction exit -----------------------------------------
        if jn is not None and jn[0] > s_f - 0.5 and jn[0] - s_f < p.corridor_length_m and leaders:
            need = jn[1] + ego.length + p.junction_exit_clear_m
            entry = jn[0]
            for c in state.controls:
                if c.junction == jn[2] and abs(c.s - jn[0]) < 15.0:
                    entry = min(entry, float(c.s))
            for rear, vl, aid in leaders:
                if entry < rear < need and vl < p.blocked_speed and rear + vl * p.blocked_horizon_s < need:
                    constraints.append(_Constraint(entry - p.stop_line_margin_m, 0.0, Hazard.JUNCTION_BLOCKED, aid))
                    break

        # ---- lane changes: gap acceptance in the target lane ---------------
        wait_s0 = -math.inf
        if plan.lane_changes and len(A):
            wait_s0 = self._lane_change_constraints(state, plan, idx, s_c, v, memory.lane_change_wait_s0, constraints)
        if served != memory.stop_served_s or wait_s0 != memory.lane_change_wait_s0:
            new_memory = ExpertMemory(served, wait_s0)
        else:
            new_memory = memory

        # ---- route end -----------------------------------------------------
        # the centre stops 1 m past the route end: the leaderboard completes a route only past 99 %
        # of its length, which on a 100 m tiny route is its last metre
        constraints.append(_Constraint(plan.length + half_len + 1.0, 0.0, Hazard.ROUTE_END, ""))

        # ---- target speed: the binding constraint -------------------------
        look = s_f + v * p.anticipation_s
        target, hazard, hazard_actor, hazard_s, bind_stop = p.cruise_speed, Hazard.NONE, "", math.inf, False
        # route shape
        j_lo = int(np.searchsorted(cor_s, s_c))
        if j_lo < len(cor_s):
            ss = cor_s[j_lo:]
            caps = idx.cap[i0 + j_lo:i1]
            env = np.sqrt(caps * caps + 2.0 * b * np.maximum(ss - (s_c + v * p.anticipation_s), 0.0))
            j = int(np.argmin(env))
            if env[j] < target:
                target, hazard, hazard_s = float(env[j]), Hazard(int(idx.cap_reason[i0 + j_lo + j])), float(ss[j]) + half_len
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
        target = max(target, 0.0)
        hazard_distance = hazard_s - s_f if hazard != Hazard.NONE else math.inf

        # ---- longitudinal control ----------------------------------------
        a_des = p.speed_gain * (target - v)
        if bind_stop and v > 0.0:
            d_bind = hazard_s - s_f
            if d_bind <= 0.05:
                a_des = -p.max_decel
            elif d_bind < p.final_approach_m:
                a_des = min(a_des, -v * v / (2.0 * d_bind))
        if target < 0.05 and v < 0.5:
            a_des = -p.max_decel  # hold at standstill
        a_des = float(np.clip(a_des, -p.max_decel, p.max_accel))
        throttle, brake = self._pedals(a_des, v)

        # ---- lateral control: pure pursuit from the rear axle -------------
        vm = self.vehicle
        hw = 0.5 * vm.wheelbase
        cy, sy = math.cos(ego.yaw), math.sin(ego.yaw)
        rx, ry = ego.x - hw * cy, ego.y - hw * sy
        ld = min(p.lookahead_base_m + p.lookahead_gain_s * v, p.lookahead_max_m)
        s_t = s_c - hw + ld
        if s_t <= plan.length:
            tx, ty, _ = plan.point_at(s_t)
        else:  # past the end: extend along the final heading
            ex, ey, eh = plan.point_at(plan.length)
            tx, ty = ex + (s_t - plan.length) * math.cos(eh), ey + (s_t - plan.length) * math.sin(eh)
        lx = cy * (tx - rx) + sy * (ty - ry)
        lyy = -sy * (tx - rx) + cy * (ty - ry)
        dist2 = max(lx * lx + lyy * lyy, 1e-6)
        delta = math.atan(vm.wheelbase * 2.0 * lyy / dist2)
        steer = float(np.clip(delta / vm.max_steer, -1.0, 1.0))

        # ---- waypoints from the planned speed profile ---------------------
        waypoints = self._waypoints(state, plan, idx, i0, i1, cor_s, constraints, target, v)

        if target < STOP_CLASS_SPEED or (bind_stop and target < p.slow_ratio * p.cruise_speed):
            action_class = ActionClass.STOP
        elif target < p.slow_ratio * p.cruise_speed:
            action_class = ActionClass.SLOW
        else:
            action_class = ActionClass.GO
        action = ExpertAction(waypoints=waypoints, target_speed=float(target),
                              control=Control(steer=steer, throttle=throttle, brake=brake),
                              action_class=action_class, hazard=hazard, hazard_actor=hazard_actor,
                              hazard_distance=float(hazard_distance), desired_accel=a_des)
        return action, new_memory

    def __call__(self, state: WorldState, plan: RoutePlan, memory: ExpertMemory | None = None):
        return self.act(state, plan, memory)

    # ------------------------------------------------------------------ parts
    def _pedals(self, a_des: float, v: float) -> tuple[float, float]:
        """Invert the vehicle model: the throttle or brake that yields ``a_des`` at speed ``v``."""
        vm = self.vehicle
        drag = vm.drag * v
        if a_des >= -drag:
            room = vm.max_accel * max(1.0 - v / vm.max_speed, 1e-3)
            return float(min(max((a_des + drag) / room, 0.0), 1.0)), 0.0
        return 0.0, float(min(max(-(a_des + drag) / vm.max_decel, 0.0), 1.0))

    def _actor_constraints(self, state, near, cor, cor_s, cor_t, cor_h, cor_end, s_c, s_f, v, gate_s, jn,
                           yield_inside, cor_cap, constraints, leaders) -> None:
        p = self.params
        yielding = gate_s is not None or yield_inside
        A = state.actors
        ego = state.ego
        t = self._t if yielding else self._t[self._t <= p.prediction_horizon_s + 1e-9]
        K = len(t)
        # coarse prefilter: the swept segment of each actor (now -> end of horizon) must touch the
        # corridor's bounding box grown by the widest clearance
        spd_all = A.speed[near]
        mov_all = spd_all > p.moving_speed
        reach_t = np.where(mov_all, np.maximum(spd_all, p.foe_max_speed if yielding else 0.0) * t[-1], 0.0)
        yaw_all = A.yaw[near]
        x0, y0 = A.x[near], A.y[near]
        x1, y1 = x0 + reach_t * np.cos(yaw_all), y0 + reach_t * np.sin(yaw_all)
        grow = 0.5 * ego.width + 4.0
        bx0, by0 = cor.min(axis=0) - grow
        bx1, by1 = cor.max(axis=0) + grow
        keep = (np.maximum(x0, x1) > bx0) & (np.minimum(x0, x1) < bx1) & (np.maximum(y0, y1) > by0) & (np.minimum(y0, y1) < by1)
        if not keep.any():
            return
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
        tx, ty = cor_t[j, 0], cor_t[j, 1]
        rx, ry = px - cor[j, 0], py - cor[j, 1]
        along = cor_s[j] + rx * tx + ry * ty
        lat = tx * ry - ty * rx
        dyaw = yaw[:, None] - cor_h[j]
        ca, sa = np.abs(np.cos(dyaw)), np.abs(np.sin(dyaw))
        ext_lon = 0.5 * L[:, None] * ca + 0.5 * W[:, None] * sa
        ext_lat = 0.5 * L[:, None] * sa + 0.5 * W[:, None] * ca
        margin = np.where(is_ped, p.corridor_margin_pedestrian_m,
                          np.where(parked, p.corridor_margin_parked_m, p.corridor_margin_vehicle_m))
        inside = (np.abs(lat) < 0.5 * ego.width + ext_lat + margin[:, None]) & (along > s_c) \
            & (along - ext_lon < cor_end)
        cos0 = np.cos(dyaw[:, 0])
        same = cos0 > self._cos_same
        in0 = inside[:, 0]
        leader = in0 & same & ~is_ped

        # leaders in the corridor: time-gap following
        for r in np.flatnonzero(leader):
            rear = float(along[r, 0] - ext_lon[r, 0])
            vl = max(float(spd[r] * cos0[r]), 0.0)
            aid = A.ids[int(near[r])]
            leaders.append((rear, vl, aid))
            constraints.append(_Constraint(rear, vl, _ACTOR_HAZARD[int(kind[r])], aid, follow=True,
                                           gap=p.min_gap_vehicle_m))

        # space-time conflicts: everything else that is or will be in the corridor. Vehicles moving our
        # way beside us (adjacent lane) are skipped: a straight extrapolation along a curve is not a cut-in.
        cand = inside.any(axis=1) & ~leader & (~same | is_ped | in0)
        if cand.any():
            rows = np.flatnonzero(cand)
            ins = inside[rows]
            k_in = np.argmax(ins, axis=1)
            kk = np.arange(K)[None, :]
            out_after = (kk >= k_in[:, None]) & ~ins
            has_exit = out_after.any(axis=1)
            t_in = t[k_in]
            t_out = np.where(has_exit, t[np.argmax(out_after, axis=1)], np.inf)
            first_run = (kk >= k_in[:, None]) & np.where(has_exit[:, None], kk < np.argmax(out_after, axis=1)[:, None], True)
            lo = np.where(first_run, along[rows] - ext_lon[rows], np.inf).min(axis=1)
            hi = np.where(first_run, along[rows] + ext_lon[rows], -np.inf).max(axis=1)
            vmax_in = p.cruise_speed
            # the ego clears no faster than the route's caps (turns) ahead let it
            vmax_out = max(min(p.junction_speed, float(cor_cap[cor_s >= s_c].min(initial=p.junction_speed))), 2.0)
            t_e_in = self._time_to_cover(lo - s_f, v, vmax_in)
            t_e_out = self._time_to_cover(hi - s_f + ego.length, v, vmax_out)
            gated = np.zeros(len(rows), dtype=bool)
            if gate_s is not None:
                region_end = (jn[1] if jn is not None and jn[1] > gate_s else gate_s + 15.0) + 10.0
                gated = (lo > gate_s - 3.0) & (lo < region_end)
            elif yield_inside:
                gated = lo < jn[1] + 10.0
            horizon = np.where(gated, p.gate_horizon_s, p.prediction_horizon_s)
            buf = np.where(gated, p.gate_buffer_s, p.conflict_buffer_s)
            # where it first touches the path must be ahead of the front bumper (the path it then sweeps may
            # run back past us: a foe crossing diagonally in front)
            entry = along[rows, k_in] - ext_lon[rows, k_in]
            conflict = (t_in <= horizon) & (t_e_in < t_out + buf) & (t_e_out > t_in - buf) & (entry > s_f - 0.5)
            for q in np.flatnonzero(conflict):
                r = rows[q]
                aid = A.ids[int(near[r])]
                if gated[q] and gate_s is None and yielding and p.foe_accel > 0 and moving[r] and not is_ped[r]:
                    # already past a permissive line, inside the junction: stopping here can leave the ego in the
                    # foe's swept path (SUMO's left-turn wait points are too tight for our boxes: Town05_long_003).
                    # If the ego clears before the foe arrives at its present speed, clearing is the safer move.
                    t_i = float(t_in[q])
                    v0 = float(spd[r])
                    vc = max(v0, p.foe_max_speed)
                    t_a = min(t_i, (vc - v0) / p.foe_accel)
                    dist_in = v0 * t_a + 0.5 * p.foe_accel * t_a * t_a + vc * (t_i - t_a)
                    if kind[r] == int(ActorKind.BICYCLE):
                        dist_in = v0 * t_i  # predicted at constant speed already
                    if float(t_e_out[q]) + p.conflict_buffer_s < dist_in / max(v0, 1e-3):
                        continue
                gap = p.min_gap_pedestrian_m if is_ped[r] else p.min_gap_vehicle_m
                stop = float(lo[q]) - gap
                hz = _ACTOR_HAZARD[int(kind[r])]
                if gated[q]:
                    if gate_s is not None:
                        stop = min(stop, gate_s - p.stop_line_margin_m)
                    hz = Hazard.YIELD
                elif not in0[r] and stop < s_f and t_in[q] > 0.0:
                    # it has not reached the path yet and we cannot stop before its entry: the earlier
                    # stop we can still make is right here (a crossing actor is gone in a few seconds)
                    stop = s_f
                constraints.append(_Constraint(stop, 0.0, hz, aid))

        # same-direction vehicles beside, outside the corridor now: does the ego's own path (e.g. a lane
        # change the route blends in) sweep into them within side_horizon_s? Checked time-synchronously
        # against the ego moving on at its speed; the answer is to fall in behind them. Vehicles wholly
        # behind are left out: braking in front of a follower is how the ego got rear-ended; the gap
        # check before a lane change (_lane_change_constraints) keeps followers clear instead.
        thr = 0.5 * ego.width + ext_lat + margin[:, None]
        side = same & ~leader & ~is_ped & ~parked & (np.abs(lat[:, 0]) >= thr[:, 0]) \
            & (along[:, 0] + ext_lon[:, 0] > s_c - 0.5 * ego.length) & (along[:, 0] < s_f + 30.0)
        if side.any():
            ks = t <= p.side_horizon_s + 1e-9
            rows = np.flatnonzero(side)
            s_ego_t = s_c + v * t[ks]
            hit = (np.abs(lat[rows][:, ks]) < thr[rows][:, ks]) \
                & (np.abs(along[rows][:, ks] - s_ego_t[None, :]) < 0.5 * ego.length + ext_lon[rows][:, ks] + 1.0)
            for q in np.flatnonzero(hit.any(axis=1)):
                r = rows[q]
                aid = A.ids[int(near[r])]
                constraints.append(_Constraint(float(along[r, 0] - ext_lon[r, 0]), max(float(spd[r] * cos0[r]), 0.0),
                                               _ACTOR_HAZARD[int(kind[r])], aid, follow=True, gap=p.min_gap_vehicle_m))

        # hazard cone straight ahead (TransFuser/NEAT): max(10 m, 3 v) within the half angle; off in turns,
        # where the corridor is the better test and the cone would point off the road
        cone_len = max(p.cone_min_m, p.cone_time_s * v)
        turn = abs(float(np.unwrap(cor_h[[0, min(int(np.searchsorted(cor_s, s_c + cone_len)), len(cor_h) - 1)]])[1]
                         - cor_h[0]))
        if turn < math.radians(p.cone_max_turn_deg):
            ex, ey = ego.to_ego(x, y)
            dy_e = yaw - ego.yaw
            ce, se = np.cos(dy_e), np.abs(np.sin(dy_e))
            e_lon = 0.5 * L * np.abs(ce) + 0.5 * W * se
            e_lat = 0.5 * L * se + 0.5 * W * np.abs(ce)
            front = ex - 0.5 * ego.length - e_lon
            in_cone = (front > -0.5) & (front < cone_len) & (np.abs(ey) < self._tan_cone * np.maximum(ex, 0.0) + 1.0) \
                & (np.abs(ey) < 0.5 * ego.width + e_lat + margin) & (is_ped | (ce > self._cos_same)) & ~parked
            for r in np.flatnonzero(in_cone & ~leader):
                aid = A.ids[int(near[r])]
                if is_ped[r]:
                    constraints.append(_Constraint(s_f + float(front[r]) - p.min_gap_pedestrian_m, 0.0, Hazard.PEDESTRIAN, aid))
                else:
                    constraints.append(_Constraint(s_f + float(front[r]), max(float(spd[r] * ce[r]), 0.0),
                                                   _ACTOR_HAZARD[int(kind[r])], aid, follow=True, gap=p.min_gap_vehicle_m))

    def _lane_change_constraints(self, state, plan, idx, s_c, v, waiting_s0, constraints) -> float:
        """Wait before a lane change of the route while the target lane has no safe gap.

        Returns the start of the change the ego now waits before (-inf: none), for the memory.
        """
        p = self.params
        ego = state.ego
        A = state.actors
        half = 0.5 * ego.length
        s_f = s_c + half
        for lc in plan.lane_changes:
            # the ego's side reaches the target lane at w_in of the blend: until then it is still in its
            # lane and can wait (half-way there), after that the change goes on
            w_in = max(0.5 - 0.5 * ego.width / max(lc.offset, 1e-6), 0.0)
            s_wait = lc.s0 + 0.5 * w_in * (lc.s1 - lc.s0)
            if s_c > s_wait + p.lane_change_commit_m:
                continue  # under way: it goes on
            stop_front = s_wait + half
            d_stop = stop_front - s_f
            if d_stop > p.corridor_length_m:
                break
            waiting = abs(waiting_s0 - lc.s0) < 1e-6
            if not waiting and v > 1.0 and v * v / (2.0 * max(d_stop, 0.01)) > p.lane_change_abort_decel:
                continue  # a late surprise: stopping half-way would be worse than going
            lo_s, hi_s = s_c - p.lane_change_lookbehind_m, lc.s1 + 10.0
            cand = (A.kind != int(ActorKind.PEDESTRIAN)) & ~A.parked \
                & ((A.x - ego.x) ** 2 + (A.y - ego.y) ** 2 < (hi_s - lo_s + 10.0) ** 2)
            rows = np.flatnonzero(cand)
            if not rows.size:
                continue
            k0 = max(int(np.searchsorted(plan.s, lo_s)) - 1, 0)
            k1 = min(int(np.searchsorted(plan.s, hi_s)) + 2, len(plan.s))
            pts, ss, tan = plan.points[k0:k1], plan.s[k0:k1], idx.tangent[k0:k1]
            d2 = (A.x[rows, None] - pts[:, 0]) ** 2 + (A.y[rows, None] - pts[:, 1]) ** 2
            j = np.argmin(d2, axis=1)
            rx, ry = A.x[rows] - pts[j, 0], A.y[rows] - pts[j, 1]
            along = ss[j] + rx * tan[j, 0] + ry * tan[j, 1]
            lat = tan[j, 0] * ry - tan[j, 1] * rx
            w = np.clip((along - lc.s0) / max(lc.s1 - lc.s0, 1e-6), 0.0, 1.0)
            cos_h = np.cos(A.yaw[rows] - idx.heading[k0 + j])
            in_lane = (np.abs(lat - lc.side * lc.offset * (1.0 - w)) < 0.5 * lc.to_width) & (cos_h > self._cos_same) \
                & (along > lo_s) & (along < hi_s)
            if not in_lane.any():
                continue
            # the ego, accelerating from its speed, when its side first reaches the target lane (intrusion)
            # and when its centre crosses into it (SUMO's traffic sees it there from then on); in between
            # a vehicle of that lane must not be beside it, so it must be on the same side at both times
            checks = []
            for s_at in (lc.s0 + w_in * (lc.s1 - lc.s0), 0.5 * (lc.s0 + lc.s1)):
                d_at = max(s_at - s_c, 0.0)
                checks.append((float(self._time_to_cover(d_at, v, p.cruise_speed)),
                               min(math.sqrt(v * v + 2.0 * p.max_accel * d_at), max(p.cruise_speed, v)), s_at))
            # a vehicle of the target lane must be clear behind or ahead of the ego already at the intrusion,
            # and at the crossing a follower must have its time gap plus the room to brake to our speed
            for q in np.flatnonzero(in_lane):
                r = rows[q]
                vr = max(float(A.speed[r] * cos_h[q]), 0.0)
                half_a = 0.5 * float(A.length[r])
                (t0, v0, s0_), (t1, v1, s1_) = checks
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
                    constraints.append(_Constraint(stop_front, 0.0, Hazard.LANE_CHANGE, A.ids[int(r)]))
                    return lc.s0
        return -math.inf

    def _waypoints(self, state, plan, idx, i0, i1, cor_s, constraints, target, v) -> np.ndarray:
        """Integrate the planned speed profile (the envelope of every constraint) and sample the route."""
        p = self.params
        ego = state.ego
        half_len = 0.5 * ego.length
        b = p.comfort_decel
        s_c = ego.route_s
        grid = cor_s[cor_s >= s_c - 1e-9]
        caps = idx.cap[i1 - len(grid):i1]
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
        wx, wy = ego.to_ego(pts[:, 0], pts[:, 1])
        return np.stack([wx, wy], axis=1)
