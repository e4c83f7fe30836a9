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

The same :meth:`Projector.block` runs inside DiCE's loop, on every sample DiCE draws
(:class:`~pipelines.counterfactual.dice_engine.RealisableStudent`), so DiCE searches on what
the world would realise; :meth:`Projector.one`, the check of each returned CF, is that
block on one row, so the two cannot disagree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from pipelines.counterfactual.params import CFParams
from pipelines.observe.observe import reserve_slots, round_features
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import ACTOR_TYPES, PAD, PEDESTRIAN, SLOT_FIELDS, TWO_WHEELER, feature_names, slot_col
from pipelines.world.geometry import box_pairs_overlap
from pipelines.world.state import EgoState, WorldState, wrap_angle

# lane kinds an actor may be placed on, by (is pedestrian, is insertion)
_KINDS = {
    (False, False): ("road", "internal"),
    (False, True): ("road",),
    (True, False): ("sidewalk", "crossing"),
    (True, True): ("sidewalk",),
}
# footprint of an inserted actor (SUMO's default types)
INSERT_SIZE = {1: (5.0, 1.8), TWO_WHEELER: (1.6, 0.65), PEDESTRIAN: (0.3, 0.6)}


class ProjectionFailed(ValueError):
    """No realisable position for a CF actor (the reason is recorded on the CF)."""


@dataclass(frozen=True)
class Snap:
    """Where the projection put an actor: the pose on its lane or sidewalk and how far it moved."""

    x: float
    y: float
    yaw: float
    lane_id: str
    dist: float


class LaneSnapper:
    """Nearest point of a lane of the given kinds, from lane centre lines resampled every ``spacing`` m."""

    K_NEAREST = 48  # lane points looked at per query before the exact (ball) fallback

    def __init__(self, lanes, spacing: float = 0.5):
        self._trees: dict[tuple[str, ...], tuple[cKDTree | None, np.ndarray, np.ndarray]] = {}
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

    def __getstate__(self):  # the KD-trees are rebuilt on demand (cheaper to build than to pickle)
        d = dict(self.__dict__)
        d["_trees"] = {}
        return d

    def _tree(self, kinds: tuple[str, ...]):
        if kinds not in self._trees:
            idx = np.flatnonzero(np.isin(self._kind, kinds))
            self._trees[kinds] = (cKDTree(self._pts[idx]) if len(idx) else None, idx, self._yaw[idx])
        return self._trees[kinds]

    def snap_many(self, x, y, yaw, kinds: tuple[str, ...], max_dist: float, max_heading: float | None):
        """Vectorised :meth:`snap`: arrays ``(x, y, yaw, dist, ok, point)`` of the nearest lane points
        (``point``: index of the lane point, -1 where none qualifies)."""
        x, y, yaw = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (x, y, yaw))
        m = len(x)
        sx, sy, syaw, sd = np.zeros(m), np.zeros(m), np.zeros(m), np.full(m, np.inf)
        ok, point = np.zeros(m, dtype=bool), np.full(m, -1, dtype=np.int64)
        tree, idx, lane_yaw = self._tree(tuple(kinds))
        if tree is None or m == 0:
            return sx, sy, syaw, sd, ok, point
        k = min(self.K_NEAREST, len(idx))
        d, j = tree.query(np.stack([x, y], axis=1), k=k, distance_upper_bound=max_dist)
        d, j = d.reshape(m, k), j.reshape(m, k)
        good = np.isfinite(d)
        ly, along = _facing(lane_yaw[np.where(good, j, 0)], yaw[:, None], max_heading)
        good &= along
        first = np.argmax(good, axis=1)  # kNN answers are sorted by distance
        ok = good.any(axis=1)
        r = np.flatnonzero(ok)
        p = idx[j[r, first[r]]]
        sx[r], sy[r], syaw[r], sd[r], point[r] = self._pts[p, 0], self._pts[p, 1], ly[r, first[r]], d[r, first[r]], p
        # all k answers in range yet none in the actor's direction: look at every point in range
        for i in np.flatnonzero(~ok & np.isfinite(d[:, -1])):
            near = np.asarray(tree.query_ball_point([x[i], y[i]], max_dist))
            dd = np.hypot(self._pts[idx[near], 0] - x[i], self._pts[idx[near], 1] - y[i])
            ll, sel = _facing(lane_yaw[near], yaw[i], max_heading)
            if sel.any():
                q = np.flatnonzero(sel)[np.argmin(dd[sel])]
                point[i] = p = idx[near[q]]
                sx[i], sy[i], syaw[i], sd[i], ok[i] = self._pts[p, 0], self._pts[p, 1], ll[q], dd[q], True
        return sx, sy, syaw, sd, ok, point

    def snap(self, x: float, y: float, yaw: float, kinds: tuple[str, ...], max_dist: float,
             max_heading: float | None) -> Snap | None:
        """Nearest lane point within ``max_dist`` whose direction is within ``max_heading`` rad of ``yaw``
        (``None``: either direction; the result then faces the lane direction nearest to ``yaw``)."""
        sx, sy, syaw, sd, ok, point = self.snap_many(x, y, yaw, kinds, max_dist, max_heading)
        if not ok[0]:
            return None
        return Snap(float(sx[0]), float(sy[0]), float(syaw[0]), str(self._lane[point[0]]), float(sd[0]))


