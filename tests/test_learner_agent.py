"""The learner's safety controller on hand-made predictions, and the learner agent on a tiny real model."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from pipelines.leaderboard.agents import PrivilegedObservation, RouteInfo, RoadOption, SensorObservation, sensor_observation
from pipelines.learner.agent import LearnerAgent
from pipelines.learner.checkpoint import Checkpoint
from pipelines.learner.controller import (
    REASONS, MapObjects, SafetyController, conflict_distance, controller_objects, decode_interfuser,
)
from pipelines.learner.model import LearnerModel
from pipelines.learner.params import ControllerParams, ModelSize
from pipelines.learner.spec import InputSpec, SpecError
from pipelines.sensors.params import SensorsParams, TargetsParams
from pipelines.sensors.targets import density_map, grid_centres, interfuser_encoding, route_keypoints
from pipelines.world.route import LaneSpan, Route, RoutePlan
from pipelines.world.state import Actors, Control, ControlKind, EgoState, TrafficControl, WorldState
from pipelines.world.static_map import LaneGeom, StaticMap

torch.set_num_threads(1)

P = ControllerParams()
GRID = TargetsParams()
DT = 0.25  # control period of these tests (binary-exact, so timer counts are exact)
NO_LIGHT = np.array([5.0, 0.0, 0.0, 0.0])
RED_LIGHT = np.array([0.0, 5.0, 0.0, 0.0])
NO_LOGIT, YES_LOGIT = -8.0, 8.0


# --------------------------------------------------------------------------- hand-made predictions
def straight(speed: float) -> np.ndarray:
    """Waypoints straight ahead at ``speed`` m/s."""
    return np.stack([speed * P.waypoint_dt * np.arange(1, 11), np.zeros(10)], 1)


def car(x, y, yaw=0.0, speed=0.0, length=4.6, width=1.9) -> dict:
    return {"id": f"car{x}_{y}", "kind": 0, "x": x, "y": y, "yaw": yaw, "speed": speed, "length": length,
            "width": width, "height": 1.5}


def ego_state(actors=(), speed=0.0) -> WorldState:
    """The ego at the origin heading +x (so world = ego frame) among ``actors``."""
    return WorldState(time=0.0, step=0, town="T", ego=EgoState(x=0.0, y=0.0, yaw=0.0, speed=speed),
                      actors=Actors.from_records(list(actors)))


def model_map(*actors) -> np.ndarray:
    """The density map a perfect model would output for ``actors``: the true map, encoded, prob as a logit."""
    physical = density_map(ego_state(actors), None, GRID).astype(np.float64)
    raw = interfuser_encoding(physical)
    prob = np.clip(physical[..., 0], 1e-6, 1 - 1e-6)
    raw[..., 0] = np.where(physical[..., 0] > 0, np.log(prob / (1 - prob)), NO_LOGIT)
    return raw


def prediction(waypoints, dmap=None, light=NO_LIGHT, stop_sign=NO_LOGIT) -> dict:
    return {"waypoints": np.asarray(waypoints, np.float64), "density_map": model_map() if dmap is None else dmap,
            "light": light, "stop_sign": np.float64(stop_sign), "junction": np.float64(NO_LOGIT)}


def decide(pred: dict, speed: float) -> tuple[Control, dict]:
    """One step of a fresh controller."""
    return SafetyController(P, DT).step(pred, speed, DT)


def objects(*rows) -> MapObjects:
    """Objects from (x, y, yaw, speed) rows, car-sized."""
    a = np.array(rows, np.float64).reshape(-1, 4)
    n = len(a)
    return MapObjects(x=a[:, 0], y=a[:, 1], yaw=a[:, 2], length=np.full(n, 4.6), width=np.full(n, 1.9),
                      speed=a[:, 3], prob=np.ones(n))


# --------------------------------------------------------------------------- density map decoding
def test_decode_interfuser_inverts_interfuser_encoding_on_random_occupied_cells():
    rng = np.random.default_rng(0)
    physical = np.zeros((20, 20, 7))
    occupied = rng.random((20, 20)) < 0.3
    n = int(occupied.sum())
    physical[occupied] = np.stack([
        rng.uniform(0.05, 1.0, n), rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), np.pi - rng.uniform(0, 2 * np.pi, n),
        rng.uniform(0.5, 12, n), rng.uniform(0.5, 3, n), rng.uniform(0, 15, n)], 1)
    np.testing.assert_allclose(decode_interfuser(interfuser_encoding(physical)), physical, atol=1e-9)


def test_the_map_of_two_cars_decodes_to_two_objects_at_their_places():
    dmap = model_map(car(8.0, 0.3, yaw=0.1, speed=3.0), car(4.0, -4.0, yaw=-1.2, speed=0.0, length=4.0, width=1.8))
    found = controller_objects(dmap, P, GRID)
    assert len(found) == 2
    order = np.argsort(-found.x)
    np.testing.assert_allclose(np.stack([found.x, found.y], 1)[order], [[8.0, 0.3], [4.0, -4.0]], atol=1e-4)
    np.testing.assert_allclose(found.yaw[order], [0.1, -1.2], atol=1e-4)
    np.testing.assert_allclose(found.length[order], [4.6, 4.0], atol=1e-4)
    np.testing.assert_allclose(found.speed[order], [3.0, 0.0], atol=1e-4)


# --------------------------------------------------------------------------- longitudinal
def test_a_car_ahead_in_the_lane_makes_it_brake():
    control, why = decide(prediction(straight(8.0), model_map(car(6.0, 0.0))), speed=8.0)
    assert control.brake == 1.0 and control.throttle == 0.0
    assert why["reason"] == "object" and why["desired_speed"] < P.brake_speed and why["n_objects"] == 1


def test_an_empty_map_lets_it_drive_on():
    control, why = decide(prediction(straight(8.0)), speed=2.0)
    assert control.throttle > 0.0 and control.brake == 0.0
    assert why["reason"] == "cruise" and why["desired_speed"] == pytest.approx(P.max_speed)
    assert why["conflict_distance"] is None and why["n_objects"] == 0


def test_slow_waypoints_set_the_speed():
    _, why = decide(prediction(straight(3.0)), speed=3.0)
    assert why["reason"] == "waypoints" and why["desired_speed"] == pytest.approx(3.0)


def test_an_object_crossing_the_path_later_is_a_conflict_one_moving_away_is_not():
    path = straight(8.0)  # the ego is at x = 12 at t = 1.5 s
    assert conflict_distance(objects((12.0, 8.0, 0.0, 0.0)), path, P) is None  # standing 8 m left: clear
    crossing = conflict_distance(objects((12.0, 8.0, -np.pi / 2, 4.0)), path, P)  # reaches y = 2 at t = 1.5 s
    assert crossing is not None and 0.0 < crossing < 12.0
    assert conflict_distance(objects((12.0, 3.5, np.pi / 2, 0.0)), path, P) is not None  # standing across, 3.5 m left
    assert conflict_distance(objects((12.0, 3.5, np.pi / 2, 4.0)), path, P) is None  # walking away to the left
    control, why = decide(prediction(path, model_map(car(12.0, 8.0, yaw=-np.pi / 2, speed=4.0))), speed=8.0)
    assert why["reason"] == "object" and control.brake == 1.0


def test_a_parked_car_inside_the_margin_but_clear_of_the_box_is_passed_slowly_one_it_would_touch_stops_it():
    # side 0.22 m clear of the ego's box (Town05_short_007): inside the 0.3 m margin, not a touch
    clear = car(4.0, -(P.ego_half_width + 0.22 + 0.925), width=1.85)
    control, why = decide(prediction(straight(8.0), model_map(clear)), speed=0.0)
    assert why["reason"] == "object" and why["desired_speed"] == pytest.approx(P.squeeze_speed)
    assert control.throttle > 0.0 and control.brake == 0.0
    old_rule = ControllerParams(squeeze_speed=0.0)
    _, why = SafetyController(old_rule, DT).step(prediction(straight(8.0), model_map(clear)), 0.0, DT)
    assert why["desired_speed"] < old_rule.brake_speed  # it used to wait for the parked car to leave
    touching = car(4.0, -(P.ego_half_width + 0.8), width=1.85)  # its side 0.125 m into the ego's box
    control, why = decide(prediction(straight(8.0), model_map(touching)), speed=0.0)
    assert why["reason"] == "object" and control.brake == 1.0
    # squeeze_standing_cars_only: only a standing car is squeezed past; a walker or a moving car as clear of the box
    # keeps the full margin (off by default: every object in the band is passed slowly)
    walker = car(4.0, -(P.ego_half_width + 0.22 + 0.35), length=0.7, width=0.7)
    moving = {**clear, "speed": 1.5}
    only_cars = ControllerParams(squeeze_standing_cars_only=True)
    for other in (walker, moving):
        pred = prediction(straight(8.0), model_map(other))
        control, why = SafetyController(only_cars, DT).step(pred, 0.0, DT)
        assert why["reason"] == "object" and why["desired_speed"] < P.brake_speed and control.brake == 1.0, other
        assert decide(pred, speed=0.0)[1]["desired_speed"] == pytest.approx(P.squeeze_speed)
    _, why = SafetyController(only_cars, DT).step(prediction(straight(8.0), model_map(clear)), 0.0, DT)
    assert why["desired_speed"] == pytest.approx(P.squeeze_speed)  # the parked car still is


def test_waypoints_behind_the_ego_ask_for_no_motion_and_no_steer():
    # stopped short in a left turn, its target point beside it, the learner drew its path backwards
    backwards = np.stack([-1.2 * np.arange(1, 11), 0.3 * np.arange(1, 11)], 1)
    control, why = decide(prediction(backwards), speed=0.0)
    assert why["waypoint_speed"] == 0.0 and why["reason"] == "waypoints" and why["aim_angle"] == 0.0
    assert control.brake == 1.0 and control.throttle == 0.0 and control.steer == 0.0


def test_objects_behind_are_ignored():
    faster_behind = car(-1.5, 0.0, speed=12.0)  # rolled forward it would run into the ego's path
    control, why = decide(prediction(straight(8.0), model_map(faster_behind)), speed=2.0)
    assert why["n_objects"] == 1 and why["conflict_distance"] is None
    assert control.throttle > 0.0 and control.brake == 0.0


def test_a_red_light_stops_it_and_a_green_one_does_not():
    control, why = decide(prediction(straight(8.0), light=RED_LIGHT), speed=5.0)
    assert why["reason"] == "red_light" and why["desired_speed"] == 0.0 and control.brake == 1.0
    green = np.array([0.0, 0.0, 0.0, 5.0])
    control, why = decide(prediction(straight(8.0), light=green), speed=5.0)
    assert why["reason"] == "cruise" and control.brake == 0.0


def test_a_stop_sign_stops_it_for_the_hold_time_then_is_ignored_for_the_release_distance():
    controller = SafetyController(P, DT)
    at_stop_sign = prediction(straight(8.0), stop_sign=YES_LOGIT)
    control, why = controller.step(at_stop_sign, 5.0, DT)
    assert why["reason"] == "stop_sign" and control.brake == 1.0
    hold_steps = round(P.stop_sign_hold_s / DT)
    for _ in range(hold_steps - 1):  # standing still, not yet long enough
        control, why = controller.step(at_stop_sign, 0.0, DT)
        assert why["reason"] == "stop_sign" and control.brake == 1.0
    control, why = controller.step(at_stop_sign, 0.0, DT)  # the hold time is reached: go
    assert why["reason"] == "cruise" and control.throttle > 0.0 and control.brake == 0.0
    for _ in range(round(60.0 / DT)):  # standing on after the stop, the same sign is not served again
        _, why = controller.step(at_stop_sign, 0.0, DT)
        assert why["reason"] != "stop_sign"
    release_steps = round(P.stop_sign_release_m / (3.0 * DT))
    for _ in range(release_steps - 1):  # the same stop sign, still predicted, is ignored while driving off
        control, why = controller.step(at_stop_sign, 3.0, DT)
        assert why["reason"] == "cruise" and control.brake == 0.0
    _, why = controller.step(at_stop_sign, 3.0, DT)  # the release distance is driven: a stop sign counts again
    assert why["reason"] == "stop_sign"


def test_after_a_served_stop_sign_it_departs_at_the_depart_speed_unless_an_object_binds():
    p = P.model_copy(update={"stop_sign_depart_speed": 2.0})
    standing = np.zeros((10, 2))  # the learner's waypoints at the stop line: stay
    for blocked in (False, True):
        controller = SafetyController(p, DT)
        dmap = model_map(car(6.0, 0.0)) if blocked else None
        for _ in range(round(p.stop_sign_hold_s / DT) + 1):  # serve the stop sign
            controller.step(prediction(standing, dmap, stop_sign=YES_LOGIT), 0.0, DT)
        control, why = controller.step(prediction(standing, dmap, stop_sign=YES_LOGIT), 0.0, DT)
        if blocked:
            assert why["reason"] == "object" and control.brake == 1.0
            continue
        assert why["reason"] == "depart" and why["desired_speed"] == 2.0 and control.throttle > 0.0
        for _ in range(round(p.stop_sign_release_m / (2.0 * DT)) - 2):  # driving off, inside the release window
            _, why = controller.step(prediction(standing, stop_sign=NO_LOGIT), 2.0, DT)
            assert why["reason"] == "depart"
        for _ in range(3):  # the window is driven: the waypoints bind again
            _, why = controller.step(prediction(standing, stop_sign=NO_LOGIT), 2.0, DT)
        assert why["reason"] == "waypoints"
    off, why = SafetyController(P, DT), None
    for _ in range(round(P.stop_sign_hold_s / DT) + 2):
        _, why = off.step(prediction(standing, stop_sign=YES_LOGIT), 0.0, DT)
    assert P.stop_sign_depart_speed == 0.0 and why["reason"] == "waypoints"


def test_waypoints_curving_left_steer_left_and_right_steer_right():
    x = np.arange(1, 11) * 2.0
    left = np.stack([x, 0.08 * x ** 2], 1)
    steer_left = decide(prediction(left), 4.0)[0].steer
    steer_right = decide(prediction(left * [1.0, -1.0]), 4.0)[0].steer
    steer_straight = decide(prediction(straight(4.0)), 4.0)[0].steer
    assert 0.0 < steer_left <= 1.0 and steer_right == pytest.approx(-steer_left) and steer_straight == 0.0


def _radius_driven(lateral: str, radius: float, speed: float) -> float:
    """The radius the ego's rear axle holds when the controller is fed, for 12 s, waypoints of a circle of ``radius``
    drawn from wherever the ego is (a model predicting the turn's shape, with nothing from the road to correct it)."""
    from pipelines.world.kinematics import VehicleModel

    vm = VehicleModel()
    hw = 0.5 * vm.wheelbase
    phase = speed * P.waypoint_dt * np.arange(1, 11) / radius  # the rear axle's circle, from the origin heading +x
    waypoints = np.stack([radius * np.sin(phase) + hw * np.cos(phase) - hw,
                          radius * (1 - np.cos(phase)) + hw * np.sin(phase)], 1)  # of the ego's centre, in its frame
    controller = SafetyController(P.model_copy(update={"lateral": lateral}), 0.1)
    ego, rears = EgoState(x=hw, y=0.0, yaw=0.0, speed=speed), []
    for _ in range(120):
        ego = dataclasses.replace(vm.step(ego, controller.step(prediction(waypoints), speed, 0.1)[0], 0.1), speed=speed)
        rears.append([ego.x - hw * np.cos(ego.yaw), ego.y - hw * np.sin(ego.yaw)])
    pts = np.array(rears[60:])  # the steady turn: fit its circle (centre and radius by least squares)
    a = np.c_[2 * pts, np.ones(len(pts))]
    cx, cy, c = np.linalg.lstsq(a, (pts ** 2).sum(1), rcond=None)[0]
    return float(np.sqrt(c + cx ** 2 + cy ** 2))


@pytest.mark.parametrize("radius,speed", [(8.0, 4.0), (30.0, 8.0)])
def test_pure_pursuit_drives_the_turn_its_waypoints_draw_where_interfusers_pid_does_not(radius, speed):
    """InterFuser's PID gains were tuned on CARLA's steering range: on our car the radius it drives depends on its
    integral's history, wide of an 8 m turn at 4 m/s and far inside a 30 m one at 8 m/s. Pure pursuit drives the
    curvature of the waypoints it is given."""
    pursuit, pid = _radius_driven("pure_pursuit", radius, speed), _radius_driven("pid", radius, speed)
    assert abs(pursuit / radius - 1.0) < 0.07, pursuit
    assert abs(pid / radius - 1.0) > 0.10, pid


def test_waypoints_bunched_round_a_standing_ego_steer_straight_and_leave_no_turn_for_the_start():
    """A standing learner's waypoints (Town05_short_004 at a stop sign): read as an aim, 2 cm ahead of the ego and 5 cm
    to its right, they turn the wheel to full lock, and it set off turning. Under steer_min_aim_m the PID is fed 0, so
    the first step that moves steers as a fresh controller would."""
    bunched = np.array([[0.03, -0.2], [0.01, 0.1]] + [[-0.3, -0.1]] * 8)
    read_as_aim = SafetyController(P.model_copy(update={"steer_min_aim_m": 0.0, "lateral": "pid"}), DT)
    assert read_as_aim.step(prediction(bunched), 0.0, DT)[0].steer == -1.0  # the behaviour this rule removes
    x = np.arange(1, 11) * 2.0
    left = np.stack([x, 0.08 * x ** 2], 1)
    for lateral in ("pid", "pure_pursuit"):
        p = P.model_copy(update={"lateral": lateral})
        controller, fresh = SafetyController(p, DT), SafetyController(p, DT)
        for _ in range(20):
            assert controller.step(prediction(bunched), 0.0, DT)[0].steer == 0.0
        assert controller.step(prediction(left), 1.0, DT)[0].steer == fresh.step(prediction(left), 1.0, DT)[0].steer > 0


def test_the_controller_is_deterministic_and_reset_forgets_the_route():
    rng = np.random.default_rng(1)
    preds = [prediction(straight(6.0) + rng.normal(0, 0.3, (10, 2)), rng.normal(-2, 2, (20, 20, 7)),
                        rng.normal(0, 1, 4), rng.normal()) for _ in range(5)]
    controller = SafetyController(P, DT)
    first = [controller.step(p, 4.0, DT) for p in preds]
    controller.reset()
    again = [controller.step(p, 4.0, DT) for p in preds]
    fresh = SafetyController(P, DT)
    assert first == again == [fresh.step(p, 4.0, DT) for p in preds]
    assert all(why["reason"] in REASONS for _, why in first)


# --------------------------------------------------------------------------- the agent
SPEC = InputSpec(cameras=(("front", 32, 48),), lidar_shape=(2, 32, 32), lidar_hist_max=5, n_commands=6,
                 speed_scale=10.0, n_waypoints=10, grid_cells=GRID.grid_cells)
SIZE = ModelSize(width=16, heads=2, ffn=32, encoder_layers=1, decoder_layers=1, stem_channels=(8, 16), map_channels=8,
                 gru_hidden=16)


def tiny_agent(device: str = "cpu") -> LearnerAgent:
    torch.manual_seed(0)
    model = LearnerModel(SIZE, SPEC).eval()
    checkpoint = Checkpoint(model, SPEC, "tiny", SIZE, SensorsParams().model_dump(mode="json"), {}, {},
                            Path("tiny.pt"), "")
    return LearnerAgent(checkpoint, P, device)


def straight_plan(length=100.0) -> RoutePlan:
    n = int(length) + 1
    pts = np.stack([np.linspace(0.0, length, n), np.zeros(n)], 1)
    return RoutePlan(Route("R0", "T", "short", ("e0",), length, (0.0, 0.0), (length, 0.0)), pts,
                     np.linspace(0.0, length, n), [LaneSpan(0.0, length, "e0_0", "e0", 0, 3.2, 13.9)])


def road_map(length=100.0) -> StaticMap:
    lanes = [LaneGeom("e0_0", "e0", "road", np.array([[-20.0, 0.0], [length + 20.0, 0.0]]), 3.2)]
    return StaticMap("T", lanes, {}, [], np.zeros(0), np.zeros((0, 4)), np.zeros((0, 6)), [], (-20, -20, length + 20, 20))


def route_info(plan: RoutePlan) -> RouteInfo:
    kp = route_keypoints(plan, GRID)
    return RouteInfo("R0", "T", "short", plan.length, kp.xy, tuple(RoadOption(int(c)) for c in kp.command), 0.05, 10.0)


def sensors(seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"front_rgb": rng.integers(0, 256, (32, 48, 3), dtype=np.uint8),
            "lidar_bev": rng.integers(0, 6, (2, 32, 32), dtype=np.uint8)}


def world(t: float) -> WorldState:
    """The ego on the route at 5 m/s behind a car, under a red signal ahead."""
    ego = EgoState(x=10.0 + 5.0 * t, y=0.0, yaw=0.0, speed=5.0, route_s=10.0 + 5.0 * t)
    red = TrafficControl(kind=ControlKind.SIGNAL, s=60.0, x=60.0, y=0.0, yaw=0.0, state="r", junction="J", tls_id="tl",
                         link_index=0)
    return WorldState(time=t, step=int(round(t * 20)), town="T", ego=ego,
                      actors=Actors.from_records([car(30.0, 0.0)]), controls=(red,), tls_states={"tl": "r"})


def runner_observation(t: float, seed: int = 0) -> SensorObservation:
    """The observation the runner builds for a sensors-track agent."""
    return sensor_observation(world(t), route_keypoints(straight_plan(), GRID), GRID, sensors(seed))


def privileged_objects(value, seen=None) -> list[str]:
    """Paths of every WorldState / EgoState / Actors / TrafficControl / RoutePlan / StaticMap reachable from ``value``."""
    seen = set() if seen is None else seen
    if id(value) in seen:
        return []
    seen.add(id(value))
    if isinstance(value, (WorldState, EgoState, Actors, TrafficControl, RoutePlan, StaticMap)):
        return [type(value).__name__]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        children = [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)]
    elif isinstance(value, dict):
        children = [(repr(k), v) for k, v in value.items()] + [(f"key {k!r}", k) for k in value]
    elif isinstance(value, (list, tuple, set)):
        children = list(enumerate(value))
    else:
        return []
    return [f"{name}.{path}" for name, child in children for path in privileged_objects(child, seen)]


