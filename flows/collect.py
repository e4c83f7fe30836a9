"""Step 1-1: the expert drives the training towns' routes; raw expert logs, one shard per route.

    python -m flows.collect            # all training towns of the active profile
    python -m flows.collect --towns Mini01

A shard (``data/logs/step1/<town>/<route id>/``) appears all at once when its
route is done; a killed run started again keeps every finished shard whose
fingerprint (route + the params it was made with) still matches.

With ``collect.noise`` on, a share of the routes is driven with DART noise on the executed
control (pipelines/collect/noise.py): the expert still labels every frame; a clean route's
fingerprint leaves the noise params out, so changing them redrives only the noisy routes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from prefect import flow

from flows.collect_route import collect_route_worker
from flows.common import (DATA, Job, code_fingerprint, fan_out, fingerprint, isolated_task, load, prune_shards,
                          raise_if_failed, route_seed, run_cli, stage_code, task_runner, write_json)

LOG_ROOT = DATA / "logs" / "step1"
TOWN_ROOT = DATA / "towns"


def plan_collection(params, towns: list[str] | None = None) -> list[Job]:
    """The job of every route the collection must log: its town, route, shard and fingerprint.

    Every town file is validated and every route planned on its network here, so a
    missing file or a route naming an unknown edge stops the stage before any route runs.
    """
    from pipelines.collect.noise import route_noise
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.town import TownFiles

    code = code_fingerprint(*stage_code("collect"))
    jobs = []
    for town in towns or params.towns.train:
        files = TownFiles(TOWN_ROOT / town)
        files.validate()
        routes = [r for r in read_routes(files.routes) if r.kind in params.collect.route_kinds]
        if params.collect.max_routes_per_town:
            routes = routes[: params.collect.max_routes_per_town]
        net = read_net(files.net)
        for r in routes:
            plan_route(net, r)
            # a clean route's shard does not depend on the noise params (None), so changing them redrives only noisy routes
            noise = route_noise(params.collect.noise, route_seed(params.world.seed, r.id))
            fp = fingerprint(r.to_json(), params.world.model_dump(), params.expert.model_dump(), params.collect.log_hz,
                             code, *([noise] if noise is not None else []))
            jobs.append(Job(r.id, (LOG_ROOT / town / r.id,), fp, town=town, route=r))
    return jobs


# one route in its own process (a crashed SUMO takes only that process down), tried ``retries`` more times
collect_route = isolated_task("collect-route", collect_route_worker)


@flow(name="collect")
def collect_flow(profile: str | None = None, towns: list[str] | None = None) -> dict:
    """Step 1-1: the expert's raw logs for every route of the training towns."""
    params = load(profile)
    jobs = plan_collection(params, towns)
    # a full run keeps exactly the profile's shards; a run for some towns touches only theirs
    roots = [LOG_ROOT] if towns is None else [LOG_ROOT / t for t in towns]
    keep = {str(j.shard) for j in jobs}
    removed = [p for root in roots for p in prune_shards(root, {str(Path(k).relative_to(root)) for k in keep if Path(k).is_relative_to(root)})]
    params_json = params.model_dump(mode="json")
    _, failed = fan_out(collect_route, jobs, lambda j: (str(TOWN_ROOT / j.town), j.route.to_json(), params_json, str(j.shard),
                                                        j.fp, route_seed(params.world.seed, j.route.id)),
                        params.collect.task_runner.retries, "routes", "route")
    metas = [shard_meta(j.shard) for j in jobs if j.done]
    report = collection_report(metas, failed, removed)
    write_json(LOG_ROOT / "collection.json", report)
    raise_if_failed(failed, "route")
    return report


def collect(towns: list[str] | None = None, profile: str | None = None) -> dict:
    """Run the flow on the task runner named in params."""
    params = load(profile)
    return collect_flow.with_options(task_runner=task_runner(params.collect.task_runner))(profile=profile, towns=towns)


def shard_meta(shard: Path) -> dict:
    import json

    return json.loads((Path(shard) / "meta.json").read_text())


def collection_report(metas: list[dict], failed: list[dict], removed: list[str]) -> dict:
    frames = sum(m["summary"]["frames"] for m in metas)
    sim = sum(m["summary"]["sim_seconds"] for m in metas)
    noise = [m["summary"].get("noise") or {} for m in metas]  # shards made before the noise was logged have none
    outcomes: dict[str, int] = {}
    for m in metas:
        outcomes[m["summary"]["outcome"]] = outcomes.get(m["summary"]["outcome"], 0) + 1
    return {"routes": len(metas), "frames": frames, "sim_seconds": sim, "outcomes": outcomes,
            "noisy_routes": sum(bool(n.get("noisy")) for n in noise),
            "noisy_steps": sum(n.get("noisy_steps", 0) for n in noise),
            "steps": sum(m["summary"]["steps"] for m in metas), "failed": failed, "pruned": removed}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--towns", nargs="*", help="towns to collect (default: the profile's training towns)")
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    args = ap.parse_args(argv)
    plan_collection(load(args.profile), args.towns)  # bad input stops here, before Prefect starts
    report = collect(args.towns, args.profile)
    print(f"collected {report['routes']} routes, {report['frames']} frames, {report['sim_seconds']:.0f} simulated s; outcomes {report['outcomes']}")


if __name__ == "__main__":
    run_cli(main)