def _facing(lane_yaw: np.ndarray, yaw, max_heading: float | None) -> tuple[np.ndarray, np.ndarray]:
    """The heading an actor takes on each lane point and whether it may stand there: within
    ``max_heading`` of the lane's direction, or (``None``, pedestrians) either direction, facing
    the one nearest its heading."""
    err = np.abs(wrap_angle(lane_yaw - yaw))
    if max_heading is None:
        return np.where(err > math.pi / 2, wrap_angle(lane_yaw + math.pi), lane_yaw), np.ones(err.shape, dtype=bool)
    return lane_yaw, err <= max_heading


@dataclass(frozen=True)
class ProjectionContext:
    """What projecting and re-observing the CFs of one anchor frame needs from it (small and picklable:
    it goes to the DiCE worker with the query)."""

    ego: EgoState
    slot_length: np.ndarray  # (n_slots,) footprint of each slot's actor (0: padding / signal)
    slot_width: np.ndarray
    slot_keep: np.ndarray  # (n_slots,) the slot actor's index in the keep arrays, -1 if none
    keep: np.ndarray  # (K, 5) x, y, yaw, length, width of the actors near the ego that are not parked
    # the next-nearest candidates beyond the slots (observe.reserve_slots): they move up into the slots
    # a CF vacates, in the canonical form the student is asked on
    reserve: np.ndarray  # (R, len(SLOT_FIELDS)) slot values, nearest first
    reserve_ids: tuple[str, ...]

    @classmethod
    def of(cls, factual: WorldState, slot_ids: tuple[str, ...], reach: float, obs: ObserveParams) -> ProjectionContext:
        ego, a = factual.ego, factual.actors
        near = np.zeros(0, dtype=np.int64)
        if len(a):
            near = np.flatnonzero(~a.parked & (np.hypot(a.x - ego.x, a.y - ego.y) <= reach))
        keep = np.stack([a.x[near], a.y[near], a.yaw[near], a.length[near], a.width[near]], axis=1) if len(near) \
            else np.zeros((0, 5))
        pos = {a.ids[i]: j for j, i in enumerate(near)}
        n = len(slot_ids)
        length, width, slot_keep = np.zeros(n), np.zeros(n), np.full(n, -1, dtype=np.int64)
        for k, aid in enumerate(slot_ids):
            if aid and aid in a.ids:
                i = a.index(aid)
                length[k], width[k] = float(a.length[i]), float(a.width[i])
                slot_keep[k] = pos.get(aid, -1)
        return cls(ego, length, width, slot_keep, keep, *reserve_slots(factual, slot_ids, obs))


