"""GNSS, IMU and speedometer from the ego's state.

Noise is seeded from (the sensor's seed, the town, the frame's step), so a frame renders
the same every time and a counterfactual of a frame sees the same noise as its anchor
(only the edit differs between the two).
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from pipelines.sensors.base import Sensor, SensorError, TensorSpec, frame_label
from pipelines.sensors.params import GnssParams, ImuParams
from pipelines.world.state import WorldState, wrap_angle
from pipelines.world.static_map import StaticMap


def frame_rng(seed: int, state: WorldState) -> np.random.Generator:
    """The noise generator of one frame: the same for the same seed, town and step."""
    return np.random.default_rng([seed, zlib.crc32(state.town.encode()), max(int(state.step), 0)])


def _finite(state: WorldState, name: str, values) -> None:
    if not all(math.isfinite(v) for v in values):
        raise SensorError(f"frame {frame_label(state)}: {name} input is not finite: {values}")


class Gnss(Sensor):
    """``gnss`` (3,) float64: x, y (world metres, noisy) and compass heading (rad, CCW from east, noisy)."""

    name = "gnss"

    def __init__(self, params: GnssParams):
        self.params = params

    def spec(self) -> dict[str, TensorSpec]:
        return {"gnss": TensorSpec((3,), "float64")}

    def render(self, state: WorldState, static_map: StaticMap | None = None) -> dict[str, np.ndarray]:
        e = state.ego
        _finite(state, "ego pose", (e.x, e.y, e.yaw))
        n = frame_rng(self.params.seed, state).standard_normal(3)
        p = self.params
        return {"gnss": np.array([e.x + p.noise_std_m * n[0], e.y + p.noise_std_m * n[1],
                                  wrap_angle(e.yaw + math.radians(p.heading_noise_std_deg) * n[2])], np.float64)}


class Imu(Sensor):
    """``imu`` (3,) float32: longitudinal and lateral acceleration (m/s^2, ego frame) and yaw rate (rad/s)."""

    name = "imu"

    def __init__(self, params: ImuParams):
        self.params = params

    def spec(self) -> dict[str, TensorSpec]:
        return {"imu": TensorSpec((3,), "float32")}

    def render(self, state: WorldState, static_map: StaticMap | None = None) -> dict[str, np.ndarray]:
        e = state.ego
        _finite(state, "ego motion", (e.accel, e.yaw_rate, e.speed))
        n = frame_rng(self.params.seed, state).standard_normal(3)
        p = self.params
        lateral = e.speed * e.yaw_rate  # centripetal
        return {"imu": np.array([e.accel + p.accel_noise_std * n[0], lateral + p.accel_noise_std * n[1],
                                 e.yaw_rate + p.gyro_noise_std * n[2]], np.float32)}


class Speedometer(Sensor):
    """``speed`` (1,) float32, m/s (exact, like CARLA's speedometer pseudo-sensor)."""

    name = "speed"

    def spec(self) -> dict[str, TensorSpec]:
        return {"speed": TensorSpec((1,), "float32")}

    def render(self, state: WorldState, static_map: StaticMap | None = None) -> dict[str, np.ndarray]:
        _finite(state, "ego speed", (state.ego.speed,))
        return {"speed": np.array([state.ego.speed], np.float32)}
