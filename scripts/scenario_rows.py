"""The leaderboard rows of SUMO scenarios evaluated with ``flows.evaluate --scenario`` (their own traffic and the
generated demand side by side) as docs/results/scenarios.{json,csv}, with every infraction of every route.

    python -m flows.evaluate --agents expert --scenario $G/bs3Dosm.sumocfg --max-routes 2
    python -m flows.evaluate --agents expert --scenario $G/bs3Dosm.sumocfg --scenario-traffic generated --max-routes 2
    python scripts/scenario_rows.py bs3Dosm A10KW          # G = the eclipse-sumo package's sumo/tools/game
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def rows_of(eval_root: Path, town: str, agent: str) -> tuple[list[dict], list[dict]]:
    """The suite's rows and events (pipelines.report.scenarios), the generated-demand town under its scenario's name."""
    from pipelines.report.scenarios import rows_of as suite_rows

    rows, events = suite_rows(eval_root, town, agent)
    return [{**r, "scenario": town.removesuffix("_generated")} for r in rows], events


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
        print(f"  {e['scenario']} {e['route_id']}: {e['kind']}: {e['message'][:140]}")


if __name__ == "__main__":
    main()
