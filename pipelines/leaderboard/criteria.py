"""The leaderboard 1.0 criteria, evaluated every simulation step from the privileged state.

Each class mirrors one criterion of CARLA's leaderboard 1.0 / scenario_runner
(``CollisionTest``, ``RunningRedLightTest``, ``RunningStopTest``,
``OutsideRouteLanesTest``, ``InRouteTest``, ``ActorSpeedAboveThresholdTest``,
``RouteCompletionTest`` and the route timeout) with its constants and its state
machine; only the geometry is ours (:mod:`pipelines.world.geometry`, SUMO lanes
instead of CARLA waypoints). Differences that the simulator forces are noted
where they are made.

Every criterion has the one shape of :class:`Criterion`: ``update(state, progress)``
each step returns that step's infractions, ``end`` names how it ended the route (if
it did), ``finish(state, end)`` returns what is counted only when the route is over.
:class:`pipelines.leaderboard.runner.RouteCriteria` runs them for one route.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pipelines.leaderboard.lanes import LaneHit, LaneLocator, RouteWaypoints
from pipelines.leaderboard.outcome import END_BLOCKED, END_COMPLETED, END_ROUTE_DEVIATION, END_TIMEOUT, Infraction
from pipelines.leaderboard.params import CriteriaParams
from pipelines.leaderboard.stop_lines import StopLine, signal_lines, stop_zones
from pipelines.world import route_end
from pipelines.world.geometry import (
    Box, PolygonSet, box_contacts, points_in_polygon, segments_intersect, stop_line_segment,
)
from pipelines.world.route import RoutePlan
from pipelines.world.state import RED_LIGHT_TAIL_SHARE, ActorKind, WorldState
from pipelines.world.static_map import StaticMap

_TYPE_OF_KIND = {
    int(ActorKind.VEHICLE): "vehicle.car", int(ActorKind.MOTORCYCLE): "vehicle.motorcycle",
    int(ActorKind.BICYCLE): "vehicle.bicycle", int(ActorKind.PEDESTRIAN): "walker.pedestrian",
}


def _loc(x: float, y: float) -> str:
    return f"(x={round(x, 3)}, y={round(y, 3)}, z=0.0)"


def route_timeout_s(length_m: float, p: CriteriaParams) -> int:
    """leaderboard 1.0 ``_estimate_route_timeout``: int(0.8 s/m * length + 5 s) (the int truncation is theirs)."""
    return route_end.route_timeout_s(length_m, p.timeout_s_per_m, p.timeout_initial_s)


def _angle_deg(a: float) -> float:
    return math.degrees(a) % 360.0


@dataclass(frozen=True)
class RouteProgress:
    """The ego's projection on its route this step: metres from the start and signed lateral offset (left positive)."""

    s: float
    lateral: float


class Criterion(Protocol):
    """What the runner asks of every criterion; the criteria below subclass it for its defaults.

    ``update`` runs once per simulation step and returns the step's infractions;
    ``end`` is the END_* reason once the criterion ends the route ("" until then, and
    always for the criteria that never end one); ``finish`` runs once when the route
    is over, with its last state (None if it never stepped) and how it ended, and
    returns the infractions counted only then (none, unless the criterion says).
    """

    @property
    def end(self) -> str:
        return ""

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]: ...

    def finish(self, state: WorldState | None, end: str) -> list[Infraction]:
        return []


