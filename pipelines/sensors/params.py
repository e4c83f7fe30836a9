"""Params of the render stage (``sensors`` section of params.yaml).

Defaults are the production values. Mounts follow the CARLA leaderboard agents that
InterFuser uses (cameras at x=1.3 m, z=2.3 m; LiDAR at x=1.3 m, z=2.5 m), in the ego
frame (x forward, y left, z up from the ground, origin under the ego's centre).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pipelines.base import Strict, TaskRunnerParams


class CameraParams(Strict):
    """One camera: name, resolution, field of view and mounting."""

    name: str = Field("front", pattern=r"^[a-z][a-z0-9_]*$")
    width: int = Field(320, ge=16, le=4096)
    height: int = Field(240, ge=16, le=4096)
    fov_deg: float = Field(100.0, gt=10, lt=170, description="horizontal field of view")
    x: float = 1.3
    y: float = 0.0
    z: float = Field(2.3, gt=0)
    yaw_deg: float = Field(0.0, description="CCW from the ego's heading: +60 looks left")
    pitch_deg: float = Field(0.0, ge=-60, le=60, description="positive looks up")
    max_distance: float = Field(150.0, gt=1, description="far clip plane and static-map culling radius, m")
    semantic: bool = Field(False, description="also output the semantic class image")


class LidarParams(Strict):
    """The LiDAR: channels, field of view, range, rate, mounting and its BEV grid."""

    channels: int = Field(32, ge=1, le=256)
    upper_fov_deg: float = 10.0
    lower_fov_deg: float = -30.0
    range_m: float = Field(85.0, gt=1)
    rotation_hz: float = Field(10.0, gt=0, description="one full sweep per frame; with points_per_second sets the azimuth steps")
    points_per_second: int = Field(327_680, gt=0)
    x: float = 1.3
    y: float = 0.0
    z: float = Field(2.5, gt=0)
    # InterFuser-style bird's-eye histogram (two height bins, counts clipped at hist_max)
    bev_x_min: float = -4.0
    bev_x_max: float = 28.0
    bev_y_min: float = -16.0
    bev_y_max: float = 16.0
    bev_cell_m: float = Field(0.25, gt=0)
    bev_split_height: float = Field(0.5, description="points at or below this height above ground go to bin 0")
    bev_hist_max: int = Field(5, ge=1, le=255)
    keep_points: bool = Field(False, description="store the point cloud in the dataset (large)")

    @property
    def azimuth_steps(self) -> int:
        return max(int(round(self.points_per_second / (self.rotation_hz * self.channels))), 8)

    @property
    def bev_shape(self) -> tuple[int, int]:
        return (int(round((self.bev_x_max - self.bev_x_min) / self.bev_cell_m)),
                int(round((self.bev_y_max - self.bev_y_min) / self.bev_cell_m)))

    @model_validator(mode="after")
    def _check(self):
        if self.upper_fov_deg <= self.lower_fov_deg:
            raise ValueError("upper_fov_deg must be above lower_fov_deg")
        if self.bev_x_max <= self.bev_x_min or self.bev_y_max <= self.bev_y_min:
            raise ValueError("empty BEV extent")
        return self


class GnssParams(Strict):
    """GNSS noise."""

    noise_std_m: float = Field(0.5, ge=0)
    heading_noise_std_deg: float = Field(1.0, ge=0)
    seed: int = 11


class ImuParams(Strict):
    """IMU noise."""

    accel_noise_std: float = Field(0.05, ge=0, description="m/s^2")
    gyro_noise_std: float = Field(0.005, ge=0, description="rad/s")
    seed: int = 13


class TargetsParams(Strict):
    """The learner's targets: waypoints, the density map grid, the traffic-info distances."""

    n_waypoints: int = Field(10, ge=1)
    grid_cells: int = Field(20, ge=2, description="density map is grid_cells x grid_cells")
    cell_m: float = Field(1.0, gt=0)
    grid_behind_m: float = Field(2.0, ge=0, description="InterFuser's map spans 2 m behind to 18 m ahead")
    light_distance_m: float = Field(30.0, gt=0, description="a signal farther than this does not affect the ego yet")
    stop_sign_distance_m: float = Field(6.0, gt=0, description="the stop_sign target marks the last metres before the line, where the learner must stop")
    target_spacing_m: float = Field(50.0, gt=1, description="spacing of the sparse route points (leaderboard downsampling)")
    target_reached_m: float = Field(7.5, gt=0, description="a route point closer than this is considered passed")
    turn_threshold_deg: float = Field(30.0, gt=0)


