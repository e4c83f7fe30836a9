"""The learner's targets from the privileged state, the route and the expert's action.

* ``waypoints`` (10, 2) float32: the expert's next waypoints in the ego frame (x forward, y left).
* ``density_map`` (20, 20, 7) float32: InterFuser's object density map, 1 m cells, channels
  ``[prob, dx, dy, yaw, length, width, speed]``. Grid, as InterFuser's ``det_utils``
  (``convert_grid_to_xy``: cell centres x = j - 9.5 lateral, y = 17.5 - i ahead): row ``i`` covers
  ``18 - i - 1 .. 18 - i`` metres ahead of the ego centre (rows span 2 m behind to 18 m ahead,
  row 0 farthest), column ``j`` covers ``10 - j - 1 .. 10 - j`` metres to the left (columns span
  10 m left to 10 m right, column 0 leftmost): a top-down image with the ego heading up.
  A cell is occupied when an actor's box covers at least 5 % of it (5 x 5 samples per cell,
  InterFuser's 5 px/m heatmap and 5 % threshold) or holds the actor's centre (so pedestrians
  always mark a cell). An occupied cell describes the covering actor whose centre is nearest:
  ``prob = sqrt(0.5 / max(0.5, d))`` (InterFuser's formula, d = centre-to-cell-centre distance),
  ``dx, dy`` = actor centre minus cell centre (m, ego frame), ``yaw`` relative to the ego (rad,
  wrapped), full ``length`` and ``width`` (m), ``speed`` (m/s). Empty cells are all zero.
  These are physical units; :func:`interfuser_encoding` gives InterFuser's normalised channels.
* traffic info: ``light_state`` (0 none, 1 red, 2 yellow, 3 green) of the nearest signal on the
  route whose stop line is 0..``light_distance_m`` ahead of the ego centre, ``is_red_light``,
  ``stop_sign`` (a stop-sign line within ``stop_sign_distance_m``), ``at_junction`` (the ego's
  route position lies on a junction-internal lane).
* ``target_point`` (2,) float32 in the ego frame and ``command``: the next sparse route point
  (leaderboard-style: junction entries and exits plus a point every ``target_spacing_m``) not
  within ``target_reached_m``, and its high-level command with CARLA's RoadOption values
  LEFT=1, RIGHT=2, STRAIGHT=3, LANEFOLLOW=4 (lane changes are not produced: our routes
  keep their lane between junctions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipelines.sensors.base import SensorError, TensorSpec, frame_label
from pipelines.sensors.params import TargetsParams
from pipelines.sensors.scene import scene_actors
from pipelines.world.route import RoutePlan
from pipelines.world.state import ControlKind, EgoState, WorldState, wrap_angle
from pipelines.world.static_map import StaticMap

LEFT, RIGHT, STRAIGHT, LANEFOLLOW = 1, 2, 3, 4
LIGHT_NONE, LIGHT_RED, LIGHT_YELLOW, LIGHT_GREEN = 0, 1, 2, 3
DENSITY_CHANNELS = ("prob", "dx", "dy", "yaw", "length", "width", "speed")
# InterFuser's normalisation of the map attributes (det_utils.generate_det_data); the controller inverts it
ENC_OFFSET_SCALE, ENC_HALF_LENGTH_SCALE, ENC_HALF_WIDTH_SCALE, ENC_SPEED_SCALE = 3.5, 3.5, 2.0, 8.0
_SUB = 5  # samples per cell and axis


def waypoints_in_ego(ego: EgoState, waypoints, frame: str = "world", n: int = 10) -> np.ndarray:
    """The expert's waypoints (n, 2), given in the world or the ego frame, as ego-frame float32."""
    w = np.asarray(waypoints, np.float64)
    if w.shape != (n, 2):
        raise ValueError(f"expert waypoints have shape {w.shape}, expected ({n}, 2)")
    if not np.all(np.isfinite(w)):
        raise ValueError("expert waypoints are not finite")
    if frame == "world":
        ex, ey = ego.to_ego(w[:, 0], w[:, 1])
        w = np.stack([ex, ey], 1)
    elif frame != "ego":
        raise ValueError(f"waypoint frame must be 'world' or 'ego', not {frame!r}")
    return w.astype(np.float32)


def grid_centres(p: TargetsParams) -> tuple[np.ndarray, np.ndarray]:
    """Cell-centre x (ahead) per row and y (left) per column, metres in the ego frame."""
    n, c = p.grid_cells, p.cell_m
    ahead = n * c - p.grid_behind_m
    xs = ahead - (np.arange(n) + 0.5) * c
    ys = (n / 2 - np.arange(n) - 0.5) * c
    return xs, ys


