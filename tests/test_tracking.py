"""The controller's object tracks: world-fixed objects seen from a moving ego, movers, and the standing phantom."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipelines.learner.controller import MapObjects, SafetyController
from pipelines.learner.params import ControllerParams
from pipelines.learner.tracking import ObjectTracker
from pipelines.world.state import ActorKind
from tests.test_learner_agent import DT, GRID, car, model_map, prediction

P = ControllerParams(track_objects=True)


def seen(world_xy, pose, map_speed=2.0) -> MapObjects:
    """What a perfect map shows of world points from ``pose`` (x, y, yaw), each with the map's speed ``map_speed``."""
    ex, ey, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    pts = np.asarray(world_xy, np.float64).reshape(-1, 2)
    dx, dy = pts[:, 0] - ex, pts[:, 1] - ey
    n = len(pts)
    return MapObjects(c * dx + s * dy, -s * dx + c * dy, np.zeros(n), np.full(n, 4.6), np.full(n, 1.9),
                      np.full(n, map_speed), np.full(n, 0.95))


def test_a_world_fixed_object_seen_from_a_moving_ego_tracks_as_standing():
    tracker = ObjectTracker(P)
    for k in range(12):
        t = k * 0.1
        pose = (5.0 * t, 0.0, 0.05 * t)  # the ego drives and turns a little
        out = tracker.update(seen([[20.0, 3.0]], pose), pose, t)
        assert out.speed[0] == (0.0 if t >= P.track_min_age_s - 1e-9 else 2.0)  # the map's speed until the track is old


@pytest.mark.parametrize("ego_speed", [0.0, 6.0])
def test_a_mover_tracks_at_its_own_speed(ego_speed):
    tracker = ObjectTracker(P)
    for k in range(15):
        t = k * 0.1
        pose = (ego_speed * t, 0.0, 0.0)
        out = tracker.update(seen([[15.0, -6.0 + 3.0 * t], [25.0, 4.0]], pose, map_speed=0.5), pose, t)
    assert out.speed[0] == pytest.approx(3.0, abs=1e-6) and out.speed[1] == 0.0
    assert len(tracker.tracks) == 2


def test_a_track_unseen_too_long_is_dropped_and_a_new_one_starts_young():
    tracker = ObjectTracker(P)
    pose = (0.0, 0.0, 0.0)
    for k in range(8):
        tracker.update(seen([[10.0, 2.0]], pose), pose, k * 0.1)
    tracker.update(seen([], pose), pose, 0.8 + P.track_forget_s + 0.1)
    out = tracker.update(seen([[10.0, 2.0]], pose), pose, 0.9 + P.track_forget_s + 0.1)
    assert len(tracker.tracks) == 1 and out.speed[0] == 2.0


def test_a_standing_phantom_walking_at_the_car_holds_it_only_untracked():
    """Town05_short_004: standing, the map held a pedestrian 4.6 m ahead walking at the car at 1.1 m/s for 170 s
    (it never came: nobody was there); rolled forward it met the car, tracked it stands where it is."""
    pedestrian = {**car(4.62, 1.2, yaw=3.08, speed=1.12, length=1.14, width=0.71), "kind": int(ActorKind.PEDESTRIAN)}
    standing = np.stack([np.linspace(0.1, 0.4, 10), np.zeros(10)], 1)
    pred = prediction(standing, model_map(pedestrian))
    for params, held in ((ControllerParams(), True), (P, False)):
        controller = SafetyController(params, DT, GRID)
        whys = [controller.step(pred, 0.0, DT, pose=(100.0, 50.0, 0.3))[1] for _ in range(8)]
        assert whys[0]["reason"] == "object" and whys[0]["conflict_distance"] == 0.0  # young tracks: the map's speed
        assert (whys[-1]["reason"] == "object") == held
