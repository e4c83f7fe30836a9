"""InterFuser's safety controller: the learner's predictions -> steer, throttle and brake (pure numpy).

Decision rules (every constant is a field of :class:`~pipelines.learner.params.ControllerParams`):

* lateral: aim at the mean of waypoints 0 and 1 (ego frame, x forward, y left); the aim angle
  ``atan2(y, x)`` divided by 90 degrees (InterFuser's normalisation) goes through the turn PID;
  the steer is its output clipped to [-1, 1] (positive = left). An aim closer than
  ``steer_min_aim_m`` (a standing learner's waypoints bunch round its centre), or behind the ego (x <= 0),
  feeds the PID 0.
  With ``lateral: pure_pursuit`` the steer is instead the wheel angle that puts the rear axle on a
  circle through the aim point, over the ego's steering range;
* waypoint speed: ``|waypoint 1 - waypoint 0| / waypoint_dt`` (TransFuser's and InterFuser's rule),
  capped at ``max_speed``; 0 when the aim is behind the ego (a car that stopped short in a turn, its target
  point beside it, drew waypoints backwards and the norm drove it off at cruise speed: Town05_long_002);
* objects: the density map (sigmoid on the occupancy logit, attributes de-normalised) is read
  as InterFuser reads it: every cell with prob > ``object_threshold``, and the 3x3 local maxima with
  prob > ``peak_threshold``, each an object at cell centre + (dx, dy); cells whose centres are within
  ``merge_radius_m`` merge into the most probable one. Objects whose centre is behind the ego (x < 0)
  are dropped;
* conflicts: at t = 0, ``rollout_dt``, ... ``horizon_s`` each object moves at its speed along its
  yaw (a yaw within ``parallel_snap_deg`` of the ego's heading, or its reverse, taken as exactly that: the
  map's yaw error would roll the next lane's traffic into the ego's path), and the ego is at its predicted
  path at the same time (its centre now at t = 0, waypoint k at ``(k + 1) * waypoint_dt``, linear in
  between, heading along the path). In the frame of the ego's path at that time, an object is in conflict when its box (projected on the path axes, its yaw
  snapped to the path's heading the same way)
  comes within ``ego_half_width + safety_margin_m`` laterally and ``ego_half_length``
  longitudinally, its near end still ahead of the ego's centre (a box beside or behind the ego cannot be
  kept away by braking). The conflict distance ``d`` is the arc length along the path to where the
  ego's front meets that box (the smallest over all conflicts); the speed cap is
  ``sqrt(2 * comfort_decel * max(d - stop_margin_m, 0))``. A conflict only within the margin (the boxes would not
  touch) caps the speed no lower than ``squeeze_speed``: the ego passes a parked car close by slowly;
* red light: softmax prob of class 1 (red) > ``light_threshold`` -> desired speed 0;
* with ``track_objects``, each object a track has followed for ``track_min_age_s`` is rolled forward at the
  speed its track moved, not the map's (``pipelines.learner.tracking``);
* stop sign: sigmoid > ``stop_sign_threshold`` latches a stop (desired speed 0) until the ego has
  stood still (speed < ``standstill_speed``) for ``stop_sign_hold_s`` without moving; then stop
  signs are ignored until the ego has driven ``stop_sign_release_m`` (a time window re-latched the
  same sign every few seconds while the learner's waypoints stood still after its stop, and the
  deadlock breaker never fired: Town05 long routes, docs/results/learner_map_head);
* depart: while driving off a served stop sign (the ``stop_sign_release_m`` window), the desired speed is at
  least ``stop_sign_depart_speed`` unless an object or a red light binds: at the stop line the learner's
  waypoints average the expert's standing and departing frames (one view, no memory of having stopped) and
  ask for nearly nothing (0 = off);
* longitudinal: the speed PID of ``clip(desired - speed, 0, clip_delta)`` clipped to
  [0, ``max_throttle``]; full brake (and no throttle) when desired < ``brake_speed`` or
  speed > desired * ``brake_ratio``.

* misread red (``red_light_max_wait_s``, 100 s; off at 0): stood that long under a predicted red or for nothing (no
  object or stop sign holding it; a red predicted on and off counts whole), the controller ignores the light until
  the ego has driven ``red_light_release_m``, and drives at least ``creep_speed`` meanwhile (as a forced speed:
  objects along a straight path cap it); a real red ends long before (Town05's longest: 85 s);
* unblock (InterFuser's deadlock breaker): after ``unblock_after_s`` standing still with no red light,
  stop sign or object predicted, the desired speed is at least ``creep_speed`` for ``unblock_for_s``
  (a learner fed its own speed of 0 tends to predict standing waypoints after a light turns green).
  Standing waypoints make a path of one point, which no object meets: a forced speed (unblock, depart) checks
  the objects along a straight path at that speed instead, and a conflict there caps it.

* force forward (``force_forward_after_s``, InterFuser's own breaker; 0 = off): stood that long whatever held it (the
  count runs down 10x as fast while moving), the controller drives ``force_forward_for_s`` at ``force_forward_throttle``
  with no brake, overriding the map, the light and the waypoints; only a stop sign being served holds it.

The reason of a decision is the binding rule: ``red_light``, then ``stop_sign``, then ``object``
(the conflict cap is below the waypoint speed), then ``waypoints`` (the waypoints ask for less
than ``max_speed``), else ``cruise``.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from pipelines.learner.params import ControllerParams
from pipelines.learner.tracking import ObjectTracker
from pipelines.sensors.params import TargetsParams
from pipelines.sensors.targets import (ENC_HALF_LENGTH_SCALE, ENC_HALF_WIDTH_SCALE, ENC_OFFSET_SCALE, ENC_SPEED_SCALE,
                                       LIGHT_RED, grid_centres)
from pipelines.world.geometry import reframe
from pipelines.world.kinematics import VehicleModel
from pipelines.world.state import Control, wrap_angle

_AIM_ANGLE_SCALE = math.pi / 2  # InterFuser feeds the aim angle in degrees / 90 to the turn PID

REASONS = ("cruise", "waypoints", "unblock", "depart", "object", "stop_sign", "red_light", "force_forward")  # of SafetyController.step, least binding first


def sigmoid(x):
    """The logistic function, without overflow for large logits."""
    return np.exp(-np.logaddexp(0.0, -np.asarray(x, np.float64)))


def softmax(logits) -> np.ndarray:
    """Class probabilities from a vector of logits."""
    z = np.asarray(logits, np.float64)
    e = np.exp(z - z.max())
    return e / e.sum()


class PID:
    """InterFuser's PIDController: the integral is the mean of the last ``window`` errors (zeros at first)."""

    def __init__(self, kp: float, ki: float, kd: float, window: int):
        self.kp, self.ki, self.kd, self.window = kp, ki, kd, window
        self.reset()

    def reset(self) -> None:
        """Forget past errors."""
        self._errors = deque([0.0] * self.window, maxlen=self.window)

    def step(self, error: float) -> float:
        """The control for this error."""
        self._errors.append(float(error))
        integral = float(np.mean(self._errors))
        derivative = self._errors[-1] - self._errors[-2] if len(self._errors) >= 2 else 0.0
        return self.kp * error + self.ki * integral + self.kd * derivative


