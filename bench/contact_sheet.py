"""Contact sheet of the sensors for one logged frame and one counterfactual of it -> docs/sensors_contact_sheet.png.

    .venv/bin/python bench/contact_sheet.py [--shard data/logs/step1/Town01/Town01_short_002] [--frame N]

The counterfactual is made here by hand the way step 2-2 realises one (a pedestrian put on the
route 9 m ahead of the ego), relabelled by the real expert; columns: front camera, LiDAR BEV
histogram (red = low bin, green = high bin), density map (prob, arrows = actor heading),
expert waypoints and route target point in the ego frame.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO / ".numba_cache"))


def main(argv=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pipelines.collect.schema import read_log, world_states
    from pipelines.expert import Expert
    from pipelines.sensors.params import SensorsParams
    from pipelines.sensors.suite import FrameMeta, SensorSuite
    from pipelines.sensors.targets import grid_centres
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.state import ActorKind, Actors
    from pipelines.world.static_map import load_static_map

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shard", default=str(REPO / "data/logs/step1/Town01/Town01_short_002"))
    ap.add_argument("--frame", type=int, default=None, help="default: the first frame driving faster than 4 m/s with a car ahead")
    ap.add_argument("--out", default=str(REPO / "docs" / "sensors_contact_sheet.png"))
    args = ap.parse_args(argv)

    tables = read_log(Path(args.shard))
    frames = list(world_states(tables))
    town = frames[0][1].town
    tdir = REPO / "data" / "towns" / town
    net = read_net(tdir / "net.net.xml")
    sm = load_static_map(town, tdir / "net.net.xml", tdir / "layout.add.xml", net=net)
    route_id = frames[0][0]["route_id"]
    plan = plan_route(net, next(r for r in read_routes(tdir / "routes.json") if r.id == route_id))
    if args.frame is None:
        pick = next((k for k, (row, st) in enumerate(frames) if st.ego.speed > 4.0 and k > 10), len(frames) // 2)
    else:
        pick = args.frame
    row, st = frames[pick]

    # the counterfactual: a pedestrian on the route 9 m ahead, crossing
    x, y, h = plan.point_at(st.ego.route_s + 9.0)
    walker = Actors.from_records([dict(id="cf_ped", kind=int(ActorKind.PEDESTRIAN), x=x, y=y, yaw=h + np.pi / 2, speed=1.3,
                                       length=0.5, width=0.5, height=1.8)])
    cf = replace(st, actors=st.actors.concat(walker))
    expert = Expert()
    cf_action, _ = expert.act(cf, plan)

    suite = SensorSuite(SensorsParams(cameras=[SensorsParams().cameras[0].model_copy(update={"semantic": True})]))
    wp = np.stack([np.asarray(row["wp_x"]), np.asarray(row["wp_y"])], 1)
    r0 = suite.row(st, sm, plan, wp, FrameMeta("step1", route_id, row["frame"]), "ego")
    r1 = suite.row(cf, sm, plan, cf_action.waypoints, FrameMeta("cf", route_id, row["frame"], "cf", row["frame"], "ped9m"), "ego")

    lp = suite.params.lidar
    xs, ys = grid_centres(suite.params.targets)
    fig, axes = plt.subplots(2, 4, figsize=(17, 7.2), gridspec_kw={"width_ratios": [1.45, 1, 1, 1]})
    for ax_row, r, title in ((axes[0], r0, f"original frame {row['frame']} (brake {row['brake']:.2f})"),
                             (axes[1], r1, f"CF: pedestrian 9 m ahead (expert relabel: {cf_action.action_class.name.lower()}, "
                                           f"brake {cf_action.control.brake:.2f})")):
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
    fig.suptitle(f"{town} {route_id}: sensors and targets of one frame and one counterfactual", fontsize=11)
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    print(f"wrote {out} (frame {row['frame']}; CF relabel {cf_action.action_class.name}, hazard {cf_action.hazard.name})")


if __name__ == "__main__":
    main()
