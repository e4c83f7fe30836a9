"""What the expert decides and remembers: the action, its class and hazard, the memory, one constraint."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from pipelines.world.state import ActorKind, Control


class ActionClass(IntEnum):
    """The student's discrete action.

    * ``STOP``: target speed below ``STOP_CLASS_SPEED``, or the binding constraint ends at
      standstill (stop line, stopped leader, crossing actor) and already slows the ego
      below ``slow_ratio * cruise_speed`` (braking to stop);
    * ``SLOW``: target speed below ``slow_ratio * cruise_speed`` for any other reason
      (turn, junction, moving leader, speed limit);
    * ``GO``: otherwise.
    """

    GO = 0
    SLOW = 1
    STOP = 2


STOP_CLASS_SPEED = 1.0  # m/s


class Hazard(IntEnum):
    """Why the target speed is what it is (the binding constraint)."""

    NONE = 0
    RED_LIGHT = 1
    YELLOW_LIGHT = 2
    STOP_SIGN = 3
    YIELD = 4  # a foe with priority (vehicle or pedestrian) at a permissive link
    VEHICLE = 5
    PEDESTRIAN = 6
    TWO_WHEELER = 7
    JUNCTION_BLOCKED = 8
    TURN = 9
    JUNCTION = 10
    SPEED_LIMIT = 11
    ROUTE_END = 12
    LANE_CHANGE = 13  # no safe gap in the lane the route changes to: wait before the change


ACTOR_HAZARD = {int(ActorKind.VEHICLE): Hazard.VEHICLE, int(ActorKind.MOTORCYCLE): Hazard.TWO_WHEELER,
                int(ActorKind.BICYCLE): Hazard.TWO_WHEELER, int(ActorKind.PEDESTRIAN): Hazard.PEDESTRIAN}


@dataclass(frozen=True)
class ExpertMemory:
    """The expert's only state between calls: the stop-sign latch and the lane-change wait.

    ``stop_served_s`` is the route position (arc length) of the last stop-sign line at
    which the ego made its full stop; stop lines at or before it are treated as yields.
    Route positions only grow along a route, so one number is enough.
    ``lane_change_wait_s0`` is the start (arc length) of the route's lane change the ego
    decided to wait before, or the merge point of a merge it waits at: once waiting it keeps
    waiting until the lane joined has a gap (the "too late to wait" exception no longer applies).
    """

    stop_served_s: float = -math.inf
    lane_change_wait_s0: float = -math.inf

    def updated(self, stop_served_s: float, lane_change_wait_s0: float) -> ExpertMemory:
        """This memory with the two values set (``self`` itself when neither changed)."""
        if stop_served_s != self.stop_served_s or lane_change_wait_s0 != self.lane_change_wait_s0:
            return ExpertMemory(stop_served_s, lane_change_wait_s0)
        return self


@dataclass(frozen=True)
class ExpertAction:
    """One decision of the expert: the planned waypoints, the target speed, the pedals and steering, and why."""

    waypoints: np.ndarray  # (n_waypoints, 2) ego frame (x forward, y left), every waypoint_dt_s
    target_speed: float  # m/s
    control: Control
    action_class: ActionClass
    hazard: Hazard
    hazard_actor: str  # actor id for actor hazards; tls id / junction id for controls; "" otherwise
    hazard_distance: float  # front bumper to the binding constraint's point along the route, m (inf: none)
    desired_accel: float  # m/s^2 the longitudinal controller asks for


@dataclass
class Constraint:
    """"Be at most ``v`` from route position ``s`` on": what every constraint producer returns."""

    s: float  # route position (of the ego's front bumper) from which the speed is limited
    v: float  # the limit from there on
    hazard: Hazard
    actor: str
    follow: bool = False  # a moving leader: time-gap law instead of the braking envelope
    gap: float = 0.0  # standstill gap for a follow constraint


def action_class(target: float, ends_in_stop: bool, cruise_speed: float, slow_ratio: float) -> ActionClass:
    """The discrete class of a target speed (see :class:`ActionClass`)."""
    if target < STOP_CLASS_SPEED or (ends_in_stop and target < slow_ratio * cruise_speed):
        return ActionClass.STOP
    if target < slow_ratio * cruise_speed:
        return ActionClass.SLOW
    return ActionClass.GO
