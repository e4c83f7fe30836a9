"""The one interface every sensor and target renderer implements (HighwayEnv's observation types in spirit).

A sensor is a small pure object configured from params: ``spec()`` says which arrays it
produces (name -> shape, dtype), ``render(state, static_map)`` produces them from one
frame of privileged truth. Output names are prefixed with the sensor's name so a suite
of sensors gives one flat dict, which is also the dataset row's tensor columns.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from pipelines.world.state import WorldState
from pipelines.world.static_map import StaticMap


class SensorError(ValueError):
    """A frame a sensor cannot render (names the frame and what is wrong)."""


@dataclass(frozen=True)
class TensorSpec:
    """The shape and dtype of one sensor output (a variable first dimension for point clouds)."""

    shape: tuple[int, ...]
    dtype: str  # numpy dtype name

    @property
    def variable(self) -> bool:
        """A leading -1 means a variable number of rows (e.g. LiDAR points)."""
        return bool(self.shape) and self.shape[0] == -1

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.shape else 1

    def check(self, name: str, arr: np.ndarray) -> np.ndarray:
        shape_ok = (arr.ndim == len(self.shape) and arr.shape[1:] == self.shape[1:]) if self.variable else arr.shape == self.shape
        if not shape_ok or arr.dtype != np.dtype(self.dtype):
            raise SensorError(f"{name}: got {arr.dtype}{arr.shape}, spec says {self.dtype}{self.shape}")
        return arr


def frame_label(state: WorldState) -> str:
    """A frame's name in error messages (town, step, time)."""
    return f"{state.town} step {state.step} (t={state.time:.2f}s)"


def require_map(state: WorldState, static_map: StaticMap | None) -> StaticMap:
    """The static map of the frame's town, or a ``SensorError`` when it is missing or of another town."""
    if static_map is None:
        raise SensorError(f"frame {frame_label(state)}: the town map of {state.town!r} is missing")
    if static_map.town != state.town:
        raise SensorError(f"frame {frame_label(state)}: static map is of town {static_map.town!r}, the frame is in {state.town!r}")
    return static_map


class Sensor(ABC):
    """A renderer of one sensor: its output specs and what it sees in a world state."""

    name: str

    @abstractmethod
    def spec(self) -> dict[str, TensorSpec]:
        """Output name -> shape and dtype."""

    @abstractmethod
    def render(self, state: WorldState, static_map: StaticMap) -> dict[str, np.ndarray]:
        """One frame -> arrays matching :meth:`spec`."""
