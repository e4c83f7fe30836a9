"""The leaderboard rows of SUMO scenarios evaluated with ``flows.evaluate --scenario`` (their own traffic and the
generated demand side by side) as docs/results/scenarios.{json,csv}, with every infraction of every route and,
for collisions and routes that did not complete, their causes from the results' own fields.

    python -m flows.evaluate --agents expert --scenario $G/bs3Dosm.sumocfg --max-routes 2
    python -m flows.evaluate --agents expert --scenario $G/bs3Dosm.sumocfg --scenario-traffic generated --max-routes 2
    python scripts/scenario_rows.py bs3Dosm A10KW          # G = the eclipse-sumo package's sumo/tools/game
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from pipelines.leaderboard.explain import collision_words  # noqa: E402
COLS = ("DS", "RC", "IS", "km_driven", "routes", "vehicles_mean", "vehicles_max", "persons_mean", "persons_max",
        "per_km_collisions_pedestrian", "per_km_collisions_vehicle", "per_km_collisions_layout", "per_km_red_light",
        "per_km_stop_infraction", "per_km_outside_route_lanes", "per_km_route_dev", "per_km_route_timeout",
        "per_km_vehicle_blocked")


def rows_of(eval_root: Path, town: str, agent: str) -> tuple[list[dict], list[dict]]:
    board = json.loads((eval_root / town / "leaderboard.json").read_text())
    rows, events = [], []
    for r in board["rows"]:
        if r["agent"] != agent:
            continue
        rows.append({"scenario": town.removesuffix("_generated"),
                     "traffic": board.get("scenario", {}).get("traffic", "?"), "agent": agent, "route_set": r["route_set"],
                     **{c: r.get(c) for c in COLS}})
        doc = json.loads((eval_root / town / agent / r["route_set"] / "results.json").read_text())
        for rec in doc["_checkpoint"]["records"]:
            causes = {}  # each kind's collision causes, in the order of its messages
            for c in rec["meta"].get("collisions", []):
                causes.setdefault(c["kind"], []).append(c)
            for kind, msgs in rec["infractions"].items():
                of_kind = iter(causes.get(kind, []))
                for m in msgs:
                    cause = next(of_kind, {})
                    events.append({"scenario": town, "route_id": rec["route_id"], "kind": kind, "message": m,
                                   **({"cause": collision_words(cause)} if cause else {})})
            if rec["status"] != "Completed":  # why, from the route's own fields (pipelines/leaderboard/explain.py)
                end = rec["meta"].get("end_cause", {})
                events.append({"scenario": town, "route_id": rec["route_id"], "kind": "status", "message": rec["status"],
                               **({"cause": end["summary"], "end_cause": end} if end else {})})
    return rows, events


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="+")
    ap.add_argument("--agent", default="expert")
    ap.add_argument("--eval-root", default=str(REPO / "data" / "eval"))
    ap.add_argument("--out", default=str(REPO / "docs" / "results" / "scenarios"))
    args = ap.parse_args(argv)
    rows, events, scenario = [], [], {}
    for name in args.scenarios:
        for town in (name, f"{name}_generated"):
            if (Path(args.eval_root) / town / "leaderboard.json").exists():
                r, e = rows_of(Path(args.eval_root), town, args.agent)
                rows += r
                events += e
                scenario[town] = json.loads((Path(args.eval_root) / town / "leaderboard.json").read_text()).get("scenario")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps({"rows": rows, "events": events, "scenarios": scenario}, indent=1) + "\n")
    import polars as pl

    pl.DataFrame(rows).write_csv(out.with_suffix(".csv"))
    print(f"{'scenario':<10}{'traffic':<11}{'set':<7}{'n':>3}{'DS':>8}{'RC':>8}{'IS':>7}{'veh':>8}{'ped':>6}")
    for r in rows:
        print(f"{r['scenario']:<10}{r['traffic']:<11}{r['route_set']:<7}{int(r['routes']):>3}{r['DS']:>8.2f}{r['RC']:>8.2f}"
              f"{r['IS']:>7.3f}{(r['vehicles_mean'] or 0):>8.1f}{(r['persons_mean'] or 0):>6.1f}")
    for e in events:
        print(f"  {e['scenario']} {e['route_id']}: {e['kind']}: {e['message'][:140]}"
              + (f"\n      why: {e['cause'][:300]}" if e.get("cause") else ""))


if __name__ == "__main__":
    main()
