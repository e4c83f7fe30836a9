"""The learner behind the leaderboard's agent interface: sensors -> model -> InterFuser's safety controller.

A SENSORS-track agent: it reads only a :class:`~pipelines.leaderboard.agents.SensorObservation`
(its rendered sensors, the speedometer, the target point and command), never the world state.
The observation goes through :func:`pipelines.learner.spec.model_inputs`, the transform training
uses, so the model sees its training distribution. The model runs on the agent's device
(``evaluate.device``, the CPU by default); the controller reads its outputs on the CPU. When the runner brings no
new frame (``evaluate.learner_perceive_every`` above 1), the controller decides on the last
perception: its waypoints taken that much later along their path (:func:`advance_waypoints`) and its objects moved
on at their own predicted speed, both moved from the pose they were predicted at into the current ego frame by the
GNSS and compass, its light and stop-sign reads as they were, the speed as measured now.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import torch

from pipelines.leaderboard.agents import Agent, RouteInfo, SensorObservation
from pipelines.learner.checkpoint import Checkpoint, load_checkpoint
from pipelines.learner.controller import SafetyController, ego_path
from pipelines.learner.device import resolve_device, to_device
from pipelines.learner.model import traced_for_inference
from pipelines.learner.params import ControllerParams
from pipelines.learner.spec import SpecError, model_inputs
from pipelines.sensors.params import SensorsParams
from pipelines.world.geometry import reframe
from pipelines.world.state import Control


def advance_waypoints(waypoints: np.ndarray, waypoint_dt: float, age_s: float) -> np.ndarray:
    """Waypoints predicted ``age_s`` ago (waypoint k at ``(k + 1) * waypoint_dt`` from the ego then, at the origin)
    as the points of that path at those times from now: linear along it, the last one held beyond its end. So a
    held prediction keeps its look-ahead (the aim between the first two) and its speeds (their spacing)."""
    path = ego_path(waypoints, waypoint_dt * np.arange(1, len(waypoints) + 1) + age_s, waypoint_dt, 0.0)
    return np.stack([path.x, path.y], 1)


class LearnerAgent(Agent):
    """A trained learner checkpoint driving through :class:`SafetyController`."""

    name = "learner"
    track = "sensors"
    holds_predictions = True  # between perceptions it decides on the last one, moved by its odometry

    def __init__(self, checkpoint: Checkpoint, controller_params: ControllerParams | None = None, device: str = "cpu"):
        """``device``: where the model runs (a params device name: auto, cpu, cuda, cuda:N)."""
        self.checkpoint = checkpoint
        self.device = resolve_device(device)
        self.model = checkpoint.model.to(self.device).eval()
        self.spec = checkpoint.spec
        self.controller_params = controller_params or ControllerParams()
        # the map grid the checkpoint's training targets were made on
        self.grid = SensorsParams.model_validate(checkpoint.sensors).targets
        if self.grid.grid_cells != self.spec.grid_cells:
            raise SpecError(f"checkpoint {checkpoint.path}: its sensors' density map is {self.grid.grid_cells} cells "
                            f"wide, its model's {self.spec.grid_cells}")
        self.controller: SafetyController | None = None
        self._forward = None  # the model traced on the first observation (same outputs, less Python per step)
        self.last_debug: dict = {}
        self._last_time: float | None = None
        self._held: tuple | None = None  # the last perception: predictions, the pose and time they were made at, objects
        self.timings = {"model": 0.0, "controller": 0.0}  # wall seconds over the route, for the closed-loop bench

    @classmethod
    def from_checkpoint(cls, path: Path, controller_params: ControllerParams | None = None,
                        device: str = "cpu") -> LearnerAgent:
        """The agent of the checkpoint at ``path``, its model on ``device``."""
        return cls(load_checkpoint(path), controller_params, device)

    def required_sensors(self) -> tuple[str, ...]:
        """The rendered arrays ``obs.sensors`` must hold."""
        return self.spec.sensor_keys()

    def setup(self, route: RouteInfo) -> None:
        """Start a route: a fresh controller at the route's control period."""
        super().setup(route)
        self.controller = SafetyController(self.controller_params, 1.0 / route.control_hz, self.grid)
        self.last_debug = {}
        self._last_time = None
        self._held = None
        self.timings = {"model": 0.0, "controller": 0.0}

    def predict(self, obs: SensorObservation) -> dict[str, np.ndarray]:
        """The model's outputs for one observation, as numpy arrays of that one sample."""
        missing = [k for k in self.required_sensors() if k not in obs.sensors]
        if missing:
            raise SpecError(f"sensor observation lacks {missing} (the learner reads {list(self.required_sensors())}; "
                            f"got {sorted(obs.sensors)})")
        batch = {k: np.asarray(obs.sensors[k])[None] for k in self.required_sensors()}
        batch.update(speed=np.array([obs.speed], np.float32), command=np.array([int(obs.command)]),
                     target_point=np.asarray(obs.target_point, np.float32)[None])
        with torch.inference_mode():
            inputs = to_device(model_inputs(batch, self.spec), self.device)
            if self._forward is None:
                self._forward = traced_for_inference(self.model, inputs)
            outputs = self._forward(inputs)
        return {k: v[0].cpu().numpy() for k, v in outputs.items()}

    def run_step(self, obs: SensorObservation) -> Control:
        """One control decision from a sensor observation (anything else is refused)."""
        if not isinstance(obs, SensorObservation):
            raise TypeError(f"the learner is a sensors-track agent: it takes a SensorObservation, not {type(obs).__name__}")
        if self.controller is None:
            raise RuntimeError("LearnerAgent.run_step before setup(route)")
        pose = (float(obs.gnss[0]), float(obs.gnss[1]), float(obs.compass))
        t0 = time.perf_counter()
        fresh = obs.fresh or self._held is None
        if fresh:
            pred, objects = self.predict(obs), None
        else:  # no new frame: the last perception, moved into the current ego frame by the odometry
            held_pred, held_pose, held_objects, held_time = self._held
            age = obs.time - held_time
            ahead = advance_waypoints(held_pred["waypoints"], self.controller_params.waypoint_dt, age)
            wx, wy = reframe(ahead[:, 0], ahead[:, 1], held_pose, pose)
            pred = {**held_pred, "waypoints": np.stack([wx, wy], 1)}
            objects = held_objects.reframed(held_pose, pose, age)
        t1 = time.perf_counter()
        dt = None if self._last_time is None else obs.time - self._last_time
        self._last_time = obs.time
        control, debug = self.controller.step(pred, float(obs.speed), dt, pose=pose, objects=objects)
        if fresh:
            self._held = (pred, pose, self.controller.last_objects, obs.time)
        self.timings["model"] += t1 - t0
        self.timings["controller"] += time.perf_counter() - t1
        self.last_debug = {**debug, "waypoints": pred["waypoints"].copy(), "fresh": fresh}
        return control

    def debug_record(self) -> dict | None:
        """The last decision: the controller's rule and speeds (``last_debug``), the waypoints and the objects it read
        from the density map (ego frame): what a collision's explanation compares with the truth."""
        if not self.last_debug:
            return None
        return {**self.last_debug, "objects": getattr(self.controller, "last_objects", None)}
