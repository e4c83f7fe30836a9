"""Median wall time of one ``Expert.act`` call with 20 / 100 / 200 actors.

Actors are spread over a 400 m x 400 m town around an L-shaped route (vehicles on
the roads near the ego, pedestrians on the kerbs, some parked cars), the ego in the
middle of it: the realistic case where ~10-30 actors are near enough to be checked.
Prints a table and writes bench/results/expert.json.

    .venv/bin/python bench/expert.py
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from pipelines.expert import Expert, ExpertMemory, ExpertParams
from pipelines.world.route import LaneSpan, Route, RoutePlan
from pipelines.world.state import ActorKind, Actors, ControlKind, EgoState, TrafficControl, WorldState
from bench.host import save

OUT = Path(__file__).parent / "results" / "expert.json"


def l_route() -> RoutePlan:
    a = np.linspace(-math.pi / 2, 0.0, 20)
    arc = np.stack([200.0 + 8.0 * np.cos(a), 8.0 + 8.0 * np.sin(a)], axis=1)
    pts = np.concatenate([[[-200.0, 0.0]], arc, [[208.0, 208.0]]])
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    ss = np.linspace(0.0, s[-1], int(math.ceil(s[-1])) + 1)
    dense = np.stack([np.interp(ss, s, pts[:, 0]), np.interp(ss, s, pts[:, 1])], axis=1)
    route = Route("bench", "Bench", "long", ("e0", "e1"), float(ss[-1]), tuple(dense[0]), tuple(dense[-1]))
    turn = 0.5 * math.pi * 8.0
    spans = [LaneSpan(0.0, 400.0, "e0_0", "e0", 0, 3.2, 13.89),
             LaneSpan(400.0, 400.0 + turn, ":J_0_0", ":J_0", 0, 3.2, 13.89, junction="J"),
             LaneSpan(400.0 + turn, float(ss[-1]), "e1_0", "e1", 0, 3.2, 13.89)]
    return RoutePlan(route, dense, ss, spans)


def town_actors(n: int, rng, ego_xy) -> Actors:
    kind = rng.choice([0, 0, 0, 0, 1, 2, 3, 3], size=n).astype(np.int8)
    # grid roads every 100 m: put vehicles on them, pedestrians beside them
    on_x = rng.random(n) < 0.5
    road = rng.integers(-2, 3, n) * 100.0
    along = rng.uniform(-200, 200, n)
    side = np.where(kind == int(ActorKind.PEDESTRIAN), rng.choice([-5.0, 5.0], n), rng.choice([-1.6, 1.6], n))
    x = np.where(on_x, along, road + side) + ego_xy[0] * 0.0
    y = np.where(on_x, road + side, along)
    yaw = np.where(on_x, np.where(side > 0, math.pi, 0.0), np.where(side > 0, math.pi / 2, -math.pi / 2))
    yaw = yaw + rng.normal(0, 0.05, n)
    speed = np.where(kind == int(ActorKind.PEDESTRIAN), rng.uniform(0, 1.5, n), rng.uniform(0, 12, n))
    ped = kind == int(ActorKind.PEDESTRIAN)
    length = np.where(ped, 0.5, np.where(kind == 0, 4.5, 1.9))
    width = np.where(ped, 0.6, np.where(kind == 0, 1.8, 0.7))
    parked = (kind == 0) & (rng.random(n) < 0.15)
    speed = np.where(parked, 0.0, speed)
    return Actors(ids=tuple(f"a{i}" for i in range(n)), kind=kind, x=x, y=y, yaw=yaw, speed=speed, length=length,
                  width=width, height=np.full(n, 1.5), lane=("",) * n, parked=parked)


def bench(n_actors: int, calls: int = 300, repeats: int = 5) -> dict:
    rng = np.random.default_rng(n_actors)
    plan = l_route()
    expert = Expert(ExpertParams())
    states = []
    for k in range(calls):
        s = 150.0 + (k % 60) * 3.0
        x, y, h = plan.point_at(s)
        ego = EgoState(x=x, y=y, yaw=h, speed=float(rng.uniform(0, 8)), route_s=s)
        ctrls = (TrafficControl(ControlKind.SIGNAL, 397.0, 197.0, 0.0, 0.0, "gGry"[k % 4], "J", "J", 0),)
        states.append(WorldState(0.1 * k, k, "Bench", ego, town_actors(n_actors, rng, (x, y)), ctrls))
    expert.act(states[0], plan, ExpertMemory())  # build the route index once
    per_call = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for st in states:
            expert.act(st, plan, ExpertMemory())
        per_call.append((time.perf_counter() - t0) / calls)
    singles = []
    for st in states:
        t0 = time.perf_counter()
        expert.act(st, plan, ExpertMemory())
        singles.append(time.perf_counter() - t0)
    near = statistics.median(int((np.hypot(st.actors.x - st.ego.x, st.actors.y - st.ego.y) < 60).sum()) for st in states)
    return {"actors": n_actors, "median_ms": 1e3 * statistics.median(singles), "p90_ms": 1e3 * float(np.percentile(singles, 90)),
            "mean_of_repeats_ms": 1e3 * statistics.median(per_call), "median_actors_within_60m": near}


def main() -> None:
    rows = [bench(n) for n in (20, 100, 200)]
    print(f"{'actors':>7} {'median ms':>10} {'p90 ms':>8} {'loop ms':>8} {'near':>5}")
    for r in rows:
        print(f"{r['actors']:>7} {r['median_ms']:>10.3f} {r['p90_ms']:>8.3f} {r['mean_of_repeats_ms']:>8.3f} "
              f"{r['median_actors_within_60m']:>5}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    save(OUT, {"bench": "expert.act per call", "results": rows})


if __name__ == "__main__":
    main()
