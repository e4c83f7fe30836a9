"""Run one agent over one route in a World, closed loop, under the leaderboard criteria.

The world steps at its own step length; the agent is asked for a control every
``1 / control_hz`` seconds (a sensors agent, the learner: ``learner_control_hz`` when set, its sensors rendered
only then; an agent that ``holds_predictions`` has them rendered only every ``learner_perceive_every`` control steps and
decides on its last perception in between) and the control is held in between. The criteria see every step. The
route ends on completion, deviation, block or timeout; an agent that raises or returns a control that is not finite and in range ends it as
"Agent crashed" with the reason, and the scores so far are kept (as the leaderboard does). Errors of the simulator
itself are not caught here: the flow retries the route in a fresh process.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from pipelines.leaderboard.agents import (
    Agent, PrivilegedObservation, RoadOption, RouteInfo, sensor_observation,
)
from pipelines.leaderboard.criteria import (
    BlockedCriterion, CollisionCriterion, Criterion, InRouteCriterion, OutsideRouteLanesCriterion, RedLightCriterion,
    RouteCompletionCriterion, RouteProgress, RouteTimeoutCriterion, StopSignCriterion,
)
from pipelines.leaderboard.explain import (
    DEBUG_WINDOW_S, LEADER_OVERLAP_M, QUEUE_GAP_M, collision_cause, decision_summary, end_cause, sumo_queue,
)
from pipelines.leaderboard.lanes import LaneLocator
from pipelines.leaderboard.outcome import END_AGENT_ERROR, END_BLOCKED, END_TIMEOUT, Infraction, RouteOutcome
from pipelines.leaderboard.stop_lines import StopLine, town_stop_lines
from pipelines.leaderboard.params import CriteriaParams, EvaluateParams, control_period_steps
from pipelines.sensors.params import TargetsParams
from pipelines.sensors.targets import RouteKeypoints, route_keypoints
from pipelines.world.route import RoutePlan
from pipelines.world.state import RED_LIGHT_TAIL_SHARE, ActorKind, Control, ControlKind, WorldState
from pipelines.world.static_map import StaticMap

TRACE_ACTOR_RADIUS_M = 45.0  # actors kept in the trace for replays
TRACE_SIGNAL_RADIUS_M = 60.0
MAX_COLLISION_SNAPSHOTS = 3  # collisions of a route whose last seconds are kept for the collision picture


class AgentError(RuntimeError):
    """The agent raised or returned an unusable control."""


def checked_control(control) -> Control:
    """The agent's control, checked to be a finite, in-range ``Control`` (an ``AgentError`` otherwise)."""
    if not isinstance(control, Control):
        raise AgentError(f"run_step returned {type(control).__name__}, not a Control")
    try:
        return control.validated()
    except ValueError as e:
        raise AgentError(str(e)) from None


