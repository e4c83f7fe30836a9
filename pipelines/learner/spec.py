"""What the learner reads and predicts: its input spec and the one transform from sensors to model inputs.

The same :func:`model_inputs` turns a batch of dataset rows (training) and a single
sensor observation (closed loop) into the model's tensors, so the learner sees one
distribution at train and test time.

Model inputs (float32, batch first):

* ``<camera>``: (B, 3, H, W) in [0, 1] for every camera of the spec (rendered ``<camera>_rgb``, HWC uint8);
* ``lidar``: (B, 2, R, C), the LiDAR bird's-eye histogram ``lidar_bev`` / ``lidar_hist_max``;
* ``measurements``: (B, 1 + n_commands): speed / speed_scale, then the command one-hot (RoadOption 1..n); without
  the speed input (``speed_input`` False) the one-hot alone, (B, n_commands);
* ``target_point``: (B, 2), the next route target in the ego frame (x forward, y left), metres.

Model outputs (:data:`OUTPUT_KEYS`): ``waypoints`` (B, n_waypoints, 2) ego-frame metres; ``density_map``
(B, grid_cells, grid_cells, 7) with channel 0 a logit of the occupancy probability and 1..6 InterFuser's
normalised attributes (:func:`pipelines.sensors.targets.interfuser_encoding`); ``light``
(B, 4) logits of none / red / yellow / green; ``stop_sign`` (B,) and ``junction`` (B,) logits.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from pipelines.learner.params import InputsParams
from pipelines.sensors.dataset import SHARD_FORMAT
from pipelines.sensors.params import SensorsParams

OUTPUT_KEYS = ("waypoints", "density_map", "light", "stop_sign", "junction")
N_LIGHT_CLASSES = 4  # pipelines.sensors.targets: LIGHT_NONE, LIGHT_RED, LIGHT_YELLOW, LIGHT_GREEN


class SpecError(ValueError):
    """Data, a checkpoint or a sensor suite that does not match the learner's input spec (the message names both)."""


@dataclass(frozen=True)
class InputSpec:
    """The shapes the model is built for; recorded in every checkpoint and checked against data and sensors."""

    cameras: tuple[tuple[str, int, int], ...]  # (name, height, width)
    lidar_shape: tuple[int, int, int] | None  # (2, rows, cols) or None without LiDAR
    lidar_hist_max: int
    n_commands: int
    speed_scale: float
    n_waypoints: int
    grid_cells: int
    shard_format: str = SHARD_FORMAT
    # where the LiDAR BEV and the density map lie in the ego frame (metres), so the map head reads the BEV at the
    # map's own cells; the defaults are the default sensors' (a spec saved without them had these)
    lidar_extent: tuple[float, float, float, float] = (-4.0, 28.0, -16.0, 16.0)  # BEV x_min, x_max, y_min, y_max
    map_cell_m: float = 1.0
    map_behind_m: float = 2.0
    speed_input: bool = True  # the ego's speed among the measurements (a spec saved without it had it)

    @property
    def map_extent(self) -> tuple[float, float, float, float]:
        """The density map's x_min, x_max, y_min, y_max (ego frame, m): row 0 at x_max, column 0 at y_max."""
        span = self.grid_cells * self.map_cell_m
        return (-self.map_behind_m, span - self.map_behind_m, -span / 2, span / 2)

    @property
    def measurement_dim(self) -> int:
        return int(self.speed_input) + self.n_commands

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict) -> InputSpec:
        d = dict(d)
        d["cameras"] = tuple(tuple(c) for c in d["cameras"])
        d["lidar_shape"] = tuple(d["lidar_shape"]) if d["lidar_shape"] is not None else None
        if "lidar_extent" in d:
            d["lidar_extent"] = tuple(float(v) for v in d["lidar_extent"])
        return cls(**d)

    def describe(self) -> str:
        cams = ", ".join(f"{n} {h}x{w}" for n, h, w in self.cameras)
        lidar = f"LiDAR BEV {self.lidar_shape[1]}x{self.lidar_shape[2]}" if self.lidar_shape else "no LiDAR"
        speed = "" if self.speed_input else "; no speed input"
        return (f"{cams}; {lidar}{speed}; {self.n_waypoints} waypoints; map {self.grid_cells}x{self.grid_cells}; "
                f"{self.shard_format}")

    def sensor_keys(self) -> tuple[str, ...]:
        """The rendered arrays the model needs."""
        return tuple(f"{n}_rgb" for n, _, _ in self.cameras) + (("lidar_bev",) if self.lidar_shape else ())


