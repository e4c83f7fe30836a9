"""One route of ``flows.evaluate`` in an isolated worker process (``flows.common.ReusedWorker``: the routes of one
task-runner thread run one after another in it): the world, the agent and the route's shard. Kept free of Prefect,
so that a worker does not import it (about 2 s of CPU a process here)."""

from __future__ import annotations

import time
from pathlib import Path

from flows.common import save_figure, write_shard


def evaluate_route_worker(*args) -> dict:
    """In a fresh process: one SUMO world, one agent, one route; writes the route's shard and replay.

    libsumo's exceptions hold SWIG objects that cannot be pickled back to the parent (which
    would only see "cannot pickle SwigPyObject"): they cross as a RuntimeError with their text.
    """
    try:
        return _evaluate_route(*args)
    except Exception as e:  # noqa: BLE001
        raise RuntimeError(f"{type(e).__name__}: {e}") from None


def _evaluate_route(town_dir: str, route_json: dict, agent_name: str, params_json: dict, eval_json: dict,
                    shard: str, fp: str, seed: int, replay_path: str | None) -> dict:
    from tqdm import tqdm

    from pipelines.leaderboard.params import EvaluateParams
    from pipelines.leaderboard.replay import render_replay, write_gif
    from pipelines.leaderboard.runner import run_route
    from pipelines.params import Params
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import Route
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles

    params = Params.model_validate(params_json)
    ep = EvaluateParams.model_validate(eval_json)
    route = Route.from_json(route_json)
    town = TownFiles(Path(town_dir))
    plan = plan_route(read_net(town.net), route)
    agent, suite, targets = build_agent(agent_name, ep, params)
    with World(town, params.world, seed=seed) as world:
        render = (lambda state: suite.render(state, world.static_map)) if suite is not None else None
        with tqdm(total=round(plan.length), desc=f"{agent_name} {route.id}", unit="m", leave=False, mininterval=2.0) as bar:
            outcome, trace = run_route(world, plan, agent, ep, params.world.step_length, sensor_suite=render, progress=bar,
                                       targets=targets)
        static_map = world.static_map
    tables = trace.tables()
    meta = {"fingerprint": fp, "outcome": outcome.to_json(), "agent": agent_name, "seed": seed}
    if trace.collisions:  # the seconds before each contact, what the agent predicted over the truth
        from pipelines.leaderboard.replay import collision_figure

        picture = Path(shard).parent.parent / "replays" / f"{route.id}.collision.png"
        save_figure(collision_figure(trace.collisions, static_map, plan, f"{agent_name} | {route.id}"), picture)
        meta["collision_picture"] = str(picture.relative_to(Path(shard).parent.parent))
    write_shard(Path(shard), tables, meta)
    if replay_path:
        t0 = time.perf_counter()
        frames = render_replay(tables, static_map, plan, outcome.infractions, f"{agent_name} | {route.id}",
                               fps=ep.replay_fps, step_length=params.world.step_length, max_frames=ep.replay_max_frames)
        write_gif(frames, replay_path, ep.replay_fps)
        meta["replay_s"] = time.perf_counter() - t0
    return meta


def build_agent(name: str, ep, params):
    """(agent, sensor suite or None, route-target params) for an agent name; the learner's from its checkpoint."""
    from pipelines.leaderboard.agents import make_agent

    if name != "learner":
        return make_agent(name, ep, params.expert), None, params.sensors.targets
    import torch

    from pipelines.learner.agent import LearnerAgent
    from pipelines.sensors.params import SensorsParams
    from pipelines.sensors.suite import SensorSuite

    # one thread per route process: routes fan out over processes, and two OpenMP threads on a shared
    # core spun for ~1.4 s per 4 ms forward pass here
    torch.set_num_threads(1)
    agent = LearnerAgent.from_checkpoint(Path(ep.checkpoint), params.learner.controller, ep.device)
    trained_on = SensorsParams.model_validate(agent.checkpoint.sensors)
    return agent, SensorSuite(trained_on, only=agent.required_sensors()), trained_on.targets


def record_crash(errors: list[str], town_dir: str, route_json: dict, agent_name: str, params_json: dict, eval_json: dict,
                 shard: str, fp: str, seed: int, replay_path: str | None) -> dict:
    """A route whose SUMO (or worker) died on every attempt: recorded as failed, never lost."""
    from pipelines.leaderboard.scoring import crashed_outcome
    from pipelines.world.route import Route

    outcome = crashed_outcome(Route.from_json(route_json), f"simulation failed {len(errors)} time(s): " + " | ".join(errors))
    meta = {"fingerprint": fp, "outcome": outcome.to_json(), "agent": agent_name, "seed": seed}
    write_shard(Path(shard), {}, meta)
    return meta


WALL_CLOCK = ("duration_system", "timing_s", "replay_s")  # the only fields two runs of a route differ in


def comparable_result(shard: Path) -> tuple[dict, dict]:
    """A route shard as two runs of it are compared: (its outcome without the wall-clock fields, every table of it as
    a polars DataFrame by file name)."""
    import json

    import polars as pl

    outcome = json.loads((Path(shard) / "meta.json").read_text())["outcome"]
    for k in WALL_CLOCK:
        outcome.pop(k, None)
        outcome.get("meta", {}).pop(k, None)
    return outcome, {p.name: pl.read_parquet(p) for p in sorted(Path(shard).glob("*.parquet"))}
