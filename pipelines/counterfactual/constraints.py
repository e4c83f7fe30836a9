"""What a counterfactual may change, within which ranges, and the check applied to every CF DiCE returns.

A feature may vary only when a world edit can realise it:

* a vehicle / two-wheeler / pedestrian slot: its ``x``, ``y`` (the actor is moved along
  its lane or sidewalk) and ``speed``; never its type or heading;
* a signal slot: its ``state`` (green, green-minor, yellow, red);
* a padding slot (when ``allow_insert``): ``type`` (0..3: stay empty, or insert a
  vehicle, two-wheeler or pedestrian), ``x``, ``y``, ``speed``;
* never the ego's own speed, the route context, stop-sign or yield slots.

Ranges keep actors plausible: ``x`` in [-x_behind, sensor_range], ``|y|`` within the
road for vehicles, pedestrians on their own side of the ego (sign of ``y``),
speeds up to a per-type maximum. A CF that moves an actor beyond ``sensor_range``
removes it from the observation (and, when realised, from the world).

DiCE does not always honour ``features_to_vary`` and ``permitted_range`` with tree
models, so :func:`check_counterfactual` re-checks each CF, and the student is asked
again on the *canonical* CF (slots re-sorted by distance, emptied slots padded) —
the observation the edited world would produce.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipelines.counterfactual.params import CFParams
from pipelines.observe.observe import padding_slot, round_features
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import (
    ACTOR_TYPES, LINE_TYPES, PAD, PEDESTRIAN, SIGNAL, SLOT_FIELDS, STATE_GREEN, STATE_RED, TWO_WHEELER,
    decimals_of, feature_names, slot_col,
)

_TOL = 1e-4


@dataclass(frozen=True)
class QuerySpec:
    """The constraints of one query: the features DiCE may vary and their permitted ranges."""

    features_to_vary: tuple[str, ...]
    permitted_range: dict[str, tuple[float, float]]

    @property
    def empty(self) -> bool:
        return not self.features_to_vary


def _speed_max(t: int, p: CFParams) -> float:
    return {PEDESTRIAN: p.pedestrian_max_speed, TWO_WHEELER: p.two_wheeler_max_speed}.get(t, p.vehicle_max_speed)


def query_spec(row: np.ndarray, n_slots: int, cf: CFParams, obs: ObserveParams) -> QuerySpec:
    """Which features DiCE may vary for this query, and in which ranges (the CF search's rules)."""
    names = feature_names(n_slots)
    val = dict(zip(names, row.tolist()))
    vary: list[str] = []
    rng: dict[str, tuple[float, float]] = {}
    x_rng = (-cf.x_behind, obs.sensor_range)
    for k in range(n_slots):
        t = int(val[slot_col(k, "type")])
        c = lambda f: slot_col(k, f)  # noqa: E731
        if t in ACTOR_TYPES:
            if t == PEDESTRIAN:
                y = val[c("y")]
                y_rng = (0.0, cf.pedestrian_lateral) if y >= 0 else (-cf.pedestrian_lateral, 0.0)
            else:
                y_rng = (-cf.vehicle_lateral, cf.vehicle_lateral)
            vary += [c("x"), c("y"), c("speed")]
            rng.update({c("x"): x_rng, c("y"): y_rng, c("speed"): (0.0, _speed_max(t, cf))})
        elif t == SIGNAL:
            vary.append(c("state"))
            rng[c("state")] = (float(STATE_GREEN), float(STATE_RED))
        elif t == PAD and cf.allow_insert:
            vary += [c("type"), c("x"), c("y"), c("speed")]
            rng.update({c("type"): (float(PAD), float(PEDESTRIAN)), c("x"): x_rng,
                        c("y"): (-cf.vehicle_lateral, cf.vehicle_lateral), c("speed"): (0.0, cf.pedestrian_max_speed)})
    # keep the original value inside the range (DiCE requires it, and "unchanged" must stay allowed)
    for f in vary:
        lo, hi = rng[f]
        rng[f] = (min(lo, val[f]), max(hi, val[f]))
    return QuerySpec(tuple(vary), rng)


def check_counterfactual(query: np.ndarray, cf_row: np.ndarray, spec: QuerySpec, n_slots: int, cf: CFParams) -> list[str]:
    """Reasons why ``cf_row`` breaks the constraints of its query (empty list: it satisfies them)."""
    names = feature_names(n_slots)
    reasons = []
    if not np.all(np.isfinite(cf_row)):
        return ["non-finite value"]
    changed = np.abs(cf_row - query) > _TOL
    for j in np.flatnonzero(changed):
        n = names[j]
        if n not in spec.features_to_vary:
            reasons.append(f"changed frozen feature {n} ({query[j]:g} -> {cf_row[j]:g})")
            continue
        lo, hi = spec.permitted_range[n]
        if not (lo - _TOL <= cf_row[j] <= hi + _TOL):
            reasons.append(f"{n}={cf_row[j]:g} outside permitted [{lo:g}, {hi:g}]")
        if decimals_of(n) == 0 and abs(cf_row[j] - round(cf_row[j])) > _TOL:
            reasons.append(f"{n}={cf_row[j]:g} is not an integer code")
    for k in range(n_slots):  # an inserted actor's speed must suit its type
        t_col = names.index(slot_col(k, "type"))
        if changed[t_col] and cf_row[t_col] in ACTOR_TYPES:
            v = cf_row[names.index(slot_col(k, "speed"))]
            if v > _speed_max(int(cf_row[t_col]), cf) + _TOL:
                reasons.append(f"inserted {slot_col(k, 'type')}={int(cf_row[t_col])} too fast ({v:g} m/s)")
    if not changed.any():
        reasons.append("no feature changed")
    return reasons


def canonical(row: np.ndarray, slot_ids: tuple[str, ...], n_slots: int, obs: ObserveParams,
              reserve: np.ndarray | None = None, reserve_ids: tuple[str, ...] = ()) -> tuple[np.ndarray, tuple[str, ...]]:
    """The observation an edited world with these slot values would give: empty and out-of-range slots
    are dropped, the rest sorted by distance together with the ``reserve`` (the frame's next-nearest
    candidates, :func:`~pipelines.observe.observe.reserve_slots`), the nearest ``n_slots`` kept and the
    rest padded. (Stop lines cannot be edited away, so the next stop line keeps its slot as in
    :func:`~pipelines.observe.observe.observe`.)"""
    names = feature_names(n_slots)
    n_ext = len(names) - n_slots * len(SLOT_FIELDS)
    ext = row[:n_ext]
    slots = []
    for k in range(n_slots):
        vals = row[n_ext + k * len(SLOT_FIELDS): n_ext + (k + 1) * len(SLOT_FIELDS)]
        t, x, y = int(round(vals[0])), float(vals[1]), float(vals[2])
        d = math.hypot(x, y)
        if t == PAD or (t in ACTOR_TYPES and d > obs.sensor_range):
            continue
        sid = slot_ids[k] or f"new{k}"
        slots.append((d, sid, vals, t in LINE_TYPES))
    if reserve is not None:
        slots += [(math.hypot(v[1], v[2]), rid, v, False) for v, rid in zip(reserve, reserve_ids)]
        # a stop line in a slot stays (the next one is kept by observe even when farther than the reserve)
        slots = sorted(slots, key=lambda r: (not r[3], r[0], r[1]))[:n_slots]
    slots.sort(key=lambda r: (r[0], r[1]))
    out = [ext]
    ids = []
    for k in range(n_slots):
        if k < len(slots):
            out.append(slots[k][2])
            ids.append(slots[k][1])
        else:
            out.append(np.asarray(padding_slot(obs)))
            ids.append("")
    flat = np.concatenate([np.asarray(v, dtype=np.float64) for v in out])
    return round_features(flat, names, np.float64), tuple(ids)


def canonical_block(X: np.ndarray, n_slots: int, obs: ObserveParams, reserve: np.ndarray | None = None) -> np.ndarray:
    """Vectorised :func:`canonical` over rows (ties keep slot order, the reserve after the slots): what
    the student is asked on."""
    X = np.asarray(X, dtype=np.float64)
    nf = len(SLOT_FIELDS)
    n_ext = X.shape[1] - n_slots * nf
    slots = X[:, n_ext:].reshape(len(X), n_slots, nf)
    if reserve is not None and len(reserve):
        slots = np.concatenate([slots, np.broadcast_to(reserve, (len(X), *reserve.shape))], axis=1)
    t = np.rint(slots[:, :, 0])
    d = np.hypot(slots[:, :, 1], slots[:, :, 2])
    actor = (t >= min(ACTOR_TYPES)) & (t <= max(ACTOR_TYPES))
    present = (t != PAD) & ~(actor & (d > obs.sensor_range))
    key = np.where(present, d, np.inf)
    if slots.shape[1] > n_slots:  # with a reserve: a stop line in a slot stays (see canonical), the rest by distance
        line = np.zeros(t.shape, dtype=bool)
        line[:, :n_slots] = np.isin(t[:, :n_slots], LINE_TYPES)
        chosen = np.argsort(np.where(line, -1.0, key), axis=1, kind="stable")[:, :n_slots]
        order = np.take_along_axis(chosen, np.argsort(np.take_along_axis(key, chosen, axis=1), axis=1, kind="stable"), axis=1)
    else:
        order = np.argsort(key, axis=1, kind="stable")
    gathered = np.take_along_axis(slots, order[:, :, None], axis=1)
    keep = np.take_along_axis(present, order, axis=1)
    gathered = np.where(keep[:, :, None], gathered, np.asarray(padding_slot(obs))[None, None, :])
    return np.concatenate([X[:, :n_ext], gathered.reshape(len(X), -1)], axis=1)


def project_to_spec(query: np.ndarray, cf_row: np.ndarray, spec: QuerySpec, n_slots: int) -> np.ndarray:
    """Frozen features back to the query's values, varied ones clipped to range (for kdtree, which
    cannot take features_to_vary): the result is then checked like any other CF."""
    names = feature_names(n_slots)
    out = query.astype(np.float64).copy()
    for j, n in enumerate(names):
        if n in spec.features_to_vary:
            lo, hi = spec.permitted_range[n]
            out[j] = min(max(cf_row[j], lo), hi)
    return round_features(out, names, np.float64)


def slot_is_line(row: np.ndarray, k: int, n_slots: int) -> bool:
    """Whether slot ``k`` of an observation row holds a stop line (signal or sign) rather than an actor."""
    return int(row[feature_names(n_slots).index(slot_col(k, "type"))]) in LINE_TYPES