def test_the_runner_gives_a_sensor_agent_nothing_privileged():
    obs = runner_observation(0.0)
    assert privileged_objects(obs) == []
    assert set(obs.sensors) == {"front_rgb", "lidar_bev"}
    assert privileged_objects(PrivilegedObservation(world(0.0), straight_plan(), road_map()))  # the walk does find them


def test_the_agent_drives_from_a_sensor_observation_with_a_real_tiny_model():
    agent = tiny_agent()
    assert agent.name == "learner" and agent.track == "sensors"
    assert agent.required_sensors() == SPEC.sensor_keys() == ("front_rgb", "lidar_bev")
    agent.setup(route_info(straight_plan()))
    for k, t in enumerate((0.0, 0.1)):
        control = agent.run_step(runner_observation(t, seed=k))
        assert isinstance(control, Control) and control.validated() is control
        assert agent.last_debug["reason"] in REASONS and agent.last_debug["waypoints"].shape == (10, 2)
        rec = agent.debug_record()  # what a collision's explanation reads: the rule, the waypoints, the objects braked for
        assert rec["reason"] == agent.last_debug["reason"] and rec["objects"] is agent.controller.last_objects
        assert len(rec["objects"]) == rec["n_objects"]


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a CUDA GPU: auto is not the CPU here")
def test_the_agents_device_auto_is_the_cpu_here_and_cuda_is_refused_in_one_line():
    from pipelines.learner.device import DeviceError

    on_cpu, auto = tiny_agent("cpu"), tiny_agent("auto")
    assert on_cpu.device == auto.device == next(auto.model.parameters()).device == torch.device("cpu")
    obs = runner_observation(0.0)
    for key, value in on_cpu.predict(obs).items():
        np.testing.assert_array_equal(value, auto.predict(obs)[key])
    with pytest.raises(DeviceError, match=r"device 'cuda' asked for, but torch .* sees no CUDA GPU: set [^\n]*$"):
        tiny_agent("cuda")