class RouteCriteria:
    """The criteria of one route (leaderboard 1.0's route scenario and its statistics), fed every simulation step.

    Each step every criterion runs on the state and the ego's progress along the route;
    the route ends with the first criterion that ends it, in the leaderboard's order
    (completion, deviation, block, timeout). ``finish()`` closes them all and returns
    the :class:`RouteOutcome` that scoring turns into a record.
    """

    def __init__(self, plan: RoutePlan, static_map: StaticMap, params: CriteriaParams, step_length: float,
                 locator: LaneLocator | None = None, stop_lines: Sequence[StopLine] = ()):
        self.plan = plan
        self.p = params
        self.static_map = static_map
        scale = max(1, int(round(step_length / params.reference_step_s)))  # CARLA's windows are per 20 Hz step
        self.completion = RouteCompletionCriterion(plan, params, window=2 * scale)
        self.in_route = InRouteCriterion(plan, params, window=5 * scale)
        self.outside = OutsideRouteLanesCriterion(plan, locator or LaneLocator(static_map), params, window=3 * scale)
        self.timeout = RouteTimeoutCriterion(plan, params)
        self.blocked = BlockedCriterion(params)
        # the order of a step's infractions, and of the reasons when two end the route at once
        self.criteria: list[Criterion] = [
            self.completion, self.in_route, self.outside, CollisionCriterion(static_map, params),
            RedLightCriterion(plan, params, stop_lines), StopSignCriterion(plan, params, stop_lines),
            self.blocked, self.timeout,
        ]
        self.timeout_s = self.timeout.timeout_s
        self.infractions: list[Infraction] = []
        self.end = ""
        self.last_state: WorldState | None = None
        self._s = None
        self._finished: RouteOutcome | None = None

    @property
    def ended(self) -> bool:
        return bool(self.end)

    def update(self, state: WorldState, debug: Sequence[tuple[WorldState, dict | None]] = ()) -> list[Infraction]:
        """Evaluate one step; returns its new infractions and sets ``end`` when the route is over.

        A collision gets its cause (:func:`pipelines.leaderboard.explain.collision_cause`), with what the agent's
        ``debug`` records (``(state, record)`` of its last decisions, oldest first) said before it."""
        if self.ended:
            raise RuntimeError(f"route {self.plan.route.id} already ended ({self.end}); no more updates")
        self.last_state = state
        progress = RouteProgress(*self.plan.project(state.ego.x, state.ego.y, s_hint=self._s))
        self._s = progress.s
        new = [i for c in self.criteria for i in c.update(state, progress)]
        if new and any(i.kind.startswith("collisions_") for i in new):
            new = [replace(i, cause=collision_cause(state, i, self.plan, self.static_map, self.outside.locator, progress.s,
                                                    [(s, d) for s, d in debug if d is not None]))
                   if i.kind.startswith("collisions_") else i for i in new]
        self.infractions += new
        self.end = next((c.end for c in self.criteria if c.end), "")
        return new

    def finish(self, end: str | None = None, failure_reason: str = "", duration_system: float = 0.0,
               queue: dict | None = None, last_decision: dict | None = None,
               held: dict[str, float] | None = None) -> RouteOutcome:
        """Close the criteria and return the outcome. ``end`` overrides (agent or simulation errors).

        A route that did not complete is explained (``RouteOutcome.explanation``), with the SUMO ``queue`` ahead of
        the ego (:func:`pipelines.leaderboard.explain.sumo_queue`), the agent's ``last_decision`` and what ``held`` it
        during its last standstill (seconds by binding hazard or controller rule) when given."""
        if self._finished is not None:
            return self._finished
        if end:
            self.end = end
        st = self.last_state
        self.infractions += [i for c in self.criteria for i in c.finish(st, self.end)]
        r = self.plan.route
        self._finished = RouteOutcome(
            route_id=r.id, town=r.town, kind=r.kind, length_m=float(self.plan.length), infractions=list(self.infractions),
            route_completion=float(self.completion.percentage), target_reached=self.completion.reached, end=self.end,
            duration_game=float(st.time) if st else 0.0, duration_system=duration_system, failure_reason=failure_reason,
            outside_lanes_pct=self.outside.percentage,
            meta={"timeout_s": self.timeout_s, "outside_lanes_m": self.outside.wrong_distance,
                  "route_deviation_out_m": self.in_route.out_distance},
        )
        standing = None
        if st is not None and st.ego.speed < self.blocked.clock.speed:
            standing = st.time - self.blocked.clock.last_moving
        self._finished.explanation = end_cause(
            self.end, st, rc=self._finished.route_completion, route_s=self._s or 0.0, failure=failure_reason,
            standing_s=standing, queue=queue, last_decision=last_decision, held=held, out_of_route_m=self.in_route.out_distance,
            collisions=self._finished.collision_causes())
        return self._finished


