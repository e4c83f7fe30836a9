"""The factory: params -> the sensor suite, and one frame -> one dataset row."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pipelines.sensors.base import Sensor, SensorError, TensorSpec, frame_label, require_map
from pipelines.sensors.camera import Camera
from pipelines.sensors.ego_sensors import Gnss, Imu, Speedometer
from pipelines.sensors.lidar import Lidar
from pipelines.sensors.params import SensorsParams
from pipelines.sensors.targets import LearnerTargets
from pipelines.world.route import RoutePlan
from pipelines.world.state import WorldState
from pipelines.world.static_map import StaticMap


def build_sensors(params: SensorsParams) -> list[Sensor]:
    """Every sensor the params ask for, in a fixed order (cameras, LiDAR, GNSS, IMU, speedometer)."""
    sensors: list[Sensor] = [Camera(c, params.camera_backend) for c in params.all_cameras()]
    sensors += [Lidar(params.lidar), Gnss(params.gnss), Imu(params.imu), Speedometer()]
    return sensors


ORIGINS = ("original", "cf", "random")  # random: the random-edit control of a CF (pipelines.counterfactual.control)


@dataclass(frozen=True)
class FrameMeta:
    """Where a row comes from. ``origin`` is one of ORIGINS; an edited (cf or random) row links to its anchor frame."""

    source: str  # step1 | step2 | cf | random
    route_id: str
    frame: int
    origin: str = "original"
    anchor_frame: int = -1  # the frame a CF was made from (-1 for original frames)
    cf_id: str = ""
    anchor_source: str = "step2"  # the log of the anchor frame (a CF row's anchor_sample_id is <anchor_source>/<route>/<anchor>)
    expert_brake: float = 0.0
    expert_target_speed: float = 0.0
    action_class: int = -1
    pose_shift_m: float = 0.0  # a recovery view's shift off the logged pose (pipelines.sensors.pose_shift)
    pose_shift_deg: float = 0.0


class SensorSuite:
    """The sensors of a params set (or only those producing the arrays named in ``only``) and the learner's targets."""

    def __init__(self, params: SensorsParams, only: tuple[str, ...] | None = None):
        self.params = params
        self.sensors = build_sensors(params)
        if only is not None:  # the closed loop renders just what the learner reads
            self.sensors = [s for s in self.sensors if set(s.spec()) & set(only)]
            missing = set(only) - {k for s in self.sensors for k in s.spec()}
            if missing:
                raise SensorError(f"no sensor of these params renders {sorted(missing)}")
        self.targets = LearnerTargets(params.targets)
        self.timings: dict[str, list[float]] = {}

    def spec(self) -> dict[str, TensorSpec]:
        out: dict[str, TensorSpec] = {}
        for s in self.sensors:
            out.update(s.spec())
        out.update(self.targets.spec())
        return out

    def render(self, state: WorldState, static_map: StaticMap, timed: bool = False) -> dict[str, np.ndarray]:
        require_map(state, static_map)
        out: dict[str, np.ndarray] = {}
        for s in self.sensors:
            t0 = time.perf_counter()
            arrays = s.render(state, static_map)
            if timed:
                self.timings.setdefault(s.name, []).append(time.perf_counter() - t0)
            for k, v in arrays.items():
                s.spec()[k].check(k, v)
            out.update(arrays)
        return out

    def row(self, state: WorldState, static_map: StaticMap, plan: RoutePlan, expert_waypoints, meta: FrameMeta,
            waypoint_frame: str = "world", timed: bool = False) -> dict:
        """One dataset row: sensors + targets + where it came from (see :mod:`pipelines.sensors.dataset`)."""
        if meta.origin not in ORIGINS:
            raise SensorError(f"frame {frame_label(state)}: origin must be one of {ORIGINS}, not {meta.origin!r}")
        edited = meta.origin != "original"
        if edited and meta.anchor_frame < 0:
            raise SensorError(f"frame {frame_label(state)}: a {meta.origin} row needs its anchor frame")
        row = self.render(state, static_map, timed=timed)
        t0 = time.perf_counter()
        row.update(self.targets.compute(state, static_map, plan, expert_waypoints, waypoint_frame))
        if timed:
            self.timings.setdefault("targets", []).append(time.perf_counter() - t0)
        row.update(sample_id=f"{meta.source}/{meta.route_id}/{meta.frame}" + (f"/{meta.origin}/{meta.cf_id}" if edited else ""),
                   source=meta.source, route_id=meta.route_id, town=state.town, frame=int(meta.frame), step=int(state.step),
                   time=float(state.time), origin=meta.origin, anchor_frame=int(meta.anchor_frame), cf_id=meta.cf_id,
                   anchor_sample_id=(f"{meta.anchor_source}/{meta.route_id}/{meta.anchor_frame}" if edited else ""),
                   expert_brake=float(meta.expert_brake), expert_target_speed=float(meta.expert_target_speed),
                   action_class=int(meta.action_class), pose_shift_m=float(meta.pose_shift_m),
                   pose_shift_deg=float(meta.pose_shift_deg))
        return row
