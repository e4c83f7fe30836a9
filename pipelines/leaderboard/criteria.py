"""The leaderboard 1.0 criteria, evaluated every simulation step from the privileged state.

Each class mirrors one criterion of CARLA's leaderboard 1.0 / scenario_runner
(``CollisionTest``, ``RunningRedLightTest``, ``RunningStopTest``,
``OutsideRouteLanesTest``, ``InRouteTest``, ``ActorSpeedAboveThresholdTest``,
``RouteCompletionTest`` and the route timeout) with its constants and its state
machine; only the geometry is ours (:mod:`pipelines.world.geometry`, SUMO lanes
instead of CARLA waypoints). Differences that the simulator forces are noted
where they are made.

:class:`RouteCriteria` runs them all for one route: ``update(state)`` once per
step returns the infractions of that step, ``ended``/``end`` say whether and why
the route is over, ``finish()`` closes the open criteria (outside-lanes share,
timeout) and returns the :class:`RouteOutcome` that scoring turns into a record.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pipelines.leaderboard.lanes import LaneHit, LaneLocator
from pipelines.leaderboard.outcome import (
    END_BLOCKED, END_COMPLETED, END_ROUTE_DEVIATION, END_TIMEOUT, Infraction, RouteOutcome,
)
from pipelines.leaderboard.params import CriteriaParams
from pipelines.leaderboard.stop_lines import StopLine, lane_zone, lines_off_plan
from pipelines.world import route_end
from pipelines.world.geometry import (
    Box, PolygonSet, box_circles_overlap, boxes_overlap, points_in_polygon, segments_intersect, stop_line_segment,
)
from pipelines.world.route import RoutePlan
from pipelines.world.state import ActorKind, ControlKind, WorldState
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


# --------------------------------------------------------------------------- criteria
class CollisionCriterion:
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
        ego = state.ego
        box = Box.of(ego)
        out = []
        a = state.actors
        if len(a):
            for i in np.flatnonzero(boxes_overlap(box, a.x, a.y, a.yaw, a.length, a.width)):
                kind = int(a.kind[i])
                type_id = "vehicle.parked" if a.parked[i] else _TYPE_OF_KIND.get(kind, "vehicle.car")
                out.append((a.ids[i], type_id))
        for i in self.buildings.overlapping(box):
            out.append((f"building_{i}", "static.building"))
        if len(self.poles):
            near = np.flatnonzero((self.poles[:, 0] - ego.x) ** 2 + (self.poles[:, 1] - ego.y) ** 2 <= (box.radius + 1.0) ** 2)
            if near.size:
                hit = box_circles_overlap(box, self.poles[near, 0], self.poles[near, 1], self.poles[near, 2])
                out += [(f"pole_{i}", "static.pole") for i in near[hit]]
        return out

    def update(self, state: WorldState) -> list[Infraction]:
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


class RedLightCriterion:
    """RunningRedLightTest: the ego's tail crosses a stop line whose signal is red, in any lane.

    CARLA tests the tail segment (from 0.8 to 1 m beyond the half length behind the
    centre) against the stop line (0.4 lane width each side) of every red light
    within 15 m, heading forward, and counts a light once in a row. At our 0.1 s
    step a car at 15 m/s moves farther than that segment is long, so the segment
    is swept: from this step's far tail point back to the last step's close one.
    The route plan's stop lines are checked on the link the route takes; every
    other signalled lane of the town (``town_lines``, off the route or in another
    lane of it) when all its links are red (``pipelines/leaderboard/stop_lines.py``).
    """

    def __init__(self, plan: RoutePlan, p: CriteriaParams, town_lines: Sequence[StopLine] = ()):
        self.p = p
        route = [(f"route:{i}", c.x, c.y, c.yaw, c.lane_width, c.tls_id, (c.link_index,))
                 for i, c in enumerate(plan.controls) if c.kind == ControlKind.SIGNAL]
        on_route = np.array([(x, y) for _, x, y, *_ in route], np.float64).reshape(-1, 2)
        others = [(f"lane:{ln.lane}", ln.x, ln.y, ln.yaw, ln.lane_width, ln.tls_id, ln.link_indices)
                  for ln in lines_off_plan(town_lines, ControlKind.SIGNAL, on_route)]  # the plan's own: on its link
        self.lines = route + others
        self.xy = np.array([(x, y) for _, x, y, *_ in self.lines], np.float64).reshape(-1, 2)
        self.last_light: str | None = None
        self.prev_tail_close: np.ndarray | None = None

    def update(self, state: WorldState) -> list[Infraction]:
        ego = state.ego
        fx, fy = math.cos(ego.yaw), math.sin(ego.yaw)
        half = 0.5 * ego.length
        tail_close = np.array([ego.x - 0.8 * half * fx, ego.y - 0.8 * half * fy])
        tail_far = np.array([ego.x - (half + 1.0) * fx, ego.y - (half + 1.0) * fy])
        start = self.prev_tail_close if self.prev_tail_close is not None else tail_close
        self.prev_tail_close = tail_close
        if not len(self.xy):
            return []
        near = np.flatnonzero(np.hypot(self.xy[:, 0] - ego.x, self.xy[:, 1] - ego.y) <= self.p.red_light_distance_m)
        for i in near:
            key, x, y, yaw, width, tls_id, links = self.lines[i]
            if self.last_light == key:
                continue
            states = state.tls_states.get(tls_id, "")
            if not all(0 <= k < len(states) and states[k] in ("r", "u") for k in links):  # SUMO red, red-yellow: CARLA's Red
                continue
            if fx * math.cos(yaw) + fy * math.sin(yaw) <= 0:
                continue
            a, b = stop_line_segment(x, y, yaw, 0.4 * width)
            if segments_intersect(start, tail_far, a, b) or segments_intersect(tail_close, tail_far, a, b):
                self.last_light = key
                where = "" if key.startswith("route:") else f" in lane {key[5:]}, off the route's lanes"
                return [Infraction("red_light", state.time, state.step, x, y,
                                   f"Agent ran a red light {tls_id} at {_loc(x, y)}{where}",
                                   actor=f"{tls_id}:{'+'.join(map(str, links))}")]
        return []


class StopSignCriterion:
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
        self.zones: list[tuple[str, float, float, float, np.ndarray]] = []  # junction, x, y, yaw, polygon
        for c in plan.controls:
            if c.kind == ControlKind.STOP:
                self.zones.append((c.junction, c.x, c.y, c.yaw,
                                   lane_zone(plan.points, c.s - p.stop_zone_m, c.s, 0.5 * c.lane_width)))
        on_route = np.array([(x, y) for _, x, y, _, _ in self.zones], np.float64).reshape(-1, 2)
        for ln in lines_off_plan(town_lines, ControlKind.STOP, on_route):  # the plan's own follow the route's lane
            self.zones.append((ln.junction, ln.x, ln.y, ln.yaw,
                               lane_zone(ln.shape, -p.stop_zone_m, math.inf, 0.5 * ln.lane_width)))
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

    def update(self, state: WorldState, s: float, lateral: float) -> list[Infraction]:
        if not len(self.zones):
            return []
        ego = state.ego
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


class _RouteWaypoints:
    """The route as CARLA's 1 m waypoints: positions, forward vectors and accumulated metres."""

    def __init__(self, plan: RoutePlan):
        self.points = np.asarray(plan.points, dtype=np.float64)
        h = plan.heading()
        self.dir = np.stack([np.cos(h), np.sin(h)], axis=1)
        self.accum = np.asarray(plan.s, dtype=np.float64)
        self.n = len(self.points)

    def passed(self, i: int, x: float, y: float) -> bool:
        return (x - self.points[i, 0]) * self.dir[i, 0] + (y - self.points[i, 1]) * self.dir[i, 1] > 0


