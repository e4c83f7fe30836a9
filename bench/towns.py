"""Town build time and contents per main town (default profile): median over repeats.

    .venv/bin/python bench/towns.py [--repeats 3]

Prints one row per town and writes bench/results/towns.json.
"""

from __future__ import annotations

import argparse
import sys
import statistics
import tempfile
from pathlib import Path

from pipelines.params import load_params
from pipelines.world.town import build_town

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.host import save  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    towns = load_params(ROOT / "params.yaml", profile="default").towns
    names = [*towns.train, towns.test]
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            times, summary = [], None
            for _ in range(args.repeats):
                summary = build_town(name, ROOT / "data/inputs/maps" / f"{name}.net.xml", towns, Path(tmp) / name)
                times.append(summary.build_s)
            s = summary.to_json()
            rows[name] = {"build_s_median": round(statistics.median(times), 2), "build_s": [round(t, 2) for t in times],
                          "junctions": s["junctions"], "road_km": s["road_km"], "car_edge_km": s["car_edge_km"],
                          "layout": s["layout"], "vehicles": sum(s["demand"]["vehicles"].values()),
                          "persons": s["demand"]["persons"],
                          "routes": {k: [v["count"], v["min_m"], v["max_m"]] for k, v in s["routes"].items()}}
            r = rows[name]
            j = r["junctions"]
            print(f"{name}: {r['build_s_median']:.2f} s  road {r['road_km']:.1f} km  junctions sig/aws/pst/pri "
                  f"{j['signal']}/{j['allway_stop']}/{j['priority_stop']}/{j['priority']}  buildings {r['layout']['buildings']}  "
                  f"poles {r['layout']['poles']}  parked {r['layout']['parked_cars']}  vehicles {r['vehicles']}  "
                  f"persons {r['persons']}  routes {r['routes']}", flush=True)
    out = ROOT / "bench/results/towns.json"
    save(out, {"repeats": args.repeats, "towns": rows})


if __name__ == "__main__":
    main()