class PoseShiftParams(Strict):
    """Recovery views (``pipelines/sensors/pose_shift.py``): a share of a source's frames rendered from the ego
    shifted sideways and turned, labelled by the expert's waypoints re-expressed from there."""

    share: float = Field(0.0, ge=0, le=1, description="share of the frames rendered shifted (they replace the logged "
                                                      "view: the frame count stays); 0 = off")
    sources: list[Literal["step1", "step2"]] = Field(["step1"], description="the logs whose frames may be shifted "
                                                                            "(step1: the pre-training data)")
    min_lateral_m: float = Field(0.3, ge=0, description="a shift is at least this far to either side ...")
    max_lateral_m: float = Field(1.5, gt=0, description="... and at most this far")
    max_yaw_deg: float = Field(12.0, ge=0, le=45, description="and turned uniformly within +- this")
    clearance_m: float = Field(0.3, ge=0, description="the shifted footprint stays this clear of actors, buildings and poles")
    max_outside_share: float = Field(0.5, ge=0, le=1, description="share of the shifted footprint allowed off the drivable area")
    tries: int = Field(4, ge=1, description="draws per frame before it keeps its logged pose")
    seed: int = 0

    @model_validator(mode="after")
    def _range(self):
        if self.min_lateral_m > self.max_lateral_m:
            raise ValueError(f"min_lateral_m {self.min_lateral_m} exceeds max_lateral_m {self.max_lateral_m}")
        return self


class SensorsParams(Strict):
    """Section ``sensors``: the cameras, the LiDAR, the ego sensors, the targets and the render fan-out."""

    cameras: list[CameraParams] = [CameraParams()]
    side_cameras: bool = Field(False, description="add InterFuser's left/right cameras (yaw +-60 deg)")
    side_width: int = Field(160, ge=16)
    side_height: int = Field(120, ge=16)
    camera_backend: Literal["auto", "gl", "numba"] = "auto"
    lidar: LidarParams = LidarParams()
    gnss: GnssParams = GnssParams()
    imu: ImuParams = ImuParams()
    targets: TargetsParams = TargetsParams()
    shard_batch_rows: int = Field(32, ge=1, description="rows per Arrow record batch inside a shard")
    compression: Literal["none", "lz4", "zstd"] = Field(
        "none", description="Arrow IPC buffer compression; 'none' keeps shards zero-copy memory-mappable")
    sources: list[Literal["step1", "step2", "cf", "random"]] = Field(
        ["step1", "step2", "cf"], description="which logs to render (a source whose directory is absent is skipped; "
        "random: the random-edit control of the CFs, rendered on request)")
    cf_valid_only: bool = Field(True, description="render only valid CFs (the expert's decision changed as proposed, "
                                                 "and not on the null edit); "
                                                 "false renders every CF with an edited world state")
    pose_shift: PoseShiftParams = PoseShiftParams()
    task_runner: TaskRunnerParams = TaskRunnerParams()

    @model_validator(mode="after")
    def _unique_cameras(self):
        names = [c.name for c in self.all_cameras()]
        if len(set(names)) != len(names):
            raise ValueError(f"camera names must be unique: {names}")
        return self

    def all_cameras(self) -> list[CameraParams]:
        cams = list(self.cameras)
        if self.side_cameras:
            base = self.cameras[0] if self.cameras else CameraParams()
            for name, yaw in (("left", 60.0), ("right", -60.0)):
                cams.append(base.model_copy(update=dict(name=name, yaw_deg=yaw, width=self.side_width,
                                                        height=self.side_height, semantic=False)))
        return cams
