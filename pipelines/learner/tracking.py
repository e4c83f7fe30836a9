"""The map's objects tracked from frame to frame, for their speed (InterFuser's controller tracks its detections).

Each decision's objects (ego frame) are placed in the world by the ego's GNSS position and compass, and matched
greedily, nearest first, to the tracks of the previous decisions (within ``track_match_m`` of where each track
would be now). A track seen over at least ``track_min_age_s`` gives its object the speed it moved at over the
last ``track_window_s`` (below ``track_still_mps``: 0), in place of the speed the map predicts. A frame's
prediction has no memory: standing still before a crossing, the learner's map held a pedestrian 4.6 m ahead
walking at the car at 1.1 m/s for 170 s, never coming nearer (Town05_short_004; nobody was there), and
rolled forward that pedestrian kept the car in place; a track shows it never moved.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np

from pipelines.learner.params import ControllerParams


@dataclass
class Track:
    """One object's world positions over time, (t, x, y) newest last."""

    samples: deque = field(default_factory=deque)

    def add(self, t: float, x: float, y: float, window_s: float) -> None:
        self.samples.append((t, x, y))
        while len(self.samples) > 2 and t - self.samples[1][0] >= window_s:  # keep one sample beyond the window
            self.samples.popleft()

    def velocity(self) -> tuple[float, float]:
        """World velocity over the kept samples (0, 0 for a single sample)."""
        (t0, x0, y0), (t1, x1, y1) = self.samples[0], self.samples[-1]
        return (0.0, 0.0) if t1 <= t0 else ((x1 - x0) / (t1 - t0), (y1 - y0) / (t1 - t0))

    def age(self) -> float:
        return self.samples[-1][0] - self.samples[0][0]

    def predicted(self, dt: float) -> tuple[float, float]:
        """Where the object would be ``dt`` after its last sample at its velocity."""
        (vx, vy), (_, x, y) = self.velocity(), self.samples[-1]
        return x + vx * dt, y + vy * dt


class ObjectTracker:
    """Tracks of the objects the controller decodes (one route; :meth:`reset` between routes)."""

    def __init__(self, params: ControllerParams):
        self.params = params
        self.tracks: list[Track] = []
        self.last_t: float | None = None

    def reset(self) -> None:
        self.tracks, self.last_t = [], None

    def update(self, objects, pose: tuple[float, float, float], t: float):
        """The objects (``MapObjects``, ego frame) with the speed of their tracks where a track is old enough."""
        p = self.params
        ex, ey, eyaw = pose
        c, s = math.cos(eyaw), math.sin(eyaw)
        wx = ex + c * objects.x - s * objects.y
        wy = ey + s * objects.x + c * objects.y
        dt = 0.0 if self.last_t is None else t - self.last_t
        self.last_t = t
        alive = [k for k in self.tracks if t - k.samples[-1][0] <= p.track_forget_s]
        predicted = [k.predicted(dt) for k in alive]
        pairs = sorted((math.hypot(wx[i] - px, wy[i] - py), i, j) for i in range(len(objects))
                       for j, (px, py) in enumerate(predicted))
        track_of: dict[int, Track] = {}
        used: set[int] = set()
        for d, i, j in pairs:
            if d > p.track_match_m:
                break
            if i in track_of or j in used:
                continue
            track_of[i] = alive[j]
            used.add(j)
        speed = np.array(objects.speed, np.float64, copy=True)
        for i in range(len(objects)):
            track = track_of.get(i)
            if track is None:
                track = Track()
                alive.append(track)
            track.add(t, float(wx[i]), float(wy[i]), p.track_window_s)
            if track.age() >= p.track_min_age_s:
                v = math.hypot(*track.velocity())
                speed[i] = v if v >= p.track_still_mps else 0.0
        self.tracks = alive
        return replace(objects, speed=speed)
