"""The InterFuser-style learner: conv stems -> transformer encoder -> query decoder -> map, traffic and waypoint heads.

Every sensor of the :class:`~pipelines.learner.spec.InputSpec` (each camera, the LiDAR BEV) has its
own conv stem whose feature map becomes tokens, tagged with a learned sensor embedding and a learned
2-D (row + column) positional embedding; each view also contributes one global token (the mean of its
tokens plus a learned embedding), and the measurements one more token. A transformer encoder mixes all
tokens; a transformer decoder reads them with learned queries:

* ``(grid_cells // map_block) ** 2`` map queries; map query ``k`` predicts the ``map_block x map_block``
  block of cells at block row ``k // (grid_cells // map_block)`` and block column ``k % (grid_cells // map_block)``
  of the density map (cell ``(i, j)`` is row ``i``, column ``j`` as in :mod:`pipelines.sensors.targets`:
  row 0 farthest ahead, column 0 leftmost);
* one traffic query: light (4 logits), stop sign and junction (one logit each);
* ``n_waypoints`` waypoint queries, read in order by InterFuser's GRU waypoint predictor, whose initial
  state comes from the target point and whose per-step offsets are summed into ego-frame waypoints (m).

Outputs are exactly :data:`~pipelines.learner.spec.OUTPUT_KEYS`; see :mod:`pipelines.learner.spec`.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn

from pipelines.learner.params import ModelSize
from pipelines.learner.spec import N_LIGHT_CLASSES, InputSpec, SpecError

MAP_CHANNELS = 7  # prob logit, dx, dy, yaw, length, width, speed (pipelines.sensors.targets.DENSITY_CHANNELS)
LIDAR_KEY = "lidar"
MEASUREMENTS_KEY = "measurements"
TARGET_POINT_KEY = "target_point"


def _embedding(*shape: int) -> nn.Parameter:
    """A learned embedding, small so it does not swamp the content it is added to."""
    return nn.Parameter(torch.randn(*shape) * 0.02)


class SensorTokens(nn.Module):
    """One view's conv stem: an image (B, C, H, W) -> its tokens (B, h*w, width) and its global token (B, 1, width)."""

    def __init__(self, in_channels: int, height: int, width: int, size: ModelSize):
        super().__init__()
        stages: list[nn.Module] = []
        channels = in_channels
        for out in size.stem_channels:
            # GroupNorm, not BatchNorm: the closed loop runs batch 1, so no statistic may depend on the batch
            stages += [nn.Conv2d(channels, out, 3, stride=2, padding=1, bias=False),
                       nn.GroupNorm(math.gcd(8, out), out), nn.ReLU(inplace=True)]
            channels = out
            height, width = (height + 1) // 2, (width + 1) // 2  # a stride-2 3x3 conv with padding 1
        stages.append(nn.Conv2d(channels, size.width, 1))
        self.stem = nn.Sequential(*stages)
        self.token_shape = (height, width)
        self.sensor_embedding = _embedding(size.width)
        self.row_embedding = _embedding(height, 1, size.width)
        self.col_embedding = _embedding(1, width, size.width)
        self.global_embedding = _embedding(size.width)

    def forward(self, image: Tensor) -> tuple[Tensor, Tensor]:
        """The view's positioned tokens and its global token."""
        features = self.stem(image).flatten(2).transpose(1, 2)  # (B, h*w, width), row-major over the feature map
        position = (self.row_embedding + self.col_embedding).flatten(0, 1)
        tokens = features + position + self.sensor_embedding
        global_token = features.mean(1, keepdim=True) + self.global_embedding
        return tokens, global_token


class GRUWaypoints(nn.Module):
    """InterFuser's GRU waypoint predictor: query features + target point -> cumulative ego-frame waypoints (m)."""

    def __init__(self, width: int, hidden: int):
        super().__init__()
        self.gru = nn.GRU(width, hidden, batch_first=True)
        self.target_encoder = nn.Linear(2, hidden)
        self.offset_decoder = nn.Linear(hidden, 2)

    def forward(self, query_features: Tensor, target_point: Tensor) -> Tensor:
        """(B, n, width) features and (B, 2) target point -> (B, n, 2) waypoints."""
        initial = self.target_encoder(target_point).unsqueeze(0)
        states, _ = self.gru(query_features, initial)
        return torch.cumsum(self.offset_decoder(states), 1)


