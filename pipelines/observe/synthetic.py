"""Random, plausible observation rows and a transparent rule labeller: fixtures for tests and benchmarks.

This is *not* the expert (pipelines/expert is): it exists so that the student,
the DiCE search and their checks can be exercised on data with a known decision
structure before, or without, SUMO logs. The rule mirrors the expert's outline:
STOP for a red/yellow signal or unserved stop sign close ahead, a vehicle or
pedestrian in the lane corridor close ahead, or the route's end; SLOW near junctions
and curves; GO else.
"""

from __future__ import annotations

import numpy as np

from pipelines.observe.observe import padding_slot, round_features
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import (
    ACTOR_TYPES, PAD, PEDESTRIAN, SIGNAL, SLOT_FIELDS, STATE_GREEN, STATE_RED, STATE_YELLOW, STOP_SIGN, TWO_WHEELER,
    VEHICLE, EXTENSION_FEATURES, feature_names,
)

GO, SLOW, STOP = 0, 1, 2


def random_observations(n: int, seed: int, params: ObserveParams | None = None) -> np.ndarray:
    """``n`` rows (float64, feature_names order) of sorted, padded, plausible slots."""
    p = params or ObserveParams()
    rng = np.random.default_rng(seed)
    end_rng = np.random.default_rng([seed, 1])  # route_left apart: the other columns as before it existed
    names = feature_names(p.n_slots)
    out = np.zeros((n, len(names)))
    for i in range(n):
        slots = []
        has_line = rng.random() < 0.35
        if has_line:
            kind = SIGNAL if rng.random() < 0.75 else STOP_SIGN
            x = rng.uniform(2, p.sensor_range - 1)
            state = int(rng.choice([STATE_GREEN, STATE_YELLOW, STATE_RED], p=[0.5, 0.1, 0.4])) if kind == SIGNAL else 6
            slots.append([kind, x, rng.uniform(-1.5, 1.5), 0.0, 0.0, state])
        for _ in range(rng.integers(0, p.n_slots + 2)):
            t = int(rng.choice([VEHICLE, TWO_WHEELER, PEDESTRIAN], p=[0.6, 0.1, 0.3]))
            x = rng.uniform(-10, p.sensor_range * 0.9)
            if t == PEDESTRIAN:
                y = rng.choice([-1, 1]) * rng.uniform(0.0 if rng.random() < 0.2 else 4.0, 8.0)
                yaw, v = rng.uniform(-np.pi, np.pi), rng.uniform(0, 1.8)
            else:
                y = rng.choice([0.0, 3.2, -3.2]) + rng.normal(0, 0.4)
                yaw = 0.0 if y > -1.6 else np.pi
                v = rng.uniform(0, 12 if t == VEHICLE else 7)
            slots.append([t, x, y, yaw, v, 0])
        slots.sort(key=lambda s: np.hypot(s[1], s[2]))
        if has_line and not any(s[0] in (SIGNAL, STOP_SIGN) for s in slots[:p.n_slots]):
            line = next(s for s in slots if s[0] in (SIGNAL, STOP_SIGN))
            slots = slots[:p.n_slots - 1] + [line]
            slots.sort(key=lambda s: np.hypot(s[1], s[2]))
        slots = slots[:p.n_slots]
        ego_speed = rng.uniform(0, 9)
        jd = rng.uniform(0, p.junction_horizon)
        curv = rng.uniform(0, 1.6) if jd < 15 else rng.uniform(0, 0.2)
        line = next((s for s in slots if s[0] in (SIGNAL, STOP_SIGN)), None)
        ext = [ego_speed, 13.9, jd, curv, line[0] if line else PAD, line[1] if line else p.sensor_range,
               float(line is not None and line[0] == STOP_SIGN and rng.random() < 0.3),
               end_rng.uniform(0, p.route_end_horizon) if end_rng.random() < 0.1 else p.route_end_horizon]
        row = list(ext)
        for k in range(p.n_slots):
            row += slots[k] if k < len(slots) else padding_slot(p)
        out[i] = row
    assert len(EXTENSION_FEATURES) + p.n_slots * len(SLOT_FIELDS) == len(names)
    return round_features(out, names, np.float64)


def rule_label(rows: np.ndarray, params: ObserveParams | None = None) -> np.ndarray:
    """GO / SLOW / STOP of the fixture's rule (see the module docstring)."""
    p = params or ObserveParams()
    names = feature_names(p.n_slots)
    col = {n: j for j, n in enumerate(names)}
    rows = np.atleast_2d(rows)
    out = np.full(len(rows), GO)
    for i, r in enumerate(rows):
        v = r[col["ego_speed"]]
        reach = max(10.0, 3.0 * v)
        stop = False
        for k in range(p.n_slots):
            t, x, y, s = (r[col[f"s{k}_{f}"]] for f in ("type", "x", "y", "state"))
            if t == SIGNAL and s in (STATE_RED, STATE_YELLOW) and 0 < x < reach + 5:
                stop = True
            if t == STOP_SIGN and 0 < x < reach + 5 and not r[col["stop_served"]]:
                stop = True
            if t in ACTOR_TYPES and 0 < x < reach and abs(y) < (2.0 if t != PEDESTRIAN else 2.5):
                stop = True
        if stop or r[col["route_left"]] < 3.0:
            out[i] = STOP
        elif r[col["junction_dist"]] < 8.0 or r[col["curvature_ahead"]] > 0.6:
            out[i] = SLOW
    return out
