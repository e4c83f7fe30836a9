"""Benchmark of the closed-loop evaluation: the expert driving routes under the leaderboard criteria, one process.

    python bench/evaluate.py [--town Town05] [--kind short] [--routes 3] [--repeats 1]

Prints and writes bench/results/evaluate.json: simulated seconds per wall second of
the closed loop (SUMO step + state read, the expert, the criteria and the trace), with
and without the world's start-up (SUMO start + traffic warm-up), and the share of each
part. Floor: 20x real time on one core. Medians over routes x repeats.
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


class TimedWorld:
    """The real World, with the wall time of its steps (SUMO step + reading the state) accumulated."""

    def __init__(self, world):
        self.world, self.step_s, self.start_s = world, 0.0, 0.0

    def start(self, plan):
        t = time.perf_counter()
        s = self.world.start(plan)
        self.start_s = time.perf_counter() - t
        return s

    def step(self, control):
        t = time.perf_counter()
        s = self.world.step(control)
        self.step_s += time.perf_counter() - t
        return s

    @property
    def static_map(self):
        return self.world.static_map


class TimedAgent:
    def __init__(self, agent):
        self.agent, self.name, self.track, self.act_s = agent, agent.name, agent.track, 0.0

    def setup(self, info):
        self.agent.setup(info)

    def run_step(self, obs):
        t = time.perf_counter()
        c = self.agent.run_step(obs)
        self.act_s += time.perf_counter() - t
        return c

    def destroy(self):
        self.agent.destroy()


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--town", default="Town05")
    ap.add_argument("--kind", default="short")
    ap.add_argument("--routes", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args(argv)

    from pipelines.leaderboard.agents import ExpertAgent
    from pipelines.leaderboard.lanes import LaneLocator
    from pipelines.leaderboard.params import EvaluateParams
    from pipelines.leaderboard.runner import run_route
    from pipelines.leaderboard.scoring import route_record
    from pipelines.params import load_params
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles

    params = load_params(REPO / "params.yaml")
    files = TownFiles(REPO / "data" / "towns" / args.town)
    net = read_net(files.net)
    static_map = load_static_map(args.town, files.net, files.layout, net=net)
    t = time.perf_counter()
    locator = LaneLocator(static_map)
    locator_s = time.perf_counter() - t
    routes = [r for r in read_routes(files.routes) if r.kind == args.kind][: args.routes]
    if not routes:
        raise SystemExit(f"{args.town} has no {args.kind} routes")
    ep = EvaluateParams()
    runs = []
    for rep in range(args.repeats):
        for r in routes:
            plan = plan_route(net, r)
            agent = TimedAgent(ExpertAgent(params.expert))
            with World(files, params.world, seed=5 + rep, static_map=static_map) as w:
                tw = TimedWorld(w)
                t0 = time.perf_counter()
                outcome, _trace = run_route(tw, plan, agent, ep, params.world.step_length, locator=locator)
                wall = time.perf_counter() - t0
            loop = wall - tw.start_s
            rest = loop - tw.step_s - agent.act_s  # criteria, trace, observation building
            rec = route_record(outcome, 0)
            run = {"route": r.id, "length_m": plan.length, "sim_s": outcome.duration_game, "wall_s": wall,
                   "start_s": tw.start_s, "loop_s": loop, "x_real_time_loop": outcome.duration_game / loop,
                   "x_real_time_with_start": outcome.duration_game / wall,
                   "share_world": tw.step_s / loop, "share_expert": agent.act_s / loop, "share_criteria_trace": rest / loop,
                   "criteria_trace_ms_per_step": 1000 * rest / max(outcome.meta["steps"], 1),
                   "status": rec["status"], "DS": rec["scores"]["score_composed"], "RC": rec["scores"]["score_route"]}
            runs.append(run)
            print(f"{r.id}: {run['sim_s']:.0f} sim s in {loop:.1f} s loop (+{tw.start_s:.1f} s start): "
                  f"x{run['x_real_time_loop']:.1f} real time (x{run['x_real_time_with_start']:.1f} with start); "
                  f"world {run['share_world']:.0%} expert {run['share_expert']:.0%} criteria+trace {run['share_criteria_trace']:.0%} "
                  f"({run['criteria_trace_ms_per_step']:.2f} ms/step); {rec['status']} DS {run['DS']:.1f}")
    med = {k: statistics.median(r[k] for r in runs) for k in ("x_real_time_loop", "x_real_time_with_start", "share_world",
                                                             "share_expert", "share_criteria_trace", "criteria_trace_ms_per_step")}
    result = {"town": args.town, "kind": args.kind, "routes": len(routes), "repeats": args.repeats,
              "lane_locator_build_s": locator_s, "median": med, "floor_x_real_time": 20.0,
              "meets_floor": med["x_real_time_loop"] >= 20.0, "runs": runs}
    print(f"median: x{med['x_real_time_loop']:.1f} real time closed loop (x{med['x_real_time_with_start']:.1f} with start-up); "
          f"criteria+trace {med['criteria_trace_ms_per_step']:.2f} ms/step; floor x20: {'met' if result['meets_floor'] else 'NOT met'}")
    out = REPO / "bench" / "results" / "evaluate.json"
    save(out, result)
    return result


if __name__ == "__main__":
    main()
