"""Where the learner computes: the device its params name, and the ranks of a ``torchrun`` launch.

``learner.train.device`` (and ``evaluate.device``) is ``auto``, ``cpu``, ``cuda`` or ``cuda:N``
(:data:`pipelines.base.Device`); :func:`resolve_device` checks it against this machine. Under
``torchrun`` (``WORLD_SIZE`` > 1) every process is one rank of a DistributedDataParallel run:
:func:`join_ranks` opens the process group (NCCL on GPUs, Gloo on the CPU) and each rank takes
GPU ``LOCAL_RANK``. On the CPU moving a tensor to the device is a no-op, so a one-process run on the CPU is
the code path it was before devices (bit-exact). Nothing here reads or writes files.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import torch
import torch.distributed as dist

from pipelines.base import ParamsError


class DeviceError(ParamsError):
    """A params device this machine does not have, or one a torchrun launch cannot share out (the message says which)."""


@dataclass(frozen=True)
class Ranks:
    """The processes training one model: this one's rank, their number, and its index on this machine."""

    rank: int = 0
    world: int = 1
    local_rank: int = 0

    @property
    def main(self) -> bool:
        """The rank that writes checkpoints, metrics and the MLflow run."""
        return self.rank == 0

    def shard(self, rows: np.ndarray) -> np.ndarray:
        """This rank's contiguous part of a batch's rows (sizes differ by at most one; empty when the batch has fewer
        rows than ranks); one process: all of them."""
        return rows if self.world == 1 else np.array_split(rows, self.world)[self.rank]


def launched_ranks() -> Ranks:
    """The ranks ``torchrun`` launched this process as (its ``RANK``, ``WORLD_SIZE``, ``LOCAL_RANK``); one otherwise."""
    env = os.environ
    return Ranks(int(env.get("RANK", 0)), int(env.get("WORLD_SIZE", 1)), int(env.get("LOCAL_RANK", 0)))


def resolve_device(name: str, ranks: Ranks = Ranks()) -> torch.device:
    """The torch device of a params device name on this machine.

    ``auto``: CUDA when torch sees a GPU, else the CPU. ``cuda`` / ``cuda:N`` without a GPU is an error (one line).
    Ranks of a multi-process run on GPUs each take GPU ``local_rank``, so they name no index.
    """
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu") if name == "auto" else torch.device(name)
    if device.type != "cuda":
        return device
    if not torch.cuda.is_available():
        build = f"CUDA {torch.version.cuda}" if torch.version.cuda else "a CPU-only build"
        raise DeviceError(f"device {name!r} asked for, but torch {torch.__version__} ({build}) sees no CUDA GPU: "
                          "set learner.train.device (or evaluate.device) to auto or cpu")
    if ranks.world > 1:
        if device.index is not None:
            raise DeviceError(f"device {name!r} under torchrun: give cuda or auto, each rank takes GPU LOCAL_RANK")
        device = torch.device("cuda", ranks.local_rank)
    index = 0 if device.index is None else device.index
    if index >= torch.cuda.device_count():
        raise DeviceError(f"device {str(device)!r}: this machine has {torch.cuda.device_count()} CUDA GPU(s)")
    return device


def join_ranks(ranks: Ranks, device: torch.device) -> None:
    """Open the process group of a multi-process run (NCCL between GPUs, Gloo on the CPU); one process: nothing."""
    if ranks.world == 1 or dist.is_initialized():
        return
    if not dist.is_available():
        raise DeviceError(f"torchrun launched {ranks.world} ranks, but this torch has no torch.distributed")
    if device.type == "cuda":
        torch.cuda.set_device(device)
    dist.init_process_group("nccl" if device.type == "cuda" else "gloo", rank=ranks.rank, world_size=ranks.world)


def leave_ranks() -> None:
    """Close the process group :func:`join_ranks` opened (none open: nothing)."""
    if dist.is_available() and dist.is_initialized():
        dist.destroy_process_group()


def to_device(tensors: dict[str, torch.Tensor], device: torch.device) -> dict[str, torch.Tensor]:
    """Every tensor of a dict on ``device`` (already there, as on the CPU: the same tensor, no copy)."""
    return {k: v.to(device) for k, v in tensors.items()}


def sum_over_ranks(values: torch.Tensor, ranks: Ranks) -> torch.Tensor:
    """The sum of every rank's ``values`` (on their device: NCCL reduces on the GPU); one process: ``values``."""
    if ranks.world == 1:
        return values
    total = values.clone()
    dist.all_reduce(total, op=dist.ReduceOp.SUM)
    return total


def mean_over_ranks(values: dict[str, float], ranks: Ranks, device: torch.device) -> dict[str, float]:
    """The mean over the ranks of each value (every rank gets the same); one process: ``values``."""
    if ranks.world == 1:
        return values
    total = sum_over_ranks(torch.tensor(list(values.values()), dtype=torch.float64, device=device), ranks)
    return {k: v / ranks.world for k, v in zip(values, total.tolist())}