class OutsideRouteLanesCriterion:
    """OutsideRouteLanesTest: share of the completed route driven off the driving lanes or in a wrong-way lane.

    Off lanes: the ego centre is farther than half a lane width + 1.3 m from the
    nearest car lane's centre line. Wrong lane: CARLA's state machine over lane
    changes outside junctions (a jump of the lane direction by 150 deg or more
    toggles it; on leaving a junction the ego's heading is compared with the lane's,
    120 deg). Distances are the route's waypoint increments, as CARLA counts them.
    """

    def __init__(self, plan: RoutePlan, locator: LaneLocator, p: CriteriaParams, window: int):
        self.p = p
        self.wp = _RouteWaypoints(plan)
        self.locator = locator
        self.window = window
        self.index = 0
        self.outside = False
        self.wrong = False
        self.last_lane: str | None = None
        self.prev_hit: LaneHit | None = None
        self.total = 0.0
        self.wrong_distance = 0.0

    def update(self, state: WorldState) -> None:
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

    def finish(self, state: WorldState | None) -> list[Infraction]:
        if self.wrong_distance <= 0:
            return []
        x, y = (state.ego.x, state.ego.y) if state is not None else (0.0, 0.0)
        pct = self.percentage
        return [Infraction("outside_route_lanes", state.time if state else 0.0, state.step if state else 0, x, y,
                           f"Agent went outside its route lanes for about {round(self.wrong_distance, 3)} meters "
                           f"({round(pct, 2)}% of the completed route)", value=pct)]


class InRouteCriterion:
    """InRouteTest: the route ends when the ego is 30 m or more from it, or when more than 30 % of the
    route length was progressed while 15 m or more from it (offroad_min = offroad_max / 2)."""

    def __init__(self, plan: RoutePlan, p: CriteriaParams, window: int):
        self.p = p
        self.wp = _RouteWaypoints(plan)
        self.window = window
        self.index = 0
        self.in_safe_route = True
        self.out_distance = 0.0
        self.failed = False

    def update(self, state: WorldState) -> list[Infraction]:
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


