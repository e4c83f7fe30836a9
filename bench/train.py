"""Benchmark of the learner: training throughput, inference latency and the closed loop with rendering.

    python bench/train.py [--data data] [--frames 3000] [--steps 40] [--town Town05] [--kind short] [--routes 2]

Prints and writes bench/results/train.json:

* ``decode``: frames per second decoding the rendered lz4 shards into memory once (the
  training path), beside shuffled per-item reads through the memory-mapped ``SensorDataset``;
* ``train``: optimiser steps of batch 32 from memory, samples per second, for the ``cpu`` size
  on 1 and 2 torch threads and the ``paper`` size on 2; ``end_to_end``: one epoch of the
  decoded frames including their decoding;
* ``inference``: ms per frame (batch 1, one thread) for both sizes;
* ``closed_loop``: the learner (the pre-trained checkpoint if there is one, else an untrained
  ``cpu`` model) driving Town05 routes with its sensors rendered every control step (10 Hz):
  simulated seconds per wall second and each part's share (world, sensors, model, controller,
  criteria and the rest).

Floors at the ``cpu`` size: training >= 100 samples/s, closed loop >= 10x real time (so the default run's evaluation
stays within its time). Figures are medians of repeated measurements in one run: the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FLOORS = {"train_samples_per_s": 100.0, "closed_loop_x_real_time": 10.0}


def measure_decode(shards, spec, max_frames: int) -> tuple[dict, object]:
    """Decode whole shards until ``max_frames``; and 500 shuffled items through the per-item dataset."""
    import numpy as np

    from pipelines.learner.dataset import SensorDataset
    from pipelines.learner.frames import FrameSet, learner_columns, read_shard_frames

    parts, n, t0 = [], 0, time.perf_counter()
    for p in shards:
        parts.append(read_shard_frames(p, spec))
        n += len(parts[-1])
        if n >= max_frames:
            break
    decode_s = time.perf_counter() - t0
    frames = FrameSet.concat(parts)
    ds = SensorDataset([p for p in shards[:len(parts)]], columns=list(learner_columns(spec)))
    idx = np.random.default_rng(0).permutation(len(ds))[:500]
    t0 = time.perf_counter()
    for i in idx:
        ds[int(i)]
    shuffled = len(idx) / (time.perf_counter() - t0)
    return {"frames": len(frames), "decode_frames_per_s": len(frames) / decode_s,
            "shuffled_items_per_s": shuffled, "shards": len(parts)}, frames


def measure_train(frames, spec, size_name: str, threads: int, steps: int, batch: int = 32) -> dict:
    """Samples per second of ``steps`` optimiser steps (after 3 warm-up steps), median over blocks of 5 steps."""
    import numpy as np
    import torch

    from pipelines.learner.model import LearnerModel, count_parameters
    from pipelines.learner.params import SIZES, LossParams, TrainParams
    from pipelines.learner.train import Trainer

    torch.set_num_threads(threads)
    torch.manual_seed(0)
    model = LearnerModel(SIZES[size_name], spec)
    trainer = Trainer(model, spec, TrainParams(batch_size=batch, epochs=1, warmup_steps=0), LossParams(), len(frames))
    rng = np.random.default_rng(0)
    rates = []
    for k in range(3 + steps):
        rows = np.sort(rng.choice(len(frames), batch, replace=False))
        t0 = time.perf_counter()
        trainer.train_step(frames, rows)
        if k >= 3:
            rates.append(batch / (time.perf_counter() - t0))
    blocks = [statistics.mean(rates[i:i + 5]) for i in range(0, len(rates), 5)]
    return {"size": size_name, "threads": threads, "batch": batch, "steps": steps, "parameters": count_parameters(model),
            "samples_per_s": statistics.median(blocks), "samples_per_s_min": min(blocks), "samples_per_s_max": max(blocks)}


def measure_inference(frames, spec, size_name: str, repeats: int = 30) -> dict:
    import torch

    from pipelines.learner.model import LearnerModel
    from pipelines.learner.params import SIZES
    from pipelines.learner.spec import model_inputs

    torch.set_num_threads(1)
    model = LearnerModel(SIZES[size_name], spec).eval()
    times = []
    with torch.inference_mode():
        for i in range(repeats + 3):
            t0 = time.perf_counter()
            model(model_inputs(frames.batch([i % len(frames)]), spec))
            if i >= 3:
                times.append(1000 * (time.perf_counter() - t0))
    return {"size": size_name, "threads": 1, "ms_per_frame": statistics.median(times), "ms_min": min(times), "ms_max": max(times)}


def measure_closed_loop(params, checkpoint: Path, town: str, kind: str, n_routes: int) -> dict:
    """The learner on ``n_routes`` routes of ``town`` with rendering, one process; shares of each part."""
    import torch

    from flows.evaluate_route import build_agent
    from pipelines.leaderboard.runner import run_route
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles

    torch.set_num_threads(1)
    files = TownFiles(Path(os.environ.get("CFD_DATA", REPO / "data")) / "towns" / town)
    net = read_net(files.net)
    routes = [r for r in read_routes(files.routes) if r.kind == kind][:n_routes]
    ep = params.evaluate.model_copy(update={"agents": ["learner"], "checkpoint": checkpoint})
    per_route = []
    for r in routes:
        plan = plan_route(net, r)
        agent, suite, targets = build_agent("learner", ep, params)
        with World(files, params.world, seed=7) as world:
            t0, c0 = time.perf_counter(), time.process_time()
            outcome, _ = run_route(world, plan, agent, ep, params.world.step_length,
                                   sensor_suite=lambda s: suite.render(s, world.static_map), targets=targets)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        sim = outcome.meta["steps"] * params.world.step_length
        t = outcome.meta["timing_s"]
        loop = t["world"] + t["sensors"] + t["agent"] + t["criteria"]
        parts = {"world": t["world"], "sensors": t["sensors"], "model": t.get("agent_model", 0.0),
                 "controller": t.get("agent_controller", 0.0), "criteria": t["criteria"]}
        parts["other"] = max(wall - sum(parts.values()), 0.0)
        per_route.append({"route": r.id, "sim_s": sim, "wall_s": wall, "loop_wall_s": loop,
                          "x_real_time": sim / loop if loop else 0.0, "x_real_time_with_start": sim / wall if wall else 0.0,
                          # this process's CPU seconds (SUMO and the GL threads included): steadier than wall time when
                          # other jobs share the cores
                          "cpu_s": cpu, "x_real_time_cpu_with_start": sim / cpu if cpu else 0.0,
                          "rc": outcome.completion_pct if hasattr(outcome, "completion_pct") else None,
                          "share": {k: v / wall for k, v in parts.items()}, "end": outcome.to_json().get("end")})
    share = {k: statistics.median(p["share"][k] for p in per_route) for k in per_route[0]["share"]}
    return {"town": town, "kind": kind, "routes": per_route, "checkpoint": str(checkpoint),
            "x_real_time": statistics.median(p["x_real_time"] for p in per_route), "share": share}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")))
    ap.add_argument("--frames", type=int, default=3000, help="frames decoded for the training figures")
    ap.add_argument("--steps", type=int, default=40, help="optimiser steps timed per configuration")
    ap.add_argument("--paper-steps", type=int, default=5)
    ap.add_argument("--town", default="Town05")
    ap.add_argument("--kind", default="short")
    ap.add_argument("--routes", type=int, default=2)
    args = ap.parse_args()
    os.environ["CFD_DATA"] = args.data
    import sys

    sys.path.insert(0, str(REPO))
    from flows.common import load
    from pipelines.learner.spec import input_spec

    params = load()
    lp = params.learner
    spec = input_spec(params.sensors, lp.inputs)
    shards = sorted((Path(args.data) / "sensors" / "step1").rglob("*.arrow"))
    if not shards:
        raise SystemExit(f"no rendered step-1 shards under {args.data}/sensors/step1: run `dvc repro render_pretrain` first")
    decode, frames = measure_decode(shards, spec, args.frames)
    print(f"decode: {decode['decode_frames_per_s']:.0f} frames/s decoding whole shards; "
          f"{decode['shuffled_items_per_s']:.0f} items/s shuffled per-item reads ({decode['frames']} frames)")
    train = [measure_train(frames, spec, "cpu", 1, args.steps), measure_train(frames, spec, "cpu", 2, args.steps),
             measure_train(frames, spec, "paper", 2, args.paper_steps)]
    for t in train:
        print(f"train {t['size']:<6} {t['threads']} thread(s): {t['samples_per_s']:.1f} samples/s "
              f"({t['samples_per_s_min']:.1f}-{t['samples_per_s_max']:.1f}), {t['parameters']:,} parameters")
    cpu2 = train[1]["samples_per_s"]
    n = decode["frames"]
    end_to_end = n / (n / decode["decode_frames_per_s"] + n / cpu2)
    print(f"end to end (decode once + one epoch, cpu, 2 threads): {end_to_end:.1f} samples/s")
    inference = [measure_inference(frames, spec, "cpu"), measure_inference(frames, spec, "paper", repeats=10)]
    for i in inference:
        print(f"inference {i['size']:<6}: {i['ms_per_frame']:.1f} ms/frame on one thread")
    ckpt = Path(args.data) / "learner" / "pretrained" / "model.pt"
    tmp = None
    if not ckpt.exists():
        import torch

        from pipelines.learner.checkpoint import save_checkpoint
        from pipelines.learner.model import LearnerModel

        torch.manual_seed(0)
        tmp = tempfile.TemporaryDirectory()
        ckpt = save_checkpoint(Path(tmp.name) / "untrained.pt", LearnerModel(lp.model_size, spec), lp.size,
                               params.sensors.model_dump(mode="json"), {"untrained": True})
    closed = measure_closed_loop(params, ckpt, args.town, args.kind, args.routes)
    from bench.host import shown_path

    closed["checkpoint"] = shown_path(ckpt) if tmp is None else "untrained (a seeded LearnerModel, not kept)"
    print(f"closed loop ({closed['town']} {closed['kind']}, {len(closed['routes'])} routes, {ckpt.name}): "
          f"x{closed['x_real_time']:.1f} real time; shares " + ", ".join(f"{k} {v:.0%}" for k, v in closed["share"].items()))
    result = {"decode": decode, "train": train, "end_to_end_samples_per_s": end_to_end, "inference": inference,
              "closed_loop": closed, "floors": FLOORS,
              "meets_floor": {"train_samples_per_s": cpu2 >= FLOORS["train_samples_per_s"],
                              "closed_loop_x_real_time": closed["x_real_time"] >= FLOORS["closed_loop_x_real_time"]},
              "torch_threads_note": "the 2 cores here deliver about one core"}
    out = REPO / "bench" / "results" / "train.json"
    from bench.host import save

    save(out, result)
    if tmp is not None:
        tmp.cleanup()


if __name__ == "__main__":
    main()