# --------------------------------------------------------------------------- criteria
class CollisionCriterion(Criterion):
    """CollisionTest: every contact of the ego's box, filtered like CARLA's collision sensor callback.

    A contact is ignored when it is with the same actor as the last counted one and
    less than 5 s passed since, or when the ego is within 3 m of a location where a
    collision was counted (locations are forgotten once the ego is 5 m away).
    Static layout (buildings, poles) is CARLA's actor id 0: it never becomes "the
    last actor", so only the 3 m rule filters it.
    """

    def __init__(self, static_map: StaticMap, p: CriteriaParams):
        self.p = p
        self.buildings = PolygonSet(static_map.buildings)
        self.poles = np.asarray(static_map.poles, dtype=np.float64).reshape(-1, 4)
        self.registered: list[tuple[float, float]] = []
        self.last_id: str | None = None
        self.collision_time = -math.inf

    def contacts(self, state: WorldState) -> list[tuple[str, str]]:
        """(actor id, CARLA type id) of everything touching the ego this step, actors first."""
        a = state.actors
        hit = box_contacts(Box.of(state.ego), a, self.buildings, self.poles)
        out = [(a.ids[i], "vehicle.parked" if a.parked[i] else _TYPE_OF_KIND.get(int(a.kind[i]), "vehicle.car"))
               for i in hit.actors]
        out += [(f"building_{i}", "static.building") for i in hit.buildings]
        return out + [(f"pole_{i}", "static.pole") for i in hit.poles]

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        x, y, t = state.ego.x, state.ego.y, state.time
        self.registered = [q for q in self.registered if math.hypot(x - q[0], y - q[1]) <= self.p.collision_forget_area_m]
        if self.last_id is not None and t - self.collision_time > self.p.collision_same_actor_s:
            self.last_id = None
        events = []
        for actor_id, type_id in self.contacts(state):
            if self.last_id == actor_id:
                continue
            if any(math.hypot(x - q[0], y - q[1]) <= self.p.collision_min_area_m for q in self.registered):
                continue
            if type_id.startswith("static."):
                kind = "collisions_layout"
            elif type_id.startswith("walker."):
                kind = "collisions_pedestrian"
            else:
                kind = "collisions_vehicle"
            events.append(Infraction(kind, t, state.step, x, y,
                                     f"Agent collided against object with type={type_id} and id={actor_id} at {_loc(x, y)}",
                                     actor=actor_id))
            self.collision_time = t
            self.registered.append((x, y))
            if not type_id.startswith("static."):
                self.last_id = actor_id
        return events


class RedLightCriterion(Criterion):
    """RunningRedLightTest: the ego's tail crosses a stop line whose signal is red, in any lane.

    CARLA tests the tail segment (from 0.8 to 1 m beyond the half length behind the
    centre) against the stop line (0.4 lane width each side) of every red light
    within 15 m, heading forward, and counts a light once in a row (a light is its place and
    links: a route through the same junction twice lists that line twice). At our 0.1 s
    step a car at 15 m/s moves farther than that segment is long, so the segment
    is swept: from this step's far tail point back to the last step's close one.
    The route plan's stop lines are checked on the link the route takes; every
    other signalled lane of the town (``town_lines``, off the route or in another
    lane of it) when all its links are red (``pipelines/leaderboard/stop_lines.py``).
    """

    def __init__(self, plan: RoutePlan, p: CriteriaParams, town_lines: Sequence[StopLine] = ()):
        self.p = p
        self.lines = signal_lines(plan, town_lines)
        self.xy = np.array([(x, y) for _, x, y, *_ in self.lines], np.float64).reshape(-1, 2)
        self.last_light: tuple | None = None  # (tls id, links, x, y) of the last light run
        self.prev_tail_close: np.ndarray | None = None

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        ego = state.ego
        fx, fy = math.cos(ego.yaw), math.sin(ego.yaw)
        half = 0.5 * ego.length
        tail_close = np.array([ego.x - RED_LIGHT_TAIL_SHARE * half * fx, ego.y - RED_LIGHT_TAIL_SHARE * half * fy])
        tail_far = np.array([ego.x - (half + 1.0) * fx, ego.y - (half + 1.0) * fy])
        start = self.prev_tail_close if self.prev_tail_close is not None else tail_close
        self.prev_tail_close = tail_close
        if not len(self.xy):
            return []
        near = np.flatnonzero(np.hypot(self.xy[:, 0] - ego.x, self.xy[:, 1] - ego.y) <= self.p.red_light_distance_m)
        for i in near:
            key, x, y, yaw, width, tls_id, links = self.lines[i]
            light = (tls_id, links, x, y)
            if self.last_light == light:
                continue
            states = state.tls_states.get(tls_id, "")
            if not all(0 <= k < len(states) and states[k] in ("r", "u") for k in links):  # SUMO red, red-yellow: CARLA's Red
                continue
            if fx * math.cos(yaw) + fy * math.sin(yaw) <= 0:
                continue
            a, b = stop_line_segment(x, y, yaw, 0.4 * width)
            if segments_intersect(start, tail_far, a, b) or segments_intersect(tail_close, tail_far, a, b):
                self.last_light = light
                where = "" if key.startswith("route:") else f" in lane {key[5:]}, off the route's lanes"
                return [Infraction("red_light", state.time, state.step, x, y,
                                   f"Agent ran a red light {tls_id} at {_loc(x, y)}{where}",
                                   actor=f"{tls_id}:{'+'.join(map(str, links))}")]
        return []


