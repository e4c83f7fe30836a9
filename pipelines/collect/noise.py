"""DART-style recovery data: seeded noise on the control the ego executes, while the expert labels every step.

The expert decides from every state exactly as in a clean drive; the log's label
(``steer``, ``throttle``, ``brake``, the waypoints, the target speed) is always that
clean decision. What :meth:`~pipelines.world.session.World.advance` receives is the
label plus noise, so the ego drifts off the expert's line and the labels logged from
those states say how the expert gets back (Laskey et al., DART, 2017).

The noise comes in **bursts**: after a gap drawn from an exponential law of mean
``gap_s`` a burst of ``burst_s`` seconds starts, during which an Ornstein-Uhlenbeck
process (stationary standard deviation ``steer_std`` in steer units, correlation time
``tau_s``; it starts at 0, so the executed steering has no jump at a burst's start) is
added to the steering, and optionally a second one (``pedal_std``) to the net pedal
``throttle - brake``. A burst is not started, and a running one ends, whenever a
**gate** is closed, so the noise cannot make the expert crash or leave the road:

* the ego is slower than ``min_speed`` (steering noise there turns the car on the spot);
* the ego is inside a junction, within ``junction_margin_m`` before its entry or after
  its exit, or within ``junction_margin_m`` of a lane change the route blends in;
* the expert's binding constraint is an actor, a signal, a stop line, a blocked exit,
  a lane-change wait or the route end nearer than ``hazard_margin_m``;
* another actor (parked cars and pedestrians included) or a pole of the town's layout
  overlaps the ego's box along the ego's heading, or is at most ``2 s`` of driving ahead,
  with a lateral gap below ``actor_clearance_m`` (poles stand at the kerb: a drift of
  0.7 m hit one in the first measurement, bench/recovery.py);
* ``|lateral|`` (offset from the route centre line) is above ``max_lateral_m`` or the
  heading error above ``max_heading_deg``: the expert recovers undisturbed from there.

Which routes get noise is drawn once per route from its seed (``route_share``), as is
the noise itself: the same params and route seed give the same drive, step for step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pipelines.collect.params import NoiseParams
from pipelines.world.state import Control, WorldState, wrap_angle

# the expert's hazards (pipelines.expert.decision.Hazard, by name: collect sits beside expert, not above it) that are
# something in the world to stop or slow for; the route-shape caps (TURN, JUNCTION, SPEED_LIMIT) are not
WORLD_HAZARDS = frozenset({"RED_LIGHT", "YELLOW_LIGHT", "STOP_SIGN", "YIELD", "VEHICLE", "PEDESTRIAN", "TWO_WHEELER",
                           "JUNCTION_BLOCKED", "ROUTE_END", "LANE_CHANGE"})
AHEAD_S = 2.0  # the actor gate looks this many seconds of driving ahead
STREAM_SELECT, STREAM_NOISE = 0x5E1EC7, 0xDA27  # independent random streams of one route seed
GATES = ("slow", "junction", "hazard", "lateral", "heading", "actor", "pole")


def route_is_noisy(p: NoiseParams, seed: int) -> bool:
    """Whether the route whose traffic seed is ``seed`` is driven with noise (a share ``route_share`` of routes)."""
    if p.route_share <= 0.0:
        return False
    return bool(np.random.default_rng([seed, p.seed, STREAM_SELECT]).random() < p.route_share)


def route_noise(p: NoiseParams, seed: int) -> dict | None:
    """The noise spec of a route for its shard fingerprint: None for a clean route (its shard does not
    depend on the noise params), the params otherwise."""
    return p.model_dump() if route_is_noisy(p, seed) else None


def quiet_intervals(plan, margin: float) -> np.ndarray:
    """``(n, 2)`` route intervals with no noise: every junction and lane change, widened by ``margin`` metres."""
    iv = [(sp.s0 - margin, sp.s1 + margin) for sp in plan.spans if sp.junction]
    iv += [(lc.s0 - margin, lc.s1 + margin) for lc in plan.lane_changes]
    return np.array(sorted(iv), dtype=np.float64).reshape(-1, 2)


def too_close(e, x, y, half_lon, half_lat, clearance: float) -> bool:
    """Whether any of the objects at ``x, y`` (half extents along and across the ego's heading) is beside or at
    most ``AHEAD_S`` of driving ahead of the ego ``e`` with a lateral gap below ``clearance``."""
    c, s = math.cos(e.yaw), math.sin(e.yaw)
    dx, dy = x - e.x, y - e.y
    lon = c * dx + s * dy
    lat = -s * dx + c * dy
    ahead = 0.5 * e.length + AHEAD_S * e.speed
    overlap = (lon + half_lon > -0.5 * e.length) & (lon - half_lon < ahead)
    gap = np.abs(lat) - half_lat - 0.5 * e.width
    return bool(np.any(overlap & (gap < clearance)))


def actor_too_close(state: WorldState, clearance: float) -> bool:
    """Whether an actor is beside or just ahead of the ego (see the module doc) with a lateral gap below ``clearance``."""
    a = state.actors
    if len(a) == 0:
        return False
    rel = a.yaw - state.ego.yaw
    half_lon = 0.5 * (np.abs(np.cos(rel)) * a.length + np.abs(np.sin(rel)) * a.width)
    half_lat = 0.5 * (np.abs(np.sin(rel)) * a.length + np.abs(np.cos(rel)) * a.width)
    return too_close(state.ego, a.x, a.y, half_lon, half_lat, clearance)


@dataclass
class NoiseStats:
    """What the injector did on one route: steps with noise, bursts, and how often each gate was closed."""

    noisy: bool = False
    steps: int = 0
    noisy_steps: int = 0
    bursts: int = 0
    gate_closed: dict = field(default_factory=lambda: dict.fromkeys(GATES, 0))  # steps each gate was the first closed

    def to_json(self) -> dict:
        return {"noisy": self.noisy, "steps": self.steps, "noisy_steps": self.noisy_steps, "bursts": self.bursts,
                "noisy_share": self.noisy_steps / self.steps if self.steps else 0.0, "gate_closed": dict(self.gate_closed)}


class NoiseInjector:
    """``executed(state, action) -> (Control, noisy)`` once per simulation step, in step order.

    ``active`` is False for a clean route: every step then executes the expert's own control. ``poles``
    is the town's :attr:`~pipelines.world.static_map.StaticMap.poles` (``(N, >=3)``: x, y, radius).
    """

    def __init__(self, p: NoiseParams, plan, seed: int, dt: float, poles: np.ndarray | None = None):
        self.p, self.plan, self.dt = p, plan, dt
        self._poles = np.zeros((0, 3)) if poles is None else np.asarray(poles, dtype=np.float64).reshape(len(poles), -1)[:, :3]
        self.active = route_is_noisy(p, seed)
        self.stats = NoiseStats(noisy=self.active)
        self._rng = np.random.default_rng([seed, p.seed, STREAM_NOISE])
        self._a = math.exp(-dt / p.tau_s)  # OU decay per step; innovation std sqrt(1 - a^2) * std
        self._b = math.sqrt(1.0 - self._a ** 2)
        self._quiet = quiet_intervals(plan, p.junction_margin_m)
        self._t_next = self._gap()
        self._t_end = -math.inf
        self._x = np.zeros(2)  # OU state: steer, net pedal

    def _gap(self) -> float:
        return float(self._rng.exponential(self.p.gap_s))

    def gate(self, state: WorldState, action) -> str:
        """The first closed gate for this step ("" when noise may be injected)."""
        p, e = self.p, state.ego
        if e.speed < p.min_speed:
            return "slow"
        front = e.route_s + 0.5 * e.length
        q = self._quiet
        if len(q) and np.any((q[:, 0] <= front) & (e.route_s - 0.5 * e.length <= q[:, 1])):
            return "junction"
        if action.hazard.name in WORLD_HAZARDS and action.hazard_distance < p.hazard_margin_m:
            return "hazard"
        if abs(e.lateral) > p.max_lateral_m:
            return "lateral"
        if abs(heading_error(state, self.plan)) > math.radians(p.max_heading_deg):
            return "heading"
        if actor_too_close(state, p.actor_clearance_m):
            return "actor"
        if len(self._poles):
            near = self._poles[(self._poles[:, 0] - e.x) ** 2 + (self._poles[:, 1] - e.y) ** 2
                               < (e.length + AHEAD_S * e.speed + 5.0) ** 2]
            if len(near) and too_close(e, near[:, 0], near[:, 1], near[:, 2], near[:, 2], p.actor_clearance_m):
                return "pole"
        return ""

    def executed(self, state: WorldState, action) -> tuple[Control, bool]:
        """The control to execute in ``state`` given the expert's ``action``, and whether it carries noise."""
        clean = action.control
        if not self.active:
            return clean, False
        self.stats.steps += 1
        t = state.time
        in_burst = t < self._t_end
        if in_burst or t >= self._t_next:
            closed = self.gate(state, action)
            if closed:
                self.stats.gate_closed[closed] += 1
                if in_burst:  # the burst ends here; the next one after a fresh gap
                    self._t_end, self._t_next = -math.inf, t + self._gap()
                return clean, False
            if not in_burst:  # a burst starts
                self.stats.bursts += 1
                self._t_end = t + self.p.burst_s
                self._t_next = self._t_end + self._gap()
                self._x[:] = 0.0
        else:
            return clean, False
        z = self._rng.standard_normal(2)
        self._x = self._a * self._x + self._b * np.array([self.p.steer_std, self.p.pedal_std]) * z
        self.stats.noisy_steps += 1
        steer = min(max(clean.steer + float(self._x[0]), -1.0), 1.0)
        throttle, brake = clean.throttle, clean.brake
        if self.p.pedal_std > 0.0:
            u = min(max(clean.throttle - clean.brake + float(self._x[1]), -1.0), 1.0)
            throttle, brake = max(u, 0.0), max(-u, 0.0)
        return Control(steer=steer, throttle=throttle, brake=brake), True


def heading_error(state: WorldState, plan) -> float:
    """The ego's yaw minus the route's heading at its route position, in (-pi, pi]."""
    return wrap_angle(state.ego.yaw - plan.point_at(state.ego.route_s)[2])