def decode_interfuser(encoded: np.ndarray) -> np.ndarray:
    """InterFuser's normalised map channels -> physical units; the inverse of ``interfuser_encoding``.

    Channel 0 (the occupancy probability) is kept; cells with prob <= 0 stay zero, as encoded.
    """
    enc = np.asarray(encoded, np.float64)
    out = np.zeros_like(enc)
    out[..., 0] = enc[..., 0]
    out[..., 1] = enc[..., 1] * ENC_OFFSET_SCALE
    out[..., 2] = enc[..., 2] * ENC_OFFSET_SCALE
    out[..., 3] = wrap_angle(enc[..., 3] * 2.0 * np.pi)
    out[..., 4] = enc[..., 4] * ENC_HALF_LENGTH_SCALE * 2.0
    out[..., 5] = enc[..., 5] * ENC_HALF_WIDTH_SCALE * 2.0
    out[..., 6] = enc[..., 6] * ENC_SPEED_SCALE
    out[~(enc[..., 0] > 0)] = 0.0
    return out


@dataclass(frozen=True)
class MapObjects:
    """Objects read from a density map, column-wise, in the ego frame (x forward, y left, yaw relative)."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    length: np.ndarray
    width: np.ndarray
    speed: np.ndarray
    prob: np.ndarray

    def __len__(self) -> int:
        return len(self.x)

    def select(self, mask) -> MapObjects:
        """The objects where ``mask`` holds."""
        return MapObjects(*(getattr(self, f)[mask] for f in ("x", "y", "yaw", "length", "width", "speed", "prob")))

    def reframed(self, pose_from: tuple[float, float, float], pose_to: tuple[float, float, float],
                 age_s: float = 0.0) -> MapObjects:
        """The objects ``age_s`` later, each moved on at its speed and heading (as the controller's rollout moves
        them), read in the ego frame of ``pose_to`` instead of ``pose_from`` (world x, y, yaw)."""
        x, y = reframe(self.x + self.speed * np.cos(self.yaw) * age_s, self.y + self.speed * np.sin(self.yaw) * age_s,
                       pose_from, pose_to)
        return replace(self, x=x, y=y, yaw=wrap_angle(self.yaw + (pose_from[2] - pose_to[2])))


def find_objects(physical: np.ndarray, threshold: float, grid: TargetsParams, merge_radius_m: float,
                 peaks_only: bool = False, peak_threshold: float | None = None) -> MapObjects:
    """Objects of a physical-unit density map, centres within ``merge_radius_m`` merged.

    A cell holds an object when its prob is above ``threshold`` (only at a 3x3 local maximum with
    ``peaks_only``), or, with ``peak_threshold``, above that at a 3x3 local maximum (InterFuser's rule:
    cells above 0.9, or above 0.4 at a local maximum). Greedy in order of decreasing prob (ties by cell
    order), so the most probable cell describes its object.
    """
    n = grid.grid_cells
    if physical.shape != (n, n, 7):
        raise ValueError(f"density map has shape {physical.shape}, the grid is {(n, n, 7)}")
    xs, ys = grid_centres(grid)
    prob = physical[..., 0]
    padded = np.pad(prob, 1, constant_values=-np.inf)
    neighbourhood = np.stack([padded[1 + di:1 + di + n, 1 + dj:1 + dj + n] for di in (-1, 0, 1) for dj in (-1, 0, 1)])
    peak = prob >= neighbourhood.max(0)  # InterFuser reads detections at the map's local maxima
    keep = (prob > threshold) & (peak if peaks_only else True)
    if peak_threshold is not None:
        keep |= peak & (prob > peak_threshold)
    rows, cols = np.nonzero(keep)
    cells = physical[rows, cols]
    order = np.argsort(-cells[:, 0], kind="stable")
    cx = xs[rows] + cells[:, 1]
    cy = ys[cols] + cells[:, 2]
    near = np.hypot(cx[:, None] - cx[None, :], cy[:, None] - cy[None, :]) <= merge_radius_m
    is_kept = np.zeros(len(cells), bool)
    for k in order:
        is_kept[k] = not (near[k] & is_kept).any()
    idx = order[is_kept[order]]
    c = cells[idx]
    # a model may predict negative sizes or speeds: read them as zero
    return MapObjects(x=cx[idx], y=cy[idx], yaw=c[:, 3], length=np.maximum(c[:, 4], 0.0),
                      width=np.maximum(c[:, 5], 0.0), speed=np.maximum(c[:, 6], 0.0), prob=c[:, 0])


def physical_map(raw: np.ndarray) -> np.ndarray:
    """The model's density map (channel 0 a logit, 1..6 InterFuser-normalised) in physical units, prob in [0, 1]."""
    encoded = np.array(raw, np.float64)
    encoded[..., 0] = sigmoid(encoded[..., 0])
    return decode_interfuser(encoded)


