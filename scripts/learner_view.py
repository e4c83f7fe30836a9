"""What the learner sees while the expert waits at a red light: its front and focus cameras, as rendered for it.

    python scripts/learner_view.py [--town Town01] [--route Town01_long_000] [--frames 3] [--out docs/learner_view_red_light.png]

Reads the step-1 log of the route (``data/logs/step1``) and the town (``data/towns``), picks
frames where the expert stands at a red light, renders them with the params' cameras and
writes one row per frame: the front view and the focus view, each scaled up by whole pixels
so no detail is invented. The far-side signal head is the one the focus view shows.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from flows.common import DATA, load
    from pipelines.collect.schema import read_log, world_states
    from pipelines.sensors.suite import SensorSuite
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--town", default="Town01")
    ap.add_argument("--route", default="Town01_long_000")
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--out", default=str(REPO / "docs" / "learner_view_red_light.png"))
    args = ap.parse_args()
    params = load()
    files = TownFiles(DATA / "towns" / args.town)
    smap = load_static_map(args.town, files.net, files.layout)
    tables = read_log(DATA / "logs" / "step1" / args.town / args.route)
    cams = [c for c in params.sensors.all_cameras() if c.name in params.learner.inputs.cameras]
    suite = SensorSuite(params.sensors, only=tuple(f"{c.name}_rgb" for c in cams))
    picked, last = [], -10**9
    for row, state in world_states(tables):
        if row["hazard"] == "red_light" and row["ego_speed"] < 0.1 and row["frame"] - last > 20:
            picked.append((row, suite.render(state, smap)))
            last = row["frame"]
            if len(picked) >= args.frames:
                break
    if not picked:
        raise SystemExit(f"{args.route}: the expert never waits at a red light")
    fig, axes = plt.subplots(len(picked), len(cams), figsize=(4 * len(cams), 3 * len(picked)), squeeze=False)
    for r, (row, out) in enumerate(picked):
        for c, cam in enumerate(cams):
            ax = axes[r][c]
            ax.imshow(out[f"{cam.name}_rgb"], interpolation="nearest")
            ax.set_title(f"{cam.name} {cam.width}x{cam.height}, {cam.fov_deg:g} deg | frame {row['frame']}", fontsize=9)
            ax.axis("off")
    fig.suptitle(f"{args.route}: the expert waits at a red light (what the learner sees)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
