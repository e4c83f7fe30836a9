"""Parameters of the closed-loop evaluation (section ``evaluate`` of params.yaml).

The criteria defaults are the CARLA leaderboard 1.0 constants (docs/design.md, section 'Leaderboard rules'):
change them only to study sensitivity, never for a reported score.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from pipelines.base import Device, Strict, TaskRunnerParams
from pipelines.world.route_end import BLOCKED_AFTER_S, BLOCKED_SPEED, TIMEOUT_INITIAL_S, TIMEOUT_S_PER_M

AGENT_NAMES = ("expert", "constant_speed", "standstill", "learner")


class CriteriaParams(Strict):
    """The leaderboard 1.0 constants of every criterion: collisions, lanes, deviation, block, timeout, lights, stops."""

    # collisions (CollisionTest)
    collision_same_actor_s: float = Field(5.0, ge=0, description="a repeated hit of the last actor within this time counts once")
    collision_min_area_m: float = Field(3.0, ge=0, description="a hit within this distance of a registered one counts once")
    collision_forget_area_m: float = Field(5.0, ge=0, description="registered hits farther than this are forgotten")
    # outside route lanes (OutsideRouteLanesTest)
    outside_lane_allowance_m: float = Field(1.3, ge=0, description="allowed distance beyond half a lane width")
    wrong_lane_vehicle_angle_deg: float = Field(120.0, gt=0, le=180)
    wrong_lane_waypoint_angle_deg: float = Field(150.0, gt=0, le=180)
    # route deviation (InRouteTest)
    route_deviation_max_m: float = Field(30.0, gt=0, description="farther than this from the route: deviation at once")
    route_deviation_min_m: float = Field(15.0, gt=0, description="progress made farther than this counts as off route")
    route_deviation_max_pct: float = Field(30.0, gt=0, le=100, description="off-route progress share that ends the route")
    # agent blocked (ActorSpeedAboveThresholdTest) and timeout (route_scenario._estimate_route_timeout):
    # the rules and their constants are pipelines/world/route_end.py, shared with the data drives
    blocked_speed: float = Field(BLOCKED_SPEED, ge=0, description="m/s")
    blocked_s: float = Field(BLOCKED_AFTER_S, gt=0)
    timeout_s_per_m: float = Field(TIMEOUT_S_PER_M, gt=0)
    timeout_initial_s: float = Field(TIMEOUT_INITIAL_S, ge=0)
    # route completion (RouteCompletionTest)
    completion_pct: float = Field(99.0, gt=0, le=100)
    completion_goal_m: float = Field(10.0, gt=0)
    # red light (RunningRedLightTest)
    red_light_distance_m: float = Field(15.0, gt=0, description="only stop lines this close to the ego are checked")
    # stop sign (RunningStopTest)
    stop_speed: float = Field(0.1, ge=0, description="m/s under which the ego has stopped")
    stop_zone_m: float = Field(5.0, gt=0, description="length of the stop zone (CARLA's trigger volume) before the line")
    stop_lookahead_m: float = Field(20.0, ge=0, description="the stop is tracked once the zone is this close ahead (CARLA: 20 waypoints of 1 m)")
    # CARLA runs its criteria at 20 Hz and tracks route progress in windows of waypoints
    # (2, 3 and 5 of 1 m); at our step length the windows are scaled to the same m/s capacity
    reference_step_s: float = Field(0.05, gt=0)


def control_period_steps(control_hz: float, step_length: float) -> int:
    """World steps per agent control step; an error when ``control_hz`` does not divide the step rate."""
    k = 1.0 / (control_hz * step_length)
    if k < 1.0 - 1e-9 or abs(k - round(k)) > 1e-6:
        raise ValueError(f"a rate of {control_hz:g} Hz does not divide the world's step rate {1.0 / step_length:g} Hz")
    return int(round(k))


class EvaluateParams(Strict):
    """Section ``evaluate``: which town, routes and agents are scored in closed loop, and how."""

    town: str | None = Field(None, description="town to evaluate; None = towns.test (the held-out town)")
    net_path: Path | None = Field(None, description="a SUMO network of your own (with routes_path)")
    routes_path: Path | None = Field(None, description="routes.json (cfd-routes/1) or a SUMO route / trip file (.rou.xml) for "
                                     "net_path or scenario_path; with net_path the town's layout and traffic are built for "
                                     "the network with the towns params")
    scenario_path: Path | None = Field(None, description=(
        "a SUMO scenario of your own (.sumocfg): its net, demand, additional files and begin time, run at "
        "world.step_length; the ego drives routes_path, or route sets generated on its network when None"))
    scenario_traffic: Literal["scenario", "generated"] = Field("scenario", description=(
        "with scenario_path: the scenario's own demand, or the towns' generated demand on its network instead"))
    name: str | None = Field(None, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$", description=(
        "what the results and MLflow runs are named (data/eval/<name>/...); None = the town, the network's file name, or "
        "the scenario's (its folder's when the .sumocfg's name is generic: run, osm, simulation...)"))
    route_kinds: list[Literal["long", "short", "tiny"]] = ["long", "short", "tiny"]
    learner_route_kinds: list[Literal["long", "short", "tiny"]] | None = Field(["long", "short"], description=(
        "route sets the learner policies drive (the experiment's evaluations: the paper's long routes and the short "
        "ones, each its own rows and tests; tiny routes stay the expert's check); None = route_kinds"))
    max_routes_per_kind: int | None = Field(None, ge=1)
    agents: list[Literal["expert", "constant_speed", "standstill", "learner"]] = ["expert", "constant_speed", "standstill"]
    checkpoint: Path | None = Field(None, description="the learner's checkpoint (needed when agents has 'learner')")
    device: Device = Field("cpu", description=(
        "where the learner's model runs in closed loop: cpu (default: batch-1 inference, one route per process) | auto "
        "| cuda | cuda:N, as learner.train.device"))
    control_hz: float = Field(10.0, gt=0, description="agent calls per simulated second; must divide the world step rate")
    learner_control_hz: float | None = Field(None, gt=0, description=(
        "the learner's calls per simulated second (its sensors render and its model runs only then; the control holds "
        "in between, as InterFuser's skip_frames); null = control_hz. Must divide the world step rate"))
    learner_perceive_every: int = Field(1, ge=1, description=(
        "the learner's sensors render and its model runs on every Nth of its control steps (1: every one); between, "
        "its controller still decides every control step on the last prediction moved into the ego's current frame "
        "by its own odometry (GNSS and compass), with the speed measured now: perception slower than control, as a "
        "car's stack runs"))
    constant_speed_mps: float = Field(8.0, gt=0, description="speed of the constant-speed reference agent")
    seed: int = 5
    replay: bool = True
    learner_replay: bool = Field(False, description=(
        "GIF replays of the learner policies' routes too (a replay took ~40 % of a learner route's evaluation, and "
        "the experiment evaluates ~10 policies); their traces are always kept, so scripts/replay_route.py draws any later"))
    replay_fps: float = Field(5.0, gt=0, description="frames per simulated second in the replay GIFs")
    replay_max_frames: int = Field(400, ge=10)
    trace_every_steps: int = Field(1, ge=1, description="trace one step in N (1 = every step)")
    task_runner: TaskRunnerParams = TaskRunnerParams()
    criteria: CriteriaParams = CriteriaParams()

    @model_validator(mode="after")
    def _custom_town(self):
        if self.net_path is not None and Path(self.net_path).suffix == ".sumocfg":
            raise ValueError(f"net_path {self.net_path} is a SUMO configuration (.sumocfg), not a network: give it as "
                             "scenario_path (--scenario) to drive in it with its own traffic")
        if self.scenario_path is not None:
            if self.net_path is not None:
                raise ValueError("scenario_path and net_path exclude each other: a scenario names its own network")
            if Path(self.scenario_path).suffix != ".sumocfg":
                raise ValueError(f"scenario_path {self.scenario_path} is not a .sumocfg")
        elif (self.net_path is None) != (self.routes_path is None):
            raise ValueError("net_path and routes_path go together: give both for a network of your own, or neither "
                             "(or scenario_path for a .sumocfg, with or without routes_path)")
        if "learner" in self.agents and self.checkpoint is None:
            raise ValueError("agent 'learner' needs a checkpoint (evaluate.checkpoint or --checkpoint)")
        return self

    def control_hz_of(self, track: str) -> float:
        """Agent calls per simulated second for an agent of ``track`` (``sensors``: the learner)."""
        return self.learner_control_hz if track == "sensors" and self.learner_control_hz else self.control_hz

    def perception_period_steps(self, step_length: float) -> int:
        """World steps between the learner's perceptions (sensors and model): ``learner_perceive_every`` control periods."""
        return control_period_steps(self.control_hz_of("sensors"), step_length) * self.learner_perceive_every
