"""How well a density map finds the actors: objects matched to the true ones, precision, recall, phantoms.

One scorer serves validation (``Trainer.validate``) and ``bench/map_decoding.py``. The true objects
of a frame are its target map's (every occupied cell points at its actor's centre; centres within
1.5 m are one actor). A predicted object matches the nearest unmatched true object within
``MATCH_M``; otherwise it is a phantom, "on the lane" when it is ahead of the ego (x > 0) within
``LANE_HALF_WIDTH_M`` of its centre line, where the controller would brake for it. ``ahead`` scores
count only objects (true and predicted) whose centre is ahead of the ego (x >= 0, the map's 18 m),
the ones the controller checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipelines.learner.controller import MapObjects, find_objects
from pipelines.sensors.params import TargetsParams

MATCH_M = 2.0
LANE_HALF_WIDTH_M = 1.6
TRUE_MERGE_M = 1.5
RANGE_BINS_M = (0.0, 6.0, 12.0, 18.0)  # recall by distance ahead of the true object's centre
ELONGATED = 1.5  # a true box this many times longer than wide has an orientation that matters (not a pedestrian's)


def true_objects(physical: np.ndarray, grid: TargetsParams) -> MapObjects:
    """The actors of a target map (physical units)."""
    return find_objects(np.asarray(physical, np.float64), 0.0, grid, TRUE_MERGE_M)


def match_partners(pred: MapObjects, true: MapObjects) -> np.ndarray:
    """For each predicted object, the index of the true object it matches, or -1 (greedy, most probable first)."""
    partner = np.full(len(pred), -1)
    taken = np.zeros(len(true), bool)
    for i in np.argsort(-pred.prob, kind="stable"):
        if not len(true):
            break
        d = np.hypot(true.x - pred.x[i], true.y - pred.y[i])
        d[taken] = np.inf
        j = int(np.argmin(d))
        if d[j] < MATCH_M:
            taken[j], partner[i] = True, j
    return partner


def box_yaw_error(pred_yaw: np.ndarray, true_yaw: np.ndarray) -> np.ndarray:
    """The angle (rad, 0 to pi/2) between two boxes' long axes: a box is the same turned by pi, so this is what a
    footprint check sees (a car predicted across its lane blocks the lane beside it)."""
    d = np.abs(np.asarray(pred_yaw) - np.asarray(true_yaw)) % np.pi
    return np.minimum(d, np.pi - d)


@dataclass
class MapScore:
    """Counts over frames; :meth:`summary` gives the rates."""

    ahead_only: bool = False
    frames: int = 0
    tp: int = 0
    fp: int = 0
    fn: int = 0
    lane_fp: int = 0
    bins_true: list = field(default_factory=lambda: [0] * (len(RANGE_BINS_M) - 1))
    bins_found: list = field(default_factory=lambda: [0] * (len(RANGE_BINS_M) - 1))
    box_yaw_errors: list = field(default_factory=list)  # rad, of each matched object whose true box is elongated

    def add(self, pred: MapObjects, true: MapObjects) -> None:
        """Score one frame."""
        if self.ahead_only:
            pred, true = pred.select(pred.x >= 0.0), true.select(true.x >= 0.0)
        partner = match_partners(pred, true)
        hit, j = partner >= 0, partner[partner >= 0]
        found = np.zeros(len(true), bool)
        found[j] = True
        elongated = true.length[j] >= ELONGATED * true.width[j]
        self.box_yaw_errors += box_yaw_error(pred.yaw[hit][elongated], true.yaw[j][elongated]).tolist()
        self.frames += 1
        self.tp += int(hit.sum())
        self.fp += int((~hit).sum())
        self.fn += int((~found).sum())
        self.lane_fp += int(((~hit) & (pred.x > 0) & (np.abs(pred.y) < LANE_HALF_WIDTH_M)).sum())
        b = np.digitize(true.x, RANGE_BINS_M) - 1
        for k in range(len(RANGE_BINS_M) - 1):
            self.bins_true[k] += int((b == k).sum())
            self.bins_found[k] += int((found & (b == k)).sum())

    def summary(self) -> dict:
        n = max(self.frames, 1)
        out = {"precision": self.tp / max(self.tp + self.fp, 1), "recall": self.tp / max(self.tp + self.fn, 1),
               "objects_per_frame": (self.tp + self.fp) / n, "true_objects_per_frame": (self.tp + self.fn) / n,
               "lane_phantoms_per_frame": self.lane_fp / n}
        errors = np.degrees(self.box_yaw_errors)
        out["box_yaw_error_deg_median"] = float(np.median(errors)) if len(errors) else None
        out["box_yaw_error_over_30deg"] = float((errors > 30.0).mean()) if len(errors) else None
        for k in range(len(RANGE_BINS_M) - 1):
            lo, hi = RANGE_BINS_M[k], RANGE_BINS_M[k + 1]
            out[f"recall_x{lo:g}_{hi:g}m"] = self.bins_found[k] / self.bins_true[k] if self.bins_true[k] else None
        return out


@dataclass
class ConflictScore:
    """How often the controller's conflict check (:func:`pipelines.learner.controller.conflict_distance`) on the
    predicted objects agrees with the same check on the true ones, along each frame's target waypoints (the
    expert's path). ``false``: the prediction stops the car where the truth does not; ``missed``: the reverse."""

    frames: int = 0
    both: int = 0
    false: int = 0
    missed: int = 0

    def add(self, pred: MapObjects, true: MapObjects, waypoints: np.ndarray, params) -> None:
        """Score one frame; the true objects are checked with their yaws as they are (no snapping)."""
        from pipelines.learner.controller import conflict_distance

        predicted = conflict_distance(pred, waypoints, params) is not None
        real = conflict_distance(true, waypoints, params.model_copy(update={"parallel_snap_deg": 0.0})) is not None
        self.frames += 1
        self.both += predicted and real
        self.false += predicted and not real
        self.missed += real and not predicted

    def summary(self) -> dict:
        n, real = max(self.frames, 1), self.both + self.missed
        return {"frames": self.frames, "true_conflicts_per_frame": real / n, "false_conflicts_per_frame": self.false / n,
                "missed_conflicts": self.missed, "true_conflicts": real,
                "missed_share": self.missed / real if real else None}