@dataclass
class BlockProjection:
    """:meth:`Projector.block`'s answer: the projected rows and, per row, why it failed (``fail`` 0: it did not)."""

    rows: np.ndarray
    worst: np.ndarray  # largest distance an actor of the row was moved by the projection (m)
    placed: np.ndarray  # (m, n_slots) slots the projection placed
    fail: np.ndarray  # 0 ok, 1 no lane, 2 overlaps the ego, 3 overlaps another actor, 4 two placed actors overlap
    fail_slot: np.ndarray
    fail_slot2: np.ndarray
    fail_what: list  # per failed-for-no-lane row: (type, inserted, x, y) of the actor

    def reason(self, i: int, cf: CFParams) -> str:
        k, code = int(self.fail_slot[i]), int(self.fail[i])
        if code == 1:
            tc, inserted, cx, cy = self.fail_what[i]
            lanes = "/".join(_KINDS[(tc == PEDESTRIAN, inserted)])
            return (f"slot {k} ({'inserted' if inserted else 'moved'} type {tc}) at ({cx:.1f}, {cy:.1f}) ego frame: no "
                    f"{lanes} lane within {cf.snap_max_dist:g} m" + ("" if tc == PEDESTRIAN else " in its direction"))
        if code == 2:
            return f"slot {k}: the projected actor would overlap the ego"
        if code == 3:
            return f"slot {k}: the projected actor would overlap another actor"
        return f"slots {k} and {int(self.fail_slot2[i])}: the projected actors would overlap"