def test_the_agents_traced_model_predicts_bit_for_bit_what_the_module_does():
    """The agent runs its model traced on the first observation: every output equals the eager module's exactly,
    past the JIT's profiling runs (it re-optimises the graph after the first calls)."""
    from pipelines.learner.spec import model_inputs

    agent = tiny_agent()
    for k in range(6):
        obs = runner_observation(0.1 * k, seed=k)
        batch = {key: obs.sensors[key][None] for key in agent.required_sensors()}
        batch.update(speed=np.array([obs.speed], np.float32), command=np.array([int(obs.command)]),
                     target_point=np.asarray(obs.target_point, np.float32)[None])
        with torch.inference_mode():
            eager = {key: v[0].numpy() for key, v in agent.model(model_inputs(batch, SPEC)).items()}
        traced = agent.predict(obs)
        assert set(traced) == set(eager)
        for key in eager:
            assert np.array_equal(traced[key], eager[key]), key
    assert agent._forward is not None


def test_between_perceptions_the_agent_decides_on_its_last_one_moved_into_the_current_frame():
    """A step without a new frame runs no model: the controller gets the last prediction's waypoints and objects
    where they are in the world, seen from the ego's pose now (it drove 0.5 m on), each object moved on 0.1 s at its
    own speed, and the ego's speed now."""
    agent = tiny_agent()
    agent.setup(route_info(straight_plan()))
    seen = prediction(straight(5.0), model_map(car(14.0, 0.0), car(10.0, 4.0, yaw=-np.pi / 2, speed=3.0)))
    calls = []
    agent.predict = lambda obs: calls.append(obs.step) or seen
    first = runner_observation(0.0)
    agent.run_step(first)
    _, _, objects, _ = agent._held
    held = dataclasses.replace(runner_observation(0.1, seed=1), sensors={}, fresh=False)
    agent.run_step(held)
    moved = float(held.gnss[0] - first.gnss[0])
    assert moved == pytest.approx(0.5) and calls == [first.step] and agent.last_debug["fresh"] is False
    # waypoints 2.5 m apart every 0.5 s: 0.1 s later each is 0.5 m on along the path (the last one held at the
    # path's end), seen from 0.5 m further on
    on = seen["waypoints"] + [0.5, 0.0]
    on[-1] = seen["waypoints"][-1]
    np.testing.assert_allclose(agent.last_debug["waypoints"], on - [moved, 0.0], atol=1e-9)
    shown = agent.controller.last_objects
    assert len(shown) == len(objects) == 2
    np.testing.assert_allclose(shown.x, objects.x + 0.1 * objects.speed * np.cos(objects.yaw) - moved, atol=1e-9)
    np.testing.assert_allclose(shown.y, objects.y + 0.1 * objects.speed * np.sin(objects.yaw), atol=1e-9)
    crossing = int(np.argmax(objects.speed))
    assert shown.y[crossing] < objects.y[crossing] - 0.2  # the crossing car came 0.3 m nearer the ego's lane


