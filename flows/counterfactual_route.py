"""One step-2 route of ``flows.counterfactuals`` in its isolated process (``flows.common.run_isolated``): the world,
the expert, the student and a DiCE worker, and the route's two shards. Kept free of Prefect, so that each route's
fresh interpreter does not import it (about 2 s of CPU a process here, one per route)."""

from __future__ import annotations

import time
from pathlib import Path

from flows.common import write_shard


def cf_route_worker(town_dir: str, route_json: dict, params_json: dict, obs_json: dict, cf_json: dict, student_path: str,
                    background, scale, log_shard: str, cf_shard: str, fp: str, seed: int) -> dict:
    """In a fresh process: one SUMO world, one route, a DiCE worker; both shards written atomically."""
    import polars as pl
    from tqdm import tqdm

    from pipelines.counterfactual.drive import drive_with_counterfactuals
    from pipelines.counterfactual.params import CFParams
    from pipelines.counterfactual.project import Projector
    from pipelines.counterfactual.samples import QUERY_SCHEMA, cf_samples_schema, random_samples_schema
    from pipelines.counterfactual.search import CFSearcher
    from pipelines.expert import Expert
    from pipelines.observe.params import ObserveParams
    from pipelines.params import Params
    from pipelines.student.model import load_student
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import Route
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles

    params = Params.model_validate(params_json)
    obs = ObserveParams.model_validate(obs_json)
    cf = CFParams.model_validate(cf_json)
    student = load_student(Path(student_path), obs.n_slots)
    route = Route.from_json(route_json)
    town = TownFiles(Path(town_dir))
    plan = plan_route(read_net(town.net), route)
    t0 = time.perf_counter()
    with World(town, params.world, seed=seed) as world, \
            CFSearcher(student, background, cf, obs, projector=Projector.of_map(world.static_map, cf, obs)) as searcher:
        searcher.warm_up()
        world.start(plan)
        with tqdm(total=round(plan.length), desc=route.id, unit="m", leave=False, mininterval=1.0) as bar:
            res = drive_with_counterfactuals(world, plan, Expert(params.expert), student, searcher, params.collect.log_hz,
                                             obs, cf, scale, progress=bar, route_seed=seed)
        restarts = searcher.restarts
    meta = {"fingerprint": fp, "summary": res.summary.to_json(), "n_anchors": res.n_anchors, "dice_restarts": restarts,
            "timings": res.timings, "wall_s": time.perf_counter() - t0}
    write_shard(Path(log_shard), res.factual.tables(), meta)
    cf_tables = {f"cf_{k}": v for k, v in res.cf_states.tables().items()}
    cf_tables["cf_samples"] = pl.DataFrame(res.cf_rows, schema=cf_samples_schema(obs.n_slots))
    cf_tables["queries"] = pl.DataFrame(res.query_rows, schema=QUERY_SCHEMA)
    cf_tables.update({f"random_{k}": v for k, v in res.random_states.tables().items()})
    cf_tables["random_samples"] = pl.DataFrame(res.random_rows, schema=random_samples_schema(obs.n_slots))
    write_shard(Path(cf_shard), cf_tables, meta)
    return meta
