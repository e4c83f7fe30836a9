"""One route of ``flows.collect`` in its isolated process (``flows.common.run_isolated``): the world, the expert and
the route's raw log shard. Kept free of Prefect, so that each route's fresh interpreter does not import it (about 2 s
of CPU a process here, and a collection starts one per route)."""

from __future__ import annotations

import time
from pathlib import Path

from flows.common import write_shard


def collect_route_worker(town_dir: str, route_json: dict, params_json: dict, shard: str, fp: str, seed: int) -> dict:
    """In a fresh process: one SUMO world, one route, one shard."""
    from tqdm import tqdm

    from pipelines.collect.drive import drive_expert
    from pipelines.collect.noise import NoiseInjector
    from pipelines.expert import Expert
    from pipelines.params import Params
    from pipelines.world.network import read_net, plan_route
    from pipelines.world.route import Route
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles

    params = Params.model_validate(params_json)
    route = Route.from_json(route_json)
    town = TownFiles(Path(town_dir))
    plan = plan_route(read_net(town.net), route)
    expert = Expert(params.expert)
    t0 = time.perf_counter()
    with World(town, params.world, seed=seed) as world:
        world.start(plan)
        t_start = time.perf_counter() - t0
        with tqdm(total=round(plan.length), desc=route.id, unit="m", leave=False, mininterval=1.0) as bar:
            noise = NoiseInjector(params.collect.noise, plan, seed, params.world.step_length,
                                  world.static_map.poles if params.collect.noise.route_share > 0 else None)
            log, summary = drive_expert(world, plan, expert, params.collect.log_hz, progress=bar, noise=noise)
    meta = {"fingerprint": fp, "summary": summary.to_json(), "startup_s": t_start, "wall_s": time.perf_counter() - t0}
    write_shard(Path(shard), log.tables(), meta)
    return meta
