"""Step 3: train the InterFuser-style learner: pre-train on the step-1 frames, or fine-tune a checkpoint.

    python -m flows.train pretrain                                   # from scratch on data/sensors/step1
    python -m flows.train finetune --arm cfdriver --seed 0           # one arm of the experiment (dvc.yaml: finetune)
    python -m flows.train finetune --init data/learner/pretrained/model.pt --sources step2 cf --name finetuned

An arm (``--arm finetuned|cfdriver|random|cfdriver_matched --seed S``, name ``<arm>_s<seed>``) starts from
``data/learner/pretrained/model.pt`` and trains on its frames at the experiment's equal budget
(:mod:`pipelines.learner.arms`, from the step-2, CF and random-edit frames; finetuned from the step-2 ones
alone, so it depends on no CF: dvc.yaml's finetune_originals) for exactly
``finetune.steps`` optimiser steps with the ``finetune`` learning rate and warm-up and the rest
of ``learner.train``'s schedule; the seed sets the dropped originals and the batch order. Its
metrics.json and checkpoint meta record the frames by origin, k, cf_share, seed and the init
checkpoint's SHA-256.

Writes, under ``data/learner/<name>/`` (``pretrained`` for pre-training):
``model.pt`` (the final checkpoint), ``last.pt`` (the checkpoint of the last finished
epoch: a killed run started again resumes from it), ``metrics.json`` (DVC metrics: the
final validation metrics, wall time, throughput), ``history.csv`` (DVC plot: one row per
epoch with every loss term and validation metric) and an MLflow run in the ``learner``
experiment with every param, the per-epoch values, and the model (``mlflow.pytorch``).
Validation is on whole routes held out per town. A non-finite loss stops the run with
one line naming the term; the last good checkpoint is kept.

It trains on ``learner.train.device`` (auto: a GPU when torch sees one). Several GPUs (or CPU
processes) train one model through DistributedDataParallel when ``torchrun`` launches it:

    torchrun --standalone --nproc_per_node 2 -m flows.train pretrain

every rank reads all frames and steps on its shard of each batch (the batches those of one process);
rank 0 alone runs the Prefect flow and writes the checkpoints, metrics and MLflow run.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from pathlib import Path

from prefect import flow

from flows.common import DATA, code_fingerprint, fingerprint, load, mlflow_run, run_cli, write_csv, write_json

LEARNER_ROOT = DATA / "learner"
SENSOR_ROOT = DATA / "sensors"
PRETRAINED = LEARNER_ROOT / "pretrained" / "model.pt"
ARM_SOURCES = ["step2", "cf", "random"]  # every CF arm reads all three: k is the same for every arm


def arm_sources(arm: str) -> list[str]:
    """The rendered sources an arm reads: the step-2 originals alone for finetuned (its frames depend on no CF), all
    three for the others; the originals come first either way, so the arms' rows of them are the same."""
    return ["step2"] if arm == "finetuned" else list(ARM_SOURCES)
HEADLINE = ("wp_l2_1", "wp_l2_5", "wp_l2_10", "light_acc", "red_light_acc", "stop_sign_acc", "junction_acc",
            "map_prob_l1", "map_iou", "map_precision", "map_recall", "loss")


def source_shards(sources: list[str], sensor_root: Path | None = None) -> list[Path]:
    """Every rendered shard of the sources (under ``sensor_root``, default ``data/sensors``), in a stable order;
    a missing source directory is an error."""
    shards = []
    for source in sources:
        root = (SENSOR_ROOT if sensor_root is None else Path(sensor_root)) / source
        if not root.exists():
            raise FileNotFoundError(f"{root} does not exist: render the {source} frames first (dvc repro)")
        shards += sorted(root.rglob("*.arrow"))
    return shards


def data_fingerprint(shards: list[Path]) -> str:
    """The rendered data a run trains on: every shard's name and SHA-256 (from its sidecar)."""
    parts = []
    for p in shards:
        side = p.with_suffix(".json")
        parts.append((str(p.relative_to(SENSOR_ROOT)), json.loads(side.read_text())["sha256"] if side.exists() else ""))
    return fingerprint(parts)


def arm_name(arm: str, seed: int) -> str:
    return f"{arm}_s{seed}"


