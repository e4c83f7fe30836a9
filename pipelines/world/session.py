"""The libsumo session: one SUMO world per process, the ego driven by our own vehicle model.

SUMO simulates everybody else; the ego is placed with ``moveToXY(keepRoute=2)``
every step from :class:`~pipelines.world.kinematics.VehicleModel`, so other traffic
reacts to it as to a SUMO car while it can still leave its lane or the road.
The route and its stop lines are kept in our own state (the :class:`RoutePlan`),
not read back from SUMO's view of the ego (docs/design.md, section 'libsumo session rules').
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pipelines.world.geometry import Box, box_corners
from pipelines.world.intrusion import FOLLOWER_LOOK_M, INTRUSION_M, krauss_safe_speed, lane_reach, polyline_position
from pipelines.world.kinematics import VehicleModel
from pipelines.world.route import RoutePlan
from pipelines.world.state import (
    ActorKind, Actors, Control, ControlKind, EgoState, TrafficControl, WorldState, sumo_angle_from_yaw,
    yaw_from_sumo_angle,
)
from pipelines.world.static_map import StaticMap, load_static_map

EGO_ID = "ego"
EGO_TYPE = "ego_type"
CONTROLS_BEHIND_M = 10.0  # keep just-passed stop lines: the red-light criterion needs them
CONTROLS_AHEAD_M = 120.0
# SUMO teleports a vehicle that has stood first in its lane this long ("grid-lock"). The ego is ours and must
# never be teleported: for the one step it is off its lane, the car SUMO held back behind it (or kept from
# being inserted there) drives into its place, and the next moveToXY puts the ego back on top of that car
# (the standstill agent was hit this way on Town05 at exactly 120.1 s, the old value). Routes end after
# CriteriaParams.blocked_s (180 s) of standing, so a longer time means SUMO never teleports the ego.
TIME_TO_TELEPORT_S = 300.0
# spawn: a vehicle this close to the ego's start, or heading for it and unable to stop before it, delays the start
START_CLEAR_RADIUS_M = 7.0
START_CLEAR_GAP_M = 1.0  # and no vehicle's box (a truck's reaches far behind its front) within this of the ego's
START_BRAKE_DECEL = 4.5  # m/s^2 (the towns' car decel) for a vehicle's stopping distance, plus 1 s of reaction
START_MAX_WAIT_S = 60.0  # traffic stepped at most this long for the start to clear; a start still covered is refused
# in a stream that never clears (a motorway), the ego is inserted only when every vehicle heading into its box can
# still stop short of it: SUMO's cars brake up to their emergency decel (passenger: 9 m/s^2) after a step
START_EMERGENCY_DECEL = 7.5
START_REACTION_S = 0.5

_KIND_OF_VCLASS = {"motorcycle": ActorKind.MOTORCYCLE, "moped": ActorKind.MOTORCYCLE, "bicycle": ActorKind.BICYCLE}


class SimulationError(RuntimeError):
    """SUMO refused or failed an operation of the session."""


@dataclass(frozen=True)
class WorldSnapshot:
    """Everything needed to put the world back exactly: SUMO's saved state plus ours."""

    sumo_state: Path
    ego: EgoState
    step: int
    sim_time: float


def _libsumo():
    from pipelines.world.sumo_import import libsumo

    return libsumo()


def _coupling_options(step_length: float, seed: int) -> list[str]:
    """The session's own SUMO options, for our towns and scenarios alike."""
    return ["--step-length", f"{step_length}", "--seed", str(seed), "--route-steps", "0",
            "--no-step-log", "true", "--no-warnings", "true", "--duration-log.disable", "true",
            "--collision.action", "none", "--pedestrian.striping.dawdling", "0",
            "--save-state.transportables", "true", "--save-state.precision", "8"]


def scenario_sumo_args(cfg: Path, step_length: float, seed: int) -> list[str]:
    """SUMO's command line for a scenario town: its own configuration (net, demand, additional files, begin, its
    processing options) with the session's coupling options on top (the command line overrides the file)."""
    from pipelines.world.maps import sumo_binary

    return [sumo_binary("sumo"), "-c", str(cfg), *_coupling_options(step_length, seed)]


