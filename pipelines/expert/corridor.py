"""Where the ego is on its route and what lies ahead: the route's shape index, the next junction, the corridor.

Route positions are arc lengths ``s`` along the route plan's polyline. The ego is known by
the position of its centre (``centre_s``, its ``route_s``) and of its front bumper
(``front_s = centre_s + length / 2``); every constraint is stated at a front-bumper position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipelines.expert.decision import Hazard
from pipelines.expert.params import ExpertParams
from pipelines.world.route import RoutePlan
from pipelines.world.state import EgoState


@dataclass(frozen=True)
class EgoOnRoute:
    """The ego as the expert reads it: its state, its speed (>= 0) and the route positions of its centre and front."""

    state: EgoState
    speed: float
    centre_s: float
    front_s: float

    @property
    def half_length(self) -> float:
        """Half the ego's length: centre to front bumper, m."""
        return 0.5 * self.state.length

    @classmethod
    def of(cls, ego: EgoState) -> EgoOnRoute:
        """Read the ego's route positions from its state."""
        centre_s = float(ego.route_s)
        return cls(ego, max(float(ego.speed), 0.0), centre_s, centre_s + 0.5 * ego.length)


@dataclass(frozen=True)
class Junction:
    """A junction the route crosses: its entry and exit route positions and its SUMO id."""

    entry_s: float
    exit_s: float
    id: str


@dataclass(frozen=True)
class RouteIndex:
    """What the route alone decides, computed once per plan: tangents, headings, speed caps, junctions."""

    tangent: np.ndarray  # (N, 2) unit tangents (chord-smoothed)
    heading: np.ndarray  # (N,)
    cap: np.ndarray  # (N,) speed cap of the route shape at each point
    cap_reason: np.ndarray  # (N,) Hazard of the cap
    junction_s0: np.ndarray  # entry / exit arc lengths of the junctions crossed, in order
    junction_s1: np.ndarray
    junction_id: tuple[str, ...]

    @classmethod
    def build(cls, plan: RoutePlan, p: ExpertParams) -> RouteIndex:
        """The turn caps ``sqrt(a_lat / curvature)``, junction caps and speed limits along ``plan``."""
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
        curvature = np.where(ok, ang / np.maximum(0.5 * (la + lb), 1e-6), 0.0)
        cap = np.full(n, p.cruise_speed)
        reason = np.full(n, int(Hazard.NONE), dtype=np.int8)
        v_turn = np.sqrt(p.max_lateral_accel / np.maximum(curvature, 1e-9))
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
        return cls(tan, heading, cap, reason, np.array(j0), np.array(j1), tuple(jid))

    def next_junction(self, front_s: float) -> Junction | None:
        """The first junction whose exit is still ahead of ``front_s`` (the ego may be inside it)."""
        if not len(self.junction_s0):
            return None
        k = int(np.searchsorted(self.junction_s1, front_s))
        if k >= len(self.junction_s0):
            return None
        return Junction(float(self.junction_s0[k]), float(self.junction_s1[k]), self.junction_id[k])


@dataclass(frozen=True)
class Corridor:
    """The route polyline from just behind the ego to ``corridor_length_m`` ahead, with what the index knows of it.

    ``i0:i1`` is the slice of the route plan's points it holds.
    """

    points: np.ndarray  # (M, 2)
    s: np.ndarray  # (M,) route positions
    tangent: np.ndarray  # (M, 2)
    heading: np.ndarray  # (M,)
    cap: np.ndarray  # (M,) speed caps of the route shape
    cap_reason: np.ndarray  # (M,)
    i0: int
    i1: int

    @property
    def end(self) -> float:
        """The route position where the corridor ends."""
        return float(self.s[-1])

    @classmethod
    def ahead(cls, plan: RoutePlan, index: RouteIndex, centre_s: float, length_m: float) -> Corridor:
        """The corridor of an ego whose centre is at ``centre_s``."""
        i0 = max(int(np.searchsorted(plan.s, centre_s - 1.0)) - 1, 0)
        i1 = min(int(np.searchsorted(plan.s, centre_s + length_m)) + 2, len(plan.s))
        return cls(plan.points[i0:i1], plan.s[i0:i1], index.tangent[i0:i1], index.heading[i0:i1], index.cap[i0:i1],
                   index.cap_reason[i0:i1], i0, i1)