def test_held_waypoints_advance_along_their_path_and_stop_at_its_end():
    from pipelines.learner.agent import advance_waypoints

    turn = np.array([[2.0, 0.0], [4.0, 0.0], [4.0, 2.0], [4.0, 4.0]])  # 0.5 s apart: 4 m/s, a right angle at 4 m
    np.testing.assert_allclose(advance_waypoints(turn, 0.5, 0.0), turn)
    np.testing.assert_allclose(advance_waypoints(turn, 0.5, 0.25), [[3.0, 0.0], [4.0, 1.0], [4.0, 3.0], [4.0, 4.0]])
    np.testing.assert_allclose(advance_waypoints(turn, 0.5, 5.0), np.tile([4.0, 4.0], (4, 1)))


def test_the_agent_refuses_privileged_observations_and_missing_sensors():
    agent = tiny_agent()
    agent.setup(route_info(straight_plan()))
    with pytest.raises(TypeError, match="WorldState"):
        agent.run_step(world(0.0))
    with pytest.raises(TypeError, match="PrivilegedObservation"):
        agent.run_step(PrivilegedObservation(world(0.0), straight_plan(), road_map()))
    obs = runner_observation(0.0)
    del obs.sensors["lidar_bev"]
    with pytest.raises(SpecError, match="lidar_bev"):
        agent.run_step(obs)