class StopSignCriterion(Criterion):
    """RunningStopTest, for every stop sign of the town: entering its zone and leaving it without coming below 0.1 m/s.

    A sign's zone (CARLA's trigger volume) is the last ``stop_zone_m`` of its own
    lane, as wide as the lane. A sign is tracked from the moment the ego, or a point
    of the next ``stop_lookahead_m`` metres ahead of it (CARLA's 20 waypoints of 1 m:
    along the route while the ego is in the route's lane, straight ahead otherwise),
    is in the zone of a lane heading the ego's way; any moment below the speed
    threshold while it is tracked counts as the stop. When neither the ego nor its
    points ahead touch the zone any more, the stop is released; it was run if the
    ego's centre was in the zone and it never stopped.
    """

    def __init__(self, plan: RoutePlan, p: CriteriaParams, town_lines: Sequence[StopLine] = ()):
        self.p = p
        self.plan = plan
        self.zones = stop_zones(plan, town_lines, p.stop_zone_m)  # (junction, x, y, yaw, polygon)
        self.xy = np.array([(x, y) for _, x, y, _, _ in self.zones], np.float64).reshape(-1, 2)
        self.target: int | None = None
        self.stopped = False
        self.affected = False

    def _probes(self, ego, s: float, lateral: float) -> np.ndarray:
        """The ego's centre and the points of the next ``stop_lookahead_m`` metres ahead of it, 1 m apart."""
        ahead = np.arange(1.0, self.p.stop_lookahead_m + 0.5)
        if abs(lateral) <= 0.5 * self.plan.span_at(s).width:  # in the route's lane: its waypoints
            pts = self.plan.points_at(s + ahead)
        else:
            pts = np.stack([ego.x + ahead * math.cos(ego.yaw), ego.y + ahead * math.sin(ego.yaw)], 1)
        return np.vstack([[ego.x, ego.y], pts])

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        if not len(self.zones):
            return []
        ego, s, lateral = state.ego, progress.s, progress.lateral
        if self.target is None:
            near = np.flatnonzero(np.hypot(self.xy[:, 0] - ego.x, self.xy[:, 1] - ego.y)
                                  <= self.p.stop_zone_m + self.p.stop_lookahead_m + 10.0)
            probes = self._probes(ego, s, lateral) if len(near) else None  # most steps: no sign near, no probes
            for i in near:
                yaw, zone = self.zones[i][3], self.zones[i][4]
                if math.cos(ego.yaw - yaw) > 0 and points_in_polygon(probes, zone).any():
                    self.target, self.stopped, self.affected = int(i), False, False
                    break
            return []
        junction, x, y, _, zone = self.zones[self.target]
        probes = self._probes(ego, s, lateral)
        if ego.speed < self.p.stop_speed:
            self.stopped = True
        if not self.affected and points_in_polygon(probes[:1], zone)[0]:
            self.affected = True
        if points_in_polygon(probes, zone).any():
            return []
        run = self.affected and not self.stopped
        self.target = None
        if not run:
            return []
        return [Infraction("stop_infraction", state.time, state.step, x, y,
                           f"Agent ran a stop with id={junction} at {_loc(x, y)}", actor=junction)]