@dataclass
class Trace:
    """Per-step record of a route for replays: ego, control, infractions, nearby actors and signals."""

    every: int = 1
    ego: dict[str, list] = field(default_factory=lambda: {k: [] for k in (
        "step", "time", "x", "y", "yaw", "speed", "length", "width", "steer", "throttle", "brake", "infractions")})
    actors: dict[str, list] = field(default_factory=lambda: {k: [] for k in (
        "step", "id", "kind", "parked", "x", "y", "yaw", "length", "width")})
    signals: dict[str, list] = field(default_factory=lambda: {k: [] for k in ("step", "x", "y", "yaw", "state", "kind")})
    # the first collisions' last seconds: (infraction, [(state, the agent's debug record or None)...]), for pictures
    collisions: list = field(default_factory=list)

    def record(self, state: WorldState, control: Control, new_infractions, plan: RoutePlan, force: bool = False) -> None:
        if not force and state.step % self.every and not new_infractions:
            return
        e = state.ego
        for k, v in (("step", state.step), ("time", state.time), ("x", e.x), ("y", e.y), ("yaw", e.yaw), ("speed", e.speed),
                     ("length", e.length), ("width", e.width), ("steer", control.steer), ("throttle", control.throttle),
                     ("brake", control.brake), ("infractions", ",".join(i.kind for i in new_infractions))):
            self.ego[k].append(v)
        a = state.actors
        if len(a):
            near = np.flatnonzero((a.x - e.x) ** 2 + (a.y - e.y) ** 2 <= TRACE_ACTOR_RADIUS_M ** 2)
            n = len(near)
            self.actors["step"] += [state.step] * n
            self.actors["id"] += [a.ids[i] for i in near]
            self.actors["kind"] += a.kind[near].astype(int).tolist()
            self.actors["parked"] += a.parked[near].tolist()
            for k in ("x", "y", "yaw", "length", "width"):
                self.actors[k] += getattr(a, k)[near].tolist()
        for c in plan.controls:
            if math.hypot(c.x - e.x, c.y - e.y) > TRACE_SIGNAL_RADIUS_M:
                continue
            if c.tls_id:
                st = state.tls_states.get(c.tls_id, "")
                ch = st[c.link_index] if 0 <= c.link_index < len(st) else "o"
            else:
                ch = "s" if int(c.kind) == 1 else "m"
            for k, v in (("step", state.step), ("x", c.x), ("y", c.y), ("yaw", c.yaw), ("state", ch), ("kind", int(c.kind))):
                self.signals[k].append(v)

    def tables(self) -> dict:
        import polars as pl

        return {
            "trace": pl.DataFrame(self.ego, schema={"step": pl.Int64, "time": pl.Float64, "x": pl.Float64, "y": pl.Float64,
                                                     "yaw": pl.Float64, "speed": pl.Float64, "length": pl.Float64,
                                                     "width": pl.Float64, "steer": pl.Float64, "throttle": pl.Float64,
                                                     "brake": pl.Float64, "infractions": pl.String}),
            "trace_actors": pl.DataFrame(self.actors, schema={"step": pl.Int64, "id": pl.String, "kind": pl.Int8,
                                                               "parked": pl.Boolean, "x": pl.Float64, "y": pl.Float64,
                                                               "yaw": pl.Float64, "length": pl.Float64, "width": pl.Float64}),
            "trace_signals": pl.DataFrame(self.signals, schema={"step": pl.Int64, "x": pl.Float64, "y": pl.Float64,
                                                                 "yaw": pl.Float64, "state": pl.String, "kind": pl.Int8}),
        }


def route_info(plan: RoutePlan, keypoints: RouteKeypoints, step_length: float, control_hz: float,
               privileged: bool) -> RouteInfo:
    """What the agent is told of its route at setup: the sparse route points (the plan itself only if privileged)."""
    r = plan.route
    return RouteInfo(r.id, r.town, r.kind, float(plan.length), keypoints.xy.copy(),
                     tuple(RoadOption(int(c)) for c in keypoints.command), step_length, control_hz,
                     plan if privileged else None)