def run_params(mode: str, lp, tp, spec, sources: list[str], init: str | None, meta: dict) -> dict:
    """Every param of a training run as its MLflow run records them: an arm's design, the data, the train, loss and
    model params, the inputs."""
    arm = meta.get("arm")
    arm_params = {"arm": arm["arm"], "seed": arm["seed"], "budget": arm["budget"], "k": arm["k"], "cf_share": arm["cf_share"],
                  "init_sha256": meta["init_sha256"], **{f"frames.{o}": n for o, n in arm["frames_by_origin"].items()}} \
        if arm else {}
    return {**arm_params, "mode": mode, "size": lp.size, "sources": ",".join(sources), "init": init or "",
            "train_frames": meta["train_frames"], "val_frames": meta["val_frames"], "parameters": meta["parameters"],
            **{f"train.{k}": v for k, v in tp.model_dump().items()},
            **{f"loss.{k}": v for k, v in lp.loss.model_dump().items()},
            **{f"model.{k}": v for k, v in lp.model_size.model_dump().items()},
            "inputs": spec.describe()}


def run_meta(run_fp: str, mode: str, name: str, sources: list[str], init: str | None, init_sha: str, frames, train_idx,
             val_idx, model, size: str, arm_meta: dict | None) -> dict:
    """What every checkpoint of the run records beside its history: the run, its data and the model's size."""
    import numpy as np

    from pipelines.learner.model import count_parameters

    origins = zip(*np.unique(frames.meta["origin"][train_idx], return_counts=True))
    return {"fingerprint": run_fp, "mode": mode, "name": name, "sources": sources, "init": init, "init_sha256": init_sha,
            "train_frames": int(len(train_idx)), "val_frames": int(len(val_idx)),
            "val_routes": sorted(set(frames.meta["route_id"][val_idx].tolist())),
            "frames_by_origin": {str(k): int(v) for k, v in origins},
            "parameters": count_parameters(model), "size": size, **({"arm": arm_meta} if arm_meta else {})}


TIMING_KEYS = ("train_samples_per_s", "train_wall_s", "decode_s")  # wall-clock figures: differ run to run


def without_timings(row: dict) -> dict:
    """``row`` without the wall-clock figures of :data:`TIMING_KEYS`."""
    return {k: v for k, v in row.items() if k not in TIMING_KEYS}


def final_metrics(history: list[dict], trainer, meta: dict, wall: float, load_s: float, kept_epoch: int | None = None) -> dict:
    """metrics.json: the validation figures of the epoch kept in model.pt (``kept_epoch``, 1-based; default the
    last), the run's size and speed (an arm's design too)."""
    import numpy as np

    final = (history[kept_epoch - 1] if kept_epoch else history[-1]) if history else {}
    metrics = {**{k: final.get(f"val_{k}") for k in HEADLINE}, "epochs": trainer.epoch, "steps": trainer.step,
               "kept_epoch": kept_epoch or trainer.epoch,
               "train_samples_per_s": float(np.mean([h["train_samples_per_s"] for h in history])) if history else 0.0,
               "train_wall_s": wall, "decode_s": load_s, "train_frames": meta["train_frames"], "val_frames": meta["val_frames"],
               "frames_by_origin": meta["frames_by_origin"], "init_sha256": meta["init_sha256"]}
    if "arm" in meta:
        metrics.update({k: meta["arm"].get(k) for k in ("arm", "seed", "budget", "k", "k_experiment", "cf_share",
                                                        "cf_share_source", "available", "classes", "dropped_sha256")})
    return metrics


