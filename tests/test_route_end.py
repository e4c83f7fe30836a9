"""The route-end rules (pipelines/world/route_end.py), one copy for the leaderboard and the data drives."""

from __future__ import annotations

import numpy as np

from pipelines.collect.drive import route_time_budget, standstill_clock
from pipelines.leaderboard.criteria import BlockedCriterion, route_timeout_s as leaderboard_timeout_s
from pipelines.leaderboard.params import CriteriaParams
from pipelines.world.route_end import StandstillClock, route_timeout_s

DT = 0.1


def _old_collect_blocked_step(speeds, dt):
    """The data drives' rule as pipelines/collect/drive.py wrote it before it moved to the world layer."""
    still_s = 0.0
    for i, v in enumerate(speeds):
        still_s = still_s + dt if v < 0.1 else 0.0
        if still_s >= 180.0:
            return i
    return None


def _blocked_step(clock, speeds, dt):
    for i, v in enumerate(speeds):
        if clock.update(i * dt, v):
            return i
    return None


def test_timeout_truncated_for_the_leaderboard_not_for_the_data_drives():
    for length in (0.0, 200.0, 201.7, 1734.2, 12345.678):
        assert route_timeout_s(length) == int(0.8 * length + 5.0)
        assert leaderboard_timeout_s(length, CriteriaParams()) == int(0.8 * length + 5.0)
        assert route_time_budget(length) == 0.8 * length + 5.0  # bit for bit what collect wrote before
    assert isinstance(route_timeout_s(201.7), int) and route_timeout_s(201.7) == 166 and route_time_budget(201.7) > 166.3


def test_data_drive_standstill_is_the_old_collect_rule_step_for_step():
    rng = np.random.default_rng(0)
    for _ in range(50):
        # moving and standing spells, some long enough to block
        speeds = np.concatenate([np.where(rng.random(n) < 0.5, 0.0, 5.0) if k % 2 else np.full(n, rng.choice([0.0, 0.05, 0.1, 3.0]))
                                 for k, n in enumerate(rng.integers(1, 2200, size=6))])
        for dt in (DT, 0.05, 0.2):
            assert _blocked_step(standstill_clock(dt), speeds, dt) == _old_collect_blocked_step(speeds, dt)


def test_the_two_variants_differ_by_a_step_or_two_and_it_is_written_down():
    standing = np.zeros(2000)
    moving_then_standing = np.concatenate([np.full(100, 5.0), np.zeros(2000)])  # last moving at t = 9.9 s
    lb = lambda: StandstillClock()  # noqa: E731
    assert _blocked_step(standstill_clock(DT), standing, DT) == _old_collect_blocked_step(standing, DT)
    # the leaderboard wants strictly more than 180 s since the start (t0 = 0) or the last moving step
    assert _blocked_step(lb(), standing, DT) * DT > 180.0
    # the data drives count the first standing step and stop at >=; the sum of the step lengths rounds below
    # their multiple, which wins a step back: never later, at most two steps earlier (here one and none)
    assert _blocked_step(lb(), standing, DT) - _blocked_step(standstill_clock(DT), standing, DT) == 1
    assert _blocked_step(lb(), moving_then_standing, DT) - _blocked_step(standstill_clock(DT), moving_then_standing, DT) == 0


def test_blocked_criterion_keeps_the_leaderboard_rule():
    c = BlockedCriterion(CriteriaParams())
    assert c.clock.step_s is None and not c.failed