def run_route(world, plan: RoutePlan, agent: Agent, params: EvaluateParams, step_length: float,
              sensor_suite=None, locator: LaneLocator | None = None, progress=None,
              targets: TargetsParams | None = None) -> tuple[RouteOutcome, Trace]:
    """Drive ``agent`` over ``plan`` in ``world`` (not yet started) until the route ends.

    ``sensor_suite(state) -> dict[str, ndarray]`` renders the sensors of a
    ``track = "sensors"`` agent; ``targets`` sets its route points as in the learner's
    training data (default: the sensors defaults). ``world`` is left running: the caller closes it.
    """
    control_hz = params.control_hz_of(agent.track)
    every = control_period_steps(control_hz, step_length)
    # an agent that decides on its last perception renders its sensors only every perception period
    perceive_every = params.perception_period_steps(step_length) if getattr(agent, "holds_predictions", False) else every
    last_perceived: int | None = None
    t_wall = time.perf_counter()
    state = world.start(plan)
    static_map = world.static_map
    criteria = RouteCriteria(plan, static_map, params.criteria, step_length, locator=locator,
                             stop_lines=town_stop_lines(str(world.town.net)))  # red lights count in any lane
    trace = Trace(every=params.trace_every_steps)
    privileged = agent.track == "privileged"
    if not privileged and agent.track != "sensors":
        raise ValueError(f"agent {agent.name!r} has track {agent.track!r}: expected 'privileged' or 'sensors'")
    targets = targets or TargetsParams()
    keypoints = route_keypoints(plan, targets)
    info = route_info(plan, keypoints, step_length, control_hz, privileged)
    control = Control(0.0, 0.0, 1.0)
    # the agent's last decisions (its optional debug record, with the state it saw): what it said before a collision
    debug_record = getattr(agent, "debug_record", None)
    if getattr(type(agent), "debug_record", None) is Agent.debug_record:  # the default keeps none: not even called
        debug_record = None
    recent: deque = deque(maxlen=int(math.ceil(DEBUG_WINDOW_S * control_hz)) + 1)
    held: dict[str, float] = {}  # seconds of the current standstill by the agent's binding hazard or rule
    still_speed, period_s = params.criteria.blocked_speed, 1.0 / control_hz
    new = criteria.update(state)
    trace.record(state, control, new, plan, force=True)
    failure = ""
    try:
        agent.setup(info)
    except Exception as e:  # noqa: BLE001 - any agent failure is recorded, the evaluation goes on
        failure = f"agent setup failed: {type(e).__name__}: {e}"
    last_s = 0
    # the town's population (every vehicle and person SUMO simulates, not only the near ones), once per simulated second
    population = getattr(world, "population", None)
    pop_every = max(1, int(round(1.0 / step_length)))
    pop: list[tuple[int, int]] = [population()] if population else []
    timing = {"world": 0.0, "sensors": 0.0, "agent": 0.0, "criteria": 0.0}  # wall seconds per part of the loop
    clock = time.perf_counter
    while not criteria.ended and not failure:
        if state.step % every == 0:
            try:
                if privileged:
                    obs = PrivilegedObservation(state, plan, static_map)
                else:
                    fresh = last_perceived is None or state.step - last_perceived >= perceive_every
                    rendered = None
                    if fresh:
                        t = clock()
                        rendered = sensor_suite(state) if sensor_suite else None
                        timing["sensors"] += clock() - t
                        last_perceived = state.step
                    obs = sensor_observation(state, keypoints, targets, rendered, fresh)
                t = clock()
                control = checked_control(agent.run_step(obs))
                timing["agent"] += clock() - t
                rec = debug_record() if debug_record is not None else None
                recent.append((state, rec))
                if rec is not None:
                    if state.ego.speed >= still_speed:
                        held.clear()
                    else:
                        why = str(rec.get("hazard", rec.get("reason", "")))
                        held[why] = held.get(why, 0.0) + period_s
            except Exception as e:  # noqa: BLE001
                failure = f"agent failed at t={state.time:.1f} s: {type(e).__name__}: {e}"
                break
        t = clock()
        state = world.step(control)
        timing["world"] += clock() - t
        t = clock()
        new = criteria.update(state, recent)
        timing["criteria"] += clock() - t
        if new and len(trace.collisions) < MAX_COLLISION_SNAPSHOTS:
            trace.collisions += [(i, [*recent, (state, None)]) for i in new if i.kind.startswith("collisions_")]
            del trace.collisions[MAX_COLLISION_SNAPSHOTS:]
        trace.record(state, control, new, plan)
        if population and state.step % pop_every == 0:
            pop.append(population())
        if progress is not None:  # whole metres, like collect's bars
            s = int(criteria.completion.percentage * plan.length / 100.0)
            if s > last_s:
                progress.update(s - last_s)
                last_s = s
    try:
        agent.destroy()
    except Exception:  # noqa: BLE001 - a failing cleanup does not change the score
        pass
    if trace.ego["step"][-1] != state.step:
        trace.record(state, control, [], plan, force=True)
    queue = None
    last = next((d for _, d in reversed(recent) if d is not None), None)
    summary = decision_summary(last)
    if criteria.end in (END_BLOCKED, END_TIMEOUT) and not failure:
        queue = world_queue(world, (summary or {}).get("hazard_actor") or "")
    outcome = criteria.finish(end=END_AGENT_ERROR if failure else None, failure_reason=failure,
                              duration_system=time.perf_counter() - t_wall, queue=queue,
                              last_decision=summary, held=held)
    outcome.meta["agent"] = agent.name
    outcome.meta["steps"] = state.step
    if pop:
        arr = np.array(pop, dtype=np.float64)
        outcome.meta["population"] = {k: {"start": int(arr[0, j]), "mean": round(float(arr[:, j].mean()), 1),
                                          "min": int(arr[:, j].min()), "max": int(arr[:, j].max())}
                                      for j, k in enumerate(("vehicles", "persons"))}
    outcome.meta["timing_s"] = {**timing, **{f"agent_{k}": v for k, v in getattr(agent, "timings", {}).items()}}
    return outcome, trace


