"""WorldState -> filtered observation ``o`` (the paper's 4 nearest actors, plus route context).

The column meanings, padding and ordering rules are documented in
:mod:`pipelines.observe.schema`. ``observe`` is a pure function of one frame;
the only thing that needs history (whether the ego already stopped at the stop
sign ahead) is carried by :class:`StopMemory`, updated frame by frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import (
    PAD, PEDESTRIAN, SIGNAL, SLOT_FIELDS, STOP_SIGN, TWO_WHEELER, VEHICLE, YIELD_LINE, decimals_of, feature_names,
    slot_col, state_code,
)
from pipelines.world.route import RoutePlan
from pipelines.world.state import ActorKind, ControlKind, TrafficControl, WorldState, wrap_angle

_TYPE_OF_KIND = {int(ActorKind.VEHICLE): VEHICLE, int(ActorKind.MOTORCYCLE): TWO_WHEELER,
                 int(ActorKind.BICYCLE): TWO_WHEELER, int(ActorKind.PEDESTRIAN): PEDESTRIAN}
_TYPE_OF_CONTROL = {ControlKind.SIGNAL: SIGNAL, ControlKind.STOP: STOP_SIGN, ControlKind.YIELD: YIELD_LINE}


def control_id(c: TrafficControl) -> str:
    """Slot id of a stop line: ``tls:<tls>:<link>`` for signals, ``ctl:<junction>`` otherwise."""
    return f"tls:{c.tls_id}:{c.link_index}" if c.kind == ControlKind.SIGNAL else f"ctl:{c.junction}"


@dataclass(frozen=True)
class Observation:
    """The filtered observation of one frame: the feature vector and who fills each slot."""

    features: np.ndarray  # float32, feature_names(n_slots) order
    slot_ids: tuple[str, ...]  # who is in each slot ("" = padding)
    names: tuple[str, ...]

    def as_dict(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, self.features)}

    def __getitem__(self, name: str) -> float:
        return float(self.features[self.names.index(name)])


@dataclass
class StopMemory:
    """Remembers the stop-sign lines the ego has come to a stop at (the expert's 'stop served')."""

    params: ObserveParams = field(default_factory=ObserveParams)
    served: set = field(default_factory=set)

    def update(self, state: WorldState) -> bool:
        """Feed the next frame; return whether the next stop line is a stop sign already served."""
        ahead = controls_ahead(state)
        if not ahead:
            return False
        c = ahead[0]
        if c.kind != ControlKind.STOP:
            return False
        key = (c.junction, round(c.s))
        dist = c.s - state.ego.route_s
        if state.ego.speed <= self.params.stop_served_speed and dist <= self.params.stop_served_dist:
            self.served.add(key)
        return key in self.served


def controls_ahead(state: WorldState) -> tuple[TrafficControl, ...]:
    """The stop lines not yet reached by the ego's centre (the session also lists just-passed ones)."""
    return tuple(c for c in state.controls if c.s >= state.ego.route_s)


def _route_context(state: WorldState, plan: RoutePlan | None, p: ObserveParams) -> tuple[float, float, float]:
    if plan is None:
        return p.default_speed_limit, p.junction_horizon, 0.0
    s = state.ego.route_s
    limit = plan.span_at(s).speed_limit
    jdist = p.junction_horizon
    for sp in plan.spans:
        if sp.junction and sp.s1 > s:
            jdist = 0.0 if sp.s0 <= s else min(sp.s0 - s, p.junction_horizon)
            break
    return limit, jdist, plan.curvature_ahead(s, p.curvature_horizon)


def observe(state: WorldState, plan: RoutePlan | None = None, params: ObserveParams | None = None,
            stop_served: bool = False) -> Observation:
    """The filtered observation of one frame (see :mod:`pipelines.observe.schema`)."""
    p = params or ObserveParams()
    ego = state.ego
    rows, forced_id = slot_candidates(state, p)
    chosen = rows[:p.n_slots]
    if forced_id is not None and all(r[1] != forced_id for r in chosen):
        chosen[-1] = next(r for r in rows if r[1] == forced_id)
        chosen.sort(key=lambda r: (r[0], r[1]))

    limit, jdist, curv = _route_context(state, plan, p)
    ahead = controls_ahead(state)
    if ahead:
        c0 = ahead[0]
        stop_kind = _TYPE_OF_CONTROL[c0.kind]
        stop_dist = min(max(c0.s - ego.route_s, 0.0), p.sensor_range)
    else:
        stop_kind, stop_dist = PAD, p.sensor_range
    route_left = min(max(plan.length - ego.route_s, 0.0), p.route_end_horizon) if plan is not None else p.route_end_horizon
    values = [ego.speed, limit, jdist, curv, stop_kind, stop_dist, float(bool(stop_served and stop_kind == STOP_SIGN)),
              route_left]
    ids = []
    for k in range(p.n_slots):
        if k < len(chosen):
            _, sid, typ, x, y, yaw, v, st = chosen[k]
            values += [typ, x, y, yaw, v, st]
            ids.append(sid)
        else:
            values += padding_slot(p)
            ids.append("")
    names = feature_names(p.n_slots)
    return Observation(round_features(np.asarray(values, dtype=np.float64), names), tuple(ids), names)


def slot_candidates(state: WorldState, p: ObserveParams) -> tuple[list[tuple], str | None]:
    """Everything a slot could hold, nearest first: (distance, id, type, x, y, yaw, speed, state) of each
    moving actor and stop line ahead within the sensor range; and the id of the next stop line, which
    :func:`observe` keeps in a slot (None when out of range or none)."""
    ego = state.ego
    rows = []
    a = state.actors
    if len(a):
        ex, ey = ego.to_ego(a.x, a.y)
        d = np.hypot(ex, ey)
        for i in np.flatnonzero(~a.parked & (d <= p.sensor_range)):
            rows.append((float(d[i]), a.ids[i], _TYPE_OF_KIND[int(a.kind[i])], float(ex[i]), float(ey[i]),
                         float(wrap_angle(float(a.yaw[i]) - ego.yaw)), float(a.speed[i]), 0))
    forced_id = None
    for j, c in enumerate(controls_ahead(state)):
        cx, cy = ego.to_ego(c.x, c.y)
        d = float(math.hypot(float(cx), float(cy)))
        if d > p.sensor_range:
            continue
        cid = control_id(c)
        if j == 0:
            forced_id = cid
        st = state_code(c.state) if c.state else 0
        rows.append((d, cid, _TYPE_OF_CONTROL[c.kind], float(cx), float(cy), float(wrap_angle(c.yaw - ego.yaw)), 0.0, st))
    rows.sort(key=lambda r: (r[0], r[1]))
    return rows, forced_id


def reserve_slots(state: WorldState, slot_ids: tuple[str, ...], p: ObserveParams) -> tuple[np.ndarray, tuple[str, ...]]:
    """The next-nearest candidates beyond the observation's slots, as slot values (``(R, len(SLOT_FIELDS))``,
    R <= n_slots, nearest first) and their ids: what the edited world observes in place of slot actors a
    counterfactual moves away or removes (a queue's next car once its leader is gone)."""
    taken = set(slot_ids)
    rows = [r for r in slot_candidates(state, p)[0] if r[1] not in taken][:p.n_slots]
    vals = np.array([r[2:] for r in rows], dtype=np.float64).reshape(len(rows), len(SLOT_FIELDS))
    return round_features(vals, tuple(slot_col(0, f) for f in SLOT_FIELDS), np.float64), tuple(r[1] for r in rows)


def padding_slot(p: ObserveParams) -> list[float]:
    """The values of an empty slot, in SLOT_FIELDS order."""
    vals = {"type": PAD, "x": p.sensor_range, "y": 0.0, "yaw": 0.0, "speed": 0.0, "state": 0}
    return [float(vals[f]) for f in SLOT_FIELDS]


def round_features(values: np.ndarray, names: tuple[str, ...], dtype=np.float32) -> np.ndarray:
    """Round each feature to its documented decimals (one row or a 2-D block); float32 for tables,
    float64 where exact decimals matter (DiCE reads the data's precision from the printed values)."""
    out = np.array(values, dtype=np.float64, copy=True)
    for j, n in enumerate(names):
        out[..., j] = np.round(out[..., j], decimals_of(n))
    return out.astype(dtype)


def observe_route(states, plan: RoutePlan | None = None, params: ObserveParams | None = None) -> list[Observation]:
    """Observations of an ordered sequence of frames of one route (carries the stop memory)."""
    p = params or ObserveParams()
    memory = StopMemory(p)
    return [observe(s, plan, p, memory.update(s)) for s in states]
