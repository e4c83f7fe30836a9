"""Training the learner: AdamW, warm-up then cosine schedule, gradient clipping, epoch by epoch, resumable.

One code path serves pre-training (a model from scratch on the step-1 frames) and
fine-tuning (a model loaded from a checkpoint, on another frame set, for a fixed number
of optimiser steps). An epoch's batch order is drawn from ``(seed, epoch)`` alone, so a
run resumed from the checkpoint of epoch ``e`` takes exactly the steps an uninterrupted
run takes from there (bit-exact on one thread). The model trains on ``learner.train.device``; under
``torchrun`` every rank runs its shard of each batch through DistributedDataParallel, the batches and their
order those of one process (:mod:`pipelines.learner.device`). Nothing here reads or writes files.
"""

from __future__ import annotations

import contextlib
import copy
import math
import time
from dataclasses import dataclass, field

import numpy as np
import torch

from pipelines.learner.frames import FrameSet
from pipelines.learner.controller import controller_objects
from pipelines.learner.device import Ranks, mean_over_ranks, resolve_device, sum_over_ranks, to_device
from pipelines.learner.losses import learner_loss, loss_normalizers, pooled_iou, shard_shares, validation_metrics
from pipelines.learner.map_eval import MapScore, true_objects
from pipelines.learner.params import ControllerParams, LossParams, TrainParams
from pipelines.learner.spec import InputSpec, model_inputs, model_targets
from pipelines.sensors.params import TargetsParams


def schedule(step: int, warmup: int, total: int, min_ratio: float) -> float:
    """The learning-rate factor at ``step``: linear warm-up, then cosine down to ``min_ratio``."""
    if warmup and step < warmup:
        return (step + 1) / warmup
    progress = min(1.0, (step - warmup) / max(1, total - warmup))
    return min_ratio + (1.0 - min_ratio) * 0.5 * (1.0 + math.cos(math.pi * progress))


def steps_per_epoch(n_train: int, batch_size: int) -> int:
    """Optimiser steps in one pass over ``n_train`` samples (at least one)."""
    return max(1, math.ceil(n_train / batch_size))


def total_steps(n_train: int, params: TrainParams) -> int:
    """Optimiser steps of the whole run: every epoch's batches, capped at ``max_steps``."""
    n = params.epochs * steps_per_epoch(n_train, params.batch_size)
    return min(n, params.max_steps) if params.max_steps else n


def epochs_needed(n_train: int, params: TrainParams) -> int:
    """Epochs to run: all of them, or as many as ``max_steps`` reaches into."""
    return math.ceil(total_steps(n_train, params) / steps_per_epoch(n_train, params.batch_size))


DRIVING_HORIZON_WAYPOINTS = 6  # waypoints within the controller's 3 s rollout (0.5 s apart)


def driving_score(val: dict[str, float]) -> float:
    """How fit a model is to drive, from its validation metrics (higher is better, in [0, 1]).

    The mean of three things the closed loop needs: the F1 of the objects the controller decodes
    ahead (what it brakes for; phantoms lower the precision), the red-light accuracy (what it stops
    for), and ``1 / (1 + L2)`` of the mean waypoint error (m) over the controller's 3 s horizon
    (where it steers and how fast). A model that is better at any of them without being worse at the
    others scores higher; the validation loss, by contrast, is dominated by whichever head is noisiest.
    """
    p, r = val.get("map_precision", 0.0), val.get("map_recall", 0.0)
    f1 = 2 * p * r / (p + r) if p + r > 0 else 0.0
    l2 = [val[f"wp_l2_{k}"] for k in range(1, DRIVING_HORIZON_WAYPOINTS + 1) if f"wp_l2_{k}" in val]
    path = 1.0 / (1.0 + sum(l2) / len(l2)) if l2 else 0.0
    return (f1 + val.get("red_light_acc", 0.0) + path) / 3.0


@dataclass
class EpochStats:
    """Mean loss terms of one epoch, its samples and throughput."""

    epoch: int
    steps: int
    samples: int
    seconds: float
    terms: dict[str, float] = field(default_factory=dict)

    @property
    def samples_per_s(self) -> float:
        return self.samples / self.seconds if self.seconds > 0 else 0.0


