"""The InterFuser-style learner: conv stems -> transformer encoder -> query decoder -> traffic and waypoint heads,
and a convolutional bird's-eye head for the density map.

Every sensor of the :class:`~pipelines.learner.spec.InputSpec` (each camera, the LiDAR BEV) has its
own conv stem whose feature map becomes tokens, tagged with a learned sensor embedding and a learned
2-D (row + column) positional embedding; each view also contributes one global token (the mean of its
tokens plus a learned embedding), and the measurements one more token. A transformer encoder mixes all
tokens; a transformer decoder reads them with learned queries:

* one traffic query: light (4 logits), stop sign and junction (one logit each);
* ``n_waypoints`` waypoint queries, read in order by InterFuser's GRU waypoint predictor, whose initial
  state comes from the target point and whose per-step offsets are summed into ego-frame waypoints (m);
  with ``ModelSize.target_conditioning`` "token" the target point is an encoder token instead and the GRU
  starts from zeros.

The density map comes from :class:`BEVMapHead`, not from decoder queries: the LiDAR BEV is resampled at
the map's own cells (``map_cell_m``, with ``map_margin`` cells of context around the map), each map cell's
sub-cells stacked as channels (space-to-depth, so no return is averaged away), then a small conv net at
1 cell (with one stride-2 branch for the ~5 m context of a car) gives the 7 channels of every cell.
Cell ``(i, j)`` is row ``i``, column ``j`` as in :mod:`pipelines.sensors.targets` (row 0 farthest ahead,
column 0 leftmost). The mean of the views' global tokens (cameras, LiDAR; before the encoder, so without the
measurements: ``ModelSize.map_context`` "views") enters the head as a per-channel bias, so it can use what
the cameras see but not the ego's speed ("encoder", the encoder's mean token, for checkpoints made so). Without a LiDAR the map is a linear read of
that mean (no spatial evidence; the default learner has the LiDAR).

Outputs are exactly :data:`~pipelines.learner.spec.OUTPUT_KEYS`; see :mod:`pipelines.learner.spec`.
"""

from __future__ import annotations

import math
import warnings

import torch
from torch import Tensor, nn

from pipelines.learner.params import ModelSize
from pipelines.learner.spec import N_LIGHT_CLASSES, InputSpec, SpecError

MAP_CHANNELS = 7  # prob logit, dx, dy, yaw, length, width, speed (pipelines.sensors.targets.DENSITY_CHANNELS)
PRIOR_OCCUPIED = 0.03  # the map head's initial occupancy probability (about the share of occupied cells)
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


def _conv(in_channels: int, out: int, stride: int = 1) -> list[nn.Module]:
    """3x3 conv, GroupNorm (batch-independent: the closed loop runs batch 1), ReLU."""
    return [nn.Conv2d(in_channels, out, 3, stride=stride, padding=1, bias=False), nn.GroupNorm(math.gcd(8, out), out),
            nn.ReLU(inplace=True)]


