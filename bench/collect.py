"""Benchmark of step-1 collection: the expert driving real routes, one process (one core).

    python bench/collect.py [--town Town01] [--routes 3]

Prints and writes bench/results/collect.json: simulated seconds per wall second, frames
logged per second, the share of wall time in SUMO stepping, state reading, the expert and
logging, and how many vehicles / pedestrians the town held while it ran.
"""

from __future__ import annotations

import argparse
import sys
import statistics
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.host import save  # noqa: E402


class CountingExpert:
    """The real expert, plus an O(1) census of the town: vehicles and pedestrians SUMO is simulating
    (the WorldState holds only those within ``world.state_radius_m`` of the ego)."""

    def __init__(self, expert, world):
        self.expert, self.world = expert, world
        self.vehicles: list[int] = []
        self.pedestrians: list[int] = []
        self.in_state: list[int] = []

    def act(self, state, plan, memory):
        self.vehicles.append(len(self.world._live[False]) - 1)  # minus the ego
        self.pedestrians.append(len(self.world._live[True]))
        self.in_state.append(len(state.actors))
        return self.expert.act(state, plan, memory)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--town", default="Town01")
    ap.add_argument("--routes", type=int, default=3, help="routes per kind (long, short)")
    ap.add_argument("--out", default=str(REPO / "bench" / "results" / "collect.json"))
    args = ap.parse_args()

    from pipelines.collect.drive import drive_expert
    from pipelines.expert import Expert
    from pipelines.params import load_params
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles

    params = load_params(REPO / "params.yaml", profile="default")
    town = TownFiles(REPO / "data" / "towns" / args.town)
    if not town.routes.exists():
        raise SystemExit(f"{town.dir} is not built: run `python -m flows.inputs && python -m flows.towns` first")
    net = read_net(town.net)
    routes = [r for r in read_routes(town.routes) if r.kind == "long"][: args.routes]
    routes += [r for r in read_routes(town.routes) if r.kind == "short"][: args.routes]
    rows = []
    for route in routes:
        plan = plan_route(net, route)
        with World(town, params.world, seed=1) as world:
            expert = CountingExpert(Expert(params.expert), world)
            world.start(plan)
            t0 = time.perf_counter()
            log, summary = drive_expert(world, plan, expert, params.collect.log_hz)
            wall = time.perf_counter() - t0
        t = summary.timings
        rows.append({
            "route": route.id, "kind": route.kind, "outcome": summary.outcome, "sim_s": summary.sim_seconds,
            "wall_s": wall, "realtime_factor": summary.sim_seconds / wall, "frames_per_s": summary.frames / wall,
            "steps_per_s": summary.steps / wall,
            "share": {k: v / wall for k, v in t.items()},
            "vehicles_mean": statistics.mean(expert.vehicles), "pedestrians_mean": statistics.mean(expert.pedestrians),
            "actors_in_state_mean": statistics.mean(expert.in_state),
        })
        r = rows[-1]
        print(f"{route.id:22s} {r['outcome']:7s} sim {r['sim_s']:6.1f} s  wall {wall:5.2f} s  x{r['realtime_factor']:5.0f} "
              f"real time  {r['frames_per_s']:5.0f} frames/s  vehicles {r['vehicles_mean']:5.1f} pedestrians {r['pedestrians_mean']:4.1f}  "
              + " ".join(f"{k} {v:.0%}" for k, v in r["share"].items()))
    med = lambda key: statistics.median(r[key] for r in rows)  # noqa: E731
    result = {
        "town": args.town, "routes": rows, "cores": 1,
        "median": {
            "realtime_factor": med("realtime_factor"), "frames_per_s": med("frames_per_s"), "steps_per_s": med("steps_per_s"),
            "vehicles": med("vehicles_mean"), "pedestrians": med("pedestrians_mean"),
            "actors_in_state": med("actors_in_state_mean"),
            "share": {k: statistics.median(r["share"][k] for r in rows) for k in rows[0]["share"]},
        },
        "floor_realtime_factor": 20.0,
    }
    m = result["median"]
    print(f"\nmedian over {len(rows)} routes (one process): x{m['realtime_factor']:.0f} real time, {m['frames_per_s']:.0f} "
          f"frames/s logged at {params.collect.log_hz:g} Hz, {m['vehicles']:.0f} vehicles and {m['pedestrians']:.0f} "
          f"pedestrians in the town ({m['actors_in_state']:.0f} actors within the state radius, parked cars included); time shares " + ", ".join(f"{k} {v:.0%}" for k, v in m["share"].items()))
    save(args.out, result)


if __name__ == "__main__":
    main()
