"""Recovery views: the shifted ego, the expert's waypoints seen from it, and which shifts are drawn."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from pipelines.sensors.params import PoseShiftParams
from pipelines.sensors.pose_shift import PoseShift, PoseShifter, apply_shift, shifted_ego
from pipelines.world.geometry import Box, footprint_outside_fraction
from pipelines.world.state import ActorKind, EgoState
from pipelines.world.static_map import StaticMap
from tests.test_sensors import actor, frame, straight_town


def test_a_shifted_view_sees_the_same_world_waypoints_from_its_new_pose():
    ego = EgoState(5.0, -1.6, 0.1, 6.0, lateral=0.05)
    wp = np.stack([np.arange(1, 11) * 3.0, np.linspace(0.0, 0.8, 10)], 1)
    state, wp_shifted = apply_shift(frame([], ego=ego), wp, PoseShift(1.0, 0.2))
    moved = state.ego
    assert np.allclose((moved.x, moved.y), ego.to_world(0.0, 1.0))
    assert moved.yaw == pytest.approx(0.3) and moved.lateral == pytest.approx(1.05)
    assert (moved.speed, moved.length, moved.route_s) == (ego.speed, ego.length, ego.route_s)
    assert np.allclose(np.stack(moved.to_world(wp_shifted[:, 0], wp_shifted[:, 1]), 1),
                       np.stack(ego.to_world(wp[:, 0], wp[:, 1]), 1))


def test_from_a_metre_right_of_the_lane_the_waypoints_lead_back_to_it():
    ego = EgoState(0.0, -1.6, 0.0, 6.0)
    wp = np.stack([np.arange(1, 11) * 3.0, np.zeros(10)], 1)  # on the lane's centre line
    _, right = apply_shift(frame([], ego=ego), wp, PoseShift(-1.0, 0.0))
    assert np.allclose(right[:, 1], 1.0) and np.allclose(right[:, 0], wp[:, 0])
    _, turned = apply_shift(frame([], ego=ego), wp, PoseShift(0.0, math.radians(-10)))  # heading right of the lane
    assert np.all(turned[:, 1] > 0)  # the lane is to its left
    same_state, same = apply_shift(frame([], ego=ego), wp, PoseShift())
    assert same_state.ego is ego and np.array_equal(same, wp)


def _draws(shifter, state, frames=range(300), route="Straight_short_000"):
    return [shifter.draw(state, route, k) for k in frames]


def test_draws_are_reproducible_within_bounds_and_on_the_road():
    town = straight_town()
    p = PoseShiftParams(share=0.3, min_lateral_m=0.3, max_lateral_m=1.5, max_yaw_deg=12.0)
    state = frame([], ego=EgoState(0.0, -1.6, 0.0, 6.0))
    a, b = _draws(PoseShifter(p, town), state), _draws(PoseShifter(p, town), state)
    assert a == b
    shifted = [s for s in a if not s.is_none]
    assert 0.2 < len(shifted) / len(a) < 0.4
    assert all(0.3 <= abs(s.lateral_m) <= 1.5 and abs(s.yaw_rad) <= math.radians(12.0) for s in shifted)
    assert {s.lateral_m > 0 for s in shifted} == {True, False}
    for s in shifted:
        assert footprint_outside_fraction(Box.of(shifted_ego(state.ego, s)), town.drivable) <= p.max_outside_share
    assert _draws(PoseShifter(p.model_copy(update={"seed": 1}), town), state) != a
    assert all(s.is_none for s in _draws(PoseShifter(PoseShiftParams(share=0.0), town), state))


def test_no_shift_touches_an_actor_or_a_pole():
    town = straight_town()
    p = PoseShiftParams(share=1.0)
    ego = EgoState(0.0, 0.0, 0.0, 6.0)
    left_car = actor(1, ActorKind.VEHICLE, 0.0, 2.2)  # 1.25 .. 3.15 m left: every left shift within 0.3 m of it
    only_right = [s for s in _draws(PoseShifter(p, town), frame([left_car], ego=ego)) if not s.is_none]
    assert only_right and all(s.lateral_m < 0 for s in only_right)
    right_car = actor(2, ActorKind.VEHICLE, 0.0, -2.2)
    assert all(s.is_none for s in _draws(PoseShifter(p, town), frame([left_car, right_car], ego=ego)))
    poled = StaticMap(town.town, town.lanes, town.junctions, town.buildings, town.building_heights,
                      np.array([[0.0, -1.5, 0.15, 4.0]]), town.parked, town.signal_heads, town.bounds)
    assert all(s.is_none for s in _draws(PoseShifter(p, poled), frame([left_car], ego=ego)))


def test_bad_shift_params_are_refused():
    with pytest.raises(ValidationError, match="min_lateral_m"):
        PoseShiftParams(min_lateral_m=2.0, max_lateral_m=1.0)
    with pytest.raises(ValidationError):
        PoseShiftParams(share=1.5)
