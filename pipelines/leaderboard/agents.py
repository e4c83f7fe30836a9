"""The agent interface of the closed-loop evaluation, what each agent may see, and the reference agents.

An agent is set up once per route with a :class:`RouteInfo` and then called at the
control rate with an observation; it returns a :class:`~pipelines.world.state.Control`.
``Agent.track`` says which observation it gets:

* ``privileged`` (the expert, the reference agents): :class:`PrivilegedObservation`, the
  whole WorldState, the RoutePlan and the StaticMap;
* ``sensors`` (the learner): :class:`SensorObservation`, only what a leaderboard
  SENSORS-track agent gets: its rendered sensors (filled by the sensor suite the runner
  is given), GNSS, IMU, speedometer, and the route as sparse target points with
  high-level commands (CARLA's RoadOption values).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from pipelines.sensors.params import TargetsParams
from pipelines.sensors.targets import RouteKeypoints, next_keypoint, route_target
from pipelines.world.kinematics import VehicleModel
from pipelines.world.route import RoutePlan
from pipelines.world.state import Control, WorldState
from pipelines.world.static_map import StaticMap


class RoadOption(IntEnum):
    """CARLA's high-level commands (agents.navigation.local_planner.RoadOption)."""

    VOID = -1
    LEFT = 1
    RIGHT = 2
    STRAIGHT = 3
    LANEFOLLOW = 4
    CHANGELANELEFT = 5
    CHANGELANERIGHT = 6


@dataclass(frozen=True)
class RouteInfo:
    """What every agent gets at setup. ``plan`` is given to privileged agents only."""

    route_id: str
    town: str
    kind: str
    length_m: float
    target_points: np.ndarray  # (K, 2) world coordinates, sparse (junctions + every ~50 m), last = goal
    commands: tuple[RoadOption, ...]  # command to follow while heading to each target point
    # (both from pipelines.sensors.targets.route_keypoints, as in the learner's training data)
    step_length: float
    control_hz: float
    plan: RoutePlan | None = None


@dataclass(frozen=True)
class PrivilegedObservation:
    """What a privileged agent (the expert) sees each control step: the world state, its route plan, the map."""

    state: WorldState
    plan: RoutePlan
    static_map: StaticMap


@dataclass
class SensorObservation:
    """A SENSORS-track observation. ``sensors`` maps sensor names to arrays (camera images, LiDAR points...)."""

    time: float
    step: int
    gnss: np.ndarray  # (2,) world x, y (no noise)
    compass: float  # yaw, rad
    speed: float  # m/s
    imu_accel: float  # longitudinal, m/s^2
    imu_yaw_rate: float  # rad/s
    target_point: np.ndarray  # (2,) next route target in the ego frame (x forward, y left)
    command: RoadOption
    next_target_point: np.ndarray  # (2,) the one after, ego frame
    sensors: dict[str, np.ndarray] = field(default_factory=dict)
    # False: no sensor frame this step (``sensors`` empty), for an agent whose perception runs slower than its control
    # (``Agent.holds_predictions``, ``evaluate.learner_perceive_every``)
    fresh: bool = True


class Agent(ABC):
    """A driving policy under evaluation."""

    name: str = "agent"
    track: str = "privileged"  # or "sensors"
    # a sensors agent that can decide on its last perception: the runner then renders only every perception period
    holds_predictions: bool = False

    def setup(self, route: RouteInfo) -> None:
        self.route = route

    @abstractmethod
    def run_step(self, observation) -> Control:
        """One control decision."""

    def destroy(self) -> None:
        """Free what the agent holds (called after every route, even a failed one)."""

    def debug_record(self) -> dict | None:
        """Optional: what the last ``run_step`` decided and why (plain values, arrays, small objects), or None.

        The runner keeps the records of the last seconds (:data:`pipelines.leaderboard.explain.DEBUG_WINDOW_S`)
        with the state each was decided on, and reads them only at a collision or when the route ends early
        (:mod:`pipelines.leaderboard.explain`). An agent that keeps the default is never asked.
        """
        return None