class RouteCompletionCriterion:
    """RouteCompletionTest: the last waypoint (within a small window ahead) the ego has passed; 100 % once
    over 99 % and within 10 m of the goal, which ends the route."""

    def __init__(self, plan: RoutePlan, p: CriteriaParams, window: int):
        self.p = p
        self.wp = _RouteWaypoints(plan)
        self.window = window
        self.index = 0
        self.percentage = 0.0
        self.target = self.wp.points[-1]
        self.reached = False

    def update(self, state: WorldState) -> None:
        if self.reached:
            return
        x, y = state.ego.x, state.ego.y
        for i in range(self.index, min(self.index + self.window + 1, self.wp.n)):
            if self.wp.passed(i, x, y):
                self.index = i
                self.percentage = 100.0 * float(self.wp.accum[i]) / max(float(self.wp.accum[-1]), 1e-9)
        if self.percentage > self.p.completion_pct and math.hypot(x - self.target[0], y - self.target[1]) < self.p.completion_goal_m:
            self.reached = True
            self.percentage = 100.0


class BlockedCriterion:
    """ActorSpeedAboveThresholdTest: below 0.1 m/s for more than 180 s since the last time above it."""

    def __init__(self, p: CriteriaParams, t0: float = 0.0):
        self.clock = route_end.StandstillClock(p.blocked_speed, p.blocked_s, t0)

    @property
    def failed(self) -> bool:
        return self.clock.blocked

    def update(self, state: WorldState) -> list[Infraction]:
        if self.clock.blocked or not self.clock.update(state.time, state.ego.speed):
            return []
        x, y = state.ego.x, state.ego.y
        return [Infraction("vehicle_blocked", state.time, state.step, x, y, f"Agent got blocked at {_loc(x, y)}")]


# --------------------------------------------------------------------------- one route
class RouteCriteria:
    """All criteria of one route. Feed it every simulation step's state."""

    def __init__(self, plan: RoutePlan, static_map: StaticMap, params: CriteriaParams, step_length: float,
                 locator: LaneLocator | None = None, stop_lines: Sequence[StopLine] = ()):
        self.plan = plan
        self.p = params
        scale = max(1, int(round(step_length / params.reference_step_s)))
        self.collisions = CollisionCriterion(static_map, params)
        self.red_light = RedLightCriterion(plan, params, stop_lines)
        self.stop_sign = StopSignCriterion(plan, params, stop_lines)
        self.outside = OutsideRouteLanesCriterion(plan, locator or LaneLocator(static_map), params, window=3 * scale)
        self.in_route = InRouteCriterion(plan, params, window=5 * scale)
        self.completion = RouteCompletionCriterion(plan, params, window=2 * scale)
        self.blocked = BlockedCriterion(params)
        self.timeout_s = route_timeout_s(plan.length, params)
        self.infractions: list[Infraction] = []
        self.end = ""
        self.last_state: WorldState | None = None
        self._s = None
        self._finished: RouteOutcome | None = None

    @property
    def ended(self) -> bool:
        return bool(self.end)

    def update(self, state: WorldState) -> list[Infraction]:
        """Evaluate one step; returns its new infractions and sets ``end`` when the route is over."""
        if self.ended:
            raise RuntimeError(f"route {self.plan.route.id} already ended ({self.end}); no more updates")
        self.last_state = state
        s, lat = self.plan.project(state.ego.x, state.ego.y, s_hint=self._s)
        self._s = s
        new: list[Infraction] = []
        self.completion.update(state)
        new += self.in_route.update(state)
        self.outside.update(state)
        new += self.collisions.update(state)
        new += self.red_light.update(state)
        new += self.stop_sign.update(state, s, lat)
        new += self.blocked.update(state)
        self.infractions += new
        if self.completion.reached:
            self.end = END_COMPLETED
        elif self.in_route.failed:
            self.end = END_ROUTE_DEVIATION
        elif self.blocked.failed:
            self.end = END_BLOCKED
        elif state.time >= self.timeout_s:
            self.end = END_TIMEOUT
        return new

    def finish(self, end: str | None = None, failure_reason: str = "", duration_system: float = 0.0) -> RouteOutcome:
        """Close the criteria and return the outcome. ``end`` overrides (agent or simulation errors)."""
        if self._finished is not None:
            return self._finished
        if end:
            self.end = end
        st = self.last_state
        closing = self.outside.finish(st)
        if self.end == END_TIMEOUT:
            closing.append(Infraction("route_timeout", st.time if st else 0.0, st.step if st else 0,
                                      st.ego.x if st else 0.0, st.ego.y if st else 0.0, "Route timeout."))
        self.infractions += closing
        r = self.plan.route
        self._finished = RouteOutcome(
            route_id=r.id, town=r.town, kind=r.kind, length_m=float(self.plan.length), infractions=list(self.infractions),
            route_completion=float(self.completion.percentage), target_reached=self.completion.reached, end=self.end,
            duration_game=float(st.time) if st else 0.0, duration_system=duration_system, failure_reason=failure_reason,
            outside_lanes_pct=self.outside.percentage,
            meta={"timeout_s": self.timeout_s, "outside_lanes_m": self.outside.wrong_distance,
                  "route_deviation_out_m": self.in_route.out_distance},
        )
        return self._finished