def input_spec(sensors: SensorsParams, inputs: InputsParams) -> InputSpec:
    """The spec of a learner reading the ``inputs`` (cameras, LiDAR, speed) as the ``sensors`` params render them."""
    cameras = inputs.cameras
    by_name = {c.name: c for c in sensors.all_cameras()}
    missing = [c for c in cameras if c not in by_name]
    if missing:
        raise SpecError(f"learner cameras {missing} are not rendered (sensors cameras: {', '.join(by_name)})")
    lp = sensors.lidar
    return InputSpec(cameras=tuple((c, by_name[c].height, by_name[c].width) for c in cameras),
                     lidar_shape=(2, *lp.bev_shape) if inputs.lidar else None, lidar_hist_max=lp.bev_hist_max,
                     n_commands=inputs.n_commands, speed_scale=inputs.speed_scale, n_waypoints=sensors.targets.n_waypoints,
                     grid_cells=sensors.targets.grid_cells,
                     lidar_extent=(lp.bev_x_min, lp.bev_x_max, lp.bev_y_min, lp.bev_y_max),
                     map_cell_m=sensors.targets.cell_m, map_behind_m=sensors.targets.grid_behind_m,
                     speed_input=inputs.speed)


def check_data_spec(spec: InputSpec, tensor_specs: dict, where: str) -> None:
    """Refuse a dataset whose tensors do not have the shapes the spec was built for."""
    want = {f"{n}_rgb": (h, w, 3) for n, h, w in spec.cameras}
    if spec.lidar_shape:
        want["lidar_bev"] = spec.lidar_shape
    want["waypoints"] = (spec.n_waypoints, 2)
    want["density_map"] = (spec.grid_cells, spec.grid_cells, 7)
    want["target_point"] = (2,)
    for key, shape in want.items():
        got = tensor_specs.get(key)
        if got is None:
            raise SpecError(f"{where}: has no {key!r} tensor, which the learner ({spec.describe()}) needs")
        if tuple(got.shape) != tuple(shape):
            raise SpecError(f"{where}: {key} has shape {tuple(got.shape)}, the learner ({spec.describe()}) expects {shape}")


def model_inputs(batch: dict, spec: InputSpec) -> dict[str, torch.Tensor]:
    """Batched sensors and measurements -> model inputs (see the module docstring).

    ``batch`` holds ``<camera>_rgb`` (B, H, W, 3) uint8, ``lidar_bev`` (B, 2, R, C) uint8, ``speed`` (B,) or (B, 1)
    m/s, ``command`` (B,) RoadOption and ``target_point`` (B, 2), as tensors or numpy arrays.
    """
    need = [*spec.sensor_keys(), "speed", "command", "target_point"]
    missing = [k for k in need if k not in batch]
    if missing:
        raise SpecError(f"the learner ({spec.describe()}) needs {missing}, which the input does not have")
    out: dict[str, torch.Tensor] = {}
    for name, h, w in spec.cameras:
        img = torch.as_tensor(batch[f"{name}_rgb"])
        if tuple(img.shape[1:]) != (h, w, 3):
            raise SpecError(f"camera {name}: got images of shape {tuple(img.shape[1:])}, the learner expects {(h, w, 3)}")
        out[name] = img.permute(0, 3, 1, 2).float().div_(255.0)
    if spec.lidar_shape:
        bev = torch.as_tensor(batch["lidar_bev"])
        if tuple(bev.shape[1:]) != tuple(spec.lidar_shape):
            raise SpecError(f"lidar_bev: got shape {tuple(bev.shape[1:])}, the learner expects {spec.lidar_shape}")
        out["lidar"] = bev.float().div_(float(spec.lidar_hist_max))
    speed = torch.as_tensor(batch["speed"], dtype=torch.float32).reshape(-1, 1)
    cmd = torch.as_tensor(batch["command"]).long().reshape(-1)
    onehot = torch.zeros(len(cmd), spec.n_commands)
    valid = (cmd >= 1) & (cmd <= spec.n_commands)
    onehot[valid.nonzero().squeeze(1), cmd[valid] - 1] = 1.0
    out["measurements"] = torch.cat([speed / spec.speed_scale, onehot], 1) if spec.speed_input else onehot
    out["target_point"] = torch.as_tensor(batch["target_point"], dtype=torch.float32).reshape(-1, 2)
    return out


def model_targets(batch: dict) -> dict[str, torch.Tensor]:
    """Batched dataset rows -> the loss targets: waypoints, InterFuser-encoded density map, traffic classes."""
    from pipelines.sensors.targets import interfuser_encoding

    dmap = np.asarray(batch["density_map"], np.float32)
    return {
        "waypoints": torch.as_tensor(batch["waypoints"], dtype=torch.float32),
        "density_map": torch.from_numpy(interfuser_encoding(dmap)),
        "light": torch.as_tensor(batch["light_state"]).long().reshape(-1),
        "stop_sign": torch.as_tensor(batch["stop_sign"]).float().reshape(-1),
        "junction": torch.as_tensor(batch["at_junction"]).float().reshape(-1),
    }
