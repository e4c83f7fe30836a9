"""The privileged world state: what the expert, the criteria and the renderers read.

Conventions used everywhere in the project:

* world frame: SUMO network coordinates, metres, x east, y north;
* headings (``yaw``) in radians, counter-clockwise from +x (SUMO's own angle is
  degrees clockwise from north: convert with :func:`yaw_from_sumo_angle`);
* ego frame: x forward, y left, origin at the ego's centre.

Actors are stored column-wise (numpy arrays, one entry per actor) because every
consumer (expert cone checks, box overlap, LiDAR) works on all actors at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import IntEnum

import numpy as np


class ActorKind(IntEnum):
    """Kinds of dynamic actors. Parked cars are vehicles with ``parked=True``."""

    VEHICLE = 0
    MOTORCYCLE = 1
    BICYCLE = 2
    PEDESTRIAN = 3


TWO_WHEELERS = (ActorKind.MOTORCYCLE, ActorKind.BICYCLE)


def yaw_from_sumo_angle(angle_deg: float) -> float:
    """SUMO angle (deg, clockwise from north) -> yaw (rad, CCW from east), in (-pi, pi]."""
    return wrap_angle(math.radians(90.0 - angle_deg))


def sumo_angle_from_yaw(yaw: float) -> float:
    """Yaw (rad, CCW from east) -> SUMO angle (deg, clockwise from north) in [0, 360)."""
    return (90.0 - math.degrees(yaw)) % 360.0


def wrap_angle(a):
    """Wrap an angle (scalar or array) to (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi) if isinstance(a, np.ndarray) else math.pi - (math.pi - a) % (2.0 * math.pi)


# the point of the ego's tail the leaderboard tests against a red light's stop line, as a share of its half
# length behind the centre (CARLA's tail segment starts there); the expert holds before it crosses
RED_LIGHT_TAIL_SHARE = 0.8


@dataclass(frozen=True)
class EgoState:
    """The ego's state: pose, speed, acceleration, steering, size and its position along the route."""

    x: float
    y: float
    yaw: float
    speed: float  # m/s, >= 0
    accel: float = 0.0  # longitudinal, m/s^2
    yaw_rate: float = 0.0  # rad/s
    steer: float = 0.0  # front wheel angle, rad (positive = left)
    length: float = 4.6
    width: float = 1.9
    height: float = 1.5
    route_s: float = 0.0  # progress along the route polyline, metres
    lateral: float = 0.0  # signed offset from the route polyline (left positive)

    def to_ego(self, x, y):
        """World coordinates (arrays) -> ego frame (x forward, y left)."""
        dx = np.asarray(x, dtype=np.float64) - self.x
        dy = np.asarray(y, dtype=np.float64) - self.y
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return c * dx + s * dy, -s * dx + c * dy

    def to_world(self, ex, ey):
        """Ego frame (arrays) -> world coordinates."""
        ex = np.asarray(ex, dtype=np.float64)
        ey = np.asarray(ey, dtype=np.float64)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + c * ex - s * ey, self.y + s * ex + c * ey


_ACTOR_FLOAT_COLUMNS = ("x", "y", "yaw", "speed", "length", "width", "height")