class Trainer:
    """Owns the optimiser and schedule of one model; ``run_epoch`` and ``validate`` over in-memory frames."""

    def __init__(self, model: torch.nn.Module, spec: InputSpec, params: TrainParams, loss: LossParams, n_train: int,
                 controller: ControllerParams | None = None, ranks: Ranks = Ranks()):
        """``controller``: whose object decoding validation scores (default: ControllerParams()); ``ranks``: the
        processes of a torchrun launch (their process group open: :func:`~pipelines.learner.device.join_ranks`).

        The model moves to ``params.device`` (a rank on GPUs: its own); ``model`` stays the bare module (what
        checkpoints save), ``train_model`` the one the steps run: under several ranks its DDP wrapper, which averages
        their gradients.
        """
        self.ranks, self.device = ranks, resolve_device(params.device, ranks)
        self.model, self.spec, self.params, self.loss = model.to(self.device), spec, params, loss
        self.train_model = model
        if ranks.world > 1:
            self.train_model = torch.nn.parallel.DistributedDataParallel(
                model, device_ids=[self.device.index] if self.device.type == "cuda" else None)
        self.controller = controller or ControllerParams()
        self.grid = TargetsParams(grid_cells=spec.grid_cells, cell_m=spec.map_cell_m, grid_behind_m=spec.map_behind_m)
        self.total_steps = total_steps(n_train, params)
        self.optimizer = torch.optim.AdamW(model.parameters(), lr=params.lr, weight_decay=params.weight_decay)
        self.scheduler = torch.optim.lr_scheduler.LambdaLR(
            self.optimizer, lambda s: schedule(s, params.warmup_steps, self.total_steps, params.min_lr_ratio))
        self.step = 0
        self.epoch = 0  # epochs completed
        self.best: dict | None = None  # the best epoch by driving_score: score, epoch, weights
        # the weights' moving average (ema_decay > 0), one tensor per state-dict entry
        self.average = {k: v.detach().clone() for k, v in model.state_dict().items()} if params.ema_decay > 0 else None

    def _update_average(self) -> None:
        """Fold this step's weights into their moving average (integer buffers: copied)."""
        decay = min(self.params.ema_decay, (1.0 + self.step) / (10.0 + self.step))
        with torch.no_grad():
            for k, v in self.model.state_dict().items():
                avg = self.average[k]
                if avg.is_floating_point():
                    avg.mul_(decay).add_(v.detach(), alpha=1.0 - decay)
                else:
                    avg.copy_(v)

    @contextlib.contextmanager
    def averaged(self):
        """The model with its averaged weights inside the block (without ema_decay: as it is), its own after."""
        if self.average is None:
            yield self.model
            return
        own = copy.deepcopy(self.model.state_dict())
        self.model.load_state_dict(self.average)
        try:
            yield self.model
        finally:
            self.model.load_state_dict(own)

    def use_average(self) -> None:
        """Leave the averaged weights in the model (the end of a run that keeps its last weights)."""
        if self.average is not None:
            self.model.load_state_dict(self.average)

    def keep_best(self, val: dict[str, float]) -> bool:
        """Remember the model's weights if ``val`` (this epoch's validation) has the best driving score yet."""
        score = driving_score(val)
        if self.best is not None and score <= self.best["score"]:
            return False
        with self.averaged() as model:  # the weights validate scored
            self.best = {"score": score, "epoch": self.epoch, "state_dict": copy.deepcopy(model.state_dict())}
        return True

    def restore_best(self) -> int | None:
        """Load the best epoch's weights into the model (none kept: leave it); returns that epoch."""
        if self.best is None:
            return None
        self.model.load_state_dict(self.best["state_dict"])
        return self.best["epoch"]

    def batch_order(self, train_index: np.ndarray, epoch: int) -> np.ndarray:
        """The epoch's shuffled rows, from (seed, epoch) only."""
        return np.random.default_rng([self.params.seed, epoch]).permutation(train_index)

    def train_step(self, frames: FrameSet, rows: np.ndarray) -> dict[str, float]:
        """One optimiser step on ``rows`` (several ranks: each on its shard of them, the terms those of all ``rows``);
        raises NonFiniteLoss (before any update) if the loss is not finite."""
        self.train_model.train()
        shard = self.ranks.shard(rows)
        batch = frames.batch(shard if len(shard) else rows[:1])
        targets = to_device(model_targets(batch), self.device)
        shares = None
        if self.ranks.world > 1:
            local = loss_normalizers(targets) if len(shard) else torch.zeros(3, dtype=torch.float64, device=self.device)
            shares = shard_shares(local, sum_over_ranks(local, self.ranks), self.ranks.world)
        outputs = self.train_model(to_device(model_inputs(batch, self.spec), self.device))
        total, terms = learner_loss(outputs, targets, self.loss, shares)
        terms = mean_over_ranks(terms, self.ranks, self.device)
        self.optimizer.zero_grad(set_to_none=True)
        total.backward()
        terms["grad_norm"] = float(torch.nn.utils.clip_grad_norm_(self.model.parameters(), self.params.grad_clip))
        self.optimizer.step()
        self.scheduler.step()
        self.step += 1
        if self.average is not None:
            self._update_average()
        terms["lr"] = self.scheduler.get_last_lr()[0]
        return terms

    def run_epoch(self, frames: FrameSet, train_index: np.ndarray, progress=None) -> EpochStats:
        """The next epoch's steps (fewer if ``max_steps`` is reached); ``progress`` is a tqdm bar over steps."""
        epoch = self.epoch + 1
        order = self.batch_order(train_index, epoch)
        bs = self.params.batch_size
        sums: dict[str, float] = {}
        steps = samples = 0
        t0 = time.perf_counter()
        for start in range(0, len(order), bs):
            if self.step >= self.total_steps:
                break
            rows = np.sort(order[start:start + bs])  # sorted rows: faster gathers, same batch
            terms = self.train_step(frames, rows)
            for k, v in terms.items():
                sums[k] = sums.get(k, 0.0) + v
            steps += 1
            samples += len(rows)
            if progress is not None:
                progress.update(1)
                progress.set_postfix(loss=f"{terms['loss']:.3f}", refresh=False)
        self.epoch = epoch
        return EpochStats(epoch, steps, samples, time.perf_counter() - t0, {k: v / max(steps, 1) for k, v in sums.items()})

    def validate(self, frames: FrameSet, index: np.ndarray, batch_size: int = 128) -> dict[str, float]:
        """Validation metrics and loss terms over ``index``, weighted by batch size.

        ``map_iou`` is pooled over every frame's occupied cells; ``map_precision``, ``map_recall`` and
        ``map_lane_phantoms`` (per frame) score the objects the controller decodes against the true ones,
        ahead of the ego (:class:`~pipelines.learner.map_eval.MapScore`). With ``ema_decay`` the averaged weights are
        scored.
        """
        with self.averaged():
            return self._validate(frames, index, batch_size)

    @torch.inference_mode()
    def _validate(self, frames: FrameSet, index: np.ndarray, batch_size: int) -> dict[str, float]:
        self.model.eval()
        sums: dict[str, float] = {}
        score = MapScore(ahead_only=True)
        for start in range(0, len(index), batch_size):
            rows = index[start:start + batch_size]
            batch = frames.batch(rows)
            outputs = self.model(to_device(model_inputs(batch, self.spec), self.device))
            targets = to_device(model_targets(batch), self.device)
            _, terms = learner_loss(outputs, targets, self.loss)
            values = {**{f"loss_{k}" if k != "loss" else "loss": v for k, v in terms.items()},
                      **validation_metrics(outputs, targets)}
            for k, v in values.items():
                sums[k] = sums.get(k, 0.0) + v * len(rows)
            for raw, true in zip(outputs["density_map"].cpu().numpy(), np.asarray(batch["density_map"])):
                score.add(controller_objects(raw, self.controller, self.grid), true_objects(true, self.grid))
        out = {k: v / max(len(index), 1) for k, v in sums.items()}
        if "map_iou" in out:
            out["map_iou"] = pooled_iou(out["map_inter"], out["map_union"])
        if len(index):
            s = score.summary()
            out.update(map_precision=s["precision"], map_recall=s["recall"], map_lane_phantoms=s["lane_phantoms_per_frame"])
        return out

    def state(self) -> dict:
        """What a checkpoint needs to resume: optimiser, schedule, counters and the torch RNG (on a GPU: its too)."""
        state = {"optimizer": self.optimizer.state_dict(), "scheduler": self.scheduler.state_dict(),
                 "step": self.step, "epoch": self.epoch, "torch_rng": torch.get_rng_state(), "best": self.best,
                 "average": self.average}
        if self.device.type == "cuda":
            state["cuda_rng"] = torch.cuda.get_rng_state(self.device)
        return state

    def load_state(self, state: dict) -> None:
        self.optimizer.load_state_dict(state["optimizer"])
        self.scheduler.load_state_dict(state["scheduler"])
        self.step, self.epoch = int(state["step"]), int(state["epoch"])
        torch.set_rng_state(state["torch_rng"])
        if self.device.type == "cuda" and "cuda_rng" in state:  # a run resumed on another kind of device: the CPU's
            torch.cuda.set_rng_state(state["cuda_rng"], self.device)
        self.best = state.get("best")
        if self.average is not None:
            if state.get("average") is None:
                raise ValueError("the checkpoint to resume has no weight average, and this run keeps one (ema_decay)")
            self.average = {k: v.to(self.device) for k, v in state["average"].items()}
