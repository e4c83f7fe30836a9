"""The expert closed loop on real town routes: collisions (oriented boxes), red lights, stop signs, speed.

A diagnostic for the expert, not the leaderboard's scorer (pipelines/leaderboard owns that):
every incident is printed with what the expert saw (its hazard, target speed, whether the
ego was in a junction, the other actor's kind, lane and speed), so failures can be read and fixed.

    .venv/bin/python bench/expert_closed_loop.py data/towns/Town05 --kinds long [--routes N] [--seed 42]

Writes bench/results/expert_closed_loop.json (one record per route plus totals).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from pipelines.expert import Expert, ExpertMemory, ExpertParams
from pipelines.world.params import WorldParams
from pipelines.world.geometry import Box, PolygonSet, box_circles_overlap, boxes_overlap
from pipelines.world.network import cached_net, plan_route
from pipelines.world.route import read_routes
from pipelines.world.session import World
from pipelines.world.state import ActorKind, ControlKind
from bench.host import save

OUT = Path(__file__).parent / "results" / "expert_closed_loop.json"
REPEAT_S = 5.0


def run_route(world: World, plan, expert: Expert, max_s: float | None = None) -> dict:
    state = world.start(plan)
    smap = world.static_map
    buildings = PolygonSet(smap.buildings)
    poles = smap.poles
    memory = ExpertMemory()
    budget = 0.8 * plan.length + 5.0 if max_s is None else max_s
    dt = world.params.step_length
    last_hit: dict[str, float] = {}
    incidents = []
    still = 0.0
    outcome = "timeout"
    dist = 0.0
    prev_front = state.ego.route_s + 0.5 * state.ego.length
    t_expert = 0.0
    n_calls = 0
    hazard_time: dict[str, float] = {}
    stopped_time: dict[str, float] = {}
    wall0 = time.perf_counter()
    while True:
        t0 = time.perf_counter()
        action, memory = expert.act(state, plan, memory)
        t_expert += time.perf_counter() - t0
        n_calls += 1
        ego = state.ego
        hz = action.hazard.name
        hazard_time[hz] = hazard_time.get(hz, 0.0) + world.params.step_length
        if ego.speed < 0.5:
            stopped_time[hz] = stopped_time.get(hz, 0.0) + world.params.step_length
        box = Box.of(ego)
        a = state.actors
        hit = boxes_overlap(box, a.x, a.y, a.yaw, a.length, a.width)
        in_junction = bool(plan.span_at(ego.route_s).junction)
        for i in np.flatnonzero(hit):
            aid = a.ids[i]
            if state.time - last_hit.get(aid, -1e9) > REPEAT_S:
                ex, ey = ego.to_ego(a.x[i], a.y[i])
                incidents.append({"type": "collision", "t": round(state.time, 1), "s": round(ego.route_s, 1),
                                  "actor": aid, "kind": ActorKind(int(a.kind[i])).name, "parked": bool(a.parked[i]),
                                  "actor_lane": a.lane[i], "actor_speed": round(float(a.speed[i]), 2),
                                  "ego_speed": round(ego.speed, 2), "ego_lateral": round(ego.lateral, 2), "rel_x": round(float(ex), 1), "rel_y": round(float(ey), 1),
                                  "rel_yaw_deg": round(math.degrees(float(a.yaw[i] - ego.yaw)) % 360, 0),
                                  "ego_in_junction": in_junction, "ego_lane": plan.span_at(ego.route_s).lane,
                                  "hazard": action.hazard.name, "target": round(action.target_speed, 2),
                                  "controls": [(c.kind.name, round(c.s - ego.route_s, 1), c.state) for c in state.controls
                                               if -10 < c.s - ego.route_s < 30]})
            last_hit[aid] = state.time
        static = list(buildings.overlapping(box))
        if len(poles):
            static += [f"pole{j}" for j in np.flatnonzero(box_circles_overlap(box, poles[:, 0], poles[:, 1], poles[:, 2]))]
        for sid in static:
            key = f"static_{sid}"
            if state.time - last_hit.get(key, -1e9) > REPEAT_S:
                incidents.append({"type": "layout", "t": round(state.time, 1), "s": round(ego.route_s, 1), "what": str(sid),
                                  "ego_speed": round(ego.speed, 2), "lateral": round(ego.lateral, 2)})
            last_hit[key] = state.time
        front = ego.route_s + 0.5 * ego.length
        for c in state.controls:
            if prev_front < c.s <= front:
                if c.kind == ControlKind.SIGNAL and c.state in ("r", "u"):
                    incidents.append({"type": "red_light", "t": round(state.time, 1), "s": round(c.s, 1), "tls": c.tls_id,
                                      "ego_speed": round(ego.speed, 2)})
                if c.kind == ControlKind.STOP and memory.stop_served_s < c.s - 0.5:
                    incidents.append({"type": "stop_sign", "t": round(state.time, 1), "s": round(c.s, 1)})
        prev_front = front
        if ego.route_s >= plan.length - 2.0:
            outcome = "goal"
            break
        if state.time >= budget:
            break
        still = still + dt if ego.speed < 0.1 else 0.0
        if still >= 180.0:
            outcome = "blocked"
            break
        world.advance(action.control)
        dist += ego.speed * dt
        state = world.state()
    wall = time.perf_counter() - wall0
    world.close()
    return {"route": plan.route.id, "kind": plan.route.kind, "length_m": round(plan.length, 1), "outcome": outcome,
            "progress_m": round(state.ego.route_s, 1), "rc_pct": round(100 * min(state.ego.route_s / plan.length, 1.0), 1),
            "sim_s": round(state.time, 1), "avg_speed": round(dist / max(state.time, 1e-9), 2),
            "wall_s": round(wall, 1), "expert_ms": round(1e3 * t_expert / max(n_calls, 1), 3),
            "collisions": sum(1 for i in incidents if i["type"] == "collision"),
            "layout": sum(1 for i in incidents if i["type"] == "layout"),
            "red_lights": sum(1 for i in incidents if i["type"] == "red_light"),
            "stop_signs": sum(1 for i in incidents if i["type"] == "stop_sign"),
            "hazard_s": {k: round(v, 1) for k, v in sorted(hazard_time.items(), key=lambda kv: -kv[1])},
            "stopped_s": {k: round(v, 1) for k, v in sorted(stopped_time.items(), key=lambda kv: -kv[1])},
            "incidents": incidents}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("town_dir", type=Path)
    ap.add_argument("--kinds", nargs="+", default=["long"])
    ap.add_argument("--routes", type=int, default=None, help="at most this many routes per kind")
    ap.add_argument("--seed", type=int, default=42)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    routes = read_routes(args.town_dir / "routes.json")
    net = cached_net(str(args.town_dir / "net.net.xml"))
    expert = Expert(ExpertParams())
    wp = WorldParams(seed=args.seed)
    records = []
    for kind in args.kinds:
        chosen = [r for r in routes if r.kind == kind][: args.routes]
        for r in chosen:
            plan = plan_route(net, r)
            world = World(args.town_dir, wp, seed=args.seed)
            rec = run_route(world, plan, expert)
            records.append(rec)
            print(f"{rec['route']:<22} {rec['outcome']:<8} RC {rec['rc_pct']:5.1f}%  {rec['length_m']:7.1f} m  "
                  f"v {rec['avg_speed']:4.2f} m/s  coll {rec['collisions']}  layout {rec['layout']}  red {rec['red_lights']}  "
                  f"stop {rec['stop_signs']}  wall {rec['wall_s']} s  expert {rec['expert_ms']} ms", flush=True)
            print("     stopped by:", rec["stopped_s"], flush=True)
            for inc in rec["incidents"]:
                print("    ", json.dumps(inc), flush=True)
    km = sum(r["rc_pct"] / 100 * r["length_m"] / 1000 for r in records)
    totals = {k: sum(r[k] for r in records) for k in ("collisions", "layout", "red_lights", "stop_signs")}
    summary = {"town": args.town_dir.name, "seed": args.seed, "routes": len(records), "km_driven": round(km, 3),
               "mean_rc_pct": round(float(np.mean([r["rc_pct"] for r in records])), 2) if records else 0.0,
               "mean_avg_speed": round(float(np.mean([r["avg_speed"] for r in records])), 2) if records else 0.0,
               **totals, "records": records}
    print(json.dumps({k: v for k, v in summary.items() if k != "records"}))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save(args.out, summary)


if __name__ == "__main__":
    main()