# --------------------------------------------------------------------------- route for sensor agents
def sensor_observation(state: WorldState, keypoints: RouteKeypoints, targets: TargetsParams,
                       sensors: dict | None = None, fresh: bool = True) -> SensorObservation:
    """The measurements a SENSORS-track agent may read, from the privileged state (sensors rendered elsewhere).

    The target point and command come from :func:`pipelines.sensors.targets.route_target`, the very function
    that gives the learner its training targets, so train and test see one distribution.
    """
    ego = state.ego
    tp, cmd = route_target(state, keypoints, targets)
    k = next_keypoint(state, keypoints, targets)
    j = min(k + 1, len(keypoints.s) - 1)
    nx, ny = ego.to_ego(keypoints.xy[j, 0], keypoints.xy[j, 1])
    return SensorObservation(
        time=state.time, step=state.step, gnss=np.array([ego.x, ego.y]), compass=ego.yaw, speed=ego.speed,
        imu_accel=ego.accel, imu_yaw_rate=ego.yaw_rate, target_point=tp.astype(np.float64),
        command=RoadOption(cmd), next_target_point=np.array([float(nx), float(ny)]), sensors=dict(sensors or {}),
        fresh=fresh,
    )


# --------------------------------------------------------------------------- reference agents
def pure_pursuit_steer(state: WorldState, plan: RoutePlan, model: VehicleModel, s_hint: float) -> tuple[float, float]:
    """Steer command towards the route point a speed-dependent distance ahead; returns (steer, route s)."""
    ego = state.ego
    s, _ = plan.project(ego.x, ego.y, s_hint=s_hint)
    look = max(4.0, 3.0 + 0.8 * ego.speed)
    tx, ty, _ = plan.point_at(s + look)
    ex, ey = ego.to_ego(tx, ty)
    return model.pursuit_steer(float(ex), float(ey)), s


class ConstantSpeedAgent(Agent):
    """Follows the route at a constant speed, blind to traffic, signals and stop signs."""

    name = "constant_speed"

    def __init__(self, speed: float = 8.0, model: VehicleModel | None = None, gain: float = 0.5):
        self.speed, self.model, self.gain = float(speed), model or VehicleModel(), gain
        self._s = None

    def setup(self, route: RouteInfo) -> None:
        super().setup(route)
        self._s = None

    def run_step(self, obs: PrivilegedObservation) -> Control:
        steer, self._s = pure_pursuit_steer(obs.state, obs.plan, self.model, self._s)
        err = self.speed - obs.state.ego.speed
        if err >= 0:
            return Control(steer=steer, throttle=float(min(1.0, self.gain * err + 0.05)), brake=0.0)
        return Control(steer=steer, throttle=0.0, brake=float(min(1.0, -0.3 * err)))


class StandStillAgent(Agent):
    """Never moves: full brake every step."""

    name = "standstill"

    def run_step(self, obs) -> Control:
        return Control(steer=0.0, throttle=0.0, brake=1.0)


class ExpertAgent(Agent):
    """The privileged rule-based expert (pipelines.expert) behind the agent interface."""

    name = "expert"

    def __init__(self, expert_params=None, expert=None):
        if expert is None:
            from pipelines.expert import Expert

            expert = Expert(expert_params)
        self.expert = expert
        self.memory = None
        self.action = None

    def setup(self, route: RouteInfo) -> None:
        super().setup(route)
        from pipelines.expert import ExpertMemory

        self.memory = ExpertMemory()
        self.action = None

    def run_step(self, obs: PrivilegedObservation) -> Control:
        self.action, self.memory = self.expert.act(obs.state, obs.plan, self.memory)
        return self.action.control

    def debug_record(self) -> dict | None:
        """The last action's binding hazard (its kind, actor and distance) and target speed."""
        a = self.action
        if a is None:
            return None
        return {"hazard": a.hazard.name.lower(), "hazard_actor": a.hazard_actor, "hazard_distance": a.hazard_distance,
                "target_speed": a.target_speed, "action_class": a.action_class.name.lower()}


def make_agent(name: str, eval_params, expert_params=None) -> Agent:
    """The agents the evaluate stage knows by name (the learner registers itself later)."""
    if name == "expert":
        return ExpertAgent(expert_params)
    if name == "constant_speed":
        return ConstantSpeedAgent(speed=eval_params.constant_speed_mps)
    if name == "standstill":
        return StandStillAgent()
    raise ValueError(f"unknown agent {name!r} (known: expert, constant_speed, standstill)")