class LearnerModel(nn.Module):
    """The learner network of one :class:`ModelSize` for one :class:`InputSpec` (see the module docstring)."""

    def __init__(self, size: ModelSize, spec: InputSpec):
        super().__init__()
        if spec.grid_cells % size.map_block:
            raise SpecError(f"map_block {size.map_block} does not divide the {spec.grid_cells}x{spec.grid_cells} "
                            f"density map of the learner's input spec ({spec.describe()})")
        camera_names = [name for name, _, _ in spec.cameras]
        reserved = {LIDAR_KEY, MEASUREMENTS_KEY, TARGET_POINT_KEY}
        if len(set(camera_names)) != len(camera_names) or reserved & set(camera_names):
            raise SpecError(f"camera names {camera_names} must be unique and not one of {sorted(reserved)}")
        self.size = size
        self.spec = spec
        self.view_keys = tuple(camera_names) + ((LIDAR_KEY,) if spec.lidar_shape else ())
        views = [SensorTokens(3, h, w, size) for _, h, w in spec.cameras]
        if spec.lidar_shape:
            views.append(SensorTokens(spec.lidar_shape[0], spec.lidar_shape[1], spec.lidar_shape[2], size))
        self.views = nn.ModuleList(views)
        self.measurement_token = nn.Linear(spec.measurement_dim, size.width)

        d = size.width
        self.encoder = nn.TransformerEncoder(
            nn.TransformerEncoderLayer(d, size.heads, size.ffn, size.dropout, batch_first=True, norm_first=True),
            size.encoder_layers, norm=nn.LayerNorm(d), enable_nested_tensor=False)
        self.decoder = nn.TransformerDecoder(
            nn.TransformerDecoderLayer(d, size.heads, size.ffn, size.dropout, batch_first=True, norm_first=True),
            size.decoder_layers, norm=nn.LayerNorm(d))

        self.map_blocks = spec.grid_cells // size.map_block  # map queries per side
        self.map_query = _embedding(d)
        self.map_row_embedding = _embedding(self.map_blocks, 1, d)
        self.map_col_embedding = _embedding(1, self.map_blocks, d)
        self.traffic_query = _embedding(1, d)
        self.waypoint_queries = _embedding(spec.n_waypoints, d)

        self.map_head = nn.Linear(d, size.map_block * size.map_block * MAP_CHANNELS)
        self.light_head = nn.Linear(d, N_LIGHT_CLASSES)
        self.stop_sign_head = nn.Linear(d, 1)
        self.junction_head = nn.Linear(d, 1)
        self.waypoint_head = GRUWaypoints(d, size.gru_hidden)

    @property
    def input_keys(self) -> tuple[str, ...]:
        """The input tensors :meth:`forward` reads."""
        return self.view_keys + (MEASUREMENTS_KEY, TARGET_POINT_KEY)

    def _check_inputs(self, inputs: dict[str, Tensor]) -> None:
        """Refuse inputs that lack a key or whose image shape differs from the spec the model was built for."""
        for key in self.input_keys:
            if key not in inputs:
                raise SpecError(f"model input {key!r} is missing (the learner reads {', '.join(self.input_keys)}; "
                                f"spec: {self.spec.describe()})")
        shapes = [(n, (3, h, w)) for n, h, w in self.spec.cameras]
        if self.spec.lidar_shape:
            shapes.append((LIDAR_KEY, tuple(self.spec.lidar_shape)))
        for key, shape in shapes:
            if tuple(inputs[key].shape[1:]) != shape:
                raise SpecError(f"model input {key!r} has shape {tuple(inputs[key].shape[1:])} per sample, "
                                f"the learner ({self.spec.describe()}) expects {shape}")

    def _map_queries(self, batch: int) -> Tensor:
        """(B, map_blocks**2, width): one shared content vector plus each block's 2-D position, block-row-major."""
        position = (self.map_row_embedding + self.map_col_embedding).flatten(0, 1)
        return (self.map_query + position).unsqueeze(0).expand(batch, -1, -1)

    def _blocks_to_grid(self, blocks: Tensor) -> Tensor:
        """Map-head outputs (B, map_blocks**2, block*block*7) -> the density map (B, grid, grid, 7)."""
        n, b = self.map_blocks, self.size.map_block
        grid = blocks.reshape(-1, n, n, b, b, MAP_CHANNELS)  # (B, block row, block col, row in block, col in block, ch)
        return grid.permute(0, 1, 3, 2, 4, 5).reshape(-1, n * b, n * b, MAP_CHANNELS)

    def forward(self, inputs: dict[str, Tensor]) -> dict[str, Tensor]:
        """Model inputs (:func:`pipelines.learner.spec.model_inputs`) -> the predictions of ``OUTPUT_KEYS``."""
        self._check_inputs(inputs)
        tokens, global_tokens = [], []
        for key, view in zip(self.view_keys, self.views):
            view_tokens, view_global = view(inputs[key])
            tokens.append(view_tokens)
            global_tokens.append(view_global)
        measurements = self.measurement_token(inputs[MEASUREMENTS_KEY]).unsqueeze(1)
        memory = self.encoder(torch.cat(tokens + global_tokens + [measurements], 1))

        batch = memory.shape[0]
        queries = torch.cat([self._map_queries(batch),
                             self.traffic_query.unsqueeze(0).expand(batch, -1, -1),
                             self.waypoint_queries.unsqueeze(0).expand(batch, -1, -1)], 1)
        decoded = self.decoder(queries, memory)
        n_map = self.map_blocks ** 2
        map_features, traffic, waypoint_features = decoded[:, :n_map], decoded[:, n_map], decoded[:, n_map + 1:]

        return {
            "waypoints": self.waypoint_head(waypoint_features, inputs[TARGET_POINT_KEY]),
            "density_map": self._blocks_to_grid(self.map_head(map_features)),
            "light": self.light_head(traffic),
            "stop_sign": self.stop_sign_head(traffic).squeeze(1),
            "junction": self.junction_head(traffic).squeeze(1),
        }


def count_parameters(model: nn.Module) -> int:
    """The number of trainable parameters (reported with each model size)."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
