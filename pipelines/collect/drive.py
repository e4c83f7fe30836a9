"""Drive the expert along one route and log it (paper Step 1-1)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pipelines.collect.schema import LogBuilder
from pipelines.world.route_end import StandstillClock, route_timeout_s

GOAL_TOLERANCE_M = 2.0


def route_time_budget(length_m: float) -> float:
    """The data drives' route timeout: the leaderboard's 0.8 s per metre plus 5 s, not truncated to whole seconds."""
    return route_timeout_s(length_m, whole_seconds=False)


def standstill_clock(dt: float) -> StandstillClock:
    """The data drives' blocked rule: the leaderboard's 0.1 m/s for 180 s, counted as a sum of ``dt`` per step."""
    return StandstillClock(step_s=dt)


def route_outcome(state, plan, budget: float, standstill: StandstillClock) -> str | None:
    """The outcome after this state: ``goal``, ``timeout``, ``blocked`` or None (drive on); counts the step on ``standstill``."""
    if state.ego.route_s >= plan.length - GOAL_TOLERANCE_M:
        return "goal"
    if state.time >= budget:
        return "timeout"
    return "blocked" if standstill.update(state.time, state.ego.speed) else None


@dataclass
class DriveSummary:
    """How one expert drive along a route went: its outcome, frames, simulated time and timings."""

    route_id: str
    town: str
    outcome: str  # goal | timeout | blocked
    frames: int
    steps: int
    sim_seconds: float
    route_length: float
    progress_m: float
    timings: dict = field(default_factory=dict)  # wall seconds per phase: sumo, read, expert, log
    noise: dict = field(default_factory=dict)  # NoiseStats.to_json() of the drive ({} without an injector)

    def to_json(self) -> dict:
        return dict(self.__dict__)


def drive_expert(world, plan, expert, log_hz: float, progress=None, noise=None) -> tuple[LogBuilder, DriveSummary]:
    """Run the expert closed loop from the route start until the goal, the timeout or a block.

    ``world`` is a started :class:`~pipelines.world.session.World` whose first state
    is ``world.state()``; one frame in ``1 / (log_hz * step_length)`` steps is logged.
    ``noise`` (a :class:`~pipelines.collect.noise.NoiseInjector`, asked once per step) turns the
    expert's control into the one executed; the log keeps the expert's as the label and both.
    """
    dt = world.params.step_length
    every = max(int(round(1.0 / (log_hz * dt))), 1)
    budget = route_time_budget(plan.length)
    log = LogBuilder(plan.route.id, plan.route.town)
    timings = {"sumo_step": 0.0, "state_read": 0.0, "expert": 0.0, "log": 0.0}
    memory = None  # the expert starts with an empty memory (see ExpertMemory)
    state = world.state()
    frame = 0
    standstill = standstill_clock(dt)
    while True:
        t0 = time.perf_counter()
        action, memory = expert.act(state, plan, memory)
        executed, noisy = (action.control, False) if noise is None else noise.executed(state, action)
        t1 = time.perf_counter()
        timings["expert"] += t1 - t0
        if state.step % every == 0:
            log.add(frame, state, action, executed, noisy)
            frame += 1
        t2 = time.perf_counter()
        timings["log"] += t2 - t1
        outcome = route_outcome(state, plan, budget, standstill)
        if outcome is not None:
            break
        world.advance(executed)
        t3 = time.perf_counter()
        state = world.state()
        t4 = time.perf_counter()
        timings["sumo_step"] += t3 - t2
        timings["state_read"] += t4 - t3
        if progress is not None and int(state.ego.route_s) > progress.n:
            progress.update(int(state.ego.route_s) - progress.n)
    summary = DriveSummary(plan.route.id, plan.route.town, outcome, frame, state.step, state.time, plan.length,
                           state.ego.route_s, timings, noise.stats.to_json() if noise is not None else {})
    return log, summary
