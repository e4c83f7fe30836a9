"""Contact sheet of the sensors for one step-2 anchor frame and one realised CF of it -> docs/sensors_contact_sheet.png.

    CFD_DATA=data .venv/bin/python bench/contact_sheet.py [--cf-shard DIR] [--cf-id ROUTE:FRAME:K]

Both frames come from the pipeline's own outputs, read exactly as the render stage reads them
(``flows.render_shard.read_source``): the CF is a real one of the counterfactual stage (its edited
WorldState in ``data/counterfactuals/<town>/<route>/cf_*.parquet``, its targets the expert's
relabel of that world), the anchor its step-2 frame in ``data/logs/step2``. Default CF: the first
valid one that turns a signal red (else any valid one). Columns:
front camera, LiDAR BEV histogram (red = low bin, green = high bin), density map (prob, arrows =
actor heading), expert waypoints and route target point in the ego frame.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO / ".numba_cache"))


def main(argv=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import json

    import polars as pl

    from flows.common import DATA
    from flows.render_shard import ANCHOR_SOURCE, SOURCE_ROOTS, read_source
    from pipelines.collect.schema import world_states
    from pipelines.sensors.params import SensorsParams
    from pipelines.sensors.suite import FrameMeta, SensorSuite
    from pipelines.sensors.targets import grid_centres
    from pipelines.student.model import class_names
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.static_map import load_static_map

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cf-shard", default=None, help="data/counterfactuals/<town>/<route> (default: the first with a valid CF)")
    ap.add_argument("--cf-id", default=None, help="<route>:<anchor frame>:<cf index> (default: a valid signal CF if any)")
    ap.add_argument("--out", default=str(REPO / "docs" / "sensors_contact_sheet.png"))
    args = ap.parse_args(argv)

    shards = [Path(args.cf_shard)] if args.cf_shard else sorted(p.parent for p in SOURCE_ROOTS["cf"].rglob("cf_samples.parquet"))
    pick = None
    # a signal turned red (the lamp is on camera; a light turned green is often above the frame when the ego
    # waits at the stop line) anywhere first, then any valid CF
    stop = class_names().index("STOP")
    for kinds in ((["signal"], None) if not args.cf_id else ((None,))):
        for shard in shards:
            tables = read_source(shard, "cf")
            frames = tables["frames"]
            if frames.height == 0:
                continue
            samples = pl.read_parquet(shard / "cf_samples.parquet").with_columns(
                cf_id=pl.col("query_key") + ":" + pl.col("cf_index").cast(pl.String))
            cand = samples.filter(pl.col("cf_id").is_in(frames["cf_id"].implode()))
            if args.cf_id:
                cand = cand.filter(pl.col("cf_id") == args.cf_id)
            if kinds:
                cand = cand.filter(pl.col("edit_kind").is_in(kinds) & (pl.col("expert_class") == stop))
            if cand.height:
                pick = (shard, tables, cand.row(0, named=True))
                break
        if pick:
            break
    if pick is None:
        raise SystemExit(f"no rendered-eligible CF found in {[str(s) for s in shards]} (cf id {args.cf_id})")
    shard, tables, sample = pick
    cf_row, cf_state = next((r, st) for r, st in world_states(tables) if r["cf_id"] == sample["cf_id"])
    anchor_dir = SOURCE_ROOTS[ANCHOR_SOURCE] / shard.relative_to(SOURCE_ROOTS["cf"])
    row, st = next((r, s_) for r, s_ in world_states(read_source(anchor_dir, ANCHOR_SOURCE)) if r["frame"] == cf_row["anchor_frame"])
    town, route_id = st.town, row["route_id"]
    tdir = DATA / "towns" / town
    net = read_net(tdir / "net.net.xml")
    sm = load_static_map(town, tdir / "net.net.xml", tdir / "layout.add.xml", net=net)
    plan = plan_route(net, next(r for r in read_routes(tdir / "routes.json") if r.id == route_id))

    suite = SensorSuite(SensorsParams())
    cn = class_names()

    def waypoints(r):
        return np.stack([np.asarray(r["wp_x"]), np.asarray(r["wp_y"])], 1)

    r0 = suite.row(st, sm, plan, waypoints(row), FrameMeta(ANCHOR_SOURCE, route_id, row["frame"]), "ego")
    r1 = suite.row(cf_state, sm, plan, waypoints(cf_row), FrameMeta("cf", route_id, cf_row["frame"], "cf", cf_row["anchor_frame"],
                                                                    cf_row["cf_id"]), "ego")
    edits = json.loads(sample["edits_json"])
    edit_txt = ", ".join(f"{e['kind']} {e.get('actor_id') or e.get('tls_id', '')}" + (f" -> {e['state']}" if "state" in e else "")
                         for e in edits)
    lp = suite.params.lidar
    xs, ys = grid_centres(suite.params.targets)
    fig, axes = plt.subplots(2, 4, figsize=(17, 7.2), gridspec_kw={"width_ratios": [1.45, 1, 1, 1]})
    for ax_row, r, title in ((axes[0], r0, f"step-2 anchor frame {row['frame']}: expert {cn[row['action_class']]} "
                                           f"({row['hazard']}), brake {row['brake']:.2f}"),
                             (axes[1], r1, f"CF {cf_row['cf_id']} ({sample['edit_kind']}: {edit_txt[:60]})\n"
                                           f"expert relabel {cn[cf_row['action_class']]} ({cf_row['hazard']}), brake {cf_row['brake']:.2f}")):
        ax_row[0].imshow(r["front_rgb"])
        ax_row[0].set_title(title, fontsize=9)
        bev = r["lidar_bev"].astype(np.float32) / lp.bev_hist_max
        ax_row[1].imshow(np.stack([bev[0], bev[1], np.zeros_like(bev[0])], -1),
                         extent=[lp.bev_y_max, lp.bev_y_min, lp.bev_x_min, lp.bev_x_max])
        ax_row[1].set_title("LiDAR BEV (red <=0.5 m, green above)", fontsize=9)
        dm = r["density_map"]
        ext = [ys[0] + 0.5, ys[-1] - 0.5, xs[-1] - 0.5, xs[0] + 0.5]
        ax_row[2].imshow(dm[..., 0], extent=ext, cmap="magma", vmin=0, vmax=1)
        occ = np.argwhere(dm[..., 0] > 0.9)
        for i, j in occ:
            yaw = dm[i, j, 3]
            ax_row[2].arrow(ys[j] + dm[i, j, 2], xs[i] + dm[i, j, 1], -np.sin(yaw) * 1.5, np.cos(yaw) * 1.5,
                            color="cyan", head_width=0.4)
        ax_row[2].set_title("density map: prob (20x20, 1 m)", fontsize=9)
        w, tp = r["waypoints"], r["target_point"]
        ax_row[3].plot(-w[:, 1], w[:, 0], "o-", label="expert waypoints")
        ax_row[3].plot([-tp[1]], [tp[0]], "r*", ms=12, label=f"target point (cmd {r['command']})")
        ax_row[3].set_xlim(-10, 10)
        ax_row[3].set_ylim(-2, max(20, float(w[:, 0].max()) + 2))
        ax_row[3].set_aspect("equal")
        ax_row[3].grid(alpha=0.3)
        ax_row[3].legend(fontsize=7, loc="lower right")
        ax_row[3].set_title(f"light {r['light_state']} junction {r['at_junction']} speed {r['speed'][0]:.1f} m/s", fontsize=9)
        for a in ax_row[1:]:
            a.set_xlabel("left  <-  lateral (m)  ->  right")
    fig.suptitle(f"{town} {route_id}: sensors and targets of a step-2 frame and a realised counterfactual of it", fontsize=11)
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    print(f"wrote {out} (anchor {ANCHOR_SOURCE}/{route_id}/{row['frame']} {cn[row['action_class']]}; CF {cf_row['cf_id']} "
          f"{sample['edit_kind']}, relabel {cn[cf_row['action_class']]} ({cf_row['hazard']}))")


if __name__ == "__main__":
    main()
