"""Open loop: how far inside a turn a checkpoint's waypoints lie, on the held-out step-1 frames of its own split.

    python scripts/turn_bias.py data/learner/pretrained/model.pt [--data data] [--json out.json]

For the validation routes' frames (``learner.train``'s split: the routes the checkpoint never trained on) whose expert
waypoints turn by more than 0.3 rad by the last one (left or right; and ``straight``, under 0.05 rad), the signed
lateral error of predicted waypoints 2, 4 and 6 against the expert's, across the expert's own heading there, positive
toward the inside of the turn. The closed-loop counterpart is ``scripts/turn_offsets.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
TURN_RAD, STRAIGHT_RAD, MOVING_M = 0.3, 0.05, 8.0  # turn by the last waypoint; frames whose last one is this far
STEPS = (1, 3, 5)  # waypoints 2, 4 and 6 (0.5 s apart)


def inside_errors(pred, true, sign: float):
    """Per frame and step of ``STEPS``: the lateral error of ``pred`` against ``true`` (N, n, 2, ego frame) across
    ``true``'s heading, times ``sign`` (+1 for a left turn: positive is inside)."""
    import numpy as np

    out = []
    for k in STEPS:
        h = true[:, k + 1] - true[:, k - 1]
        h = h / (np.linalg.norm(h, axis=1, keepdims=True) + 1e-9)
        d = pred[:, k] - true[:, k]
        out.append(sign * (h[:, 0] * d[:, 1] - h[:, 1] * d[:, 0]))
    return np.stack(out, 1)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint")
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")), help="holds sensors/step1/")
    ap.add_argument("--params", default=str(REPO / "params.yaml"))
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args(argv)

    import numpy as np
    import torch

    from pipelines.learner.checkpoint import load_checkpoint
    from pipelines.learner.dataset import find_shards
    from pipelines.learner.frames import load_frames, split_by_route
    from pipelines.learner.spec import model_inputs
    from pipelines.params import load_params

    torch.set_num_threads(1)
    train = load_params(args.params).learner.train
    ck = load_checkpoint(Path(args.checkpoint))
    frames = load_frames(find_shards(Path(args.data) / "sensors" / "step1"), ck.spec, progress=False)
    _, val = split_by_route(frames, train.val_route_fraction, train.seed)
    pred, true = [], []
    with torch.inference_mode():
        for s in range(0, len(val), 128):
            batch = frames.batch(val[s:s + 128])
            pred.append(ck.model(model_inputs(batch, ck.spec))["waypoints"].numpy())
            true.append(np.asarray(batch["waypoints"]))
    pred, true = np.concatenate(pred), np.concatenate(true)
    turn = np.arctan2(true[:, -1, 1], np.maximum(true[:, -1, 0], 1e-3))
    moving = np.linalg.norm(true[:, -1], axis=1) > MOVING_M
    doc = {"checkpoint": args.checkpoint, "checkpoint_sha256": ck.sha256, "frames": int(len(val))}
    for name, sel, sign in (("left", (turn > TURN_RAD) & moving, 1.0), ("right", (turn < -TURN_RAD) & moving, -1.0),
                            ("straight", (np.abs(turn) < STRAIGHT_RAD) & moving, 1.0)):
        err = inside_errors(pred[sel], true[sel], sign)
        doc[name] = {"frames": int(sel.sum()), **{f"wp{k + 1}_inside_median_m": round(float(np.median(err[:, i])), 3)
                                                  for i, k in enumerate(STEPS)},
                     **{f"wp{k + 1}_inside_mean_m": round(float(err[:, i].mean()), 3) for i, k in enumerate(STEPS)}}
        print(f"{name:8s} {sel.sum():4d} frames  inside, median: " +
              "  ".join(f"wp{k + 1} {np.median(err[:, i]):+.2f} m" for i, k in enumerate(STEPS)))
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