@flow(name="train")
def train_flow(mode: str = "pretrain", profile: str | None = None, init: str | None = None,
               sources: list[str] | None = None, name: str | None = None, max_steps: int | None = None,
               arm: str | None = None, seed: int | None = None) -> dict:
    """Pre-train (``mode='pretrain'``), fine-tune (``'finetune'``, from ``init``) or fine-tune one ``arm`` of the
    experiment at ``seed``; returns the final metrics."""
    import numpy as np
    import torch
    from tqdm import tqdm

    from pipelines.learner.arms import ARM_EXTRA_META, arm_schedule
    from pipelines.learner.checkpoint import load_checkpoint, resume, save_checkpoint
    from pipelines.learner.device import join_ranks, launched_ranks, leave_ranks, resolve_device
    from pipelines.learner.frames import load_frames, split_by_route
    from pipelines.learner.model import LearnerModel
    from pipelines.learner.spec import input_spec
    from pipelines.learner.train import Trainer, epochs_needed

    # the run: what it trains, on which frames, from which checkpoint
    if mode not in ("pretrain", "finetune"):
        raise ValueError(f"mode must be 'pretrain' or 'finetune', not {mode!r}")
    if arm is not None:
        if mode != "finetune" or seed is None or sources or name:
            raise ValueError("--arm is a fine-tune with --seed, its sources and name are the arm's "
                             "(finetune --arm ARM --seed S)")
        init, sources, name = init or str(PRETRAINED), arm_sources(arm), arm_name(arm, seed)
    if mode == "finetune" and not init:
        raise ValueError("finetune needs --init, the checkpoint to start from")
    params = load(profile)
    lp = params.learner
    tp = lp.train if max_steps is None else lp.train.model_copy(update={"max_steps": max_steps})
    ranks = launched_ranks()  # torchrun: this process's rank; rank 0 alone writes
    join_ranks(ranks, resolve_device(tp.device, ranks))
    sources = sources or (["step1"] if mode == "pretrain" else ["step2", "cf"])
    name = name or ("pretrained" if mode == "pretrain" else "finetuned")
    out = LEARNER_ROOT / name
    spec = input_spec(params.sensors, lp.inputs)
    sensors_json = params.sensors.model_dump(mode="json")

    # the frames: held-out routes for validation; an arm's at the equal budget, with the arm's schedule
    shards = source_shards(sources)
    t_load = time.perf_counter()
    frames = load_frames(shards, spec, extra_meta=ARM_EXTRA_META if arm is not None else ())
    load_s = time.perf_counter() - t_load
    plan = None
    if arm is None:
        train_idx, val_idx = split_by_route(frames, tp.val_route_fraction, tp.seed)
    else:
        plan, tp = arm_schedule(frames.meta, params.finetune, tp, arm, seed, max_steps)
        # in slot order (arms.arm_plan): position i of every arm holds the same original unless replaced; frees the rest
        frames = frames.subset(np.concatenate([plan.train, plan.val]))
        train_idx, val_idx = np.arange(len(plan.train)), np.arange(len(plan.train), len(frames))
        d = plan.design
        dose = "originals only" if arm == "finetuned" else f"k {plan.k}, cf_share {d.cf_share:.4f} from the {d.cf_share_source}"
        if ranks.main:
            print(f"{name}: {plan.frames_by_origin} (budget {d.budget}, {dose}), {tp.max_steps} steps")

    # the model: new, or the checkpoint fine-tuned; a killed run resumes from its last epoch
    torch.set_num_threads(tp.threads)
    torch.manual_seed(tp.seed)
    init_sha = ""
    if mode == "pretrain":
        model = LearnerModel(lp.model_size, spec)
    else:
        ck = load_checkpoint(Path(init), lp.size, lp.model_size, spec)
        model, init_sha = ck.model, ck.sha256
    arm_meta = plan.summary() if plan is not None else None
    run_fp = fingerprint(mode, lp.model_dump(mode="json"), tp.model_dump(mode="json"), sensors_json,
                         data_fingerprint(shards), init_sha, code_fingerprint("flows/train.py", "pipelines/learner"),
                         *([arm_meta] if arm_meta else []))
    trainer = Trainer(model, spec, tp, lp.loss, len(train_idx), ranks=ranks)
    last = out / "last.pt"
    history = resume(last, run_fp, model, trainer)
    if history is not None and ranks.main:
        print(f"resuming {name} after epoch {trainer.epoch} (step {trainer.step})")
    history = history or []
    n_epochs = epochs_needed(len(train_idx), tp)
    meta = run_meta(run_fp, mode, name, sources, init, init_sha, frames, train_idx, val_idx, model, lp.size, arm_meta)

    # the epochs, each one checkpointed; then the final checkpoint, metrics and history
    t0 = time.perf_counter()
    writes = ranks.main
    with (mlflow_run("learner", name, tags={"stage": "train", "mode": mode, "profile": params.profile}) if writes
          else contextlib.nullcontext()) as run:
        if writes:
            import mlflow

            if arm_meta:
                mlflow.set_tags({"arm": arm, "seed": str(seed)})
            mlflow.log_params(run_params(mode, lp, tp, spec, sources, init, meta))
        with tqdm(total=trainer.total_steps, initial=trainer.step, desc=f"train {name}", unit="step",
                  disable=not writes) as bar:
            while trainer.epoch < n_epochs:
                stats = trainer.run_epoch(frames, train_idx, bar)
                val = trainer.validate(frames, val_idx) if len(val_idx) else {}
                if mode == "pretrain" and val:  # the pre-trained model kept is the best epoch to drive with
                    trainer.keep_best(val)
                row = {"epoch": stats.epoch, "step": trainer.step, "train_samples_per_s": stats.samples_per_s,
                       **{f"train_{k}": v for k, v in stats.terms.items()}, **{f"val_{k}": v for k, v in val.items()}}
                history.append(row)
                if writes:
                    mlflow.log_metrics({k: float(v) for k, v in row.items() if k != "epoch"}, step=stats.epoch)
                    save_checkpoint(last, model, lp.size, sensors_json,
                                    {**meta, "history": history, "epoch": trainer.epoch, "step": trainer.step},
                                    trainer.state())
        # pre-training keeps its best epoch by driving_score; a fine-tuned arm keeps its last (equal steps per arm)
        trainer.use_average()  # with ema_decay the averaged weights are the last ones; pre-training's best replaces them
        kept_epoch = trainer.restore_best() if mode == "pretrain" else None  # epochs completed when it was kept
        metrics = final_metrics(history, trainer, meta, time.perf_counter() - t0, load_s, kept_epoch)
        leave_ranks()
        if not writes:
            return metrics
        # model.pt holds no wall-clock figure, so two trainings of the same weights are one file with one SHA-256
        # (the results of every evaluation carry it); metrics.json, history.csv and last.pt keep the timings
        save_checkpoint(out / "model.pt", model, lp.size, sensors_json,
                        {**meta, "history": [without_timings(h) for h in history], "epoch": trainer.epoch,
                         "step": trainer.step, "metrics": without_timings(metrics)})
        write_json(out / "metrics.json", metrics)
        write_csv(out / "history.csv", history)
        mlflow.log_metrics({f"final_{k}": float(v) for k, v in metrics.items() if isinstance(v, (int, float))})
        mlflow.log_artifact(str(out / "metrics.json"))
        mlflow.log_artifact(str(out / "history.csv"))
        import mlflow.pytorch

        mlflow.pytorch.log_model(model, name="model", serialization_format="pickle",
                                 pip_requirements=[f"torch=={torch.__version__.split('+')[0]}"])
        metrics["mlflow_run_id"] = run.info.run_id
    return metrics


