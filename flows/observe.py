"""Filtered observations of the step-1 logs: one Parquet per route shard.

    python -m flows.observe [--profile smoke]

Reads ``data/logs/step1/<town>/<route>/`` (raw expert logs) and the towns' routes,
writes ``data/observations/step1/<town>/<route>.parquet`` (schema:
:mod:`pipelines.observe.schema`, plus ``action_class`` and ``hazard``) and
``data/observations/step1/summary.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from prefect import flow, task

from flows.common import DATA, load, run_cli, write_json, write_parquet

LOG_ROOT = DATA / "logs" / "step1"
TOWN_ROOT = DATA / "towns"
OBS_ROOT = DATA / "observations" / "step1"


def route_plan(town: str, route_id: str, town_root: Path = TOWN_ROOT):
    from pipelines.world.network import cached_net, plan_route
    from pipelines.world.route import RouteError, read_routes

    routes = {r.id: r for r in read_routes(town_root / town / "routes.json")}
    if route_id not in routes:
        raise RouteError(f"route {route_id!r} is not in {town_root / town / 'routes.json'}")
    return plan_route(cached_net(str(town_root / town / "net.net.xml")), routes[route_id])


def log_shards(root: Path, towns: list[str]) -> list[Path]:
    return sorted(p.parent for t in towns for p in (root / t).glob("*/meta.json"))


@task(name="observe-route")
def observe_shard(shard: str, params_json: dict, out: str) -> dict:
    from pipelines.collect.schema import read_log
    from pipelines.observe.params import ObserveParams
    from pipelines.observe.tables import observation_table

    shard = Path(shard)
    town, rid = shard.parent.name, shard.name
    df = observation_table(read_log(shard), route_plan(town, rid), ObserveParams.model_validate(params_json))
    write_parquet(Path(out), df)
    counts = df["action_class"].value_counts()
    return {"route_id": rid, "town": town, "frames": df.height,
            "classes": {int(r["action_class"]): int(r["count"]) for r in counts.iter_rows(named=True)}}


@flow(name="observe")
def observe_flow(profile: str | None = None) -> dict:
    """Filtered observation tables of every step-1 shard of the training towns."""
    from tqdm import tqdm

    params = load(profile)
    obs = params.observe
    shards = log_shards(LOG_ROOT, params.towns.train)
    if not shards:
        raise FileNotFoundError(f"no step-1 log shards under {LOG_ROOT}: run the collect stage first")
    keep = set()
    results = []
    for shard in tqdm(shards, desc="observe", unit="route"):
        out = OBS_ROOT / shard.parent.name / f"{shard.name}.parquet"
        keep.add(out)
        results.append(observe_shard(str(shard), obs.model_dump(mode="json"), str(out)))
    for stale in OBS_ROOT.glob("*/*.parquet"):  # routes that left the collection
        if stale not in keep:
            stale.unlink()
    summary = {"routes": len(results), "frames": sum(r["frames"] for r in results), "per_route": results,
               "schema": __import__("pipelines.observe.schema", fromlist=["SCHEMA_VERSION"]).SCHEMA_VERSION}
    write_json(OBS_ROOT / "summary.json", summary)
    return summary


def read_observation_tables(root: Path, towns: list[str], n_slots: int):
    """Every observation shard of ``towns``, schema-checked, concatenated."""
    import polars as pl

    from pipelines.observe.schema import read_observations
    from pipelines.observe.tables import LABEL_COLUMNS

    files = sorted(p for t in towns for p in (root / t).glob("*.parquet"))
    if not files:
        raise FileNotFoundError(f"no observation tables under {root} for towns {towns}: run the observe stage first")
    return pl.concat([read_observations(f, n_slots, LABEL_COLUMNS) for f in files])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile")
    args = ap.parse_args(argv)
    s = observe_flow(profile=args.profile)
    print(f"observed {s['routes']} routes, {s['frames']} frames -> {OBS_ROOT}")


if __name__ == "__main__":
    run_cli(main)
