"""Closed-loop evaluation: agents driven over a route set under the CARLA leaderboard 1.0 rules.

    python -m flows.evaluate                          # the profile's agents on the held-out town
    python -m flows.evaluate --agents expert --kinds long
    python -m flows.evaluate --net my_city.net.xml --routes my_routes.rou.xml
    python -m flows.evaluate --agents expert --scenario my_city.sumocfg          # with its own traffic
    python -m flows.evaluate --agents expert --scenario my_city.sumocfg --scenario-traffic generated
    python -m flows.evaluate --agents learner --checkpoint data/learner/pretrained/model.pt --out data/eval_learner/pretrained

Outputs, under ``data/eval/<town>/<agent>/<route set>/``: ``results.json`` in the
leaderboard 1.0 layout, ``routes.parquet`` (one row per route), ``routes/<route id>/``
(the route's outcome and its trace tables, written atomically) and
``replays/<route id>.gif``; ``data/eval/<town>/<agent>/summary.png``; and
``data/eval/<town>/leaderboard.json`` with one row per agent and route set. Every
(agent, route set) is an MLflow run named ``<agent>/<town>/<route set>``.

The learner (``--agents learner --checkpoint PATH``) is a sensors-track agent: every control
step the flow renders the sensors its checkpoint was trained on (the checkpoint's own sensors
params, only the views the model reads) and the agent sees those and the speedometer, route
target and command, never the world state; its results carry the checkpoint's SHA-256.

A killed evaluation started again skips the routes it finished (leaderboard
``--resume``); a route whose SUMO process dies is retried once, then recorded as
"Failed - Simulation crashed".
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from prefect import flow, task

from flows.common import (DATA, RetriesExhausted, code_fingerprint, fingerprint, load, raise_if_failed, retrying, route_seed,
                          run_cli, run_isolated, save_figure, shard_complete, stage_code, task_runner, wait_for, write_json,
                          write_parquet, write_shard)

EVAL_ROOT = DATA / "eval"
TOWN_ROOT = DATA / "towns"
USER_TOWNS = EVAL_ROOT / "_towns"  # towns built for a user's network, shared by every output root


# --------------------------------------------------------------------------- params and inputs
def resolve_routes(params, ep):
    """(town name, town dir, routes) of the route set to evaluate; every route planned (checked) first.

    A user's network or scenario gets a town under ``data/eval/_towns/``, cached by a hash of the contents
    of every file it is built from (an edited network or demand builds a new one) and of the params that
    shape it.
    """
    from pipelines.leaderboard.routes import plan_all
    from pipelines.world.network import read_net
    from pipelines.world.route import read_routes
    from pipelines.world.town import TownFiles, build_town

    if ep.scenario_path is not None:
        return resolve_scenario(params, ep)
    if ep.net_path is not None:
        net_path, routes_path = Path(ep.net_path), Path(ep.routes_path)
        for p in (net_path, routes_path):
            if not p.exists():
                raise FileNotFoundError(f"evaluate: {p} does not exist")
        name = net_path.name.split(".")[0]
        net = read_net(net_path)  # a .sumocfg given as the network: a NetworkError saying to use --scenario
        routes = user_routes(routes_path, net, name, params)
        plan_all(net, routes)  # a route naming edges not in the network fails here, before any route runs
        town_dir = user_town_dir(net_path, params)
        if not (town_dir / "summary.json").exists():
            build_town(name, net_path, params.towns, town_dir)  # layout and traffic for the user's network
        return name, town_dir, routes
    name = ep.town or params.towns.test
    files = TownFiles(TOWN_ROOT / name)
    if not files.routes.exists():
        raise FileNotFoundError(f"town {name}: {files.routes} does not exist (run the towns stage first)")
    routes = read_routes(files.routes)
    plan_all(read_net(files.net), routes)
    return name, files.dir, routes


def user_town_dir(net_path: Path, params) -> Path:
    """The cached town of a user's network: keyed by the network file's contents and the towns params, not its path."""
    key = fingerprint(file_digest(net_path), params.towns.model_dump(mode="json"), town_code())
    return USER_TOWNS / f"{Path(net_path).name.split('.')[0]}-{key}"


def town_code() -> str:
    """The code that builds a user's town: part of its cache key, so a fix to the layout or routes rebuilds it."""
    return code_fingerprint("pipelines/world/layout.py", "pipelines/world/town.py", "pipelines/world/scenario.py",
                            "pipelines/world/routes_gen.py", "pipelines/world/demand.py")


def file_digest(path: Path) -> str:
    from pipelines.sensors.dataset import file_sha256

    return file_sha256(Path(path))


