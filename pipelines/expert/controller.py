"""The expert's controller: a P law on speed with an exact feed-forward, and pure pursuit from the rear axle.

No integrator, so the expert stays a pure function of state, route and memory.
"""

from __future__ import annotations

import math

import numpy as np

from pipelines.expert.corridor import EgoOnRoute
from pipelines.expert.envelope import Binding
from pipelines.expert.params import ExpertParams
from pipelines.world.kinematics import VehicleModel
from pipelines.world.route import RoutePlan


def desired_accel(binding: Binding, ego: EgoOnRoute, p: ExpertParams) -> float:
    """The acceleration towards the target speed; braking to stop at the binding point in the final approach."""
    v = ego.speed
    a_des = p.speed_gain * (binding.target - v)
    if binding.ends_in_stop and v > 0.0:
        d_bind = binding.s - ego.front_s
        if d_bind <= 0.05:
            a_des = -p.max_decel
        elif d_bind < p.final_approach_m:
            a_des = min(a_des, -v * v / (2.0 * d_bind))
    if binding.target < 0.05 and v < 0.5:
        a_des = -p.max_decel  # hold at standstill
    return float(np.clip(a_des, -p.max_decel, p.max_accel))


def pedals(a_des: float, v: float, vm: VehicleModel) -> tuple[float, float]:
    """Invert the vehicle model: the throttle or brake that yields ``a_des`` at speed ``v``."""
    drag = vm.drag * v
    if a_des >= -drag:
        room = vm.max_accel * max(1.0 - v / vm.max_speed, 1e-3)
        return float(min(max((a_des + drag) / room, 0.0), 1.0)), 0.0
    return 0.0, float(min(max(-(a_des + drag) / vm.max_decel, 0.0), 1.0))


def pure_pursuit_steer(ego: EgoOnRoute, plan: RoutePlan, p: ExpertParams, vm: VehicleModel) -> float:
    """Steering in [-1, 1] towards the route point a speed-dependent look-ahead beyond the rear axle."""
    e, v = ego.state, ego.speed
    hw = 0.5 * vm.wheelbase
    cy, sy = math.cos(e.yaw), math.sin(e.yaw)
    rx, ry = e.x - hw * cy, e.y - hw * sy
    ld = min(p.lookahead_base_m + p.lookahead_gain_s * v, p.lookahead_max_m)
    s_t = ego.centre_s - hw + ld
    if s_t <= plan.length:
        tx, ty, _ = plan.point_at(s_t)
    else:  # past the end: extend along the final heading
        ex, ey, eh = plan.point_at(plan.length)
        tx, ty = ex + (s_t - plan.length) * math.cos(eh), ey + (s_t - plan.length) * math.sin(eh)
    lx = cy * (tx - rx) + sy * (ty - ry)
    ly = -sy * (tx - rx) + cy * (ty - ry)
    return vm.pursuit_steer(lx, ly)