def route_signal(world) -> tuple[str, int, float, str] | None:
    """The ego's next signal on its route whose line its tail point has not crossed: (tls id, link index, distance
    from its front, state), None when none is near."""
    e = world.ego
    tail = e.route_s - RED_LIGHT_TAIL_SHARE * 0.5 * e.length
    ahead = [c for c in world.controls_ahead(world.read_tls_states()) if c.kind == ControlKind.SIGNAL and c.s > tail]
    if not ahead:
        return None
    c = min(ahead, key=lambda c: c.s)
    return c.tls_id, c.link_index, float(c.s - (e.route_s + 0.5 * e.length)), c.state


def route_leader(world) -> tuple[str, float] | None:
    """The nearest SUMO vehicle ahead of the ego on its route and within its lane, as (id, gap from the ego's front
    to its rear), None when none is within ``QUEUE_GAP_M``: the first hop of the queue (:func:`sumo_queue`)."""
    e, plan = world.ego, world.plan
    A = world.read_actors()
    front, best = e.route_s + 0.5 * e.length, None
    for i in range(len(A)):
        if A.parked[i] or A.kind[i] == int(ActorKind.PEDESTRIAN) \
                or (A.x[i] - e.x) ** 2 + (A.y[i] - e.y) ** 2 > (QUEUE_GAP_M + A.length[i] + e.length) ** 2:
            continue
        s, lat = plan.project(float(A.x[i]), float(A.y[i]), s_hint=e.route_s + 10.0)
        gap = s - 0.5 * float(A.length[i]) - front
        if abs(lat) <= 0.5 * plan.span_at(s).width and -LEADER_OVERLAP_M <= gap <= QUEUE_GAP_M \
                and (best is None or gap < best[1]):
            best = (str(A.ids[i]), float(gap))
    return best


def world_queue(world, hazard_id: str = "") -> dict | None:
    """The SUMO queue ahead of the ego (:func:`pipelines.leaderboard.explain.sumo_queue`, with the vehicle the agent
    stood for, ``hazard_id``) when ``world`` is a running libsumo session; None for any other world, or with the SUMO
    error's text when SUMO cannot say."""
    from pipelines.world.session import EGO_ID, World

    if not isinstance(world, World) or not getattr(world, "_running", False):
        return None
    try:
        return sumo_queue(EGO_ID, hazard_id, route_signal(world), route_leader(world))
    except Exception as e:  # noqa: BLE001 - an explanation never fails a route
        return {"error": f"{type(e).__name__}: {e}"}

