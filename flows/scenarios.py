"""The scenario suite: a policy on the long, short and tiny routes of every car scenario eclipse-sumo ships
(``sumo/tools/game``), among each scenario's own traffic, as one table with every early end's cause.

    python -m flows.scenarios                       # the expert on every shipped car scenario
    python -m flows.scenarios --only A10KW bs3Dosm  # some of them
    python -m flows.scenarios --out docs/results/scenario_suite   # the committed table
    python -m flows.scenarios --agents learner --checkpoint data/learner/pretrained/model.pt --kinds short --max-routes 4

Each scenario runs through ``flows.evaluate --scenario`` (results under ``data/eval/<scenario>/``, resumed
shard by shard); the suite writes ``<out>.md``, ``<out>.csv`` and ``<out>.json`` (rows, events, what was
left out and why, the wall time of each scenario). Not a stage of the default DAG: a standing benchmark.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from prefect import flow

from flows.common import DATA, run_cli, write_csv, write_json, write_text

SUITE_OUT = DATA / "scenario_suite"


@flow(name="scenarios")
def scenarios_flow(profile: str | None = None, agents: list[str] | None = None, kinds: list[str] | None = None,
                   only: list[str] | None = None, out: str | None = None, mlflow: bool = False,
                   checkpoint: str | None = None, max_routes_per_kind: int | None = None) -> dict:
    """Evaluate ``agents`` (the expert) on every shipped car scenario (or those named in ``only``) and tabulate;
    a learner drives ``checkpoint`` (sensor-only, the scenario's buildings where it has them), on the first
    ``max_routes_per_kind`` routes of each set when given."""
    import polars as pl

    from flows.evaluate import evaluate
    from pipelines.report.scenarios import rows_of, suite_markdown
    from pipelines.world.scenario import no_car_traffic, read_scenario, shipped_scenarios_dir

    agents, kinds = agents or ["expert"], kinds or ["long", "short", "tiny"]
    game = shipped_scenarios_dir()
    cfgs = sorted(game.rglob("*.sumocfg"))
    if only:
        unknown = set(only) - {c.stem for c in cfgs}
        if unknown:
            raise ValueError(f"scenarios: no shipped scenario named {sorted(unknown)}; there are {sorted(c.stem for c in cfgs)}")
        cfgs = [c for c in cfgs if c.stem in only]
    rows, events, left_out, wall_s = [], [], {}, {}
    for cfg in cfgs:
        why = no_car_traffic(read_scenario(cfg))
        if why is not None:
            left_out[str(cfg.relative_to(game))] = why
            continue
        t0 = time.perf_counter()
        board = evaluate(profile=profile, agents=agents, kinds=kinds, scenario_path=str(cfg), mlflow=mlflow,
                         checkpoint=checkpoint, max_routes_per_kind=max_routes_per_kind)
        wall_s[board["town"]] = round(time.perf_counter() - t0, 1)
        for agent in agents:
            r, e = rows_of(DATA / "eval", board["town"], agent)
            rows += r
            events += e
    dst = Path(out) if out else SUITE_OUT
    # wall_s: this invocation's time per scenario (a resumed suite skips finished routes); the rows' route_wall_s
    # sum every route's own time
    doc = {"agents": agents, "kinds": kinds, "rows": rows, "events": events, "left_out": left_out, "wall_s": wall_s,
           "wall_s_total": round(sum(wall_s.values()), 1),
           "route_wall_s_total": round(sum(r["route_wall_s"] for r in rows), 1)}
    write_json(dst.with_suffix(".json"), doc)
    write_csv(dst.with_suffix(".csv"), pl.DataFrame(rows))
    write_text(dst.with_suffix(".md"), suite_markdown(rows, events, left_out))
    return doc


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    ap.add_argument("--agents", nargs="*", help="agents to evaluate (default: expert)")
    ap.add_argument("--kinds", nargs="*", help="route sets (default: long short tiny)")
    ap.add_argument("--only", nargs="*", help="scenario names (the .sumocfg stems) to run; default: all")
    ap.add_argument("--out", help=f"output path without suffix (default: {SUITE_OUT})")
    ap.add_argument("--mlflow", action="store_true", help="log each evaluation to MLflow")
    ap.add_argument("--checkpoint", help="the learner's checkpoint (with --agents learner)")
    ap.add_argument("--max-routes", type=int, help="the first N routes of each set (default: all)")
    args = ap.parse_args(argv)
    doc = scenarios_flow(profile=args.profile, agents=args.agents, kinds=args.kinds, only=args.only, out=args.out,
                         mlflow=args.mlflow, checkpoint=args.checkpoint, max_routes_per_kind=args.max_routes)
    print(f"{len(doc['rows'])} rows, {len(doc['events'])} events, {len(doc['left_out'])} left out; "
          f"{doc['wall_s_total']:.0f} s")


if __name__ == "__main__":
    run_cli(main)
