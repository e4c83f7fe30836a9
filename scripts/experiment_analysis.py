"""Why the arms drive as they do: what each arm trained on, what it learned offline, how its routes ended.

Reads a finished experiment (the finetune and evaluate_finetuned outputs of ``dvc repro``) and
writes ``docs/results/experiment/experiment_analysis.json`` with, per arm (over its seeds):

* the expert's action classes (GO / SLOW / STOP) and red-light share of the frames it trained on,
  recomputed from shard metadata with the arm selection the fine-tune used (``pipelines.learner.arms``),
  and of the k frames it swapped in against the k originals it dropped;
* its validation metrics on the held-out step-2 routes (``data/learner/<arm>_s<seed>/metrics.json``);
* how its closed-loop routes ended (completed, blocked, timeout, deviation, ...) and its infractions by kind;
* the CF yield of the counterfactual stage (``data/cf_report/quality.json``).

    python scripts/experiment_analysis.py [--data data] [--out docs/results/experiment/experiment_analysis.json]
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import statistics
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

EXTRA_META = ("action_class", "is_red_light")  # beside the frame reader's own META_KEEP
VAL_KEYS = ("loss", "wp_l2_1", "wp_l2_5", "wp_l2_10", "light_acc", "red_light_acc", "stop_sign_acc", "junction_acc",
            "map_iou")


def shard_meta(sensor_root: Path, sources: list[str]) -> dict[str, np.ndarray]:
    """The metadata columns of every shard, in the fine-tune's row order: its shard list and its frame reader,
    in the reader's metadata-only mode (no tensor decoded)."""
    from flows.train import source_shards
    from pipelines.learner.frames import load_frames

    return load_frames(source_shards(sources, sensor_root), None, progress=False, extra_meta=EXTRA_META).meta


def class_shares(meta: dict, rows: np.ndarray, names: tuple[str, ...]) -> dict[str, float]:
    classes = np.asarray(meta["action_class"][rows], dtype=int)
    out = {name: float(np.mean(classes == i)) if len(rows) else float("nan") for i, name in enumerate(names)}
    out["red_light"] = float(np.mean(np.asarray(meta["is_red_light"][rows], dtype=bool))) if len(rows) else float("nan")
    out["frames"] = int(len(rows))
    return out


def teleport_standing_s() -> float:
    """Seconds of standing after which SUMO teleported a standing vehicle in the evaluated runs: the session's
    ``--time-to-teleport`` (``pipelines.world.session.TIME_TO_TELEPORT_S``, 300 s now; 120 s before), less the step
    it takes. The evaluations record no time-to-teleport of their own, so a run made before the change needs
    ``--teleport-s 119``."""
    from pipelines.world.session import TIME_TO_TELEPORT_S

    return TIME_TO_TELEPORT_S - 1.0


def standing_before(trace, time_s: float, speed: float = 0.1) -> float:
    """Seconds the ego had stood still (below ``speed``) when ``time_s`` came."""
    t, v = trace["time"].to_numpy(), trace["speed"].to_numpy()
    moving = t[(t <= time_s) & (v > speed)]
    return float(time_s - (moving.max() if moving.size else t.min()))