def test_objects_are_read_at_the_maps_local_maxima():
    """A warm blob around one peak is one object at the peak, however small the merge radius."""
    from pipelines.learner.controller import find_objects

    dmap = np.zeros((20, 20, 7))
    dmap[8:11, 9:12, 0] = 0.8
    dmap[9, 10, 0] = 0.95
    dmap[..., 4], dmap[..., 5] = 4.5, 1.8
    peaks = find_objects(dmap, 0.75, GRID, 0.0, peaks_only=True)
    cells = find_objects(dmap, 0.75, GRID, 0.0, peaks_only=False)
    xs, ys = grid_centres(GRID)
    assert len(peaks) == 1 and (peaks.x[0], peaks.y[0]) == (xs[9], ys[10]) and peaks.prob[0] == 0.95
    assert len(cells) == 9


def test_a_learner_standing_with_nothing_to_stop_for_creeps_forward_but_not_at_a_red_light():
    """InterFuser's deadlock breaker: standing waypoints alone do not hold the car for ever; a red light does."""
    standing = prediction(straight(0.0))
    for light, want_unblock in ((NO_LIGHT, True), (RED_LIGHT, False)):
        controller = SafetyController(P, DT, GRID)
        steps = int(round(P.unblock_after_s / DT))
        reasons = [controller.step({**standing, "light": light}, 0.0, DT)[1]["reason"] for _ in range(steps + 1)]
        assert ("unblock" in reasons) == want_unblock
        if want_unblock:
            assert reasons.index("unblock") == steps - 1 and reasons[0] == "waypoints"
            control, why = controller.step(standing, 0.0, DT)
            assert why["reason"] == "unblock" and why["desired_speed"] == P.creep_speed and control.throttle > 0
    # standing waypoints are a path of one point: the creep checks a straight path, and a car 6 m ahead holds it
    controller = SafetyController(P, DT, GRID)
    blocked = prediction(straight(0.0), model_map(car(6.0, 0.0)))
    reasons = [controller.step(blocked, 0.0, DT)[1]["reason"] for _ in range(int(round(P.unblock_after_s / DT)) + 4)]
    assert "unblock" not in reasons and reasons[-1] == "object"