class OutsideRouteLanesCriterion(Criterion):
    """OutsideRouteLanesTest: share of the completed route driven off the driving lanes or in a wrong-way lane.

    Off lanes: the ego centre is farther than half a lane width + 1.3 m from the
    nearest car lane's centre line. Wrong lane: CARLA's state machine over lane
    changes outside junctions (a jump of the lane direction by 150 deg or more
    toggles it; on leaving a junction the ego's heading is compared with the lane's,
    120 deg). Distances are the route's waypoint increments, as CARLA counts them.
    """

    def __init__(self, plan: RoutePlan, locator: LaneLocator, p: CriteriaParams, window: int):
        self.p = p
        self.wp = RouteWaypoints(plan)
        self.locator = locator
        self.window = window
        self.index = 0
        self.outside = False
        self.wrong = False
        self.last_lane: str | None = None
        self.prev_hit: LaneHit | None = None
        self.total = 0.0
        self.wrong_distance = 0.0

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        x, y = state.ego.x, state.ego.y
        hit = self.locator.nearest(x, y)
        self.outside = hit is None or hit.distance > 0.5 * hit.width + self.p.outside_lane_allowance_m
        if hit is not None:
            self._wrong_lane(hit, state.ego.yaw)
        for i in range(self.index + 1, min(self.index + self.window + 1, self.wp.n)):
            if self.wp.passed(i, x, y):
                d = float(np.hypot(*(self.wp.points[i] - self.wp.points[self.index])))
                self.index = i
                self.total += d
                if self.outside or self.wrong:
                    self.wrong_distance += d
        return []

    def _wrong_lane(self, hit: LaneHit, ego_yaw: float) -> None:
        if hit.in_junction:
            self.wrong = False
        elif self.last_lane != hit.lane:
            if self.prev_hit is None or self.prev_hit.in_junction:
                angle = (_angle_deg(hit.heading) - _angle_deg(ego_yaw)) % 360.0
                lim = self.p.wrong_lane_vehicle_angle_deg
                self.wrong = not (angle < lim or angle > 360.0 - lim)
            else:
                angle = (_angle_deg(self.prev_hit.heading) - _angle_deg(hit.heading)) % 360.0
                lim = self.p.wrong_lane_waypoint_angle_deg
                if lim <= angle <= 360.0 - lim:
                    self.wrong = not self.wrong  # going back to the lane, or out of it: take the opposite
                else:
                    self.wrong = False
        self.last_lane = hit.lane
        self.prev_hit = hit

    @property
    def percentage(self) -> float:
        return 100.0 * self.wrong_distance / self.total if self.total > 0 else 0.0

    def finish(self, state: WorldState | None, end: str) -> list[Infraction]:
        if self.wrong_distance <= 0:
            return []
        x, y = (state.ego.x, state.ego.y) if state is not None else (0.0, 0.0)
        pct = self.percentage
        return [Infraction("outside_route_lanes", state.time if state else 0.0, state.step if state else 0, x, y,
                           f"Agent went outside its route lanes for about {round(self.wrong_distance, 3)} meters "
                           f"({round(pct, 2)}% of the completed route)", value=pct)]


