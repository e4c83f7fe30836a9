"""The ego's own vehicle model: a kinematic bicycle driven by steer, throttle and brake.

SUMO only places the ego (``moveToXY`` every step); where it goes is decided here,
so the ego can cut a corner, leave its lane or the road, like a CARLA car.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pipelines.world.state import Control, EgoState, wrap_angle


@dataclass(frozen=True)
class VehicleModel:
    """The ego's kinematic bicycle with a simple powertrain: steer, throttle and brake to motion."""

    wheelbase: float = 2.9  # m
    max_steer: float = 0.6  # rad of front-wheel angle at steer = +-1
    max_accel: float = 3.5  # m/s^2 at full throttle, standing still
    max_decel: float = 8.0  # m/s^2 at full brake
    drag: float = 0.02  # 1/s: speed-proportional resistance, caps the top speed
    max_speed: float = 20.0  # m/s
    steer_rate: float = 4.0  # rad/s the wheels can turn

    def pursuit_steer(self, lx: float, ly: float) -> float:
        """Pure pursuit: the steer in [-1, 1] whose wheel angle puts the rear axle on a circle through the aim point
        ``(lx, ly)``, metres ahead of and left of the point the circle starts from (the rear axle for the expert and
        the learner; the expert's and the learner's steering law)."""
        wheel = math.atan(2.0 * self.wheelbase * ly / max(lx * lx + ly * ly, 1e-6))
        return max(-1.0, min(1.0, wheel / self.max_steer))

    def step(self, ego: EgoState, control: Control, dt: float) -> EgoState:
        """Advance the ego by ``dt`` seconds under ``control`` (rear-axle bicycle, centre reported)."""
        target = max(-1.0, min(1.0, control.steer)) * self.max_steer
        dsteer = max(-self.steer_rate * dt, min(self.steer_rate * dt, target - ego.steer))
        steer = ego.steer + dsteer
        throttle = max(0.0, min(1.0, control.throttle))
        brake = max(0.0, min(1.0, control.brake))
        accel = throttle * self.max_accel * (1.0 - ego.speed / self.max_speed) - brake * self.max_decel - self.drag * ego.speed
        speed = max(0.0, ego.speed + accel * dt)
        accel = (speed - ego.speed) / dt
        v = 0.5 * (speed + ego.speed)
        yaw_rate = v * math.tan(steer) / self.wheelbase
        yaw = ego.yaw + yaw_rate * dt
        mid = ego.yaw + 0.5 * yaw_rate * dt
        # the reported position is the box centre, half a wheelbase ahead of the rear axle
        half = 0.5 * self.wheelbase
        rx = ego.x - half * math.cos(ego.yaw) + v * dt * math.cos(mid)
        ry = ego.y - half * math.sin(ego.yaw) + v * dt * math.sin(mid)
        return EgoState(
            x=rx + half * math.cos(yaw), y=ry + half * math.sin(yaw), yaw=wrap_angle(yaw), speed=speed,
            accel=accel, yaw_rate=yaw_rate, steer=steer, length=ego.length, width=ego.width, height=ego.height,
            route_s=ego.route_s, lateral=ego.lateral,
        )