def density_map(state: WorldState, static_map: StaticMap | None, p: TargetsParams) -> np.ndarray:
    """InterFuser's object density map around the ego: grid cells x 7 channels (prob, offsets, yaw, size, speed)."""
    n, cell = p.grid_cells, p.cell_m
    xs, ys = grid_centres(p)
    out = np.zeros((n, n, 7), np.float32)
    act = scene_actors(state, static_map) if static_map is not None else state.actors
    if len(act) == 0:
        return out
    e = state.ego
    ax, ay = e.to_ego(act.x, act.y)
    rel_yaw = wrap_angle(act.yaw - e.yaw)
    rad = 0.5 * np.hypot(act.length, act.width)
    x_lo, x_hi = xs[-1] - cell / 2, xs[0] + cell / 2
    y_lo, y_hi = ys[-1] - cell / 2, ys[0] + cell / 2
    cand = np.flatnonzero((ax + rad >= x_lo) & (ax - rad <= x_hi) & (ay + rad >= y_lo) & (ay - rad <= y_hi))
    if len(cand) == 0:
        return out
    off = ((np.arange(_SUB) + 0.5) / _SUB - 0.5) * cell
    cx = np.repeat(xs, n)  # cell centres, row-major
    cy = np.tile(ys, n)
    sx = (cx[:, None, None] + off[None, :, None]).repeat(_SUB, 2).reshape(n * n, -1)
    sy = (cy[:, None, None] + off[None, None, :]).repeat(_SUB, 1).reshape(n * n, -1)
    best_d = np.full(n * n, np.inf)
    best_a = np.full(n * n, -1)
    for a in cand:
        c, s = math.cos(rel_yaw[a]), math.sin(rel_yaw[a])
        dx, dy = sx - ax[a], sy - ay[a]
        inside = (np.abs(c * dx + s * dy) <= act.length[a] / 2) & (np.abs(-s * dx + c * dy) <= act.width[a] / 2)
        occ = inside.mean(1) >= 0.05
        i = int(math.floor((x_hi - ax[a]) / cell))
        j = int(math.floor((y_hi - ay[a]) / cell))
        if 0 <= i < n and 0 <= j < n:
            occ[i * n + j] = True
        d = np.hypot(ax[a] - cx, ay[a] - cy)
        upd = occ & (d < best_d)
        best_d[upd] = d[upd]
        best_a[upd] = a
    cells = np.flatnonzero(best_a >= 0)
    a = best_a[cells]
    flat = out.reshape(n * n, 7)
    flat[cells, 0] = np.sqrt(0.5 / np.maximum(0.5, best_d[cells]))
    flat[cells, 1] = ax[a] - cx[cells]
    flat[cells, 2] = ay[a] - cy[cells]
    flat[cells, 3] = rel_yaw[a]
    flat[cells, 4] = act.length[a]
    flat[cells, 5] = act.width[a]
    flat[cells, 6] = act.speed[a]
    return out


def interfuser_encoding(dmap: np.ndarray) -> np.ndarray:
    """Our physical-unit map -> InterFuser's normalised channels (det_utils.generate_det_data).

    InterFuser stores dx/3.5, dy/3.5, ((yaw/pi + 2) mod 2)/2, half-length/3.5, half-width/2, speed/8
    (CARLA extents are half sizes). Empty cells stay zero.
    """
    out = np.zeros_like(dmap)
    occ = dmap[..., 0] > 0
    out[..., 0] = dmap[..., 0]
    out[..., 1] = dmap[..., 1] / ENC_OFFSET_SCALE
    out[..., 2] = dmap[..., 2] / ENC_OFFSET_SCALE
    out[..., 3] = ((dmap[..., 3] / np.pi + 2.0) % 2.0) / 2.0
    out[..., 4] = dmap[..., 4] / 2.0 / ENC_HALF_LENGTH_SCALE
    out[..., 5] = dmap[..., 5] / 2.0 / ENC_HALF_WIDTH_SCALE
    out[..., 6] = dmap[..., 6] / ENC_SPEED_SCALE
    out[~occ] = 0.0
    return out


def light_class(state_char: str) -> int:
    """The learner's traffic-light class of a SUMO link state character."""
    if state_char in ("r", "u"):
        return LIGHT_RED
    if state_char in ("y", "Y"):
        return LIGHT_YELLOW
    if state_char in ("g", "G", "s"):
        return LIGHT_GREEN
    return LIGHT_NONE


def traffic_info(state: WorldState, plan: RoutePlan, p: TargetsParams) -> dict[str, int]:
    """The traffic-info targets of a frame: the light ahead, a stop sign ahead, in a junction."""
    s = state.ego.route_s
    light, stop = LIGHT_NONE, 0
    for c in sorted(state.controls, key=lambda c: c.s):
        d = c.s - s
        if d < 0:
            continue
        if c.kind == ControlKind.SIGNAL and light == LIGHT_NONE and d <= p.light_distance_m:
            light = light_class(c.state)
        if c.kind == ControlKind.STOP and d <= p.stop_sign_distance_m:
            stop = 1
    at_junction = int(bool(plan.span_at(s).junction)) if plan is not None and plan.spans else 0
    return {"light_state": light, "is_red_light": int(light == LIGHT_RED), "stop_sign": stop, "at_junction": at_junction}


