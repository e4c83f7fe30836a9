"""What one route's evaluation produced, as scoring, the report and the flows read it.

:class:`RouteOutcome` (the route's infractions, completion and end) and
:class:`Infraction` (one traffic event), with the infraction kinds in the leaderboard
1.0 ``RouteRecord.infractions`` order and the ways a route ends. Plain data, no
geometry: the criteria (:mod:`pipelines.leaderboard.criteria`) produce it, a reader
of results needs nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

# the leaderboard 1.0 RouteRecord.infractions keys, in its order
INFRACTION_KEYS = (
    "collisions_pedestrian", "collisions_vehicle", "collisions_layout", "red_light", "stop_infraction",
    "outside_route_lanes", "route_dev", "route_timeout", "vehicle_blocked",
)

# how a route ends (besides still running)
END_COMPLETED = "completed"
END_ROUTE_DEVIATION = "route_dev"
END_BLOCKED = "vehicle_blocked"
END_TIMEOUT = "route_timeout"
END_AGENT_ERROR = "agent_error"
END_SIMULATION_ERROR = "simulation_error"


@dataclass(frozen=True)
class Infraction:
    """One traffic event, with the leaderboard's message and where/when it happened (for replays)."""

    kind: str  # one of INFRACTION_KEYS
    time: float
    step: int
    x: float
    y: float
    message: str
    actor: str = ""
    value: float = 0.0  # outside_route_lanes: the percentage
    # collisions: why (pipelines.leaderboard.explain.collision_cause): partner, geometry, speeds, what the agent said
    cause: dict = field(default_factory=dict, compare=False, hash=False)

    def to_json(self) -> dict:
        return {"kind": self.kind, "time": self.time, "step": self.step, "x": self.x, "y": self.y,
                "message": self.message, "actor": self.actor, "value": self.value,
                **({"cause": self.cause} if self.cause else {})}

    @classmethod
    def from_json(cls, d: dict) -> Infraction:
        return cls(d["kind"], float(d["time"]), int(d["step"]), float(d["x"]), float(d["y"]), d["message"],
                   d.get("actor", ""), float(d.get("value", 0.0)), dict(d.get("cause", {})))


@dataclass
class RouteOutcome:
    """What happened on one route: the input of scoring."""

    route_id: str
    town: str
    kind: str
    length_m: float
    infractions: list[Infraction]
    route_completion: float  # percent, CARLA's score_route
    target_reached: bool
    end: str  # END_* or "" when the route was stopped from outside
    duration_game: float
    duration_system: float = 0.0
    failure_reason: str = ""  # agent or simulation error text
    outside_lanes_pct: float = 0.0
    meta: dict = field(default_factory=dict)
    # a route that did not complete: how it ended, in fields and words (pipelines.leaderboard.explain.end_cause)
    explanation: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"route_id": self.route_id, "town": self.town, "kind": self.kind, "length_m": self.length_m,
                "infractions": [i.to_json() for i in self.infractions], "route_completion": self.route_completion,
                "target_reached": self.target_reached, "end": self.end, "duration_game": self.duration_game,
                "duration_system": self.duration_system, "failure_reason": self.failure_reason,
                "outside_lanes_pct": self.outside_lanes_pct, "meta": self.meta,
                **({"explanation": self.explanation} if self.explanation else {})}

    @classmethod
    def from_json(cls, d: dict) -> RouteOutcome:
        return cls(d["route_id"], d["town"], d["kind"], float(d["length_m"]),
                   [Infraction.from_json(i) for i in d["infractions"]], float(d["route_completion"]),
                   bool(d["target_reached"]), d["end"], float(d["duration_game"]), float(d.get("duration_system", 0.0)),
                   d.get("failure_reason", ""), float(d.get("outside_lanes_pct", 0.0)), dict(d.get("meta", {})),
                   dict(d.get("explanation", {})))

    def collision_causes(self) -> list[dict]:
        """The cause of each collision, with its kind and time (collisions recorded before causes existed: none)."""
        return [{"kind": i.kind, "time": i.time, **i.cause} for i in self.infractions if i.kind.startswith("collisions_") and i.cause]