def user_routes(routes_path: Path, net, name: str, params) -> list:
    """The user's ego routes: routes.json as written, a SUMO route / trip file banded like the towns' sets."""
    from pipelines.leaderboard.routes import parse_sumo_routes
    from pipelines.world.params import RouteGenParams
    from pipelines.world.route import read_routes

    if routes_path.suffix == ".json":
        return read_routes(routes_path)
    bands = getattr(params.towns, "route_gen", None) or RouteGenParams()
    return parse_sumo_routes(routes_path.read_text(), net, name, source=str(routes_path), params=bands)


def scenario_town_name(ep) -> str:
    """What a scenario's results, replays and MLflow runs are named after: the .sumocfg's name (with the
    generated demand instead of its own: ``<name>_generated``)."""
    name = Path(ep.scenario_path).name.split(".")[0]
    return name if ep.scenario_traffic == "scenario" else f"{name}_generated"


def resolve_scenario(params, ep):
    """(town name, town dir, routes) of a SUMO scenario: its own traffic, the user's ego routes or generated ones."""
    from pipelines.leaderboard.routes import plan_all
    from pipelines.world.network import read_net
    from pipelines.world.route import RouteError, read_routes
    from pipelines.world.scenario import content_hash, copy_net, read_scenario
    from pipelines.world.town import TownFiles, build_scenario_town

    sc = read_scenario(Path(ep.scenario_path))
    routes = None
    routes_digest = None
    if ep.routes_path is not None:
        routes_path = Path(ep.routes_path)
        if not routes_path.exists():
            raise FileNotFoundError(f"evaluate: {routes_path} does not exist")
        if routes_path.resolve() in sc.route_files:
            raise RouteError(f"evaluate: {routes_path} is one of the scenario's own route files (its traffic), "
                              "not ego routes: give a separate route or trip file, or none to generate the ego's routes")
        routes_digest = file_digest(routes_path)
        import tempfile

        with tempfile.TemporaryDirectory(prefix="cfd-net-") as tmp:
            net_copy = Path(tmp) / "net.net.xml"
            copy_net(sc.net, net_copy)
            routes = user_routes(routes_path, read_net(net_copy), sc.name, params)
    key = content_hash(sc, ep.scenario_traffic, routes_digest, params.towns.model_dump(mode="json"),
                       params.world.model_dump(mode="json", include={"ego_length", "ego_width", "step_length"}), town_code())
    town_dir = USER_TOWNS / f"{scenario_town_name(ep)}-{key}"
    files = TownFiles(town_dir)
    if not files.summary.exists():
        build_scenario_town(sc, params.towns, params.world, town_dir, traffic=ep.scenario_traffic, routes=routes)
    routes = read_routes(files.routes)
    plan_all(read_net(files.net), routes)
    return scenario_town_name(ep), town_dir, routes


def select_routes(routes, ep) -> dict[str, list]:
    out = {}
    for kind in ep.route_kinds:
        rs = [r for r in routes if r.kind == kind]
        if ep.max_routes_per_kind:
            rs = rs[: ep.max_routes_per_kind]
        if rs:
            out[kind] = rs
    return out


# --------------------------------------------------------------------------- one route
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
    agent = LearnerAgent.from_checkpoint(Path(ep.checkpoint), params.learner.controller)
    trained_on = SensorsParams.model_validate(agent.checkpoint.sensors)
    return agent, SensorSuite(trained_on, only=agent.required_sensors()), trained_on.targets


def with_overrides(ep, **over):
    """``ep`` with the CLI's non-None values; a learner drives ``learner_route_kinds`` and draws replays only with
    ``learner_replay``, unless the CLI says otherwise. A bad value is a one-line ParamsError."""
    from pydantic import ValidationError

    from pipelines.params import ParamsError

    over = {k: v for k, v in over.items() if v is not None}
    if "learner" in over.get("agents", ep.agents):
        if "route_kinds" not in over and ep.learner_route_kinds:
            over["route_kinds"] = ep.learner_route_kinds
        if "replay" not in over:
            over["replay"] = ep.replay and ep.learner_replay
    if not over:
        return ep
    try:
        return type(ep).model_validate({**ep.model_dump(), **over})
    except ValidationError as e:  # a bad agent name, route set... from the CLI or a deployment: one line each
        raise ParamsError("; ".join(f"evaluate: {'.'.join(map(str, err['loc'])) or 'params'}: {err['msg']}"
                                    + (f" (got {err['input']!r})" if err["type"] == "literal_error" else "")
                                    for err in e.errors())) from None


