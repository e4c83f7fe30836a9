"""Benchmark of DART recovery data (collect.noise): what noise on the executed control costs and the drift it makes.

    python bench/recovery.py [--towns Town01 Town02 Town03 Town04] [--long 2] [--short 4] [--tiny 2] [--modes clean noisy]
                             [--set steer_std=0.2 ...]

Every selected route of the default profile's training towns is driven twice with the same
traffic seed as the collect stage (route_seed(world.seed, route id)): once clean, once with the
noise of params.yaml's ``collect.noise`` forced on (``route_share`` 1). Each drive runs under the
leaderboard criteria (pipelines/leaderboard/runner.RouteCriteria: collisions, outside route
lanes, route deviation), fed every simulation step. Prints and writes bench/results/recovery.json:

* cost: frames, simulated seconds and wall minutes per route, clean vs noisy (the same route count:
  noise replaces clean drives, it adds none);
* drift: the distribution of |lateral offset| from the route centre and |heading error| over the
  logged frames (what the learner trains on), clean vs noisy, and over the noisy frames alone;
* safety: collisions, off-lane (outside route lanes) and route deviations per drive and per km;
* what the gates did: the share of steps with noise, bursts per km, which gate kept it off.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from bench.host import save  # noqa: E402

QUANTILES = (0.5, 0.9, 0.99)


class RecordingNoise:
    """The noise injector, remembering for every step whether it injected (to tell what a collision followed)."""

    def __init__(self, noise):
        self.noise, self.stats = noise, noise.stats
        self.on: dict[int, bool] = {}

    def executed(self, state, action):
        control, noisy = self.noise.executed(state, action)
        self.on[state.step] = noisy
        return control, noisy


class CriteriaExpert:
    """The real expert, with the leaderboard criteria and the drift measured on every state it is asked about."""

    def __init__(self, expert, plan, criteria):
        self.expert, self.plan, self.criteria = expert, plan, criteria
        self.lateral: list[float] = []
        self.heading: list[float] = []

    def act(self, state, plan, memory):
        from pipelines.collect.noise import heading_error

        if not self.criteria.ended:
            self.criteria.update(state)
        self.lateral.append(abs(state.ego.lateral))
        self.heading.append(abs(math.degrees(heading_error(state, plan))))
        return self.expert.act(state, plan, memory)


def distribution(values) -> dict:
    v = np.asarray(values, dtype=np.float64)
    if len(v) == 0:
        return {"n": 0}
    return {"n": int(len(v)), "mean": float(v.mean()), **{f"p{round(q * 100)}": float(np.quantile(v, q)) for q in QUANTILES},
            "max": float(v.max())}


def drive(town, net, route, params, noise_params, criteria_params):
    from flows.common import route_seed
    from pipelines.collect.drive import drive_expert
    from pipelines.collect.noise import NoiseInjector, heading_error
    from pipelines.collect.schema import FRAMES_SCHEMA
    from pipelines.expert import Expert
    from pipelines.leaderboard.runner import RouteCriteria
    from pipelines.world.network import plan_route
    from pipelines.world.session import World

    import polars as pl

    plan = plan_route(net, route)
    seed = route_seed(params.world.seed, route.id)
    t0 = time.perf_counter()
    with World(town, params.world, seed=seed) as world:
        world.start(plan)
        criteria = RouteCriteria(plan, world.static_map, criteria_params, params.world.step_length)
        expert = CriteriaExpert(Expert(params.expert), plan, criteria)
        noise = RecordingNoise(NoiseInjector(noise_params, plan, seed, params.world.step_length,
                                             world.static_map.poles))
        log, summary = drive_expert(world, plan, expert, params.collect.log_hz, noise=noise)
    wall = time.perf_counter() - t0
    outcome = criteria.finish()
    frames = pl.DataFrame(log.frames, schema=FRAMES_SCHEMA)
    lat = frames["ego_lateral"].abs().to_numpy()
    head = np.array([abs(math.degrees(heading_error(st, plan))) for _, st in _states(frames)])
    noisy = frames["noisy"].to_numpy()
    kinds = [i.kind for i in outcome.infractions]
    window = int(round(3.0 / params.world.step_length))  # a collision "after noise": noise in the 3 s before it
    events = [{"kind": i.kind, "time": i.time, "actor": i.actor, "message": i.message,
               "lateral_m": float(expert.lateral[min(i.step, len(expert.lateral) - 1)]),
               "noise_in_3s_before": any(noise.on.get(k, False) for k in range(i.step - window, i.step + 1))}
              for i in outcome.infractions if i.kind.startswith("collisions_") or i.kind in ("outside_route_lanes", "route_dev")]
    return {
        "route": route.id, "kind": route.kind, "length_m": plan.length, "outcome": summary.outcome, "end": outcome.end,
        "route_completion": outcome.route_completion, "frames": summary.frames, "steps": summary.steps,
        "sim_s": summary.sim_seconds, "wall_s": wall,
        "collisions": sum(k.startswith("collisions_") for k in kinds),
        "collisions_by_kind": {k: kinds.count(k) for k in sorted(set(kinds)) if k.startswith("collisions_")},
        "off_lane": kinds.count("outside_route_lanes"), "outside_lanes_pct": outcome.outside_lanes_pct,
        "route_dev": kinds.count("route_dev"), "noise": summary.noise, "events": events,
        "_lat": lat, "_head": head, "_noisy": noisy,
        "_moving": frames["ego_speed"].to_numpy() >= noise_params.min_speed, "_lat_steps": np.array(expert.lateral),
    }


def _states(frames):
    from pipelines.world.state import Actors, EgoState, WorldState

    for row in frames.iter_rows(named=True):
        ego = EgoState(x=row["ego_x"], y=row["ego_y"], yaw=row["ego_yaw"], speed=row["ego_speed"], accel=0.0,
                       yaw_rate=0.0, steer=0.0, length=row["ego_length"], width=row["ego_width"],
                       route_s=row["ego_route_s"], lateral=row["ego_lateral"])
        yield row, WorldState(time=row["time"], step=row["step"], town=row["town"], ego=ego, actors=Actors.empty(),
                              controls=(), tls_states={})


def totals(rows: list[dict]) -> dict:
    km = sum(r["length_m"] * r["route_completion"] / 100.0 for r in rows) / 1000.0
    lat = np.concatenate([r["_lat"] for r in rows])
    head = np.concatenate([r["_head"] for r in rows])
    noisy = np.concatenate([r["_noisy"] for r in rows])
    moving = np.concatenate([r["_moving"] for r in rows])
    out = {
        "drives": len(rows), "km_driven": km, "frames": sum(r["frames"] for r in rows),
        "sim_s": sum(r["sim_s"] for r in rows), "wall_min": sum(r["wall_s"] for r in rows) / 60.0,
        "frames_per_route": statistics.mean(r["frames"] for r in rows),
        "wall_min_per_route": statistics.mean(r["wall_s"] for r in rows) / 60.0,
        "outcomes": {o: sum(r["outcome"] == o for r in rows) for o in sorted({r["outcome"] for r in rows})},
        "collisions": sum(r["collisions"] for r in rows), "collisions_per_km": sum(r["collisions"] for r in rows) / max(km, 1e-9),
        "drives_with_collision": sum(r["collisions"] > 0 for r in rows),
        "off_lane": sum(r["off_lane"] for r in rows), "drives_off_lane": sum(r["off_lane"] > 0 for r in rows),
        "off_lane_per_km": sum(r["off_lane"] for r in rows) / max(km, 1e-9),
        "route_dev": sum(r["route_dev"] for r in rows),
        "collisions_after_noise": sum(e["kind"].startswith("collisions_") and e["noise_in_3s_before"]
                                      for r in rows for e in r["events"]),
        "collisions_by_kind": {k: sum(r["collisions_by_kind"].get(k, 0) for r in rows)
                               for k in sorted({k for r in rows for k in r["collisions_by_kind"]})},
        "lateral_m": distribution(lat), "heading_deg": distribution(head),
        "frames_lateral_over": {f"{b:g}m": float(np.mean(lat > b)) for b in (0.25, 0.5, 1.0, 1.5)},
        "frames_heading_over": {f"{b:g}deg": float(np.mean(head > b)) for b in (2.0, 5.0, 10.0)},
        "noisy_frames": int(noisy.sum()), "noisy_frame_share": float(noisy.mean()) if len(noisy) else 0.0,
        "moving_frames": int(moving.sum()), "noisy_share_of_moving_frames": float(noisy[moving].mean()) if moving.any() else 0.0,
        "lateral_m_moving_frames": distribution(lat[moving]),
    }
    if noisy.any():
        out["lateral_m_noisy_frames"] = distribution(lat[noisy])
        out["heading_deg_noisy_frames"] = distribution(head[noisy])
    stats = [r["noise"] for r in rows if r["noise"].get("noisy")]
    if stats:
        steps = sum(s["steps"] for s in stats)
        out["noisy_step_share"] = sum(s["noisy_steps"] for s in stats) / steps
        out["bursts_per_km"] = sum(s["bursts"] for s in stats) / max(km, 1e-9)
        out["gate_closed_share"] = {g: sum(s["gate_closed"][g] for s in stats) / steps for g in stats[0]["gate_closed"]}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--towns", nargs="*", default=None, help="default: the default profile's training towns")
    ap.add_argument("--long", type=int, default=2, help="long routes per town (first N; the committed JSON: 2, 4, 2)")
    ap.add_argument("--short", type=int, default=4)
    ap.add_argument("--tiny", type=int, default=2)
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="override collect.noise fields")
    ap.add_argument("--modes", nargs="*", default=["clean", "noisy"], choices=["clean", "noisy"],
                    help="noisy alone to compare noise settings (no cost ratio then)")
    ap.add_argument("--out", default=str(REPO / "bench" / "results" / "recovery.json"))
    args = ap.parse_args()

    from pipelines.collect.params import NoiseParams
    from pipelines.leaderboard.params import CriteriaParams
    from pipelines.params import load_params
    from pipelines.world.network import read_net
    from pipelines.world.route import read_routes
    from pipelines.world.town import TownFiles

    params = load_params(REPO / "params.yaml", profile="default")
    overrides = dict(kv.split("=", 1) for kv in args.set)
    noise_params = NoiseParams.model_validate({**params.collect.noise.model_dump(), **overrides, "route_share": 1.0})
    criteria_params = params.evaluate.criteria if hasattr(params, "evaluate") else CriteriaParams()
    towns = args.towns or params.towns.train
    rows = {"clean": [], "noisy": []}
    for name in towns:
        town = TownFiles(REPO / "data" / "towns" / name)
        if not town.routes.exists():
            raise SystemExit(f"{town.dir} is not built: run `python -m flows.inputs && python -m flows.towns` first")
        net = read_net(town.net)
        routes = read_routes(town.routes)
        pick = [r for k, n in (("long", args.long), ("short", args.short), ("tiny", args.tiny))
                for r in [r for r in routes if r.kind == k][:n]]
        for route in pick:
            for mode, npar in (("clean", NoiseParams()), ("noisy", noise_params)):
                if mode not in args.modes:
                    continue
                r = drive(town, net, route, params, npar, criteria_params)
                rows[mode].append(r)
                n = r["noise"]
                print(f"{route.id:18s} {mode:5s} {r['outcome']:7s} RC {r['route_completion']:5.1f} frames {r['frames']:5d} "
                      f"sim {r['sim_s']:6.1f} s wall {r['wall_s']:5.1f} s  |lat| p90 {np.quantile(r['_lat'], 0.9):.2f} "
                      f"max {r['_lat'].max():.2f} m  coll {r['collisions']} off-lane {r['off_lane']} dev {r['route_dev']}"
                      + (f"  noise {n['noisy_share']:.0%} of steps, {n['bursts']} bursts" if n.get("noisy") else ""),
                      flush=True)
                for e in r["events"]:
                    print(f"    {e['kind']} t={e['time']:.1f} s |lat| {e['lateral_m']:.2f} m"
                          f"{' after noise' if e['noise_in_3s_before'] else ''}: {e['message']}", flush=True)
    result = {"towns": towns, "routes_per_town": {"long": args.long, "short": args.short, "tiny": args.tiny},
              "noise": noise_params.model_dump(), "cores": 1,
              **{m: totals(rows[m]) for m in args.modes},
              "routes": [{k: v for k, v in r.items() if not k.startswith("_")} | {"mode": m}
                         for m in rows for r in rows[m]]}
    if len(args.modes) == 2:
        c, n = result["clean"], result["noisy"]
        result["cost"] = {"frames_ratio": n["frames"] / c["frames"], "wall_ratio": n["wall_min"] / c["wall_min"],
                          "sim_ratio": n["sim_s"] / c["sim_s"], "extra_routes": 0}
    for m in args.modes:
        t = result[m]
        print(f"\n{m}: {t['drives']} drives, {t['km_driven']:.2f} km, {t['frames']} frames ({t['frames_per_route']:.0f}/route), "
              f"{t['wall_min']:.1f} wall min ({t['wall_min_per_route']:.2f}/route); |lateral| p50/p90/p99/max "
              f"{t['lateral_m']['p50']:.2f}/{t['lateral_m']['p90']:.2f}/{t['lateral_m']['p99']:.2f}/{t['lateral_m']['max']:.2f} m, "
              f"|heading| p50/p90/p99 {t['heading_deg']['p50']:.1f}/{t['heading_deg']['p90']:.1f}/{t['heading_deg']['p99']:.1f} deg; "
              f"frames > 0.5 m {t['frames_lateral_over']['0.5m']:.1%}; collisions {t['collisions']} "
              f"({t['collisions_per_km']:.2f}/km, {t['drives_with_collision']} drives), off-lane {t['off_lane']} "
              f"({t['drives_off_lane']} drives), route deviations {t['route_dev']}; outcomes {t['outcomes']}")
    n = result.get("noisy", {})
    if "noisy_step_share" in n:
        print(f"noise on {n['noisy_step_share']:.1%} of steps ({n['noisy_share_of_moving_frames']:.1%} of the frames "
              f"moving at {noise_params.min_speed:g} m/s or more), {n['bursts_per_km']:.1f} bursts/km; gates closed: "
              + ", ".join(f"{g} {v:.0%}" for g, v in n["gate_closed_share"].items()))
    if "cost" in result:
        print(f"cost: frames x{result['cost']['frames_ratio']:.3f}, simulated time x{result['cost']['sim_ratio']:.3f}, "
              f"wall x{result['cost']['wall_ratio']:.3f} (no extra routes: noise replaces clean drives)")
    save(args.out, result)


if __name__ == "__main__":
    main()