def test_interfusers_force_forward_drives_a_car_held_by_an_object_but_not_one_serving_a_stop_sign():
    """force_forward_after_s standing, whatever holds it (here a car 2 m ahead, a red light), the controller drives
    force_forward_for_s at force_forward_throttle with no brake, then the object holds it again; the count runs down
    10x as fast while moving; a stop sign being served holds it; off (0), the object holds it for ever."""
    p = P.model_copy(update={"force_forward_after_s": 5.0, "force_forward_for_s": 0.5, "red_light_max_wait_s": 0.0})
    blocked = prediction(straight(0.0), model_map(car(5.0, 0.0)), light=RED_LIGHT)
    steps = int(round(p.force_forward_after_s / DT))
    controller = SafetyController(p, DT, GRID)
    decisions = [controller.step(blocked, 0.0, DT) for _ in range(steps + 4)]
    reasons = [why["reason"] for _, why in decisions]
    assert set(reasons[:steps]) == {"red_light"}
    forced = [i for i, r in enumerate(reasons) if r == "force_forward"]
    assert forced == [steps, steps + 1]  # the count passes 5 s at step 21; 0.5 s = 2 steps of 0.25 s
    for i in forced:
        control = decisions[i][0]
        assert control.throttle == p.force_forward_throttle and control.brake == 0.0
    assert reasons[-1] == "red_light" and decisions[-1][0].brake == 1.0
    # moving between stands runs the count down 10x as fast: 4 s standing, 0.5 s moving, 4 s standing is no 5 s
    mover = SafetyController(p, DT, GRID)
    seq = [0.0] * 16 + [1.0] * 2 + [0.0] * 16
    assert "force_forward" not in [mover.step(blocked, v, DT)[1]["reason"] for v in seq]
    # a stop sign being served wins
    sign = SafetyController(p.model_copy(update={"stop_sign_hold_s": 100.0}), DT, GRID)
    at_sign = prediction(straight(0.0), model_map(car(5.0, 0.0)), stop_sign=YES_LOGIT)
    assert "force_forward" not in [sign.step(at_sign, 0.0, DT)[1]["reason"] for _ in range(steps + 4)]
    off = SafetyController(P.model_copy(update={"force_forward_after_s": 0.0}), DT, GRID)
    assert "force_forward" not in [off.step(blocked, 0.0, DT)[1]["reason"] for _ in range(steps * 3)]