def checkpoint_sha(ep) -> str | None:
    from pipelines.sensors.dataset import file_sha256

    if ep.checkpoint is None or "learner" not in ep.agents:
        return None
    if not Path(ep.checkpoint).exists():
        raise FileNotFoundError(f"evaluate: checkpoint {ep.checkpoint} does not exist")
    return file_sha256(Path(ep.checkpoint))


def crashed_outcome(route, reason: str):
    from pipelines.leaderboard.outcome import END_SIMULATION_ERROR, RouteOutcome

    return RouteOutcome(route.id, route.town, route.kind, float(route.length_m), [], 0.0, False, END_SIMULATION_ERROR, 0.0,
                        failure_reason=reason)


@task(name="evaluate-route")
def evaluate_route(town_dir: str, route_json: dict, agent_name: str, params_json: dict, eval_json: dict, shard: str,
                   fp: str, seed: int, replay_path: str | None, retries: int) -> dict:
    """One route in its own process; a dead SUMO (or worker) is retried, then recorded as failed, never lost."""
    from pipelines.world.route import Route

    try:
        return retrying(run_isolated, retries, evaluate_route_worker, town_dir, route_json, agent_name, params_json,
                        eval_json, shard, fp, seed, replay_path)
    except RetriesExhausted as e:
        errors = e.errors
    route = Route.from_json(route_json)
    outcome = crashed_outcome(route, f"simulation failed {len(errors)} time(s): " + " | ".join(errors))
    meta = {"fingerprint": fp, "outcome": outcome.to_json(), "agent": agent_name, "seed": seed}
    write_shard(Path(shard), {}, meta)
    return meta


# --------------------------------------------------------------------------- the flow
def out_dir(root: Path, town: str, agent: str, route_set: str) -> Path:
    return root / town / agent / route_set


def route_fingerprint(route, agent: str, params, ep, ckpt_sha: str | None) -> str:
    scored = ep.model_dump(mode="json", include={"control_hz", "constant_speed_mps", "seed", "criteria", "trace_every_steps"})
    expert = params.expert.model_dump(mode="json") if agent == "expert" else None
    learner = (ckpt_sha, params.learner.controller.model_dump(mode="json"), code_fingerprint("pipelines/learner")) \
        if agent == "learner" else None
    return fingerprint(route.to_json(), agent, params.world.model_dump(mode="json"), scored, expert, learner,
                       code_fingerprint(*stage_code("evaluate")))


def log_mlflow(doc: dict, agent: str, town: str, route_set: str, files: list[Path], label: str, ckpt: dict | None) -> str:
    from flows.common import mlflow_run
    from pipelines.leaderboard.scoring import summary_row

    tags = {"agent": agent, "town": town, "route_set": route_set, **({"checkpoint_sha256": ckpt["sha256"]} if ckpt else {})}
    with mlflow_run("evaluate", f"{label}/{town}/{route_set}", tags=tags) as run:
        import mlflow

        mlflow.log_params({"agent": agent, "town": town, "route_set": route_set,
                           "routes": len(doc["_checkpoint"]["records"]), **({"checkpoint": ckpt["path"]} if ckpt else {})})
        mlflow.log_metrics(summary_row(doc))
        for f in files:
            if Path(f).exists():
                mlflow.log_artifact(str(f))
        return run.info.run_id