def route_outcomes(eval_root: Path, teleport_s: float | None = None) -> dict:
    """End reasons and infraction counts of every route; vehicle collisions after ``teleport_s`` of standing apart
    (default :func:`teleport_standing_s`): SUMO teleported the standing ego then, so those hits are the coupling's,
    not the policy's."""
    import polars as pl

    teleport_s = teleport_standing_s() if teleport_s is None else teleport_s
    ends, infractions, rc, teleport_hits = collections.Counter(), collections.Counter(), [], []
    for meta in sorted(eval_root.glob("*/learner/*/routes/*/meta.json")):
        o = json.loads(meta.read_text())["outcome"]
        ends[o["end"]] += 1
        rc.append(o["route_completion"])
        trace = None
        for inf in o["infractions"]:
            infractions[inf["kind"]] += 1
            if inf["kind"] == "collisions_vehicle":
                trace = trace if trace is not None else pl.read_parquet(meta.parent / "trace.parquet")
                if standing_before(trace, inf["time"]) >= teleport_s:
                    teleport_hits.append(o["route_id"])
    return {"routes": len(rc), "ends": dict(ends), "infractions": dict(infractions), "teleport_standing_s": teleport_s,
            "vehicle_collisions_after_teleport_standing": len(teleport_hits), "teleport_hit_routes": teleport_hits,
            "rc_mean": statistics.fmean(rc) if rc else float("nan")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")))
    ap.add_argument("--out", default=str(REPO / "docs" / "results" / "experiment" / "experiment_analysis.json"))
    ap.add_argument("--teleport-s", type=float, default=None,
                    help="standing seconds after which SUMO teleported (default: the session's time-to-teleport - 1; "
                         "119 for runs before the 300 s setting)")
    args = ap.parse_args()
    data = Path(args.data)

    from flows.train import ARM_SOURCES
    from pipelines.learner.arms import arm_plan, design
    from pipelines.params import load_params
    from pipelines.student.model import class_names

    params = load_params()
    DEFAULT_CLASS_NAMES = class_names()
    fp, tp = params.finetune, params.learner.train
    meta = shard_meta(data / "sensors", ARM_SOURCES)
    d = design(meta, fp.arms, fp.budget, fp.cf_share, tp.val_route_fraction, tp.seed)
    arms: dict[str, dict] = {}
    for arm in fp.arms:
        per_seed = []
        for seed in fp.seeds:
            plan = arm_plan(meta, d, arm, seed)
            swapped_in = plan.train[np.asarray(meta["origin"][plan.train]) != "original"]
            metrics_path = data / "learner" / f"{arm}_s{seed}" / "metrics.json"
            metrics = json.loads(metrics_path.read_text()) if metrics_path.exists() else {}
            per_seed.append({
                "seed": seed,
                "train": class_shares(meta, plan.train, DEFAULT_CLASS_NAMES),
                "swapped_in": class_shares(meta, swapped_in, DEFAULT_CLASS_NAMES),
                "dropped": class_shares(meta, plan.dropped, DEFAULT_CLASS_NAMES),
                "validation": {k: metrics.get(k) for k in VAL_KEYS},
                "closed_loop": route_outcomes(data / "eval_learner" / f"{arm}_s{seed}", args.teleport_s),
            })
        arms[arm] = {"seeds": per_seed}
    pretrained = route_outcomes(data / "eval_learner" / "pretrained", args.teleport_s)
    quality_path = data / "cf_report" / "quality.json"
    quality = json.loads(quality_path.read_text()) if quality_path.exists() else {}
    doc = {"budget": d.budget, "k": d.k, "cf_share": d.cf_share, "cf_share_source": d.cf_share_source,
           "available": d.available, "arms": arms, "pretrained_closed_loop": pretrained,
           "cf_yield": {k: quality.get(k) for k in ("n_anchors", "n_queries", "n_cfs", "n_realised", "n_valid",
                                                     "n_valid_unattributed", "n_removed_by_null_edit", "expert_validity",
                                                     "expert_validity_unattributed", "valid_per_anchor", "by_edit_kind",
                                                     "by_target_class", "random_control")}}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(doc, indent=1, default=float))

    print(f"budget {d.budget}, k {d.k} (cf_share {d.cf_share:.4f} from the {d.cf_share_source}); available {d.available}")
    print("| arm | seed | train GO/SLOW/STOP | red | swapped in GO/SLOW/STOP | dropped GO/SLOW/STOP | val wp L2@10 | "
          "red acc | routes completed | ends |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for arm, a in arms.items():
        for s in a["seeds"]:
            t, w, dr, v, c = s["train"], s["swapped_in"], s["dropped"], s["validation"], s["closed_loop"]
            def trio(x):
                return "/".join(f"{x[n]:.2f}" if x["frames"] else "–" for n in DEFAULT_CLASS_NAMES)
            print(f"| {arm} | {s['seed']} | {trio(t)} | {t['red_light']:.2f} | {trio(w)} | {trio(dr)} | "
                  f"{v.get('wp_l2_10') or float('nan'):.2f} | {v.get('red_light_acc') or float('nan'):.2f} | "
                  f"{c['ends'].get('completed', 0)}/{c['routes']} | {c['ends']} |")
    print(f"pretrained: {pretrained}")


if __name__ == "__main__":
    main()
