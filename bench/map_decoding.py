"""How well the learner's density map finds the actors on held-out routes, per decoding rule.

    python bench/map_decoding.py [--data data] [--checkpoint data/learner/pretrained/model.pt] [--frames 600]
                                 [--out bench/results/map_decoding.json] [--note "how it was trained"]

The safety controller brakes for the objects it reads from the predicted map, so a phantom
object in the ego's lane stops the car and a missed one is hit. For held-out step-1 frames (the
checkpoint's validation routes: Town05 is never rendered for pre-training, so these are whole
training-town routes the learner never saw) this decodes the predicted map with several rules:
every cell above a threshold (``cells``), the 3x3 local maxima above it (``peaks``), and
InterFuser's rule the controller uses (``interfuser``: cells above ``object_threshold``, or local
maxima above ``peak_threshold``, from ``learner.controller``), and matches the objects to the true
ones (the target map's, within 2 m; :mod:`pipelines.learner.map_eval`): precision, recall (also by
distance ahead), objects per frame and phantom objects per frame in the ego's lane (ahead,
|y| < 1.6 m). ``scope`` ``map`` scores the whole map (2 m behind to 18 m ahead, 10 m either
side), ``ahead`` only centres ahead of the ego (x >= 0), the objects the controller checks.
``floor`` says whether the controller's rule meets issue 19's floor (precision and recall >= 0.6,
lane phantoms <= 0.1 per frame, scope ``ahead``). Also the pooled IoU of occupied cells. Prints a
table and writes the JSON (with ``conflicts``: how often the controller's conflict check on the predicted
objects, along the frame's expert path, stops the car where the true objects would not, or misses one they
raise, per ``parallel_snap_deg``; and ``before``: the headline of the JSON it replaces, if it was of
another checkpoint).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
THRESHOLDS = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
SNAPS_DEG = (0.0, 20.0, 30.0, 45.0)  # the controller's parallel_snap_deg values whose conflict check is scored
FLOOR = {"precision": 0.6, "recall": 0.6, "lane_phantoms_per_frame": 0.1}


def headline(doc: dict) -> dict:
    """The controller's rule at scope ``ahead`` (or, for a JSON of the old format, its best-precision row)."""
    rows = doc.get("results", [])
    rule = [r for r in rows if r.get("decoding") == "interfuser" and r.get("scope") == "ahead"]
    if rule:
        return {k: doc.get(k) for k in ("checkpoint", "checkpoint_sha256", "frames")} | {"controller_rule": rule[0]}
    best = max(rows, key=lambda r: r["precision"], default=None)
    at_75 = [r for r in rows if r.get("decoding") == "peaks" and r.get("threshold") == 0.75]
    return {k: doc.get(k) for k in ("checkpoint", "checkpoint_sha256", "frames")} | {
        "best_precision_row": best, "controller_rule_then": at_75[0] if at_75 else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")))
    ap.add_argument("--checkpoint", help="default: <data>/learner/pretrained/model.pt")
    ap.add_argument("--frames", type=int, default=600)
    ap.add_argument("--out", default=str(REPO / "bench" / "results" / "map_decoding.json"))
    ap.add_argument("--note", default="", help="how the checkpoint was trained, recorded in the JSON")
    args = ap.parse_args()
    sys.path.insert(0, str(REPO))
    import numpy as np
    import torch

    from pipelines.learner.checkpoint import load_checkpoint
    from pipelines.learner.controller import find_objects, physical_map
    from pipelines.learner.frames import load_frames
    from pipelines.learner.losses import IOU_PROB, OCCUPIED_PROB
    from pipelines.learner.map_eval import MATCH_M, ConflictScore, MapScore, true_objects
    from pipelines.learner.spec import model_inputs
    from pipelines.params import load_params
    from pipelines.sensors.params import SensorsParams

    torch.set_num_threads(1)
    ckpt_path = Path(args.checkpoint or Path(args.data) / "learner" / "pretrained" / "model.pt")
    ck = load_checkpoint(ckpt_path)
    grid = SensorsParams.model_validate(ck.sensors).targets
    cp = load_params().learner.controller
    held_out = set(ck.meta["val_routes"])
    shards = [p for p in sorted((Path(args.data) / "sensors" / "step1").rglob("*.arrow")) if p.stem in held_out]
    frames = load_frames(shards, ck.spec, progress=False, extra_meta=("pose_shift_m",))
    logged = np.flatnonzero(np.asarray(frames.meta["pose_shift_m"]) == 0.0)  # recovery views left out: the logged drive's frames
    rows = np.sort(logged[np.random.default_rng(0).permutation(len(logged))[:args.frames]])
    maps, paths = [], []
    inter = union = 0
    with torch.inference_mode():
        for start in range(0, len(rows), 64):
            batch = frames.batch(rows[start:start + 64])
            predicted = ck.model(model_inputs(batch, ck.spec))["density_map"].numpy()
            paths += list(np.asarray(batch["waypoints"], np.float64))
            for raw, true in zip(predicted, np.asarray(batch["density_map"], np.float64)):
                physical = physical_map(raw)
                maps.append((physical, true_objects(true, grid)))
                p, t = physical[..., 0] >= IOU_PROB, true[..., 0] >= OCCUPIED_PROB
                inter, union = inter + int((p & t).sum()), union + int((p | t).sum())
    rules = [("cells", th, dict(threshold=th, peaks_only=False)) for th in THRESHOLDS]
    rules += [("peaks", th, dict(threshold=th, peaks_only=True)) for th in THRESHOLDS]
    rules.append(("interfuser", [cp.object_threshold, cp.peak_threshold],
                  dict(threshold=cp.object_threshold, peaks_only=False, peak_threshold=cp.peak_threshold)))
    results = []
    for scope in ("map", "ahead"):
        for name, th, kw in rules:
            score = MapScore(ahead_only=scope == "ahead")
            for physical, true in maps:
                score.add(find_objects(physical, grid=grid, merge_radius_m=cp.merge_radius_m, **kw), true)
            r = {"scope": scope, "decoding": name, "threshold": th, **score.summary()}
            results.append(r)
            print(f"{scope:5s} {name:10s} {str(th):10s}: precision {r['precision']:.3f} recall {r['recall']:.3f} "
                  f"objects/frame {r['objects_per_frame']:.2f} (true {r['true_objects_per_frame']:.2f}) "
                  f"lane phantoms/frame {r['lane_phantoms_per_frame']:.3f}")
    conflicts = []
    for snap in SNAPS_DEG:
        cs, p = ConflictScore(), cp.model_copy(update={"parallel_snap_deg": snap})
        for (physical, true), path in zip(maps, paths):
            cs.add(find_objects(physical, cp.object_threshold, grid, cp.merge_radius_m, peak_threshold=cp.peak_threshold),
                   true, path, p)
        conflicts.append({"parallel_snap_deg": snap, **cs.summary()})
        c = conflicts[-1]
        print(f"conflicts, parallel_snap_deg {snap:4.0f}: false {c['false_conflicts_per_frame']:.3f}/frame, missed "
              f"{c['missed_conflicts']} of {c['true_conflicts']} true")
    rule = next(r for r in results if r["scope"] == "ahead" and r["decoding"] == "interfuser")
    floor = {"precision": rule["precision"] >= FLOOR["precision"], "recall": rule["recall"] >= FLOOR["recall"],
             "lane_phantoms_per_frame": rule["lane_phantoms_per_frame"] <= FLOOR["lane_phantoms_per_frame"]}
    out = Path(args.out)
    before = None
    if out.exists():
        old = json.loads(out.read_text())
        before = old.get("before") if old.get("checkpoint_sha256") == ck.sha256 else headline(old)
    from bench.host import shown_path

    doc = {"checkpoint": shown_path(ckpt_path), "checkpoint_sha256": ck.sha256, "checkpoint_note": args.note,
           "checkpoint_epoch": ck.meta.get("epoch"), "checkpoint_step": ck.meta.get("step"), "frames": len(maps),
           "frames_from": "step-1 frames of the checkpoint's validation routes (training towns, routes held out), "
                          "logged views only (no recovery view)",
           "routes": sorted(held_out), "match_m": MATCH_M, "merge_radius_m": cp.merge_radius_m,
           "occupied_cell_iou": inter / union if union else 0.0, "floor": FLOOR,
           "controller_rule_meets_floor": floor, "results": results, "conflicts": conflicts, "before": before}
    print(f"occupied-cell IoU {doc['occupied_cell_iou']:.3f}; controller rule (ahead) meets the floor: {floor}")
    from bench.host import save

    save(out, doc)


if __name__ == "__main__":
    main()
