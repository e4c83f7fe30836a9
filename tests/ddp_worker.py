"""One rank of the two-rank DDP check of ``tests/test_learner_train.py``: the tiny learner trained on its shards.

    python -m torch.distributed.run --standalone --nproc_per_node 2 -m tests.ddp_worker OUT SHARD...

Each rank joins the process group (Gloo on the CPU), trains two epochs and writes ``OUT/rank<r>.pt``: its epochs'
mean loss terms and its final weights. :func:`ddp_trainer` is also the single-process run it is compared with.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch

from pipelines.learner.device import Ranks, join_ranks, launched_ranks, leave_ranks, resolve_device
from pipelines.learner.frames import FrameSet, load_frames, split_by_route
from pipelines.learner.model import LearnerModel
from pipelines.learner.params import LossParams, TrainParams
from pipelines.learner.train import Trainer
from tests.test_learner_train import SIZE, SPEC

EPOCHS = 2
# 29 training rows in batches of 7: shards of 4 and 3 rows, and a last batch of one row (one rank has none)
TRAIN_ROWS, BATCH = 29, 7


def ddp_frames(shards: list[Path]) -> tuple[FrameSet, np.ndarray]:
    """The frames and training rows; every third frame has no object, so the shards' occupied cells differ."""
    frames = load_frames(shards, SPEC, progress=False)
    frames.arrays["density_map"][::3] = 0.0
    train, _ = split_by_route(frames, 0.34, seed=0)
    return frames, train[:TRAIN_ROWS]


def ddp_trainer(train: np.ndarray, ranks: Ranks = Ranks()) -> Trainer:
    """The tiny learner's trainer (device auto: the CPU on a machine without a GPU)."""
    torch.manual_seed(0)
    model = LearnerModel(SIZE, SPEC)
    params = TrainParams(batch_size=BATCH, epochs=EPOCHS, lr=2e-3, warmup_steps=2, threads=1, seed=0, device="auto")
    return Trainer(model, SPEC, params, LossParams(), len(train), ranks=ranks)


def main(out: Path, shards: list[Path]) -> None:
    torch.set_num_threads(1)
    ranks = launched_ranks()
    join_ranks(ranks, resolve_device("auto", ranks))
    frames, train = ddp_frames(shards)
    trainer = ddp_trainer(train, ranks)
    epochs = [trainer.run_epoch(frames, train).terms for _ in range(EPOCHS)]
    torch.save({"world": ranks.world, "steps": trainer.step, "epochs": epochs, "state_dict": trainer.model.state_dict()},
               out / f"rank{ranks.rank}.pt")
    leave_ranks()


if __name__ == "__main__":
    main(Path(sys.argv[1]), [Path(p) for p in sys.argv[2:]])