def _vehicle_box(vid: str) -> tuple[Box, float]:
    """SUMO vehicle ``vid``'s box (SUMO gives its front bumper: moved to its centre) and speed, read once."""
    ls = _libsumo()
    fx, fy = ls.vehicle.getPosition(vid)
    yaw = yaw_from_sumo_angle(ls.vehicle.getAngle(vid))
    length, width = ls.vehicle.getLength(vid), ls.vehicle.getWidth(vid)
    centre_x, centre_y = fx - 0.5 * length * math.cos(yaw), fy - 0.5 * length * math.sin(yaw)
    return Box(centre_x, centre_y, yaw, length, width), ls.vehicle.getSpeed(vid)


class World:
    """A SUMO town with an ego vehicle. Use as a context manager; one per process."""

    _active: World | None = None

    def __init__(self, town, params, seed: int, static_map: StaticMap | None = None,
                 vehicle_model: VehicleModel | None = None):
        if isinstance(town, (str, Path)):
            from pipelines.world.town import TownFiles

            town = TownFiles(Path(town))
        self.town = town  # a TownFiles: dir, net, layout, vehicles, persons, validate()
        self.town_name = town.dir.name
        self.town.validate()
        if self.town.is_scenario():  # its directory is named <scenario>-<content hash>: the world is the scenario's
            import json

            self.town_name = json.loads(self.town.summary.read_text()).get("town", self.town_name)
        self.params = params
        self.seed = int(seed)
        self.vehicle_model = vehicle_model or VehicleModel()
        self._static_map = static_map
        self.plan: RoutePlan | None = None
        self.ego: EgoState | None = None
        self.step_index = 0
        self._t0 = 0.0
        self._actor_static: dict[str, tuple[int, float, float, float]] = {}
        self._tls_ids: tuple[str, ...] = ()
        self._edge_lanes: dict[str, list] = {}
        self._braked: set[str] = set()  # vehicles slowed for the ego's body in their lane (world.followers_see_intrusion)
        self.ego_reinserted = 0  # times SUMO lost the ego and it was put back
        # live actor ids, kept from SUMO's departed/arrived lists: vehicle.getIDList costs ~0.5 ms per call
        # when thousands of vehicles are loaded (--route-steps 0), more than reading every actor
        self._live: dict[bool, set[str]] = {False: set(), True: set()}
        self._running = False

    # -- lifecycle ---------------------------------------------------------
    @property
    def static_map(self) -> StaticMap:
        if self._static_map is None:
            self._static_map = load_static_map(self.town_name, self.town.net, self.town.layout)
        return self._static_map

    def sumo_args(self) -> list[str]:
        from pipelines.world.maps import sumo_binary

        if self.town.is_scenario():
            return scenario_sumo_args(self.town.scenario, self.params.step_length, self.seed)
        return [sumo_binary("sumo"), "-n", str(self.town.net), "-r", f"{self.town.vehicles},{self.town.persons}",
                *_coupling_options(self.params.step_length, self.seed), "--time-to-teleport", f"{TIME_TO_TELEPORT_S:g}",
                "--default.carfollowmodel", "Krauss", "--ignore-route-errors", "true"]

    def start(self, plan: RoutePlan) -> WorldState:
        """Start SUMO, warm the traffic up, insert the ego at the route start; the first state."""
        if World._active is not None and World._active is not self:
            raise SimulationError("another World is running in this process (libsumo allows one per process)")
        ls = _libsumo()
        try:
            ls.start(self.sumo_args())
        except Exception as e:
            raise SimulationError(f"SUMO failed to start for town {self.town_name}: {e}") from e
        World._active = self
        self._running = True
        self.plan = plan
        self._tls_ids = tuple(ls.trafficlight.getIDList())
        warm_steps = int(round(self.params.warmup_s / self.params.step_length))
        for _ in range(warm_steps):
            ls.simulationStep()
        # the plan itself begins a few metres into the first lane (network.ROUTE_START_OFFSET_M): the ego
        # spawns at its first point, like CARLA's at the route's first waypoint
        start_s = 0.5
        x, y, yaw = plan.point_at(start_s)
        sp = plan.span_at(start_s)
        self._wait_for_clear_start(Box(x, y, yaw, self.params.ego_length, self.params.ego_width))
        self._resync_live()
        ls.route.add("ego_route", list(plan.route.edges))
        if EGO_TYPE not in ls.vehicletype.getIDList():  # a scenario town defines it (its DEFAULT_VEHTYPE may be a distribution)
            ls.vehicletype.copy("DEFAULT_VEHTYPE", EGO_TYPE)
        ls.vehicletype.setLength(EGO_TYPE, self.params.ego_length)
        ls.vehicletype.setWidth(EGO_TYPE, self.params.ego_width)
        ls.vehicletype.setMinGap(EGO_TYPE, 0.5)
        ls.vehicletype.setImperfection(EGO_TYPE, 0.0)
        ls.vehicle.add(EGO_ID, "ego_route", typeID=EGO_TYPE, depart="now", departLane=str(sp.lane_index), departSpeed="0")
        self.ego = EgoState(x=x, y=y, yaw=yaw, speed=0.0, length=self.params.ego_length, width=self.params.ego_width,
                            route_s=start_s, lateral=0.0)
        self._apply_ego_modes()
        self._place_ego()
        self._sumo_step()
        self._t0 = ls.simulation.getTime()
        self.step_index = 0
        return self.state()

    def _wait_for_clear_start(self, ego: Box, max_wait_s: float = START_MAX_WAIT_S) -> None:
        """Step the traffic until the ego's start is clear: no vehicle within ``START_CLEAR_RADIUS_M`` of it or with
        its box within ``START_CLEAR_GAP_M`` of the ego's, and none heading for it that could not stop before
        reaching it (Town05_short_002: a car crossing the junction at 13 m/s, 7.4 m away, rear-ended the ego 0.4 s
        after it appeared in front of it). In traffic that never clears so (a highway's stream), it waits as long
        again for a moment no vehicle's box is within ``START_CLEAR_GAP_M`` and every one heading into it can still
        stop short of it (``_stops_short_of``); a start not clear so then is refused: the ego was inserted on top of
        the ramp scenario's off-ramp queue (a collision at 0 m/s), and in front of its motorway stream."""
        ls = _libsumo()
        steps = max(1, int(max_wait_s / self.params.step_length))
        near = ego.grown(START_CLEAR_GAP_M)
        for _ in range(steps):
            if all(self._clear_of(_vehicle_box(vid), ego, near) for vid in ls.vehicle.getIDList()):
                return
            ls.simulationStep()
        covering: list[str] = []
        for _ in range(steps):  # a start in steady traffic never clears so: then the first moment none covers it
            boxes = {vid: _vehicle_box(vid) for vid in ls.vehicle.getIDList()}
            covering = [vid for vid, (box, _) in boxes.items() if near.overlaps(box)]
            rushing = [] if covering else [vid for vid, v in boxes.items() if not self._stops_short_of(v, ego)]
            if not covering and not rushing:
                return
            ls.simulationStep()
        vid = (covering or rushing)[0]
        what, tail = ("covered", "by") if covering else ("in the way", "of")
        why = "" if covering else ", too fast to stop for a car standing there"
        raise SimulationError(f"route {self.plan.route.id}: its start stayed {what} for {2 * max_wait_s:.0f} s {tail} "
                              f"{ls.vehicle.getVehicleClass(vid)} {vid!r} ({ls.vehicle.getSpeed(vid):.1f} m/s on "
                              f"lane {ls.vehicle.getLaneID(vid)}{why}); the ego cannot be inserted there")

    @staticmethod
    def _clear_of(vehicle: tuple[Box, float], ego: Box, near: Box) -> bool:
        """Whether a vehicle (its box and speed) leaves the ego's start clear now and in the next seconds (``near``:
        the ego's box grown by ``START_CLEAR_GAP_M``)."""
        box, v = vehicle
        d = math.hypot(box.x - ego.x, box.y - ego.y)
        if d <= START_CLEAR_RADIUS_M or near.overlaps(box):
            return False
        if v < 0.1:
            return True
        if math.cos(box.yaw) * (ego.x - box.x) + math.sin(box.yaw) * (ego.y - box.y) <= 0.0:  # moving away from it
            return True
        return d > START_CLEAR_RADIUS_M + v * 1.0 + v * v / (2.0 * START_BRAKE_DECEL)

    @staticmethod
    def _stops_short_of(vehicle: tuple[Box, float], ego: Box) -> bool:
        """Whether a vehicle (its box and speed) can stop short of a car standing in box ``ego`` at
        ``START_EMERGENCY_DECEL`` after ``START_REACTION_S``; always true of one not heading into it (standing,
        moving away, or passing beside it). The ramp scenario's motorway stream rear-ended an ego inserted at rest
        in front of it, 0.1-2.8 s after its start."""
        box, v = vehicle
        if v < 0.1:
            return True
        c, s = math.cos(box.yaw), math.sin(box.yaw)
        along = c * (ego.x - box.x) + s * (ego.y - box.y)
        beside = -s * (ego.x - box.x) + c * (ego.y - box.y)
        if along <= 0.0 or abs(beside) > 0.5 * (box.width + ego.width) + START_CLEAR_GAP_M:
            return True
        gap = along - 0.5 * (box.length + ego.length)
        return gap > v * START_REACTION_S + v * v / (2.0 * START_EMERGENCY_DECEL)

    def _sumo_step(self) -> None:
        ls = _libsumo()
        ls.simulationStep()
        sim = ls.simulation
        self._live[False].update(sim.getDepartedIDList())
        self._live[False].difference_update(sim.getArrivedIDList())
        self._live[True].update(sim.getDepartedPersonIDList())
        self._live[True].difference_update(sim.getArrivedPersonIDList())

    def population(self) -> tuple[int, int]:
        """(vehicles, persons) in the simulation now, the ego not counted (the whole town, not only the near ones)."""
        v = self._live[False]
        return len(v) - (EGO_ID in v), len(self._live[True])

    def resync_actors(self) -> None:
        """Re-read the live actor ids from SUMO: after an edit that inserts an actor at once (``vehicle.moveTo``
        of a pending vehicle), for which SUMO reports no departure."""
        self._resync_live()

    def _resync_live(self) -> None:
        ls = _libsumo()
        self._live = {False: set(ls.vehicle.getIDList()), True: set(ls.person.getIDList())}

    def _apply_ego_modes(self) -> None:
        ls = _libsumo()
        ls.vehicle.setSpeedMode(EGO_ID, 0)
        ls.vehicle.setLaneChangeMode(EGO_ID, 0)

    def _road_lanes(self, edge: str) -> list:
        """The road lanes of ``edge`` in the static map (cached)."""
        lanes = self._edge_lanes.get(edge)
        if lanes is None:
            lanes = [ln for ln in self.static_map.lanes if ln.edge == edge and ln.kind == "road"]
            self._edge_lanes[edge] = lanes
        return lanes

    def _lane_hint(self, sp) -> int:
        """Index of the lane of the span's edge the ego's centre is nearest to (during a lane change
        it is the lane the ego physically occupies, not the one the route is heading for)."""
        if sp.lane.startswith(":"):
            return sp.lane_index
        lanes = self._road_lanes(sp.edge)
        if len(lanes) < 2:
            return sp.lane_index
        p = np.array([self.ego.x, self.ego.y])

        def dist(shape):
            a, b = shape[:-1], shape[1:]
            ab = b - a
            t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab ** 2).sum(1), 1e-9), 0, 1)
            return float(np.min(((a + t[:, None] * ab - p) ** 2).sum(1)))

        best = min(lanes, key=lambda ln: dist(ln.shape))
        return int(best.id.rsplit("_", 1)[1])

    def _place_ego(self) -> None:
        ls = _libsumo()
        sp = self.plan.span_at(self.ego.route_s)
        edge = sp.lane.rsplit("_", 1)[0]
        # SUMO positions a vehicle by its front bumper; our state holds the box centre
        half = 0.5 * self.ego.length
        fx, fy = self.ego.x + half * math.cos(self.ego.yaw), self.ego.y + half * math.sin(self.ego.yaw)
        angle = sumo_angle_from_yaw(self.ego.yaw)
        lane = self._lane_hint(sp)
        try:
            ls.vehicle.moveToXY(EGO_ID, edge, lane, fx, fy, angle, keepRoute=2)
        except ls.TraCIException:
            # SUMO dropped the ego (teleported away after a long wait, or arrived): put it back where we drive it
            ls.vehicle.add(EGO_ID, "ego_route", typeID=EGO_TYPE, depart="now", departSpeed="0")
            self._apply_ego_modes()
            ls.vehicle.moveToXY(EGO_ID, edge, lane, fx, fy, angle, keepRoute=2)
            self.ego_reinserted += 1
        ls.vehicle.setSpeed(EGO_ID, self.ego.speed)

    def close(self) -> None:
        if self._running:
            try:
                _libsumo().close()
            finally:
                self._running = False
                World._active = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- stepping ----------------------------------------------------------
    def step(self, control: Control) -> WorldState:
        """Apply ``control`` for one step of ``step_length`` seconds and return the new state."""
        self.advance(control)
        return self.state()

    def advance(self, control: Control) -> None:
        """Move the ego by ``control`` and step SUMO, without reading the world back."""
        if not self._running:
            raise SimulationError("World.step called before start() or after close()")
        control = control.validated()
        dt = self.params.step_length
        ego = self.vehicle_model.step(self.ego, control, dt)
        s, lat = self.plan.project(ego.x, ego.y, s_hint=self.ego.route_s)
        self.ego = replace(ego, route_s=s, lateral=lat)
        self._place_ego()
        if self.params.followers_see_intrusion:
            self._brake_followers()
        self._sumo_step()
        self.step_index += 1

    def _brake_followers(self) -> None:
        """The vehicles behind the ego on every other lane of its edge that its box reaches into get the speed
        SUMO's Krauss model gives a follower of the ego, when slower than theirs; released once it is not
        (:mod:`pipelines.world.intrusion`)."""
        ls = _libsumo()
        braked: set[str] = set()
        sp = self.plan.span_at(self.ego.route_s)
        lanes = [] if sp.lane.startswith(":") else self._road_lanes(sp.edge)
        if len(lanes) > 1:
            e = self.ego
            corners = box_corners(e.x, e.y, e.yaw, e.length, e.width)
            on = ls.vehicle.getLaneID(EGO_ID)
            for ln in lanes:
                if ln.id == on:
                    continue
                reach, rear = lane_reach(corners, ln.shape, 0.5 * ln.width)
                if reach <= INTRUSION_M:
                    continue
                for vid in ls.lane.getLastStepVehicleIDs(ln.id):
                    if vid == EGO_ID:
                        continue
                    fx, fy = ls.vehicle.getPosition(vid)
                    gap = rear - float(polyline_position(ln.shape, fx, fy)[0][0])
                    if not 0.0 < gap <= FOLLOWER_LOOK_M:
                        continue
                    safe = krauss_safe_speed(gap - ls.vehicle.getMinGap(vid), e.speed, ls.vehicle.getDecel(vid),
                                             ls.vehicle.getTau(vid))
                    if safe < ls.vehicle.getSpeed(vid):
                        ls.vehicle.setSpeed(vid, safe)
                        braked.add(vid)
        for vid in self._braked - braked:
            if vid in self._live[False]:
                ls.vehicle.setSpeed(vid, -1.0)  # SUMO drives it again
        self._braked = braked

    # -- reading -----------------------------------------------------------
    def _static_of(self, vid: str, person: bool) -> tuple[int, float, float, float]:
        cached = self._actor_static.get(vid)
        if cached is None:
            ls = _libsumo()
            if person:
                tid = ls.person.getTypeID(vid)
                cached = (int(ActorKind.PEDESTRIAN), ls.person.getLength(vid), ls.person.getWidth(vid),
                          ls.vehicletype.getHeight(tid))
            else:
                tid = ls.vehicle.getTypeID(vid)
                kind = _KIND_OF_VCLASS.get(ls.vehicletype.getVehicleClass(tid), ActorKind.VEHICLE)
                cached = (int(kind), ls.vehicle.getLength(vid), ls.vehicle.getWidth(vid), ls.vehicletype.getHeight(tid))
            self._actor_static[vid] = cached
        return cached

    def read_actors(self) -> Actors:
        """Every SUMO vehicle and person within ``state_radius_m`` of the ego, and the parked cars there.

        SUMO positions are front bumpers: shifted to the box centre. Far actors cost one
        getter each (their position), so big towns read as fast as small ones. Actors on an edge
        that crosses the ego's on another level (a bridge: ``StaticMap.separated_edges``) are
        left out: the network has no heights, and SUMO's own traffic does not meet them either.
        """
        ls = _libsumo()
        ex, ey = self.ego.x, self.ego.y
        r2 = self.params.state_radius_m ** 2
        separated = self.static_map.separated_edges  # empty in most towns: no per-step lookup then
        other_level = separated.get(self.plan.span_at(self.ego.route_s).edge, ()) if separated and self.plan else ()
        rows: list[tuple] = []
        ids: list[str] = []
        lanes: list[str] = []
        for domain, person in ((ls.vehicle, False), (ls.person, True)):
            for aid in sorted(self._live[person]):  # sorted: the same order after a restore
                if aid == EGO_ID:
                    continue
                try:
                    x, y = domain.getPosition(aid)
                except ls.TraCIException:  # removed by an edit without an arrival: forget it
                    self._live[person].discard(aid)
                    continue
                if (x - ex) ** 2 + (y - ey) ** 2 > r2:
                    continue
                lane = domain.getRoadID(aid) if person else domain.getLaneID(aid)
                if other_level and (lane if person else lane.rpartition("_")[0]) in other_level:
                    continue
                kind, length, width, height = self._static_of(aid, person)
                yaw = math.radians(90.0 - domain.getAngle(aid))
                rows.append((kind, x - 0.5 * length * math.cos(yaw), y - 0.5 * length * math.sin(yaw), yaw,
                             domain.getSpeed(aid), length, width, height))
                ids.append(aid)
                lanes.append(lane)
        arr = np.array(rows, dtype=np.float64).reshape(-1, 8)
        yaw = np.pi - np.mod(np.pi - arr[:, 3], 2.0 * np.pi)
        live = Actors(ids=tuple(ids), kind=arr[:, 0].astype(np.int8), x=arr[:, 1], y=arr[:, 2], yaw=yaw,
                      speed=arr[:, 4], length=arr[:, 5], width=arr[:, 6], height=arr[:, 7], lane=tuple(lanes),
                      parked=np.zeros(len(ids), bool))
        parked = self.static_map.parked_actors()  # built once per map
        near = (parked.x - ex) ** 2 + (parked.y - ey) ** 2 <= r2
        return live.concat(parked.select(near))

    def read_tls_states(self) -> dict[str, str]:
        tl = _libsumo().trafficlight
        return {t: tl.getRedYellowGreenState(t) for t in self._tls_ids}

    def controls_ahead(self, tls_states: dict[str, str]) -> tuple[TrafficControl, ...]:
        s = self.ego.route_s
        out = []
        for c in self.plan.controls:
            if c.s < s - CONTROLS_BEHIND_M or c.s > s + CONTROLS_AHEAD_M:
                continue
            if c.kind == ControlKind.SIGNAL:
                states = tls_states.get(c.tls_id, "")
                state = states[c.link_index] if 0 <= c.link_index < len(states) else "o"
            else:
                state = "s" if c.kind == ControlKind.STOP else "m"
            out.append(TrafficControl(c.kind, c.s, c.x, c.y, c.yaw, state, c.junction, c.tls_id, c.link_index, c.lane_width))
        return tuple(out)

    def state(self) -> WorldState:
        ls = _libsumo()
        tls = self.read_tls_states()
        return WorldState(time=round(ls.simulation.getTime() - self._t0, 6), step=self.step_index, town=self.town_name,
                          ego=self.ego, actors=self.read_actors(), controls=self.controls_ahead(tls), tls_states=tls)

    # -- save / restore ----------------------------------------------------
    def save_state(self, path: Path) -> WorldSnapshot:
        path = Path(path)
        _libsumo().simulation.saveState(str(path))
        return WorldSnapshot(path, self.ego, self.step_index, _libsumo().simulation.getTime())

    def checkpoint(self, path: Path) -> WorldSnapshot:
        """Save and at once reload the state, so the factual branch too continues from a loaded state:
        only then is a later ``load_state(snap)`` replay bit-exact (saved values are rounded to 8 digits)."""
        snap = self.save_state(path)
        self.load_state(snap)
        return snap

    def load_state(self, snap: WorldSnapshot) -> WorldState:
        """Put SUMO and the ego back to ``snap`` (loadState resets the ego's modes: re-applied here)."""
        ls = _libsumo()
        if not Path(snap.sumo_state).exists():
            raise SimulationError(f"saved state {snap.sumo_state} does not exist")
        ls.simulation.loadState(str(snap.sumo_state))
        self._resync_live()
        self._braked = set()
        self.ego = snap.ego
        self.step_index = snap.step
        self._apply_ego_modes()
        self._place_ego()
        return self.state()


def sumo_version() -> str:
    """The version of the SUMO that libsumo runs."""
    return _libsumo().getVersion()[1] if hasattr(_libsumo(), "getVersion") else os.environ.get("SUMO_VERSION", "?")