def decode_density_map(raw: np.ndarray, threshold: float, grid: TargetsParams, merge_radius_m: float,
                       peaks_only: bool = True, peak_threshold: float | None = None) -> MapObjects:
    """The model's density map -> its objects (see :func:`find_objects`; default: local maxima above ``threshold``)."""
    return find_objects(physical_map(raw), threshold, grid, merge_radius_m, peaks_only, peak_threshold)


def controller_objects(raw: np.ndarray, p: ControllerParams, grid: TargetsParams) -> MapObjects:
    """The objects the controller brakes for: cells above ``object_threshold`` or local maxima above ``peak_threshold``."""
    return decode_density_map(raw, p.object_threshold, grid, p.merge_radius_m, peaks_only=False,
                              peak_threshold=p.peak_threshold)


@dataclass(frozen=True)
class EgoPath:
    """The ego's predicted motion sampled at the rollout times: position, heading and arc length."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    s: np.ndarray


def ego_path(waypoints: np.ndarray, times: np.ndarray, waypoint_dt: float, min_heading_step_m: float) -> EgoPath:
    """The ego at ``times``: at its centre at t = 0, at waypoint k at (k + 1) * waypoint_dt, linear in between.

    A step shorter than ``min_heading_step_m`` (standing still) keeps the previous heading, so noise in
    the waypoints of a stopped car does not turn its footprint.
    """
    pts = np.concatenate([np.zeros((1, 2)), np.asarray(waypoints, np.float64)])
    steps = np.diff(pts, axis=0)
    step_len = np.hypot(steps[:, 0], steps[:, 1])
    headings = np.zeros(len(steps))
    previous = 0.0  # the ego's own heading in its frame
    for k, (dx, dy) in enumerate(steps):
        if step_len[k] >= min_heading_step_m:
            previous = math.atan2(dy, dx)
        headings[k] = previous
    pt_times = waypoint_dt * np.arange(len(pts))
    s = np.concatenate([[0.0], np.cumsum(step_len)])
    seg = np.clip(np.searchsorted(pt_times, times, side="right") - 1, 0, len(steps) - 1)
    return EgoPath(np.interp(times, pt_times, pts[:, 0]), np.interp(times, pt_times, pts[:, 1]), headings[seg],
                   np.interp(times, pt_times, s))


def snap_parallel(yaw, reference, snap_deg: float) -> np.ndarray:
    """``yaw`` turned onto ``reference`` (or its reverse) where it is within ``snap_deg`` of it, else kept.

    The map's box orientation of a car is off by 17 degrees (median, bench/map_decoding.py); read as it is, a car
    parked at the kerb 2.7 m beside the ego's centre line reaches into its path box, and a car in the next lane
    rolled forward 3 s drifts into it.
    """
    yaw, reference = np.broadcast_arrays(np.asarray(yaw, np.float64), np.asarray(reference, np.float64))
    off = wrap_angle(yaw - reference)
    reverse = np.abs(off) > np.pi / 2
    folded = np.where(reverse, wrap_angle(off - np.pi), off)
    target = np.where(reverse, wrap_angle(reference + np.pi), reference)
    return np.where(np.abs(folded) < np.radians(snap_deg), target, yaw)


def conflict_distance(objects: MapObjects, waypoints: np.ndarray, p: ControllerParams,
                      margin_m: float | None = None) -> float | None:
    """Arc length along the ego's path to its first contact with a rolled-forward object (None without conflict).

    Only objects whose centre is ahead of the ego (x >= 0) count. ``margin_m`` is the lateral clearance kept
    (default ``safety_margin_m``; 0: the boxes themselves would touch). See the module docstring for the rule.
    """
    margin = p.safety_margin_m if margin_m is None else float(margin_m)
    ahead = objects.select(objects.x >= 0.0)
    if len(ahead) == 0:
        return None
    times = np.arange(0.0, p.horizon_s + p.rollout_dt / 2, p.rollout_dt)
    path = ego_path(waypoints, times, p.waypoint_dt, p.min_heading_step_m)
    heading = snap_parallel(ahead.yaw, np.zeros(1), p.parallel_snap_deg)  # near-parallel traffic keeps its lane
    ox = ahead.x[:, None] + ahead.speed[:, None] * np.cos(heading)[:, None] * times
    oy = ahead.y[:, None] + ahead.speed[:, None] * np.sin(heading)[:, None] * times
    c, s = np.cos(path.heading), np.sin(path.heading)
    lon = c * (ox - path.x) + s * (oy - path.y)  # (objects, times), in the frame of the ego's path
    lat = -s * (ox - path.x) + c * (oy - path.y)
    rel = snap_parallel(ahead.yaw[:, None], path.heading, p.parallel_snap_deg) - path.heading
    half_l, half_w = ahead.length[:, None] / 2, ahead.width[:, None] / 2
    extent_lon = np.abs(half_l * np.cos(rel)) + np.abs(half_w * np.sin(rel))
    extent_lat = np.abs(half_l * np.sin(rel)) + np.abs(half_w * np.cos(rel))
    reach_lon = extent_lon + p.ego_half_length
    conflict = (np.abs(lat) < extent_lat + p.ego_half_width + margin) & (np.abs(lon) < reach_lon)
    # a box reaching back past the ego's centre is beside or behind it: braking cannot keep it away (standing, the
    # ego would wait for a parked car beside it for ever)
    conflict &= lon - extent_lon > 0.0
    if not conflict.any():
        return None
    contact = np.maximum(path.s + lon - reach_lon, 0.0)  # where the ego's front meets the object's box
    return float(contact[conflict].min())


def object_speed_cap(objects: MapObjects, waypoints: np.ndarray, p: ControllerParams) -> tuple[float, float | None]:
    """The speed the objects allow along ``waypoints`` and the conflict distance that binds it (inf, None: no conflict).

    A box the ego's own box would touch caps the speed at ``sqrt(2 * comfort_decel * max(d - stop_margin_m, 0))``;
    one that only enters the ``safety_margin_m`` band (a parked car the ego passes close by) caps it the same way but
    never below ``squeeze_speed``: the ego passes it slowly instead of waiting for it to leave. With
    ``squeeze_standing_cars_only`` only a standing car (slower than ``squeeze_max_object_speed``, at least
    ``squeeze_min_object_length`` long) is passed so; any other object in the band caps it in full.
    """
    def cap(distance):
        return math.inf if distance is None else math.sqrt(2.0 * p.comfort_decel * max(distance - p.stop_margin_m, 0.0))

    margin_distance = conflict_distance(objects, waypoints, p)
    if margin_distance is None or p.squeeze_speed <= 0.0:
        return cap(margin_distance), margin_distance
    binding = [(max(cap(margin_distance), p.squeeze_speed), margin_distance)]
    distances = [conflict_distance(objects, waypoints, p, margin_m=0.0)]  # a touch: no squeeze
    if p.squeeze_standing_cars_only:  # in the band and not a standing car: no squeeze either
        standing_car = (objects.speed < p.squeeze_max_object_speed) & (objects.length >= p.squeeze_min_object_length)
        distances.append(conflict_distance(objects.select(~standing_car), waypoints, p))
    binding += [(cap(d), d) for d in distances if d is not None]
    return min(binding, key=lambda b: b[0])


class SafetyController:
    """InterFuser's controller of one route: predictions of one sample + the speed -> a Control and why."""

    def __init__(self, params: ControllerParams, step_dt: float, grid: TargetsParams | None = None):
        """``step_dt``: the control period, used as the interval of a step whose caller measured none."""
        self.params, self.step_dt, self.grid = params, float(step_dt), grid or TargetsParams()
        self.vehicle = VehicleModel()  # the ego's own car: the world drives it (pipelines/world/session.py)
        p = params
        self.turn_pid = PID(p.turn_kp, p.turn_ki, p.turn_kd, p.turn_window)
        self.speed_pid = PID(p.speed_kp, p.speed_ki, p.speed_kd, p.speed_window)
        self.tracker = ObjectTracker(p)
        self.reset()

    def reset(self) -> None:
        """Forget the previous route: PID histories and the stop-sign state."""
        self.turn_pid.reset()
        self.speed_pid.reset()
        self.stop_sign_active = False  # a stop sign is being served
        self.standstill_s = 0.0  # time stood still while serving it
        self.stop_sign_ignore_m = 0.0  # distance left to drive during which stop signs are ignored
        self.still_s = 0.0  # time stood still with no red light or stop sign predicted
        self.forced_s = 0.0  # time left of a forced creep forward
        self.misread_wait_s = 0.0  # time stood still under a predicted red or for nothing (objects and stop signs pause it)
        self.red_ignore_m = 0.0  # distance left to drive during which the predicted light is taken as misread
        self.clock = 0.0  # time since the route started, by the steps' intervals
        self.stopped_s = 0.0  # InterFuser's stop count: time stood, run down 10x as fast while moving
        self.force_forward_s = 0.0  # time left of a forced drive
        self.tracker.reset()

    def _stop_sign(self, prob: float, speed: float, dt: float) -> bool:
        """Advance the stop-sign state; True while the ego must stay stopped for a stop sign."""
        p = self.params
        self.stop_sign_ignore_m = max(0.0, self.stop_sign_ignore_m - speed * dt)
        if not self.stop_sign_active and self.stop_sign_ignore_m <= 0.0 and prob > p.stop_sign_threshold:
            self.stop_sign_active, self.standstill_s = True, 0.0
        if not self.stop_sign_active:
            return False
        self.standstill_s = self.standstill_s + dt if speed < p.standstill_speed else 0.0
        if self.standstill_s >= p.stop_sign_hold_s:
            self.stop_sign_active, self.stop_sign_ignore_m = False, p.stop_sign_release_m
            return False
        return True

    def _pursuit_steer(self, aim: np.ndarray) -> float:
        """Pure pursuit: the steer whose wheel angle puts the rear axle on a circle through ``aim``."""
        vm = self.vehicle
        return vm.pursuit_steer(float(aim[0]) + 0.5 * vm.wheelbase, float(aim[1]))  # from the rear axle (frame: centre)

    def _forced(self, desired: float, reason: str, floor: float, why: str, objects, n: int) -> tuple[float, str]:
        """A forced speed ``floor`` over standing waypoints: their path is a point, so the objects are checked along
        a straight path at that speed; a conflict on it caps the speed as the object rule does."""
        p = self.params
        path = np.stack([floor * p.waypoint_dt * np.arange(1, n + 1), np.zeros(n)], 1)
        cap, _ = object_speed_cap(objects, path, p)
        return (floor, why) if cap >= floor else (max(desired, cap), "object")

    def _force_forward(self, standing: bool, dt: float) -> bool:
        """Advance InterFuser's stop count; True while a forced drive runs."""
        p = self.params
        self.stopped_s = self.stopped_s + dt if standing else max(0.0, self.stopped_s - 10.0 * dt)
        self.force_forward_s = max(0.0, self.force_forward_s - dt)
        if self.stopped_s > p.force_forward_after_s:
            self.force_forward_s, self.stopped_s = p.force_forward_for_s, 0.0
        return self.force_forward_s > 0.0

    def step(self, pred: dict, speed: float, dt_since_last: float | None = None,
             pose: tuple[float, float, float] | None = None, objects: MapObjects | None = None) -> tuple[Control, dict]:
        """One decision from one sample's predictions (numpy; see the module docstring), the ego's speed (m/s) and,
        for ``track_objects``, its pose (GNSS x, y and compass yaw). ``objects`` (ego frame): the objects to brake
        for instead of those of ``pred``'s density map (a held perception's, moved into the current frame)."""
        p = self.params
        dt = self.step_dt if dt_since_last is None else float(dt_since_last)
        self.clock += dt
        waypoints = np.asarray(pred["waypoints"], np.float64)

        aim = (waypoints[0] + waypoints[1]) / 2.0
        # an aim behind the ego asks for a motion a forward-driving car cannot make: read it as standing
        ahead = aim[0] > 0.0
        readable = ahead and math.hypot(aim[0], aim[1]) >= p.steer_min_aim_m
        aim_angle = math.atan2(aim[1], aim[0]) if readable else 0.0
        if p.lateral == "pure_pursuit":
            steer = self._pursuit_steer(aim) if readable else 0.0
        else:
            steer = self.turn_pid.step(aim_angle / _AIM_ANGLE_SCALE)
        steer = float(np.clip(steer, -1.0, 1.0))

        waypoint_speed = float(np.hypot(*(waypoints[1] - waypoints[0]))) / p.waypoint_dt if ahead else 0.0
        desired, reason = (waypoint_speed, "waypoints") if waypoint_speed < p.max_speed else (p.max_speed, "cruise")
        if objects is None:
            objects = controller_objects(pred["density_map"], p, self.grid)
            if p.track_objects and pose is not None:
                objects = self.tracker.update(objects, pose, self.clock)
        cap, distance = object_speed_cap(objects, waypoints, p)
        if cap < desired:
            desired, reason = cap, "object"
        red_prob = float(softmax(pred["light"])[LIGHT_RED])
        stop_prob = float(sigmoid(pred["stop_sign"]))
        # the stop-sign state advances every step, even under a red light, so its timers stay true
        if self._stop_sign(stop_prob, speed, dt):
            desired, reason = 0.0, "stop_sign"
        self.red_ignore_m = max(0.0, self.red_ignore_m - speed * dt)
        standing = speed < p.standstill_speed
        # a red predicted on and off while the waypoints stand counts whole (Town05_long_000 stood 180 s: red 47 s,
        # waypoints 130 s, each rule restarting the other's clock); a step an object or stop sign holds pauses it
        if not standing:
            self.misread_wait_s = 0.0
        elif reason not in ("object", "stop_sign"):
            self.misread_wait_s += dt
        if 0.0 < p.red_light_max_wait_s <= self.misread_wait_s:  # longer than any red: taken as misread
            self.red_ignore_m, self.misread_wait_s = p.red_light_release_m, 0.0
        if red_prob > p.light_threshold and self.red_ignore_m <= 0.0:
            desired, reason = 0.0, "red_light"
        # InterFuser's deadlock breaker: a learner that stood still with nothing predicted to stop for (its
        # waypoints copy its own standstill) creeps forward; a red light, stop sign or object still wins
        self.forced_s = max(0.0, self.forced_s - dt)
        waiting = reason in ("red_light", "stop_sign", "object")
        self.still_s = self.still_s + dt if standing and not waiting else 0.0
        if self.still_s >= p.unblock_after_s:
            self.forced_s, self.still_s = p.unblock_for_s, 0.0
        creeping = self.forced_s > 0.0 or self.red_ignore_m > 0.0  # the deadlock breaker, or past a misread red
        if creeping and not waiting and desired < p.creep_speed:
            desired, reason = self._forced(desired, reason, p.creep_speed, "unblock", objects, len(waypoints))
        if self.stop_sign_ignore_m > 0.0 and not waiting and desired < p.stop_sign_depart_speed:
            desired, reason = self._forced(desired, reason, p.stop_sign_depart_speed, "depart", objects, len(waypoints))

        delta = float(np.clip(desired - speed, 0.0, p.clip_delta))
        throttle = float(np.clip(self.speed_pid.step(delta), 0.0, p.max_throttle))
        brake = desired < p.brake_speed or speed > desired * p.brake_ratio
        if p.force_forward_after_s > 0.0 and self._force_forward(standing, dt) and reason != "stop_sign":
            throttle, brake, reason = p.force_forward_throttle, False, "force_forward"
        control = Control(steer=steer, throttle=0.0 if brake else throttle, brake=1.0 if brake else 0.0)
        debug = {"desired_speed": desired, "reason": reason, "waypoint_speed": waypoint_speed,
                 "conflict_distance": distance, "n_objects": len(objects), "aim_angle": aim_angle,
                 "red_light_prob": red_prob, "stop_sign_prob": stop_prob, "junction_prob": float(sigmoid(pred["junction"])),
                 "stop_sign_active": self.stop_sign_active}
        self.last_objects = objects  # read-only for explanations: the objects this decision braked for (ego frame)
        return control, debug
