"""Benchmark of the evaluate stage's route processes: a fresh interpreter per route against one reused worker.

    python bench/route_workers.py [--data data] [--agent learner] [--checkpoint PATH] [--town Town05]
                                  [--kinds short] [--routes 4] [--repeats 2]

The same routes, driven by ``flows.evaluate_route.evaluate_route_worker`` as the evaluate flow calls it, run once
each in a fresh interpreter (``flows.common.run_isolated``) and once all in one ``flows.common.ReusedWorker``,
alternating which goes first over ``--repeats``. Per route: wall and CPU seconds (the worker's own, read from /proc),
the worker's resident memory after it (does a reused worker grow?), and whether its results equal the fresh
interpreter's (every trace table and the outcome but its wall-clock fields). ``ratio``: the median over routes and
repeats of fresh / reused wall seconds; ``saved_s_per_route``: the median of their difference.

Prints and writes bench/results/route_workers.json (or ``--out``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
from bench.host import save, shown_path  # noqa: E402

def proc_cpu_s(pid: int) -> float:
    """User + system CPU seconds of a live process (/proc/PID/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def proc_rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def same_result(a: tuple[dict, dict], b: tuple[dict, dict]) -> bool:
    return a[0] == b[0] and a[1].keys() == b[1].keys() and all(t.equals(b[1][k]) for k, t in a[1].items())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")))
    ap.add_argument("--agent", default="learner", help="learner (default) or a reference agent (expert, ...)")
    ap.add_argument("--checkpoint", default=None, help="the learner's; default: <data>/learner/pretrained/model.pt")
    ap.add_argument("--town", default="Town05")
    ap.add_argument("--kinds", nargs="+", default=["short"])
    ap.add_argument("--routes", type=int, default=4, help="routes of each kind")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results" / "route_workers.json")
    args = ap.parse_args()
    os.environ["CFD_DATA"] = args.data  # committed paths name the data root as data/
    from flows.common import ReusedWorker, load, route_seed, run_isolated
    from flows.evaluate_route import comparable_result, evaluate_route_worker
    from pipelines.world.route import read_routes

    params = load()
    checkpoint = args.checkpoint or str(Path(args.data) / "learner" / "pretrained" / "model.pt")
    if args.agent == "learner" and not Path(checkpoint).exists():
        raise SystemExit(f"no checkpoint at {checkpoint}: train one (dvc repro pretrain) or pass --checkpoint")
    ep = params.evaluate.model_copy(update={"checkpoint": checkpoint if args.agent == "learner" else None})
    town = Path(args.data) / "towns" / args.town
    routes = [r for kind in args.kinds for r in [r for r in read_routes(town / "routes.json") if r.kind == kind][:args.routes]]
    if not routes:
        raise SystemExit(f"{town}: no routes of kinds {args.kinds}")
    params_json, eval_json = params.model_dump(mode="json"), ep.model_dump(mode="json")

    def call_args(route, shard: Path) -> tuple:
        return (str(town), route.to_json(), args.agent, params_json, eval_json, str(shard), "bench",
                route_seed(ep.seed, route.id), None)

    def fresh(route, shard: Path) -> dict:
        t, c = time.perf_counter(), os.times()
        run_isolated(evaluate_route_worker, *call_args(route, shard))
        c2 = os.times()
        return {"wall_s": time.perf_counter() - t, "cpu_s": c2.children_user + c2.children_system
                - c.children_user - c.children_system}

    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="cfd-bench-workers-") as tmp:
        for k in range(args.repeats):
            order = ("reused", "fresh") if k % 2 else ("fresh", "reused")
            for mode in order:
                worker = ReusedWorker() if mode == "reused" else None
                try:
                    for i, r in enumerate(routes):
                        shard = Path(tmp) / f"{k}-{mode}" / r.id
                        if worker is None:
                            row = fresh(r, shard)
                        else:
                            t, c = time.perf_counter(), proc_cpu_s(worker.proc.pid)
                            worker.call(evaluate_route_worker, *call_args(r, shard))
                            row = {"wall_s": time.perf_counter() - t, "cpu_s": proc_cpu_s(worker.proc.pid) - c,
                                   "worker_rss_mb": proc_rss_mb(worker.proc.pid), "call": i + 1}
                        rows.append({"repeat": k, "mode": mode, "route": r.id, **row})
                        print(f"repeat {k + 1}/{args.repeats} {mode:6s} {r.id}: {row['wall_s']:.1f} s wall, "
                              f"{row['cpu_s']:.1f} s CPU" + (f", worker {row['worker_rss_mb']:.0f} MB"
                                                             if "worker_rss_mb" in row else ""), flush=True)
                finally:
                    if worker is not None:
                        worker.close()
        equal = all(same_result(comparable_result(Path(tmp) / f"{k}-fresh" / r.id), comparable_result(Path(tmp) / f"{k}-reused" / r.id))
                    for k in range(args.repeats) for r in routes)

    def pick(mode, key):
        return {(x["repeat"], x["route"]): x[key] for x in rows if x["mode"] == mode}

    wall_f, wall_r = pick("fresh", "wall_s"), pick("reused", "wall_s")
    cpu_f, cpu_r = pick("fresh", "cpu_s"), pick("reused", "cpu_s")
    rss = [x["worker_rss_mb"] for x in rows if x["mode"] == "reused"]
    last_calls = [x["worker_rss_mb"] for x in rows if x["mode"] == "reused" and x["call"] > 1]
    first_calls = [x["worker_rss_mb"] for x in rows if x["mode"] == "reused" and x["call"] == 1]
    result = {
        "agent": args.agent, "town": args.town, "kinds": args.kinds, "routes": [r.id for r in routes],
        "repeats": args.repeats, "checkpoint": shown_path(checkpoint) if args.agent == "learner" else None,
        "results_equal": equal,
        "fresh_wall_s_per_route": statistics.median(wall_f.values()),
        "reused_wall_s_per_route": statistics.median(wall_r.values()),
        "ratio": statistics.median(wall_f[key] / wall_r[key] for key in wall_f),
        "saved_s_per_route": statistics.median(wall_f[key] - wall_r[key] for key in wall_f),
        "saved_cpu_s_per_route": statistics.median(cpu_f[key] - cpu_r[key] for key in cpu_f),
        "saved_s_per_route_after_the_first": statistics.median(
            wall_f[key] - wall_r[key] for key in wall_f if key[1] != routes[0].id) if len(routes) > 1 else None,
        "worker_rss_mb": {"after_first_route": statistics.median(first_calls), "max": max(rss),
                          "growth_per_route": (statistics.median(last_calls) - statistics.median(first_calls))
                          / max(1, len(routes) - 1) if last_calls else None},
        "rows": rows,
    }
    print(f"fresh interpreter per route: {result['fresh_wall_s_per_route']:.1f} s a route; reused worker: "
          f"{result['reused_wall_s_per_route']:.1f} s (x{result['ratio']:.2f}, {result['saved_s_per_route']:.1f} s and "
          f"{result['saved_cpu_s_per_route']:.1f} CPU s saved a route); results equal: {equal}; worker "
          f"{result['worker_rss_mb']['after_first_route']:.0f} MB after its first route, {result['worker_rss_mb']['max']:.0f} MB at most")
    save(args.out, result)


if __name__ == "__main__":
    main()
