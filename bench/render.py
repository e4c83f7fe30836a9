"""Render throughput on one core: the full default sensor suite + targets on Town01 with 20 / 100 / 200
moving actors within 60 m of the ego (plus the town's parked cars), each renderer's share; the
dataset's size per 1,000 frames and the memory a training loader uses.

    .venv/bin/python bench/render.py [--frames 60]

Prints a table and writes bench/results/render.json. Figures are medians over frames along a
route (the ego moves 1 m per frame, so views differ).
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO / ".numba_cache"))

from pipelines.sensors.params import SensorsParams  # noqa: E402
from pipelines.sensors.suite import FrameMeta, SensorSuite  # noqa: E402
from pipelines.world.network import plan_route, read_net  # noqa: E402
from pipelines.world.route import read_routes  # noqa: E402
from pipelines.world.state import ActorKind, Actors, EgoState, WorldState  # noqa: E402
from pipelines.world.static_map import load_static_map  # noqa: E402
from bench.host import save  # noqa: E402

TOWN = REPO / "data" / "towns" / "Town01"
SIZES = {ActorKind.VEHICLE: (4.6, 1.9, 1.5), ActorKind.MOTORCYCLE: (2.2, 0.8, 1.5),
         ActorKind.BICYCLE: (1.8, 0.6, 1.7), ActorKind.PEDESTRIAN: (0.5, 0.5, 1.8)}


def town():
    net = read_net(TOWN / "net.net.xml")
    sm = load_static_map("Town01", TOWN / "net.net.xml", TOWN / "layout.add.xml", net=net)
    route = next(r for r in read_routes(TOWN / "routes.json") if r.kind == "long")
    return sm, plan_route(net, route)


def lane_samples(sm, kinds):
    pts = []
    for ln in sm.lanes:
        if ln.kind in kinds and len(ln.shape) > 1:
            seg = np.linalg.norm(np.diff(ln.shape, axis=0), axis=1)
            s = np.concatenate([[0], np.cumsum(seg)])
            ss = np.arange(0, s[-1], 2.0)
            x, y = np.interp(ss, s, ln.shape[:, 0]), np.interp(ss, s, ln.shape[:, 1])
            h = np.interp(ss, s[:-1], np.arctan2(np.diff(ln.shape[:, 1]), np.diff(ln.shape[:, 0])))
            pts.append(np.stack([x, y, h], 1))
    return np.concatenate(pts)


def actors_near(sm, centre, n, rng) -> Actors:
    """``n`` actors on lanes (pedestrians on sidewalks) within 60 m of ``centre``, not overlapping the ego spot."""
    road, walk = lane_samples(sm, ("road", "internal")), lane_samples(sm, ("sidewalk", "crossing"))
    recs = []
    for i in range(n):
        kind = ActorKind(rng.choice(4, p=[0.7, 0.1, 0.1, 0.1]))
        pool = walk if kind == ActorKind.PEDESTRIAN else road
        d = np.hypot(pool[:, 0] - centre[0], pool[:, 1] - centre[1])
        cand = pool[(d < 60) & (d > 8)]
        x, y, h = cand[rng.integers(len(cand))]
        ln, wd, ht = SIZES[kind]
        recs.append(dict(id=f"b{i}", kind=int(kind), x=x, y=y, yaw=h, speed=float(rng.uniform(0, 8)), length=ln, width=wd, height=ht))
    return Actors.from_records(recs)


def frame_at(plan, s, actors, tls, step):
    x, y, h = plan.point_at(s)
    return WorldState(time=step * 0.5, step=step, town="Town01", ego=EgoState(x, y, h, 5.0, route_s=s, accel=0.3, yaw_rate=0.05),
                      actors=actors, tls_states=tls)


def all_red_green(sm, k):
    """Every signal of the town with a fixed state string (alternating by frame)."""
    ids = {h.tls_id: max(0, 0) for h in sm.signal_heads}
    n = {}
    for h in sm.signal_heads:
        n[h.tls_id] = max(n.get(h.tls_id, 0), h.link_index + 1)
    return {t: ("rG" if k % 2 else "Gr") * (n[t] // 2 + 1) for t in ids}


def bench_suite(sm, plan, n_actors, frames, params: SensorsParams, seed=0):
    rng = np.random.default_rng(seed)
    s0 = 300.0
    centre = plan.point_at(s0 + frames / 2)[:2]
    actors = actors_near(sm, centre, n_actors, rng)
    suite = SensorSuite(params)
    wp = np.stack([np.arange(1, 11.0), np.zeros(10)], 1)
    for k in range(5):  # warm up (numba cache load, GL upload)
        suite.row(frame_at(plan, s0 + k, actors, all_red_green(sm, k), k), sm, plan, wp, FrameMeta("bench", "r", k), "ego")
    suite.timings.clear()
    totals = []
    in_range = []
    for k in range(frames):
        st = frame_at(plan, s0 + k, actors, all_red_green(sm, k), k)
        t0 = time.perf_counter()
        suite.row(st, sm, plan, wp, FrameMeta("bench", "r", k), "ego", timed=True)
        totals.append(time.perf_counter() - t0)
        all_x = np.concatenate([actors.x, sm.parked[:, 0]])
        all_y = np.concatenate([actors.y, sm.parked[:, 1]])
        in_range.append(int((np.hypot(all_x - st.ego.x, all_y - st.ego.y) <= 60).sum()))
    med = {k: float(np.median(v)) for k, v in suite.timings.items()}
    total = float(np.median(totals))
    return {"moving_actors": n_actors, "actors_within_60m_incl_parked": int(np.median(in_range)),
            "fps": 1.0 / total, "ms_per_frame": total * 1e3,
            "ms_by_renderer": {k: v * 1e3 for k, v in med.items()},
            "share": {k: v / total for k, v in med.items()}, "camera_backend": suite.sensors[0].backend_name}


def status_kb() -> dict[str, int]:
    out = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(("RssAnon", "RssFile", "VmRSS")):
            k, v = line.split(":")
            out[k] = int(v.split()[0])
    return out


def bench_dataset(sm, plan, params: SensorsParams, frames=1000, unique=50):
    """Write ``frames`` rows (``unique`` distinct renders repeated) and read them back through the torch loader."""
    import torch

    from pipelines.learner.dataset import SensorDataset, collate
    from pipelines.sensors.dataset import shard_schema, write_shard

    rng = np.random.default_rng(1)
    actors = actors_near(sm, plan.point_at(320)[:2], 100, rng)
    suite = SensorSuite(params)
    wp = np.stack([np.arange(1, 11.0), np.zeros(10)], 1)
    rows = [suite.row(frame_at(plan, 300.0 + k, actors, all_red_green(sm, k), k), sm, plan, wp,
                      FrameMeta("bench", "r", k), "ego") for k in range(unique)]
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        schema = shard_schema(suite.spec())
        for comp in ("none", "zstd"):
            path = Path(tmp) / comp / "bench.arrow"
            per_shard = 250
            t0 = time.perf_counter()
            for sh in range(frames // per_shard):
                write_shard(path.with_name(f"shard{sh}.arrow"), (dict(rows[i % unique], frame=sh * per_shard + i)
                                                                for i in range(per_shard)), schema, params.shard_batch_rows, comp)
            write_s = time.perf_counter() - t0
            size = sum(p.stat().st_size for p in path.parent.glob("*.arrow"))
            out[comp] = {"mb_per_1000_frames": size / 1e6 / frames * 1000, "write_s_per_1000_frames": write_s / frames * 1000}
        # loader memory: iterate the shards once with a DataLoader, watch the process's anonymous memory
        for comp in ("none", "zstd"):
            gc.collect()
            before = status_kb()
            ds = SensorDataset(Path(tmp) / comp)
            loader = torch.utils.data.DataLoader(ds, batch_size=16, shuffle=True, num_workers=0, collate_fn=collate,
                                                 generator=torch.Generator().manual_seed(0))
            peak_anon, t0, n = 0, time.perf_counter(), 0
            for batch in loader:
                n += len(batch["sample_id"])
                peak_anon = max(peak_anon, status_kb()["RssAnon"])
            read_s = time.perf_counter() - t0
            after = status_kb()
            out[f"loader_{comp}"] = {
                "frames": n, "batch_size": 16, "items_per_s": n / read_s,
                "peak_anon_growth_mb": (peak_anon - before["RssAnon"]) / 1e3,
                "file_backed_rss_growth_mb": (after["RssFile"] - before["RssFile"]) / 1e3,
                "note": "anonymous = memory the loader really holds (a batch, the current record batch); file-backed = "
                        "mapped shard pages, page cache the kernel drops under pressure"}
            del ds, loader, batch
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=60)
    args = ap.parse_args(argv)
    sm, plan = town()
    params = SensorsParams()
    res = {"town": "Town01", "camera": f"{params.cameras[0].width}x{params.cameras[0].height} fov {params.cameras[0].fov_deg}",
           "lidar": f"{params.lidar.channels}x{params.lidar.azimuth_steps} rays, {params.lidar.range_m} m",
           "frames_per_config": args.frames, "suite": {}}
    print(f"Town01, camera {res['camera']}, LiDAR {res['lidar']}, {args.frames} frames per config (medians)")
    for n in (20, 100, 200):
        r = bench_suite(sm, plan, n, args.frames, params)
        res["suite"][str(n)] = r
        shares = ", ".join(f"{k} {100 * v:.0f}%" for k, v in r["share"].items())
        print(f"{n:4d} moving actors ({r['actors_within_60m_incl_parked']:3d} within 60 m incl. parked): "
              f"{r['fps']:6.1f} fps ({r['ms_per_frame']:.2f} ms)  [{r['camera_backend']}]  {shares}")
    r = bench_suite(sm, plan, 100, max(args.frames // 2, 10), params.model_copy(update={"camera_backend": "numba"}))
    res["suite_numba_camera_100"] = r
    print(f"numba camera fallback, 100 actors: {r['fps']:.1f} fps ({r['ms_by_renderer']['front']:.2f} ms camera)")
    res["dataset"] = bench_dataset(sm, plan, params)
    d = res["dataset"]
    print(f"dataset: {d['none']['mb_per_1000_frames']:.0f} MB / 1000 frames uncompressed (memory-mappable), "
          f"{d['zstd']['mb_per_1000_frames']:.0f} MB zstd")
    for comp in ("none", "zstd"):
        lo = d[f"loader_{comp}"]
        print(f"loader ({comp}) over 1000 frames, batch 16: {lo['items_per_s']:.0f} items/s, anonymous memory "
              f"+{lo['peak_anon_growth_mb']:.0f} MB at peak, mapped file pages +{lo['file_backed_rss_growth_mb']:.0f} MB")
    out = REPO / "bench" / "results" / "render.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    save(out, res)


if __name__ == "__main__":
    main()