@dataclass(frozen=True)
class RouteKeypoints:
    """The route's sparse target points with their navigation commands (what the learner is told)."""

    s: np.ndarray  # (K,) arc length
    xy: np.ndarray  # (K, 2) world
    command: np.ndarray  # (K,) int8 RoadOption


def route_keypoints(plan: RoutePlan, p: TargetsParams) -> RouteKeypoints:
    """Leaderboard-style sparse route: junction entries/exits (with the turn), a point every ``target_spacing_m``, the goal."""
    pts: list[tuple[float, int]] = []
    junctions: list[list[float]] = []
    for sp in plan.spans:
        if sp.junction:
            if junctions and junctions[-1][2] == sp.junction and abs(junctions[-1][1] - sp.s0) < 1e-6:
                junctions[-1][1] = sp.s1
            else:
                junctions.append([sp.s0, sp.s1, sp.junction])
    thr = math.radians(p.turn_threshold_deg)
    last = 0.0
    for s0, s1, _ in junctions:
        h0 = plan.point_at(max(s0 - 1.0, 0.0))[2]
        h1 = plan.point_at(min(s1 + 1.0, plan.length))[2]
        turn = wrap_angle(h1 - h0)
        cmd = LEFT if turn > thr else RIGHT if turn < -thr else STRAIGHT
        for s in np.arange(last + p.target_spacing_m, s0 - p.target_spacing_m / 2, p.target_spacing_m):
            pts.append((float(s), LANEFOLLOW))
        pts += [(s0, cmd), (s1, cmd)]
        last = s1
    for s in np.arange(last + p.target_spacing_m, plan.length - p.target_spacing_m / 2, p.target_spacing_m):
        pts.append((float(s), LANEFOLLOW))
    pts.append((plan.length, LANEFOLLOW))
    s = np.array([q[0] for q in pts])
    return RouteKeypoints(s, plan.points_at(s), np.array([q[1] for q in pts], np.int8))


def next_keypoint(state: WorldState, keypoints: RouteKeypoints, p: TargetsParams) -> int:
    """Index of the next route point more than ``target_reached_m`` of route ahead of the ego (the goal at the end)."""
    k = int(np.searchsorted(keypoints.s, state.ego.route_s + p.target_reached_m, side="right"))
    return min(k, len(keypoints.s) - 1)


def route_target(state: WorldState, keypoints: RouteKeypoints, p: TargetsParams) -> tuple[np.ndarray, int]:
    """The next route point beyond ``target_reached_m`` (ego frame, float32) and its command.

    The one target rule of the project: the learner's training targets and the closed-loop
    observation of a sensor agent both come from here.
    """
    k = next_keypoint(state, keypoints, p)
    ex, ey = state.ego.to_ego(keypoints.xy[k, 0], keypoints.xy[k, 1])
    return np.array([ex, ey], np.float32), int(keypoints.command[k])


class LearnerTargets:
    """All targets of one frame; needs the route and the expert's waypoints besides the world."""

    def __init__(self, params: TargetsParams):
        self.params = params
        self._kp: tuple[int, RoutePlan, RouteKeypoints] | None = None

    def spec(self) -> dict[str, TensorSpec]:
        n = self.params.grid_cells
        return {"waypoints": TensorSpec((self.params.n_waypoints, 2), "float32"),
                "density_map": TensorSpec((n, n, 7), "float32"),
                "target_point": TensorSpec((2,), "float32")}

    SCALARS = {"light_state": "int8", "is_red_light": "bool", "stop_sign": "bool", "at_junction": "bool", "command": "int8"}

    def keypoints(self, plan: RoutePlan) -> RouteKeypoints:
        if self._kp is None or self._kp[1] is not plan:
            self._kp = (id(plan), plan, route_keypoints(plan, self.params))
        return self._kp[2]

    def compute(self, state: WorldState, static_map: StaticMap | None, plan: RoutePlan, expert_waypoints,
                waypoint_frame: str = "world") -> dict:
        if plan is None:
            raise SensorError(f"frame {frame_label(state)}: no route plan for the targets")
        try:
            wp = waypoints_in_ego(state.ego, expert_waypoints, waypoint_frame, self.params.n_waypoints)
        except ValueError as e:
            raise SensorError(f"frame {frame_label(state)}: {e}") from None
        tp, cmd = route_target(state, self.keypoints(plan), self.params)
        return {"waypoints": wp, "density_map": density_map(state, static_map, self.params), "target_point": tp,
                "command": cmd, **traffic_info(state, plan, self.params)}