class BEVMapHead(nn.Module):
    """The LiDAR BEV (B, 2, R, C) -> the density map (B, grid, grid, 7) at the map's own cells (module docstring)."""

    def __init__(self, spec: InputSpec, channels: int, margin: int, context_width: int):
        super().__init__()
        n, cell = spec.grid_cells, spec.map_cell_m
        rows, cols = spec.lidar_shape[1], spec.lidar_shape[2]
        bx0, bx1, by0, by1 = spec.lidar_extent
        bev_cell = min((bx1 - bx0) / rows, (by1 - by0) / cols)
        self.factor = max(1, round(cell / bev_cell))  # BEV samples per map cell and axis
        self.margin = margin
        mx0, mx1, my0, my1 = spec.map_extent
        side = (n + 2 * margin) * self.factor
        step = cell / self.factor
        # sample centres, row 0 farthest ahead (x falls with the row), column 0 leftmost (y falls with the column)
        xs = mx1 + margin * cell - (torch.arange(side, dtype=torch.float64) + 0.5) * step
        ys = my1 + margin * cell - (torch.arange(side, dtype=torch.float64) + 0.5) * step
        u_row = 2.0 * (bx1 - xs) / (bx1 - bx0) - 1.0  # grid_sample's normalised coordinates (align_corners=False)
        u_col = 2.0 * (by1 - ys) / (by1 - by0) - 1.0
        grid = torch.stack(torch.broadcast_tensors(u_col[None, :], u_row[:, None]), -1).float()  # (side, side, (col, row))
        self.register_buffer("sample_grid", grid.unsqueeze(0), persistent=False)
        c, in_channels = channels, spec.lidar_shape[0] * self.factor ** 2
        self.stem = nn.Sequential(*_conv(in_channels, c), *_conv(c, c))
        self.down = nn.Sequential(*_conv(c, 2 * c, stride=2), *_conv(2 * c, 2 * c))
        self.up = nn.Conv2d(2 * c, c, 1)
        self.context = nn.Linear(context_width, c)
        self.fuse = nn.Sequential(*_conv(c, c))
        self.head = nn.Sequential(nn.Conv2d(c, c, 1), nn.ReLU(inplace=True), nn.Conv2d(c, MAP_CHANNELS, 1))
        with torch.no_grad():  # start at the rarity of occupied cells (~3 %), as detectors' focal-loss heads do
            self.head[-1].bias[0] = -math.log((1 - PRIOR_OCCUPIED) / PRIOR_OCCUPIED)
        self.grid_cells = n

    def resample(self, bev: Tensor) -> Tensor:
        """(B, 2, R, C) BEV -> (B, 2 * factor**2, grid + 2 margin, grid + 2 margin): the map's cells, sub-cells as channels."""
        grid = self.sample_grid.expand(bev.shape[0], -1, -1, -1)
        sampled = nn.functional.grid_sample(bev, grid, mode="nearest", padding_mode="zeros", align_corners=False)
        return nn.functional.pixel_unshuffle(sampled, self.factor) if self.factor > 1 else sampled

    def forward(self, bev: Tensor, context: Tensor) -> Tensor:
        """The BEV and a (B, context_width) context vector -> (B, grid, grid, 7)."""
        x = self.stem(self.resample(bev))
        coarse = self.down(x)
        up = nn.functional.interpolate(self.up(coarse), size=x.shape[-2:], mode="nearest")
        x = self.fuse(x + up + self.context(context)[:, :, None, None])
        m, n = self.margin, self.grid_cells
        return self.head(x[:, :, m:m + n, m:m + n]).permute(0, 2, 3, 1)


class GRUWaypoints(nn.Module):
    """InterFuser's GRU waypoint predictor: query features + target point -> cumulative ego-frame waypoints (m);
    unconditioned (``conditioned=False``) it starts from a zero state and ignores the target point."""

    def __init__(self, width: int, hidden: int, conditioned: bool = True):
        super().__init__()
        self.gru = nn.GRU(width, hidden, batch_first=True)
        self.target_encoder = nn.Linear(2, hidden) if conditioned else None
        self.offset_decoder = nn.Linear(hidden, 2)

    def forward(self, query_features: Tensor, target_point: Tensor) -> Tensor:
        """(B, n, width) features and (B, 2) target point -> (B, n, 2) waypoints."""
        if self.target_encoder is None:
            initial = query_features.new_zeros(1, query_features.shape[0], self.gru.hidden_size)
        else:
            initial = self.target_encoder(target_point).unsqueeze(0)
        states, _ = self.gru(query_features, initial)
        return torch.cumsum(self.offset_decoder(states), 1)


