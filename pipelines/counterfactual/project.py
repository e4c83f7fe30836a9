"""Project a DiCE counterfactual onto what the world can realise, before it is checked and realised.

DiCE samples actor positions anywhere in their permitted box (ego frame), so many CFs
put a car on a pavement or a pedestrian in a building: SUMO then maps it onto some
far lane or refuses the edit (the main loss of expert validity measured before this
step: 133 of 353 passing CFs refused, mostly "outside the network"). Here every
moved or inserted actor of a CF is snapped onto the nearest lane point it may stand on:

=====================  ===========================================================
actor                  may stand on (``LaneGeom.kind``)
=====================  ===========================================================
vehicle, moved         ``road`` and ``internal`` lanes whose direction is within
                       ``snap_max_heading`` of the actor's heading (no wrong-way cars)
vehicle, inserted      ``road`` lanes (SUMO cannot insert inside a junction), same rule
pedestrian, moved      ``sidewalk`` and ``crossing`` lanes, either walking direction
pedestrian, inserted   ``sidewalk`` lanes
=====================  ===========================================================

The snapped actor takes the lane's heading (so a projected CF may change the slot's
``yaw`` by the heading error, which is why the projected CF is re-checked with the
yaw of edited slots allowed to vary). A CF is dropped, with the reason, when an actor
has no such lane within ``snap_max_dist`` metres, or when its box would overlap the
ego or another actor. The projected CF is what the student is asked again on, what
the edits are planned from and what the CF samples table records; the raw DiCE row
is kept beside it (``dice_`` columns) with the projection distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from pipelines.counterfactual.params import CFParams
from pipelines.observe.observe import round_features
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import ACTOR_TYPES, PAD, PEDESTRIAN, TWO_WHEELER, feature_names, slot_col
from pipelines.world.geometry import Box, boxes_overlap
from pipelines.world.state import WorldState, wrap_angle

# lane kinds an actor may be placed on, by (is pedestrian, is insertion)
_KINDS = {
    (False, False): ("road", "internal"),
    (False, True): ("road",),
    (True, False): ("sidewalk", "crossing"),
    (True, True): ("sidewalk",),
}
# footprint of an inserted actor (SUMO's default types)
INSERT_SIZE = {1: (5.0, 1.8), TWO_WHEELER: (1.6, 0.65), PEDESTRIAN: (0.3, 0.6)}
_MOVED = ("x", "y")


class ProjectionFailed(ValueError):
    """No realisable position for a CF actor (the reason is recorded on the CF)."""


@dataclass(frozen=True)
class Snap:
    x: float
    y: float
    yaw: float
    lane_id: str
    dist: float


class LaneSnapper:
    """Nearest point of a lane of the given kinds, from lane centre lines resampled every ``spacing`` m."""

    def __init__(self, lanes, spacing: float = 0.5):
        self._trees: dict[tuple[str, ...], tuple[cKDTree, np.ndarray, np.ndarray]] = {}
        pts, yaws, kinds, lane_ids = [], [], [], []
        for ln in lanes:
            shape = np.asarray(ln.shape, dtype=np.float64)
            if len(shape) < 2:
                continue
            for (x0, y0), (x1, y1) in zip(shape[:-1], shape[1:]):
                seg = math.hypot(x1 - x0, y1 - y0)
                if seg < 1e-6:
                    continue
                n = max(int(math.ceil(seg / spacing)), 1)
                t = np.arange(n + 1) / n
                pts.append(np.stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)], axis=1))
                yaws.append(np.full(n + 1, math.atan2(y1 - y0, x1 - x0)))
                kinds += [ln.kind] * (n + 1)
                lane_ids += [ln.id] * (n + 1)
        self._pts = np.concatenate(pts) if pts else np.zeros((0, 2))
        self._yaw = np.concatenate(yaws) if yaws else np.zeros(0)
        self._kind = np.asarray(kinds, dtype=object)
        self._lane = np.asarray(lane_ids, dtype=object)

    @classmethod
    def from_static_map(cls, static_map, spacing: float = 0.5) -> LaneSnapper:
        return cls(static_map.lanes, spacing)

    def _tree(self, kinds: tuple[str, ...]):
        if kinds not in self._trees:
            idx = np.flatnonzero(np.isin(self._kind, kinds))
            self._trees[kinds] = (cKDTree(self._pts[idx]) if len(idx) else None, idx, self._yaw[idx])
        return self._trees[kinds]

    def snap(self, x: float, y: float, yaw: float, kinds: tuple[str, ...], max_dist: float,
             max_heading: float | None) -> Snap | None:
        """Nearest lane point within ``max_dist`` whose direction is within ``max_heading`` rad of ``yaw``
        (``None``: either direction; the result then faces the lane direction nearest to ``yaw``)."""
        tree, idx, lane_yaw = self._tree(tuple(kinds))
        if tree is None:
            return None
        near = tree.query_ball_point([x, y], max_dist)
        if not near:
            return None
        near = np.asarray(near)
        d = np.hypot(self._pts[idx[near], 0] - x, self._pts[idx[near], 1] - y)
        ly = lane_yaw[near]
        err = np.abs(wrap_angle(ly - yaw))
        if max_heading is None:
            flip = err > math.pi / 2
            ly = np.where(flip, wrap_angle(ly + math.pi), ly)
        else:
            ok = err <= max_heading
            if not ok.any():
                return None
            near, d, ly = near[ok], d[ok], ly[ok]
        j = int(np.argmin(d))
        p = idx[near[j]]
        return Snap(float(self._pts[p, 0]), float(self._pts[p, 1]), float(ly[j]), str(self._lane[p]), float(d[j]))


def project_counterfactual(query: np.ndarray, cf_row: np.ndarray, slot_ids: tuple[str, ...], factual: WorldState,
                           snapper: LaneSnapper, cf: CFParams, obs: ObserveParams) -> tuple[np.ndarray, float, list[int]]:
    """The CF with every moved / inserted actor on a realisable lane point (see the module docstring).

    Returns the projected row (rounded like an observation), the largest distance an actor was
    moved by the projection (m) and the slots it edited; raises :class:`ProjectionFailed`."""
    n = obs.n_slots
    names = feature_names(n)
    col = {nm: j for j, nm in enumerate(names)}
    out = np.asarray(cf_row, dtype=np.float64).copy()
    ego = factual.ego
    a = factual.actors
    worst = 0.0
    placed: list[tuple[int, str, Box]] = []  # (slot, actor id or "", new box)
    moved_ids: set[str] = set()
    for k in range(n):
        g = lambda row, f: float(row[col[slot_col(k, f)]])  # noqa: E731
        tq, tc = int(round(g(query, "type"))), int(round(g(out, "type")))
        inserted = tq == PAD and tc in ACTOR_TYPES
        moved = tq in ACTOR_TYPES and any(abs(g(query, f) - g(out, f)) > 1e-4 for f in _MOVED)
        if not (inserted or moved):
            continue
        cx, cy = g(out, "x"), g(out, "y")
        if math.hypot(cx, cy) > obs.sensor_range:
            continue  # moved out of sight (removed) or inserted out of sight: nothing to place
        wx, wy = (float(v) for v in ego.to_world(cx, cy))
        wyaw = float(wrap_angle(ego.yaw + g(out, "yaw")))
        ped = tc == PEDESTRIAN
        s = snapper.snap(wx, wy, wyaw, _KINDS[(ped, inserted)], cf.snap_max_dist, None if ped else cf.snap_max_heading)
        if s is None:
            what = "inserted" if inserted else "moved"
            lanes = "/".join(_KINDS[(ped, inserted)])
            raise ProjectionFailed(f"slot {k} ({what} type {tc}) at ({cx:.1f}, {cy:.1f}) ego frame: no {lanes} lane "
                                   f"within {cf.snap_max_dist:g} m" + ("" if ped else " in its direction"))
        ex, ey = (float(v) for v in ego.to_ego(s.x, s.y))
        out[col[slot_col(k, "x")]], out[col[slot_col(k, "y")]] = ex, ey
        out[col[slot_col(k, "yaw")]] = float(wrap_angle(s.yaw - ego.yaw))
        worst = max(worst, s.dist)
        if inserted:
            length, width = INSERT_SIZE[tc]
            aid = ""
        else:
            aid = slot_ids[k]
            i = a.index(aid)
            length, width = float(a.length[i]), float(a.width[i])
            moved_ids.add(aid)
        placed.append((k, aid, Box(s.x, s.y, s.yaw, length, width)))
    # a placed actor must not overlap the ego, another placed actor or an actor left where it is
    ego_box = Box(ego.x, ego.y, ego.yaw, ego.length, ego.width)
    keep = np.asarray([i for i, aid in enumerate(a.ids) if aid not in moved_ids and not a.parked[i]], dtype=np.int64) \
        if len(a) else np.zeros(0, dtype=np.int64)
    for j, (k, _aid, box) in enumerate(placed):
        if boxes_overlap(box, ego_box.x, ego_box.y, ego_box.yaw, ego_box.length, ego_box.width)[0]:
            raise ProjectionFailed(f"slot {k}: the projected actor would overlap the ego")
        if len(keep) and boxes_overlap(box, a.x[keep], a.y[keep], a.yaw[keep], a.length[keep], a.width[keep]).any():
            raise ProjectionFailed(f"slot {k}: the projected actor would overlap another actor")
        for k2, _a2, b2 in placed[j + 1:]:
            if boxes_overlap(box, b2.x, b2.y, b2.yaw, b2.length, b2.width)[0]:
                raise ProjectionFailed(f"slots {k} and {k2}: the projected actors would overlap")
    return round_features(out, names, np.float64), worst, [k for k, _, _ in placed]


def edited_slots(query: np.ndarray, cf_row: np.ndarray, n_slots: int) -> int:
    """How many slots a CF changes (1 = a single-actor / single-signal edit)."""
    names = feature_names(n_slots)
    n_ext = len(names) - n_slots * 6
    q = np.asarray(query)[n_ext:].reshape(n_slots, 6)
    c = np.asarray(cf_row)[n_ext:].reshape(n_slots, 6)
    changed = np.abs(q - c) > 1e-4
    # a padding slot that stays padding does not count, whatever DiCE wrote into its x/y
    stays_pad = (np.rint(q[:, 0]) == PAD) & (np.rint(c[:, 0]) == PAD)
    return int((changed.any(axis=1) & ~stays_pad).sum())