@flow(name="evaluate")
def evaluate_flow(profile: str | None = None, agents: list[str] | None = None, kinds: list[str] | None = None,
                  town: str | None = None, net_path: str | None = None, routes_path: str | None = None,
                  replay: bool | None = None, max_routes_per_kind: int | None = None, mlflow: bool = True,
                  checkpoint: str | None = None, out: str | None = None, scenario_path: str | None = None,
                  scenario_traffic: str | None = None) -> dict:
    """Evaluate every agent on every route of the route sets; returns the leaderboard rows."""
    import polars as pl

    from pipelines.leaderboard.outcome import RouteOutcome
    from pipelines.leaderboard.replay import summary_figure
    from pipelines.leaderboard.scoring import results_document, route_record, routes_table, summary_row, write_json_atomic

    params = load(profile)
    ep = with_overrides(params.evaluate, agents=agents, route_kinds=kinds, town=town, net_path=net_path,
                        routes_path=routes_path, replay=replay, max_routes_per_kind=max_routes_per_kind,
                        checkpoint=checkpoint, scenario_path=scenario_path, scenario_traffic=scenario_traffic)
    root = Path(out) if out else EVAL_ROOT
    ckpt_sha = checkpoint_sha(ep)
    ckpt = {"path": str(ep.checkpoint), "sha256": ckpt_sha} if ckpt_sha else None
    label = {"learner": f"learner[{Path(str(ep.checkpoint)).parent.name}]"} if ckpt else {}
    town_name, town_dir, routes = resolve_routes(params, ep)
    scenario = scenario_info(town_dir) if ep.scenario_path is not None else None
    sets = select_routes(routes, ep)
    if not sets:
        raise ValueError(f"town {town_name} has no routes of kinds {ep.route_kinds}")
    params_json, eval_json = params.model_dump(mode="json"), ep.model_dump(mode="json")
    jobs = []
    for agent in ep.agents:
        for kind, rs in sets.items():
            od = out_dir(root, town_name, agent, kind)
            for r in rs:
                fp = route_fingerprint(r, agent, params, ep, ckpt_sha if agent == "learner" else None)
                jobs.append((agent, kind, r, od / "routes" / r.id, fp, od / "replays" / f"{r.id}.gif"))
    todo = [j for j in jobs if not shard_complete(j[3], j[4])]
    futures = [evaluate_route.submit(str(town_dir), r.to_json(), agent, params_json, eval_json, str(shard), fp,
                                     route_seed(ep.seed, r.id), str(gif) if ep.replay else None, ep.task_runner.retries)
               for agent, kind, r, shard, fp, gif in todo]
    raise_if_failed(wait_for({f"{j[0]}/{j[2].id}": fut for j, fut in zip(todo, futures)}, len(jobs), "routes", "route"),
                    "route")

    rows = []
    for agent in ep.agents:
        docs = {}
        for kind, rs in sets.items():
            od = out_dir(root, town_name, agent, kind)
            records = []
            for i, r in enumerate(rs):
                meta = json.loads((od / "routes" / r.id / "meta.json").read_text())
                records.append(route_record(RouteOutcome.from_json(meta["outcome"]), i))
            doc = results_document(records, len(rs), agent=agent, town=town_name, route_set=kind)
            if agent == "learner":
                doc["checkpoint"] = ckpt
            if scenario:
                doc["scenario"] = scenario
            write_json_atomic(od / "results.json", doc)
            table = routes_table(records, agent)
            write_parquet(od / "routes.parquet", table)
            docs[kind] = doc
            row = {"agent": agent, "town": town_name, "route_set": kind, **summary_row(doc), **population_row(records),
                   **({"checkpoint_sha256": ckpt_sha} if agent == "learner" else {})}
            if mlflow:
                row["mlflow_run_id"] = log_mlflow(doc, agent, town_name, kind, [od / "results.json", od / "routes.parquet"],
                                                  label.get(agent, agent), ckpt if agent == "learner" else None)
            rows.append(row)
        save_figure(summary_figure(docs, agent), root / town_name / agent / "summary.png", dpi=90)
    board_path = root / town_name / "leaderboard.json"
    if board_path.exists():  # keep the rows of agents / route sets this run did not evaluate
        done = {(r["agent"], r["route_set"]) for r in rows}
        rows = [r for r in json.loads(board_path.read_text()).get("rows", []) if (r["agent"], r["route_set"]) not in done] + rows
    board = {"town": town_name, "rows": rows,
             "per_km": "pooled over routes: sum(count) / sum(RC/100 * km) (leaderboard 2.0); lb1_formula_* is the 1.0 code's",
             **({"scenario": scenario} if scenario else {})}
    write_json(board_path, board)
    pl.DataFrame(rows).write_csv(root / town_name / "leaderboard.csv")
    return board


def scenario_info(town_dir: Path) -> dict:
    """What the results say of a scenario: its file, traffic (its own or generated), demand, layout source and the
    options the session overrides (the step length among them)."""
    summary = json.loads((Path(town_dir) / "summary.json").read_text())
    sc = summary["scenario"]
    return {"path": sc["path"], "traffic": sc["traffic"], "begin": sc["begin"], "overridden": sc["overridden"],
            "demand": summary["demand"], "layout": summary["layout"], "content_sha256": sc["content_sha256"],
            "note": f"run at step length {sc['overridden']['step-length']['used']} s, overriding the scenario's "
                    f"{sc['overridden']['step-length']['scenario']} s"}


def population_row(records: list[dict]) -> dict:
    """Mean and max over the routes of the town's vehicles and persons during each run (sampled every second)."""
    pops = [r["meta"]["population"] for r in records if "population" in r["meta"]]
    if not pops:
        return {}
    return {f"{k}_{stat}": float(max(p[k][stat] for p in pops) if stat == "max" else sum(p[k][stat] for p in pops) / len(pops))
            for k in ("vehicles", "persons") for stat in ("mean", "max")}