def main(argv=None) -> None:
    from pipelines.learner.device import launched_ranks
    from pipelines.learner.losses import NonFiniteLoss
    from pipelines.learner.params import ARM_NAMES
    from pipelines.learner.spec import SpecError
    from pipelines.sensors.dataset import ShardError

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", choices=["pretrain", "finetune"])
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    ap.add_argument("--init", help="checkpoint to fine-tune from")
    ap.add_argument("--sources", nargs="*", choices=["step1", "step2", "cf", "random"], help="rendered frame sets to train on")
    ap.add_argument("--name", help="output name under data/learner/ (default: pretrained / finetuned)")
    ap.add_argument("--max-steps", type=int, help="cap on optimiser steps (an arm: instead of finetune.steps)")
    ap.add_argument("--arm", choices=list(ARM_NAMES),
                    help="fine-tune one arm of the experiment (with --seed), into data/learner/<arm>_s<seed>")
    ap.add_argument("--seed", type=int, help="the arm's seed: dropped originals and batch order")
    args = ap.parse_args(argv)
    if (args.arm is None) != (args.seed is None):
        ap.error("--arm and --seed go together")
    main_rank = launched_ranks().main
    run = train_flow if main_rank else train_flow.fn  # torchrun: one Prefect flow run, rank 0's
    try:
        m = run(args.mode, args.profile, args.init, args.sources, args.name, args.max_steps, args.arm, args.seed)
    except (SpecError, ShardError, NonFiniteLoss) as e:  # bad data, a mismatched checkpoint, a diverged run
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    if not main_rank:
        return
    print(f"{args.mode}: {m['epochs']} epochs, {m['steps']} steps in {m['train_wall_s']:.0f} s "
          f"({m['train_samples_per_s']:.0f} samples/s); val waypoint L2 @1 {m['wp_l2_1']}, @10 {m['wp_l2_10']}, "
          f"red-light acc {m['red_light_acc']}")


if __name__ == "__main__":
    run_cli(main)
