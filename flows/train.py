"""Step 3: train the InterFuser-style learner: pre-train on the step-1 frames, or fine-tune a checkpoint.

    python -m flows.train pretrain                                   # from scratch on data/sensors/step1
    python -m flows.train finetune --init data/learner/pretrained/model.pt --sources step2 cf --name finetuned

Writes, under ``data/learner/<name>/`` (``pretrained`` for pre-training):
``model.pt`` (the final checkpoint), ``last.pt`` (the checkpoint of the last finished
epoch: a killed run started again resumes from it), ``metrics.json`` (DVC metrics: the
final validation metrics, wall time, throughput), ``history.csv`` (DVC plot: one row per
epoch with every loss term and validation metric) and an MLflow run in the ``learner``
experiment with every param, the per-epoch values, and the model (``mlflow.pytorch``).
Validation is on whole routes held out per town. A non-finite loss stops the run with
one line naming the term; the last good checkpoint is kept.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from prefect import flow

from flows.common import DATA, code_fingerprint, fingerprint, load, mlflow_run, run_cli, write_json

LEARNER_ROOT = DATA / "learner"
SENSOR_ROOT = DATA / "sensors"
HEADLINE = ("wp_l2_1", "wp_l2_5", "wp_l2_10", "light_acc", "red_light_acc", "stop_sign_acc", "junction_acc",
            "map_prob_l1", "map_iou", "loss")


def source_shards(sources: list[str]) -> list[Path]:
    """Every rendered shard of the sources, in a stable order; a missing source directory is an error."""
    shards = []
    for source in sources:
        root = SENSOR_ROOT / source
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


def write_history(path: Path, history: list[dict]) -> None:
    import polars as pl

    tmp = path.with_name(path.name + ".tmp")
    pl.DataFrame(history).write_csv(tmp)
    tmp.replace(path)


@flow(name="train")
def train_flow(mode: str = "pretrain", profile: str | None = None, init: str | None = None,
               sources: list[str] | None = None, name: str | None = None, max_steps: int | None = None) -> dict:
    """Pre-train (``mode='pretrain'``) or fine-tune (``'finetune'``, from ``init``); returns the final metrics."""
    import numpy as np
    import torch
    from tqdm import tqdm

    from pipelines.learner.checkpoint import load_checkpoint, read_checkpoint, save_checkpoint
    from pipelines.learner.frames import load_frames, split_by_route
    from pipelines.learner.model import LearnerModel, count_parameters
    from pipelines.learner.spec import input_spec
    from pipelines.learner.train import Trainer, epochs_needed

    if mode not in ("pretrain", "finetune"):
        raise ValueError(f"mode must be 'pretrain' or 'finetune', not {mode!r}")
    if mode == "finetune" and not init:
        raise ValueError("finetune needs --init, the checkpoint to start from")
    params = load(profile)
    lp = params.learner
    tp = lp.train if max_steps is None else lp.train.model_copy(update={"max_steps": max_steps})
    sources = sources or (["step1"] if mode == "pretrain" else ["step2", "cf"])
    name = name or ("pretrained" if mode == "pretrain" else "finetuned")
    out = LEARNER_ROOT / name
    spec = input_spec(params.sensors, lp.inputs.cameras, lp.inputs.lidar, lp.inputs.n_commands, lp.inputs.speed_scale)
    torch.set_num_threads(tp.threads)
    torch.manual_seed(tp.seed)

    shards = source_shards(sources)
    t_load = time.perf_counter()
    frames = load_frames(shards, spec)
    load_s = time.perf_counter() - t_load
    train_idx, val_idx = split_by_route(frames, tp.val_route_fraction, tp.seed)
    init_sha = ""
    if mode == "pretrain":
        model = LearnerModel(lp.model_size, spec)
    else:
        ck = load_checkpoint(Path(init), lp.size, lp.model_size, spec)
        model, init_sha = ck.model, ck.sha256
    run_fp = fingerprint(mode, lp.model_dump(mode="json"), tp.model_dump(mode="json"), params.sensors.model_dump(mode="json"),
                         data_fingerprint(shards), init_sha, code_fingerprint("flows/train.py", "pipelines/learner"))
    trainer = Trainer(model, spec, tp, lp.loss, len(train_idx))
    history: list[dict] = []
    last = out / "last.pt"
    if last.exists():
        doc = read_checkpoint(last)
        if doc["meta"].get("fingerprint") == run_fp and doc.get("train_state"):
            model.load_state_dict(doc["state_dict"])
            trainer.load_state(doc["train_state"])
            history = doc["meta"]["history"]
            print(f"resuming {name} after epoch {trainer.epoch} (step {trainer.step})")
    n_epochs = epochs_needed(len(train_idx), tp)
    meta_base = {"fingerprint": run_fp, "mode": mode, "name": name, "sources": sources, "init": init, "init_sha256": init_sha,
                 "train_frames": int(len(train_idx)), "val_frames": int(len(val_idx)),
                 "val_routes": sorted(set(frames.meta["route_id"][val_idx].tolist())),
                 "frames_by_origin": {str(k): int(v) for k, v in zip(*np.unique(frames.meta["origin"][train_idx], return_counts=True))},
                 "parameters": count_parameters(model), "size": lp.size}
    t0 = time.perf_counter()
    with mlflow_run("learner", name, tags={"stage": "train", "mode": mode, "profile": params.profile}) as run:
        import mlflow

        mlflow.log_params({"mode": mode, "size": lp.size, "sources": ",".join(sources), "init": init or "",
                           "train_frames": len(train_idx), "val_frames": len(val_idx), "parameters": meta_base["parameters"],
                           **{f"train.{k}": v for k, v in tp.model_dump().items()},
                           **{f"loss.{k}": v for k, v in lp.loss.model_dump().items()},
                           **{f"model.{k}": v for k, v in lp.model_size.model_dump().items()},
                           "inputs": spec.describe()})
        with tqdm(total=trainer.total_steps, initial=trainer.step, desc=f"train {name}", unit="step") as bar:
            while trainer.epoch < n_epochs:
                stats = trainer.run_epoch(frames, train_idx, bar)
                val = trainer.validate(frames, val_idx) if len(val_idx) else {}
                row = {"epoch": stats.epoch, "step": trainer.step, "train_samples_per_s": stats.samples_per_s,
                       **{f"train_{k}": v for k, v in stats.terms.items()}, **{f"val_{k}": v for k, v in val.items()}}
                history.append(row)
                mlflow.log_metrics({k: float(v) for k, v in row.items() if k != "epoch"}, step=stats.epoch)
                save_checkpoint(last, model, lp.size, params.sensors.model_dump(mode="json"),
                                {**meta_base, "history": history, "epoch": trainer.epoch, "step": trainer.step},
                                trainer.state())
        wall = time.perf_counter() - t0
        final = history[-1] if history else {}
        metrics = {**{k: final.get(f"val_{k}") for k in HEADLINE}, "epochs": trainer.epoch, "steps": trainer.step,
                   "train_samples_per_s": float(np.mean([h["train_samples_per_s"] for h in history])) if history else 0.0,
                   "train_wall_s": wall, "decode_s": load_s, "train_frames": int(len(train_idx)), "val_frames": int(len(val_idx))}
        save_checkpoint(out / "model.pt", model, lp.size, params.sensors.model_dump(mode="json"),
                        {**meta_base, "history": history, "epoch": trainer.epoch, "step": trainer.step, "metrics": metrics})
        write_json(out / "metrics.json", metrics)
        write_history(out / "history.csv", history)
        mlflow.log_metrics({f"final_{k}": float(v) for k, v in metrics.items() if isinstance(v, (int, float))})
        mlflow.log_artifact(str(out / "metrics.json"))
        mlflow.log_artifact(str(out / "history.csv"))
        import mlflow.pytorch

        mlflow.pytorch.log_model(model, name="model", serialization_format="pickle",
                                 pip_requirements=[f"torch=={torch.__version__.split('+')[0]}"])
        metrics["mlflow_run_id"] = run.info.run_id
    return metrics


def main(argv=None) -> None:
    from pipelines.learner.losses import NonFiniteLoss
    from pipelines.learner.spec import SpecError
    from pipelines.sensors.dataset import ShardError

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", choices=["pretrain", "finetune"])
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    ap.add_argument("--init", help="checkpoint to fine-tune from")
    ap.add_argument("--sources", nargs="*", choices=["step1", "step2", "cf"], help="rendered frame sets to train on")
    ap.add_argument("--name", help="output name under data/learner/ (default: pretrained / finetuned)")
    ap.add_argument("--max-steps", type=int, help="cap on optimiser steps")
    args = ap.parse_args(argv)
    try:
        m = train_flow(args.mode, args.profile, args.init, args.sources, args.name, args.max_steps)
    except (SpecError, ShardError, NonFiniteLoss) as e:  # bad data, a mismatched checkpoint, a diverged run
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    print(f"{args.mode}: {m['epochs']} epochs, {m['steps']} steps in {m['train_wall_s']:.0f} s "
          f"({m['train_samples_per_s']:.0f} samples/s); val waypoint L2 @1 {m['wp_l2_1']}, @10 {m['wp_l2_10']}, "
          f"red-light acc {m['red_light_acc']}")


if __name__ == "__main__":
    run_cli(main)