def test_a_red_held_longer_than_any_real_one_is_taken_as_misread_for_the_release_distance_but_objects_still_hold():
    """Standing red_light_max_wait_s under a predicted red (a phantom red held Town05_short_011 180 s), the controller
    creeps on and ignores the light until it has driven red_light_release_m; off (0), the red holds for ever."""
    p = P.model_copy(update={"red_light_max_wait_s": 10.0, "red_light_release_m": 2.0})
    red = prediction(straight(0.0), light=RED_LIGHT)
    controller = SafetyController(p, DT, GRID)
    steps = int(round(p.red_light_max_wait_s / DT))
    reasons = [controller.step(red, 0.0, DT)[1]["reason"] for _ in range(steps - 1)]
    assert set(reasons) == {"red_light"}
    control, why = controller.step(red, 0.0, DT)  # its step that completes the wait
    assert why["reason"] == "unblock" and why["desired_speed"] == p.creep_speed and control.throttle > 0
    for _ in range(int(round(p.red_light_release_m / (p.creep_speed * DT))) - 1):  # driving the release distance
        assert controller.step(red, p.creep_speed, DT)[1]["reason"] == "unblock"
    assert controller.step(red, p.creep_speed, DT)[1]["reason"] == "red_light"  # past it, the light binds again
    off = SafetyController(P.model_copy(update={"red_light_max_wait_s": 0.0}), DT, GRID)
    assert {off.step(red, 0.0, DT)[1]["reason"] for _ in range(steps * 3)} == {"red_light"}
    # the creep past a misread red still stops for a car ahead
    held = SafetyController(p, DT, GRID)
    blocked = prediction(straight(0.0), model_map(car(6.0, 0.0)), light=RED_LIGHT)
    reasons = [held.step(blocked, 0.0, DT)[1]["reason"] for _ in range(steps + 4)]
    assert "unblock" not in reasons and reasons[-1] == "object"


