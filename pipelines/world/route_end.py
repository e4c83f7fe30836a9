"""When a drive along a route is over: the leaderboard 1.0 route timeout and agent-blocked rules, one copy.

The closed-loop evaluation (``pipelines.leaderboard.criteria``) and the expert's data drives
(``pipelines.collect.drive``, and through it the counterfactual stage's step-2 drives) both end
a route by these rules. They live in the world layer because it is the one layer both may
import (the layers contract in pyproject.toml: collect sits below the leaderboard).

The data drives have always used two small variants, kept here as parameters so that the
collected logs stay the same to the frame:

- their time budget is not truncated to whole seconds (``whole_seconds=False``; the leaderboard
  truncates, ``int(0.8 * length + 5)``), so a data drive may run up to a second longer;
- their standstill is counted by summing the step length of each step below the speed
  threshold, the starting step included, and ends the drive at ``after_s`` or more
  (``step_s=dt``); the leaderboard measures the time since the ego was last at or above the
  threshold (the route start counting as such a moment) and wants strictly more than
  ``after_s``. A stuck data drive therefore ends at most two steps before an evaluated one would
  (never after it; the rounding of the summed step lengths can make it the same step).
"""

from __future__ import annotations

TIMEOUT_S_PER_M = 0.8  # route_scenario._estimate_route_timeout
TIMEOUT_INITIAL_S = 5.0
BLOCKED_SPEED = 0.1  # m/s, ActorSpeedAboveThresholdTest
BLOCKED_AFTER_S = 180.0


def route_timeout_s(length_m: float, s_per_m: float = TIMEOUT_S_PER_M, initial_s: float = TIMEOUT_INITIAL_S,
                    whole_seconds: bool = True) -> float:
    """The time a route may take: ``s_per_m * length + initial_s``, truncated to whole seconds as leaderboard 1.0
    does (an ``int``) unless ``whole_seconds`` is False (the data drives' budget)."""
    budget = s_per_m * length_m + initial_s
    return int(budget) if whole_seconds else budget


class StandstillClock:
    """Whether the ego is blocked: below ``speed`` for longer than ``after_s``. Feed it every step; once blocked it stays so.

    By default the leaderboard 1.0 rule: blocked when below ``speed`` more than ``after_s`` after the
    last step at or above it (or after ``t0``). With ``step_s`` the data drives' variant (module
    docstring): ``step_s`` is summed for each step below ``speed`` and the drive is blocked at
    ``after_s`` or more.
    """

    def __init__(self, speed: float = BLOCKED_SPEED, after_s: float = BLOCKED_AFTER_S, t0: float = 0.0,
                 step_s: float | None = None):
        self.speed = speed
        self.after_s = after_s
        self.step_s = step_s
        self.last_moving = t0  # the leaderboard's rule
        self.still_s = 0.0  # the summed variant
        self.blocked = False

    def update(self, t: float, speed: float) -> bool:
        """Count one step at time ``t`` driven at ``speed``; True once the ego is blocked."""
        if self.blocked:
            return True
        if self.step_s is not None:
            self.still_s = self.still_s + self.step_s if speed < self.speed else 0.0
            self.blocked = self.still_s >= self.after_s
        elif speed < self.speed:
            self.blocked = t - self.last_moving > self.after_s
        else:
            self.last_moving = t
        return self.blocked
