"""Recovery views: a frame rendered from the ego shifted sideways and turned off its logged pose.

The expert's waypoints lie on the route ahead of it (``pipelines.expert.envelope.planned_waypoints``), so
re-expressed in the shifted ego's frame they lead back to the lane: the label a learner a metre off its line
needs, and a state the expert's own drive (even under DART noise, which stops at ``collect.noise.max_lateral_m``
and near junctions) seldom shows. The views, the LiDAR, the object map and the target point are all made from
the shifted pose; speed, IMU, traffic info and the expert's speed profile stay those of the logged frame. A shift
is drawn per frame from a seed of its own (``seed``, route, frame), so a re-render gives the same rows; a draw
whose footprint would touch an actor, a building or a pole, or leave the drivable area beyond
``max_outside_share``, is drawn again, up to ``tries`` times, and the frame keeps its logged pose if none fits.
"""

from __future__ import annotations

import dataclasses
import math
import zlib

import numpy as np

from pipelines.sensors.params import PoseShiftParams
from pipelines.sensors.scene import scene_actors
from pipelines.world.geometry import Box, PolygonSet, box_contacts, footprint_outside_fraction
from pipelines.world.state import EgoState, WorldState, wrap_angle
from pipelines.world.static_map import StaticMap


@dataclasses.dataclass(frozen=True)
class PoseShift:
    """A shift of the ego in its own frame: ``lateral_m`` to the left (negative: right), then ``yaw_rad`` CCW."""

    lateral_m: float = 0.0
    yaw_rad: float = 0.0

    @property
    def is_none(self) -> bool:
        return self.lateral_m == 0.0 and self.yaw_rad == 0.0


def shifted_ego(ego: EgoState, shift: PoseShift) -> EgoState:
    """The ego moved ``lateral_m`` along its left axis and turned by ``yaw_rad`` (its route offset follows)."""
    x, y = ego.to_world(0.0, shift.lateral_m)
    return dataclasses.replace(ego, x=float(x), y=float(y), yaw=float(wrap_angle(ego.yaw + shift.yaw_rad)),
                               lateral=ego.lateral + shift.lateral_m)


def frame_rng(seed: int, route_id: str, frame: int) -> np.random.Generator:
    """The random stream of one frame's shift: the same (seed, route, frame) draws the same shift in any process."""
    return np.random.default_rng([seed, zlib.crc32(route_id.encode()), frame])


class PoseShifter:
    """Draws the recovery shifts of one town's frames (the buildings' index and the poles' array built once per map)."""

    def __init__(self, params: PoseShiftParams, static_map: StaticMap):
        self.params = params
        self.static_map = static_map
        self.buildings = PolygonSet(static_map.buildings)
        self.poles = np.asarray(static_map.poles, dtype=np.float64).reshape(-1, 4)

    def fits(self, ego: EgoState, state: WorldState) -> bool:
        """Is the shifted ego clear of every actor, building and pole by ``clearance_m``, and on the road enough?"""
        p = self.params
        if box_contacts(Box.of(ego).grown(p.clearance_m), scene_actors(state, self.static_map), self.buildings, self.poles):
            return False
        return footprint_outside_fraction(Box.of(ego), self.static_map.drivable) <= p.max_outside_share

    def draw(self, state: WorldState, route_id: str, frame: int) -> PoseShift:
        """The shift of this frame: none for a frame outside ``share`` or where no draw fits."""
        p = self.params
        rng = frame_rng(p.seed, route_id, frame)
        if p.share <= 0 or rng.random() >= p.share:
            return PoseShift()
        for _ in range(p.tries):
            side = 1.0 if rng.random() < 0.5 else -1.0
            shift = PoseShift(side * rng.uniform(p.min_lateral_m, p.max_lateral_m),
                              math.radians(rng.uniform(-p.max_yaw_deg, p.max_yaw_deg)))
            if self.fits(shifted_ego(state.ego, shift), state):
                return shift
        return PoseShift()


def apply_shift(state: WorldState, waypoints_ego: np.ndarray, shift: PoseShift) -> tuple[WorldState, np.ndarray]:
    """The state with the shifted ego, and the logged ego-frame waypoints re-expressed in its frame."""
    if shift.is_none:
        return state, np.asarray(waypoints_ego, np.float64)
    wx, wy = state.ego.to_world(waypoints_ego[:, 0], waypoints_ego[:, 1])
    ego = shifted_ego(state.ego, shift)
    ex, ey = ego.to_ego(wx, wy)
    return dataclasses.replace(state, ego=ego), np.stack([ex, ey], 1)