def test_a_red_predicted_on_and_off_while_the_waypoints_stand_counts_whole_toward_the_misread_wait():
    """Town05_long_000 stood 180 s: a red predicted for 47 s of it, standing waypoints the rest. Each rule restarted the
    other's clock; together they reach red_light_max_wait_s and it creeps on, and a car predicted ahead still holds it."""
    p = P.model_copy(update={"red_light_max_wait_s": 10.0, "unblock_after_s": 5.0})
    red, dark = prediction(straight(0.0), light=RED_LIGHT), prediction(straight(0.0))
    flicker = [red if (k // 20) % 2 == 0 else dark for k in range(int(round(p.red_light_max_wait_s / DT)))]
    controller = SafetyController(p, DT, GRID)
    reasons = [controller.step(pred, 0.0, DT)[1]["reason"] for pred in flicker]
    assert set(reasons[:-1]) == {"red_light", "waypoints"} and reasons[-1] == "unblock"
    # a red held with a car predicted ahead for a moment: those steps pause the wait, they do not restart it
    # (restarting held Town05_long_002 173 s under a red it had passed before)
    car_ahead = prediction(straight(5.0), model_map(car(4.0, 0.0)), light=RED_LIGHT)  # waypoints ask, the car holds
    paused = SafetyController(p, DT, GRID)
    half = int(round(p.red_light_max_wait_s / DT / 2))
    reasons = [paused.step(pred, 0.0, DT)[1]["reason"] for pred in [red] * half + [car_ahead] * 3 + [red] * half]
    assert reasons[half:half + 3] == ["red_light"] * 3 and reasons[-1] == "unblock" and set(reasons[:-1]) == {"red_light"}
    # the same flicker behind a car predicted 6 m ahead: the creep checks a straight path and the car stops it
    blocked = [{**pred, "density_map": model_map(car(6.0, 0.0))} for pred in flicker + flicker[:5]]
    held = SafetyController(p, DT, GRID)
    reasons = [held.step(pred, 0.0, DT)[1]["reason"] for pred in blocked]
    assert "unblock" not in reasons and reasons[-1] == "object"


def test_interfusers_rule_reads_a_weak_peak_and_every_sure_cell():
    """Cells above object_threshold (0.9) all count; below it only 3x3 local maxima above peak_threshold (0.4)."""
    from pipelines.learner.controller import find_objects

    dmap = np.zeros((20, 20, 7))
    dmap[..., 4], dmap[..., 5] = 4.5, 1.8
    dmap[4, 4, 0], dmap[4, 5, 0] = 0.5, 0.45  # a weak object: its peak only
    dmap[12, 8, 0], dmap[12, 9, 0] = 0.95, 0.93  # two sure cells next to each other: both (merge_radius 0)
    dmap[16, 16, 0] = 0.35  # a peak below peak_threshold: nothing
    found = find_objects(dmap, P.object_threshold, GRID, 0.0, peak_threshold=P.peak_threshold)
    xs, ys = grid_centres(GRID)
    assert sorted(zip(found.x, found.y)) == sorted([(xs[4], ys[4]), (xs[12], ys[8]), (xs[12], ys[9])])


def test_map_score_counts_matches_misses_and_phantoms_in_the_lane():
    from pipelines.learner.map_eval import MapScore, true_objects

    truth = density_map(ego_state([car(8.0, 0.3), car(4.0, -4.0, yaw=-1.2)]), None, GRID).astype(np.float64)
    true = true_objects(truth, GRID)
    assert len(true) == 2
    pred = objects((8.5, 0.0, 0.0, 0.0), (14.0, 0.5, 0.0, 0.0), (5.0, 8.0, 0.0, 0.0))  # a hit, a lane phantom, a phantom
    score = MapScore()
    score.add(pred, true)
    s = score.summary()
    assert (score.tp, score.fp, score.fn, score.lane_fp) == (1, 2, 1, 1)
    assert s["precision"] == pytest.approx(1 / 3) and s["recall"] == 0.5 and s["lane_phantoms_per_frame"] == 1.0
    assert (s["recall_x0_6m"], s["recall_x6_12m"], s["recall_x12_18m"]) == (0.0, 1.0, None)


def test_map_score_measures_the_box_orientation_of_matched_objects():
    from pipelines.learner.map_eval import MapScore, box_yaw_error, true_objects

    # a box turned by pi is the same footprint; a quarter turn is the worst
    assert box_yaw_error(np.array([np.pi, 0.1, np.pi / 2, -3.0]), np.array([0.0, -0.1, 0.0, 3.0])) == \
        pytest.approx([0.0, 0.2, np.pi / 2, 2 * np.pi - 6.0])
    truth = density_map(ego_state([car(8.0, 0.3), car(4.0, -4.0, yaw=-1.2)]), None, GRID).astype(np.float64)
    pred = objects((8.5, 0.0, np.pi / 2, 0.0), (4.2, -4.0, -1.2 + np.pi, 0.0))  # across its lane; right but turned by pi
    score = MapScore()
    score.add(pred, true_objects(truth, GRID))
    s = score.summary()
    assert s["box_yaw_error_deg_median"] == pytest.approx(45.0, abs=0.5) and s["box_yaw_error_over_30deg"] == 0.5


def test_near_parallel_boxes_are_read_parallel_and_crossing_ones_as_predicted():
    from pipelines.learner.controller import snap_parallel

    yaws = np.radians([10.0, -15.0, 170.0, -175.0, 45.0, 90.0, -120.0])
    assert np.degrees(snap_parallel(yaws, np.zeros(1), 20.0)) == pytest.approx([0.0, 0.0, 180.0, 180.0, 45.0, 90.0, -120.0])
    assert snap_parallel(yaws, np.zeros(1), 0.0) == pytest.approx(yaws)  # 0: every yaw as predicted
    # a car parked at the kerb 2.7 m right of the ego's line, its box predicted 9 degrees off: no conflict when
    # snapped (0.9 m clear of the ego's side), a conflict when read as predicted; a car across the lane stays one
    from pipelines.learner.controller import conflict_distance

    kerb = objects((7.0, -2.7, np.radians(9.0), 0.0))
    snapped = P.model_copy(update={"parallel_snap_deg": 20.0, "safety_margin_m": 0.6})  # InterFuser's margin
    assert conflict_distance(kerb, straight(4.0), snapped) is None
    assert conflict_distance(kerb, straight(4.0), snapped.model_copy(update={"parallel_snap_deg": 0.0})) is not None
    # the next lane's car 3.2 m left, 12 degrees off at 8 m/s: rolled forward along its yaw it would cut in
    next_lane = objects((4.0, 3.2, np.radians(-12.0), 8.0))
    assert conflict_distance(next_lane, straight(8.0), snapped) is None
    assert conflict_distance(next_lane, straight(8.0), snapped.model_copy(update={"parallel_snap_deg": 0.0})) is not None
    across = objects((7.0, -2.7, np.radians(60.0), 0.0))
    assert conflict_distance(across, straight(4.0), snapped) is not None


def test_conflict_score_counts_false_and_missed_stops_against_the_true_map():
    from pipelines.learner.map_eval import ConflictScore

    true_kerb, true_ahead = objects((7.0, -2.7, 0.0, 0.0)), objects((9.0, 0.0, 0.0, 0.0))
    predicted_kerb = objects((7.0, -2.7, np.radians(9.0), 0.0))  # the kerb car, its box 9 degrees off
    for snap, false in ((0.0, 1), (20.0, 0)):
        score = ConflictScore()
        score.add(predicted_kerb, true_kerb, straight(4.0),
                  P.model_copy(update={"parallel_snap_deg": snap, "safety_margin_m": 0.6}))  # InterFuser's margin
        score.add(objects(), true_ahead, straight(4.0), P)  # a car ahead the map missed
        score.add(true_ahead, true_ahead, straight(4.0), P)  # and one it found
        s = score.summary()
        assert (score.frames, score.false, score.missed, score.both) == (3, false, 1, 1)
        assert s["missed_share"] == 0.5 and s["false_conflicts_per_frame"] == pytest.approx(false / 3)


def test_a_box_beside_the_ego_does_not_hold_it_and_one_just_ahead_does():
    from pipelines.learner.controller import conflict_distance

    close = P.model_copy(update={"safety_margin_m": 1.0})  # a kerb car 2.7 m right is inside this margin
    beside = objects((0.5, -2.7, 0.0, 0.0))  # its rear behind the ego's centre
    assert conflict_distance(beside, straight(4.0), close) is None
    ahead = objects((6.0, -2.7, 0.0, 0.0))  # the same car parked 6 m on: the ego brakes for it
    assert conflict_distance(ahead, straight(4.0), close) is not None
    faster_behind = objects((-3.0, 0.0, 0.0, 12.0))
    assert conflict_distance(faster_behind, straight(2.0), P) is None