@dataclass(frozen=True)
class Actors:
    """Every dynamic actor except the ego, column-wise.

    ``lane`` is SUMO's lane id for vehicles and two-wheelers (internal junction
    lanes start with ``:``), the edge id for pedestrians (sidewalk, crossing or
    walking area), and ``""`` for parked cars.
    """

    ids: tuple[str, ...]
    kind: np.ndarray  # int8, ActorKind
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    speed: np.ndarray
    length: np.ndarray
    width: np.ndarray
    height: np.ndarray
    lane: tuple[str, ...]
    parked: np.ndarray  # bool

    def __post_init__(self):
        n = len(self.ids)
        for name in ("kind", *_ACTOR_FLOAT_COLUMNS, "parked"):
            col = getattr(self, name)
            if col.shape != (n,):
                raise ValueError(f"Actors.{name} has shape {col.shape}, expected ({n},)")
        if len(self.lane) != n:
            raise ValueError(f"Actors.lane has {len(self.lane)} entries, expected {n}")
        for name in ("length", "width", "height"):
            col = getattr(self, name)
            if n and not np.all(np.isfinite(col) & (col > 0)):
                bad = self.ids[int(np.flatnonzero(~(np.isfinite(col) & (col > 0)))[0])]
                raise ValueError(f"actor {bad!r} has no valid {name}")

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def empty(cls) -> Actors:
        f = np.zeros(0, dtype=np.float64)
        return cls((), np.zeros(0, np.int8), f, f, f, f, f, f, f, (), np.zeros(0, bool))

    @classmethod
    def from_records(cls, records: list[dict]) -> Actors:
        """Build from dicts with keys id, kind, x, y, yaw, speed, length, width, height[, lane, parked]."""
        if not records:
            return cls.empty()
        cols = {c: np.array([float(r[c]) for r in records]) for c in _ACTOR_FLOAT_COLUMNS}
        return cls(
            ids=tuple(str(r["id"]) for r in records),
            kind=np.array([int(r["kind"]) for r in records], dtype=np.int8),
            lane=tuple(str(r.get("lane", "")) for r in records),
            parked=np.array([bool(r.get("parked", False)) for r in records]),
            **cols,
        )

    @classmethod
    def _of_checked(cls, **columns) -> Actors:
        """Actors from the columns of checked Actors (a selection or a concatenation of them), not checked again:
        the renderers and criteria select and join actors several times a step."""
        actors = object.__new__(cls)
        for name, value in columns.items():
            object.__setattr__(actors, name, value)
        return actors

    def select(self, mask_or_index) -> Actors:
        idx = np.flatnonzero(mask_or_index) if np.asarray(mask_or_index).dtype == bool else np.asarray(mask_or_index, dtype=np.int64)
        rows = idx.tolist()
        return Actors._of_checked(
            ids=tuple([self.ids[i] for i in rows]),
            kind=self.kind[idx],
            **{c: getattr(self, c)[idx] for c in _ACTOR_FLOAT_COLUMNS},
            lane=tuple([self.lane[i] for i in rows]),
            parked=self.parked[idx],
        )

    def concat(self, other: Actors) -> Actors:
        return Actors._of_checked(
            ids=self.ids + other.ids,
            kind=np.concatenate([self.kind, other.kind]),
            **{c: np.concatenate([getattr(self, c), getattr(other, c)]) for c in _ACTOR_FLOAT_COLUMNS},
            lane=self.lane + other.lane,
            parked=np.concatenate([self.parked, other.parked]),
        )

    def index(self, actor_id: str) -> int:
        return self.ids.index(actor_id)

    def records(self) -> list[dict]:
        return [
            {"id": self.ids[i], "kind": int(self.kind[i]), "lane": self.lane[i], "parked": bool(self.parked[i]),
             **{c: float(getattr(self, c)[i]) for c in _ACTOR_FLOAT_COLUMNS}}
            for i in range(len(self))
        ]


class ControlKind(IntEnum):
    """The kind of a stop line on the route: a signal, a stop sign or a yield."""

    SIGNAL = 0  # a traffic-light controlled link
    STOP = 1  # stop sign (priority_stop / allway_stop junction): full stop, then go
    YIELD = 2  # unsignalised junction entered from a minor road


@dataclass(frozen=True)
class TrafficControl:
    """A stop line on the ego's route and its current state.

    ``s`` is the stop line's position along the route polyline (metres from the
    route start); ``state`` is SUMO's link state character for signals
    (``r``, ``y``, ``g``, ``G``, ``u``, ``o``, ``O``, ``s``) and the junction's
    link state for stop/yield controls (``s``, ``w``, ``m``, ``=``...).
    """

    kind: ControlKind
    s: float
    x: float
    y: float
    yaw: float  # driving direction at the stop line
    state: str
    junction: str
    tls_id: str = ""
    link_index: int = -1
    lane_width: float = 3.2

    @property
    def is_red(self) -> bool:
        return self.kind == ControlKind.SIGNAL and self.state in ("r", "u")

    @property
    def is_yellow(self) -> bool:
        return self.kind == ControlKind.SIGNAL and self.state in ("y", "Y")

    @property
    def is_permissive(self) -> bool:
        """Green or minor link that must yield to foes with priority."""
        return self.state in ("g", "m", "=", "w") or self.kind in (ControlKind.STOP, ControlKind.YIELD)


@dataclass(frozen=True)
class WorldState:
    """One frame of privileged truth."""

    time: float  # simulation seconds since the route started
    step: int
    town: str
    ego: EgoState
    actors: Actors
    controls: tuple[TrafficControl, ...] = ()  # stop lines ahead on the route, nearest first
    tls_states: dict[str, str] = field(default_factory=dict)  # every signal of the town: tls id -> state string

    def with_actors(self, actors: Actors) -> WorldState:
        return replace(self, actors=actors)

    def with_controls(self, controls) -> WorldState:
        return replace(self, controls=tuple(controls))


@dataclass(frozen=True)
class Control:
    """The driving command an agent returns: steer in [-1, 1] (left positive), throttle and brake in [0, 1]."""

    steer: float = 0.0
    throttle: float = 0.0
    brake: float = 0.0

    def validated(self) -> Control:
        vals = (self.steer, self.throttle, self.brake)
        if not all(isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v) for v in vals):
            raise ValueError(f"control has a non-finite value: {self}")
        if not (-1.0 <= self.steer <= 1.0 and 0.0 <= self.throttle <= 1.0 and 0.0 <= self.brake <= 1.0):
            raise ValueError(f"control out of range (steer in [-1,1], throttle/brake in [0,1]): {self}")
        return self
