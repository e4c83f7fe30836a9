"""How well the learner's density map localises objects on held-out routes, per decoding threshold.

    python bench/map_decoding.py [--data data] [--checkpoint data/learner/pretrained/model.pt] [--frames 600]

The safety controller brakes for the objects it reads from the predicted map, so a phantom
object in the ego's lane stops the car. For held-out step-1 frames (the checkpoint's validation
routes) this decodes the predicted map at several thresholds, every warm cell or only the 3x3
local maxima, and matches the objects to the true ones (the target map's objects, within 2 m):
precision, recall, objects per frame, and phantom objects per frame in the ego's lane (ahead,
|y| < 1.6 m). Prints a table and writes bench/results/map_decoding.json.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
THRESHOLDS = (0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.75, 0.8)
MATCH_M = 2.0
LANE_HALF_WIDTH_M = 1.6


def match(pred, true) -> tuple[int, int, int, int]:
    """(true positives, false positives, misses, false positives in the ego's lane) of one frame."""
    import numpy as np

    used, tp, fp, lane_fp = set(), 0, 0, 0
    for i in range(len(pred)):
        d = np.hypot(true.x - pred.x[i], true.y - pred.y[i]) if len(true) else np.zeros(0)
        j = int(np.argmin(d)) if len(d) else -1
        if j >= 0 and d[j] < MATCH_M and j not in used:
            tp += 1
            used.add(j)
        else:
            fp += 1
            lane_fp += int(pred.x[i] > 0 and abs(pred.y[i]) < LANE_HALF_WIDTH_M)
    return tp, fp, len(true) - len(used), lane_fp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")))
    ap.add_argument("--checkpoint", help="default: <data>/learner/pretrained/model.pt")
    ap.add_argument("--frames", type=int, default=600)
    args = ap.parse_args()
    sys.path.insert(0, str(REPO))
    import numpy as np
    import torch

    from pipelines.learner.checkpoint import load_checkpoint
    from pipelines.learner.controller import decode_interfuser, find_objects, sigmoid
    from pipelines.learner.frames import load_frames
    from pipelines.learner.spec import model_inputs
    from pipelines.sensors.params import SensorsParams

    torch.set_num_threads(1)
    ckpt_path = Path(args.checkpoint or Path(args.data) / "learner" / "pretrained" / "model.pt")
    ck = load_checkpoint(ckpt_path)
    grid = SensorsParams.model_validate(ck.sensors).targets
    held_out = set(ck.meta["val_routes"])
    shards = [p for p in sorted((Path(args.data) / "sensors" / "step1").rglob("*.arrow")) if p.stem in held_out]
    frames = load_frames(shards, ck.spec, progress=False)
    rows = np.sort(np.random.default_rng(0).permutation(len(frames))[:args.frames])
    maps = []
    with torch.inference_mode():
        for start in range(0, len(rows), 64):
            batch = frames.batch(rows[start:start + 64])
            predicted = ck.model(model_inputs(batch, ck.spec))["density_map"].numpy()
            for raw, true in zip(predicted, batch["density_map"]):
                encoded = raw.astype(np.float64)
                encoded[..., 0] = sigmoid(encoded[..., 0])
                maps.append((decode_interfuser(encoded), true))
    results = []
    for peaks in (False, True):
        for th in THRESHOLDS:
            tp = fp = fn = lane_fp = 0
            for physical, true in maps:
                counts = match(find_objects(physical, th, grid, 1.0, peaks_only=peaks), find_objects(true, 0.0, grid, 1.5))
                tp, fp, fn, lane_fp = tp + counts[0], fp + counts[1], fn + counts[2], lane_fp + counts[3]
            r = {"decoding": "peaks" if peaks else "cells", "threshold": th, "precision": tp / max(tp + fp, 1),
                 "recall": tp / max(tp + fn, 1), "objects_per_frame": (tp + fp) / len(maps),
                 "true_objects_per_frame": (tp + fn) / len(maps), "lane_phantoms_per_frame": lane_fp / len(maps)}
            results.append(r)
            print(f"{r['decoding']:5s} threshold {th:.2f}: precision {r['precision']:.2f} recall {r['recall']:.2f} "
                  f"objects/frame {r['objects_per_frame']:.2f} (true {r['true_objects_per_frame']:.2f}) "
                  f"in-lane phantoms/frame {r['lane_phantoms_per_frame']:.3f}")
    out = REPO / "bench" / "results" / "map_decoding.json"
    doc = {"checkpoint": str(ckpt_path), "checkpoint_sha256": ck.sha256, "frames": len(maps),
           "routes": sorted(held_out), "match_m": MATCH_M, "results": results}
    from bench.host import save

    save(out, doc)


if __name__ == "__main__":
    main()