class InRouteCriterion(Criterion):
    """InRouteTest: the route ends when the ego is 30 m or more from it, or when more than 30 % of the
    route length was progressed while 15 m or more from it (offroad_min = offroad_max / 2)."""

    def __init__(self, plan: RoutePlan, p: CriteriaParams, window: int):
        self.p = p
        self.wp = RouteWaypoints(plan)
        self.window = window
        self.index = 0
        self.in_safe_route = True
        self.out_distance = 0.0
        self.failed = False

    @property
    def end(self) -> str:
        return END_ROUTE_DEVIATION if self.failed else ""

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        if self.failed:
            return []
        x, y = state.ego.x, state.ego.y
        hi = min(self.index + self.window + 1, self.wp.n)
        d = np.hypot(self.wp.points[self.index:hi, 0] - x, self.wp.points[self.index:hi, 1] - y)
        k = int(len(d) - 1 - np.argmin(d[::-1]))  # CARLA keeps the last of equal minima (<=)
        closest, shortest = self.index + k, float(d[k])
        off_route = True
        if shortest < self.p.route_deviation_max_m:
            off_route = False
            self.in_safe_route = shortest < self.p.route_deviation_min_m
        if closest != self.index:
            if not self.in_safe_route:
                self.out_distance += float(self.wp.accum[closest] - self.wp.accum[self.index])
                if 100.0 * self.out_distance / max(float(self.wp.accum[-1]), 1e-9) > self.p.route_deviation_max_pct:
                    off_route = True
            self.index = closest
        if not off_route:
            return []
        self.failed = True
        return [Infraction("route_dev", state.time, state.step, x, y, f"Agent deviated from the route at {_loc(x, y)}")]


class RouteCompletionCriterion(Criterion):
    """RouteCompletionTest: the last waypoint (within a small window ahead) the ego has passed; 100 % once
    over 99 % and within 10 m of the goal, which ends the route."""

    def __init__(self, plan: RoutePlan, p: CriteriaParams, window: int):
        self.p = p
        self.wp = RouteWaypoints(plan)
        self.window = window
        self.index = 0
        self.percentage = 0.0
        self.target = self.wp.points[-1]
        self.reached = False

    @property
    def end(self) -> str:
        return END_COMPLETED if self.reached else ""

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        if self.reached:
            return []
        x, y = state.ego.x, state.ego.y
        for i in range(self.index, min(self.index + self.window + 1, self.wp.n)):
            if self.wp.passed(i, x, y):
                self.index = i
                self.percentage = 100.0 * float(self.wp.accum[i]) / max(float(self.wp.accum[-1]), 1e-9)
        if self.percentage > self.p.completion_pct and math.hypot(x - self.target[0], y - self.target[1]) < self.p.completion_goal_m:
            self.reached = True
            self.percentage = 100.0
        return []


class BlockedCriterion(Criterion):
    """ActorSpeedAboveThresholdTest: below 0.1 m/s for more than 180 s since the last time above it."""

    def __init__(self, p: CriteriaParams, t0: float = 0.0):
        self.clock = route_end.StandstillClock(p.blocked_speed, p.blocked_s, t0)

    @property
    def failed(self) -> bool:
        return self.clock.blocked

    @property
    def end(self) -> str:
        return END_BLOCKED if self.failed else ""

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        if self.clock.blocked or not self.clock.update(state.time, state.ego.speed):
            return []
        x, y = state.ego.x, state.ego.y
        return [Infraction("vehicle_blocked", state.time, state.step, x, y, f"Agent got blocked at {_loc(x, y)}")]


class RouteTimeoutCriterion(Criterion):
    """The route scenario's ``TimeOut`` node: the route ends once the game time reaches :func:`route_timeout_s`
    of its length, and, as leaderboard 1.0's statistics do, counts "Route timeout." only when that is how it ended."""

    def __init__(self, plan: RoutePlan, p: CriteriaParams):
        self.timeout_s = route_timeout_s(plan.length, p)
        self.timed_out = False

    @property
    def end(self) -> str:
        return END_TIMEOUT if self.timed_out else ""

    def update(self, state: WorldState, progress: RouteProgress) -> list[Infraction]:
        self.timed_out = self.timed_out or state.time >= self.timeout_s
        return []

    def finish(self, state: WorldState | None, end: str) -> list[Infraction]:
        if end != END_TIMEOUT:
            return []
        return [Infraction("route_timeout", state.time if state else 0.0, state.step if state else 0,
                           state.ego.x if state else 0.0, state.ego.y if state else 0.0, "Route timeout.")]