class LearnerModel(nn.Module):
    """The learner network of one :class:`ModelSize` for one :class:`InputSpec` (see the module docstring)."""

    def __init__(self, size: ModelSize, spec: InputSpec):
        super().__init__()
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
        self.target_token = nn.Linear(2, size.width) if size.target_conditioning == "token" else None

        d = size.width
        self.encoder = nn.TransformerEncoder(
            nn.TransformerEncoderLayer(d, size.heads, size.ffn, size.dropout, batch_first=True, norm_first=True),
            size.encoder_layers, norm=nn.LayerNorm(d), enable_nested_tensor=False)
        self.decoder = nn.TransformerDecoder(
            nn.TransformerDecoderLayer(d, size.heads, size.ffn, size.dropout, batch_first=True, norm_first=True),
            size.decoder_layers, norm=nn.LayerNorm(d))

        self.traffic_query = _embedding(1, d)
        self.waypoint_queries = _embedding(spec.n_waypoints, d)

        if spec.lidar_shape:
            self.map_head = BEVMapHead(spec, size.map_channels, size.map_margin, d)
        else:
            self.map_head = nn.Linear(d, spec.grid_cells * spec.grid_cells * MAP_CHANNELS)
        self.light_head = nn.Linear(d, N_LIGHT_CLASSES)
        self.stop_sign_head = nn.Linear(d, 1)
        self.junction_head = nn.Linear(d, 1)
        self.waypoint_head = GRUWaypoints(d, size.gru_hidden, conditioned=size.target_conditioning == "gru_init")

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

    def forward(self, inputs: dict[str, Tensor]) -> dict[str, Tensor]:
        """Model inputs (:func:`pipelines.learner.spec.model_inputs`) -> the predictions of ``OUTPUT_KEYS``."""
        self._check_inputs(inputs)
        tokens, global_tokens = [], []
        for key, view in zip(self.view_keys, self.views):
            view_tokens, view_global = view(inputs[key])
            tokens.append(view_tokens)
            global_tokens.append(view_global)
        route = [self.measurement_token(inputs[MEASUREMENTS_KEY]).unsqueeze(1)]
        if self.target_token is not None:
            route.append(self.target_token(inputs[TARGET_POINT_KEY]).unsqueeze(1))
        memory = self.encoder(torch.cat(tokens + global_tokens + route, 1))

        batch = memory.shape[0]
        queries = torch.cat([self.traffic_query.unsqueeze(0).expand(batch, -1, -1),
                             self.waypoint_queries.unsqueeze(0).expand(batch, -1, -1)], 1)
        decoded = self.decoder(queries, memory)
        traffic, waypoint_features = decoded[:, 0], decoded[:, 1:]
        # the map's context: the encoder's tokens (speed mixed in) or the views' own global tokens (ModelSize.map_context)
        context = memory.mean(1) if self.size.map_context == "encoder" else torch.cat(global_tokens, 1).mean(1)
        if self.spec.lidar_shape:
            density = self.map_head(inputs[LIDAR_KEY], context)
        else:
            n = self.spec.grid_cells
            density = self.map_head(context).reshape(batch, n, n, MAP_CHANNELS)

        return {
            "waypoints": self.waypoint_head(waypoint_features, inputs[TARGET_POINT_KEY]),
            "density_map": density,
            "light": self.light_head(traffic),
            "stop_sign": self.stop_sign_head(traffic).squeeze(1),
            "junction": self.junction_head(traffic).squeeze(1),
        }


def traced_for_inference(model: LearnerModel, example: dict[str, Tensor]) -> torch.jit.ScriptModule:
    """``model`` (in eval mode) traced on ``example`` for inference at its batch size and image shapes.

    The trace runs the same aten ops in the same order, so its outputs are bit-identical to the module's; it only
    drops Python's per-module dispatch (about a third of a batch-1 forward on one CPU thread). The checks of
    ``_check_inputs`` run once, on ``example``: callers keep passing inputs of that shape (model_inputs checks them).
    Call it, and the trace, under ``torch.inference_mode()``.
    """
    if model.training:
        raise ValueError("traced_for_inference needs the model in eval mode (dropout and the attention fast path)")
    with warnings.catch_warnings():  # the deprecation notice of torch.jit, and the shape checks frozen as constants
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        return torch.jit.trace(model, (example,), strict=False, check_trace=False)


def count_parameters(model: nn.Module) -> int:
    """The number of trainable parameters (reported with each model size)."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