class Projector:
    """Projects CFs onto the lanes of one town: one row (:meth:`one`, which raises) or a block of
    rows at once (:meth:`block`, what the DiCE worker's realisable student runs on every sample)."""

    def __init__(self, snapper: LaneSnapper, cf: CFParams, obs: ObserveParams):
        self.snapper, self.cf, self.obs = snapper, cf, obs
        self.names = feature_names(obs.n_slots)

    @classmethod
    def of_map(cls, static_map, cf: CFParams, obs: ObserveParams) -> Projector | None:
        """The town's projector, or ``None`` when ``cf.project`` is off."""
        return cls(LaneSnapper.from_static_map(static_map), cf, obs) if cf.project else None

    def context(self, factual: WorldState, slot_ids: tuple[str, ...]) -> ProjectionContext:
        # placed actors are within sensor range plus the snap distance; boxes are at most ~20 m long
        return ProjectionContext.of(factual, slot_ids, self.obs.sensor_range + self.cf.snap_max_dist + 20.0, self.obs)

    def one(self, query: np.ndarray, cf_row: np.ndarray, ctx: ProjectionContext) -> tuple[np.ndarray, float, list[int]]:
        """The projected row (rounded like an observation), the largest projection distance (m) and the
        slots it placed; raises :class:`ProjectionFailed` with the reason."""
        b = self.block(query, np.asarray(cf_row, dtype=np.float64)[None, :], ctx)
        if b.fail[0]:
            raise ProjectionFailed(b.reason(0, self.cf))
        return b.rows[0], float(b.worst[0]), [int(k) for k in np.flatnonzero(b.placed[0])]

    def block(self, query: np.ndarray, X: np.ndarray, ctx: ProjectionContext) -> BlockProjection:
        cf, obs, n = self.cf, self.obs, self.obs.n_slots
        col = {nm: j for j, nm in enumerate(self.names)}
        X = np.array(X, dtype=np.float64, copy=True)
        m = len(X)
        ego = ctx.ego
        fail = np.zeros(m, dtype=np.int8)
        fail_slot, fail_slot2 = np.full(m, -1), np.full(m, -1)
        fail_what: list = [None] * m
        worst = np.zeros(m)
        placed = np.zeros((m, n), dtype=bool)
        moved_any = np.zeros((m, n), dtype=bool)
        box = np.zeros((m, n, 5))
        for k in range(n):
            jt, jx, jy, jyaw = (col[slot_col(k, f)] for f in ("type", "x", "y", "yaw"))
            tq = int(round(query[jt]))
            tc = np.rint(X[:, jt]).astype(np.int64)
            inserted = (tq == PAD) & np.isin(tc, ACTOR_TYPES)
            moved = (tq in ACTOR_TYPES) & ((np.abs(X[:, jx] - query[jx]) > 1e-4) | (np.abs(X[:, jy] - query[jy]) > 1e-4))
            moved_any[:, k] = moved
            # moved or inserted out of sight: removed / nothing to place
            act = (inserted | moved) & (np.hypot(X[:, jx], X[:, jy]) <= obs.sensor_range) & (fail == 0)
            for (ped, ins), kinds in _KINDS.items():
                r = np.flatnonzero(act & ((tc == PEDESTRIAN) == ped) & (inserted == ins))
                if not len(r):
                    continue
                wx, wy = ego.to_world(X[r, jx], X[r, jy])
                wyaw = wrap_angle(ego.yaw + X[r, jyaw])
                sx, sy, syaw, sd, ok, _ = self.snapper.snap_many(wx, wy, wyaw, kinds, cf.snap_max_dist,
                                                              None if ped else cf.snap_max_heading)
                for i in r[~ok]:
                    fail[i], fail_slot[i] = 1, k
                    fail_what[i] = (int(tc[i]), bool(ins), float(X[i, jx]), float(X[i, jy]))
                r, sx, sy, syaw, sd = r[ok], sx[ok], sy[ok], syaw[ok], sd[ok]
                ex, ey = ego.to_ego(sx, sy)
                X[r, jx], X[r, jy], X[r, jyaw] = ex, ey, wrap_angle(syaw - ego.yaw)
                worst[r] = np.maximum(worst[r], sd)
                placed[r, k] = True
                if ins:
                    size = np.array([INSERT_SIZE[int(t)] for t in tc[r]]).reshape(len(r), 2)
                else:
                    size = np.tile([ctx.slot_length[k], ctx.slot_width[k]], (len(r), 1))
                box[r, k] = np.stack([sx, sy, syaw, size[:, 0], size[:, 1]], axis=1)
        # a placed actor must not overlap the ego, an actor left where it is or another placed actor
        for k in range(n):
            r = np.flatnonzero(placed[:, k] & (fail == 0))
            if not len(r):
                continue
            b = box[r, k]
            hit = box_pairs_overlap(*b.T, ego.x, ego.y, ego.yaw, ego.length, ego.width)
            fail[r[hit]], fail_slot[r[hit]] = 2, k
            r, b = r[~hit], b[~hit]
            if len(ctx.keep) and len(r):
                over = box_pairs_overlap(*(b.T[:, :, None]), *(ctx.keep.T[:, None, :]))  # (rows, K)
                for k2 in range(n):  # a moved actor is no longer where it was
                    if ctx.slot_keep[k2] >= 0:
                        over[moved_any[r, k2], ctx.slot_keep[k2]] = False
                hit = over.any(axis=1)
                fail[r[hit]], fail_slot[r[hit]] = 3, k
                r, b = r[~hit], b[~hit]
            for k2 in range(k + 1, n):
                both = placed[r, k2]
                if not both.any():
                    continue
                hit = np.zeros(len(r), dtype=bool)
                hit[both] = box_pairs_overlap(*b[both].T, *box[r[both], k2].T)
                fail[r[hit]], fail_slot[r[hit]], fail_slot2[r[hit]] = 4, k, k2
                r, b = r[~hit], b[~hit]
        return BlockProjection(round_features(X, self.names, np.float64), worst, placed, fail, fail_slot, fail_slot2,
                               fail_what)


def edited_slots(query: np.ndarray, cf_row: np.ndarray, n_slots: int) -> int:
    """How many slots a CF changes (1 = a single-actor / single-signal edit)."""
    names = feature_names(n_slots)
    nf = len(SLOT_FIELDS)
    n_ext = len(names) - n_slots * nf
    q = np.asarray(query)[n_ext:].reshape(n_slots, nf)
    c = np.asarray(cf_row)[n_ext:].reshape(n_slots, nf)
    changed = np.abs(q - c) > 1e-4
    # a padding slot that stays padding does not count, whatever DiCE wrote into its x/y
    stays_pad = (np.rint(q[:, 0]) == PAD) & (np.rint(c[:, 0]) == PAD)
    return int((changed.any(axis=1) & ~stays_pad).sum())