def evaluate(profile: str | None = None, **kwargs) -> dict:
    """Run the flow on the task runner named in ``evaluate.task_runner``."""
    params = load(profile)
    # bad input is one line before the flow starts (inside it Prefect would log a traceback first)
    ep = with_overrides(params.evaluate, agents=kwargs.get("agents"), route_kinds=kwargs.get("kinds"),
                        town=kwargs.get("town"), net_path=kwargs.get("net_path"), routes_path=kwargs.get("routes_path"),
                        max_routes_per_kind=kwargs.get("max_routes_per_kind"), checkpoint=kwargs.get("checkpoint"),
                        scenario_path=kwargs.get("scenario_path"), scenario_traffic=kwargs.get("scenario_traffic"))
    check_inputs(ep)
    return evaluate_flow.with_options(task_runner=task_runner(params.evaluate.task_runner))(profile=profile, **kwargs)


def check_inputs(ep) -> None:
    """The files the evaluation is given exist and are what they are given as (a .sumocfg is a scenario, not a network)."""
    from pipelines.world.network import check_not_a_config
    from pipelines.world.route import RouteError
    from pipelines.world.scenario import read_scenario

    for p in (ep.net_path, ep.routes_path, ep.scenario_path):
        if p is not None and not Path(p).exists():
            raise FileNotFoundError(f"evaluate: {p} does not exist")
    if ep.net_path is not None:
        check_not_a_config(Path(ep.net_path))
    if ep.scenario_path is not None:
        sc = read_scenario(Path(ep.scenario_path))
        if ep.routes_path is not None and Path(ep.routes_path).resolve() in sc.route_files:
            raise RouteError(f"evaluate: {ep.routes_path} is one of the scenario's own route files (its traffic), "
                             "not ego routes: give a separate route or trip file, or none to generate the ego's routes")


def print_board(board: dict) -> None:
    print(f"town {board['town']}")
    print(f"{'agent':<16}{'set':<7}{'routes':>7}{'DS':>8}{'RC':>8}{'IS':>7}{'km':>7}  per km: ped veh layout red stop off dev t/o blk")
    for r in board["rows"]:
        per = " ".join(f"{r['per_km_' + k]:.2f}" for k in ("collisions_pedestrian", "collisions_vehicle", "collisions_layout",
                                                            "red_light", "stop_infraction", "outside_route_lanes", "route_dev",
                                                            "route_timeout", "vehicle_blocked"))
        print(f"{r['agent']:<16}{r['route_set']:<7}{int(r['routes']):>7}{r['DS']:>8.2f}{r['RC']:>8.2f}{r['IS']:>7.3f}"
              f"{r['km_driven']:>7.2f}  {per}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    ap.add_argument("--agents", nargs="*", help="agents to evaluate (expert, constant_speed, standstill, learner)")
    ap.add_argument("--checkpoint", help="the learner's checkpoint (with --agents learner)")
    ap.add_argument("--out", help="output root (default data/eval)")
    ap.add_argument("--kinds", nargs="*", help="route sets (long, short, tiny)")
    ap.add_argument("--town", help="town under data/towns (default: the held-out town)")
    ap.add_argument("--net", help="a SUMO network of your own (with --routes)")
    ap.add_argument("--routes", help="routes.json or a SUMO route / trip file: the ego's routes for --net or --scenario")
    ap.add_argument("--scenario", help="a SUMO scenario (.sumocfg) with its own traffic; ego routes from --routes, "
                                       "or generated on its network in the towns' length bands")
    ap.add_argument("--scenario-traffic", choices=["scenario", "generated"],
                    help="the scenario's own demand (default) or the towns' generated demand on its network")
    ap.add_argument("--max-routes", type=int, help="at most this many routes per route set")
    ap.add_argument("--no-replay", action="store_true", help="skip the GIF replays")
    ap.add_argument("--no-mlflow", action="store_true")
    args = ap.parse_args(argv)
    board = evaluate(args.profile, agents=args.agents, kinds=args.kinds, town=args.town, net_path=args.net,
                     routes_path=args.routes, replay=False if args.no_replay else None,
                     max_routes_per_kind=args.max_routes, mlflow=not args.no_mlflow, checkpoint=args.checkpoint,
                     out=args.out, scenario_path=args.scenario, scenario_traffic=args.scenario_traffic)
    print_board(board)


if __name__ == "__main__":
    run_cli(main)
