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
``replays/<route id>.gif`` (and ``replays/<route id>.collision.png`` for a route with a
collision: the seconds before each contact, the learner's predicted map and waypoints
over the truth); ``data/eval/<town>/<agent>/summary.png``; and
``data/eval/<town>/leaderboard.json`` with one row per agent and route set. Every
(agent, route set) is an MLflow run named ``<agent>/<town>/<route set>``. ``<town>`` is
``--name`` when given, else the town, the network's file name, or the scenario's (its
folder's when the .sumocfg has a generic name such as ``run.sumocfg`` or ``osm.sumocfg``).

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
from pathlib import Path

from prefect import flow

from flows.common import (DATA, Job, code_fingerprint, fan_out, fingerprint, isolated_task, load, raise_if_failed,
                          route_seed, run_cli, save_figure, stage_code, task_runner, write_json, write_parquet)
from flows.evaluate_route import evaluate_route_worker, record_crash
from pipelines.leaderboard.targets import (TOWN_CODE, TownRoots, check_inputs, resolve_routes, scenario_info,
                                           select_routes)

EVAL_ROOT = DATA / "eval"
TOWN_ROOT = DATA / "towns"
USER_TOWNS = EVAL_ROOT / "_towns"  # towns built for a user's network, shared by every output root
# the flow's arguments that override the evaluate params (``kinds`` is ``route_kinds``)
OVERRIDES = ("agents", "kinds", "town", "net_path", "routes_path", "replay", "max_routes_per_kind", "checkpoint",
             "scenario_path", "scenario_traffic", "name")


def town_roots() -> TownRoots:
    """Where the towns are: the towns stage's, and the evaluation's own for users' networks and scenarios."""
    return TownRoots(TOWN_ROOT, USER_TOWNS, code_fingerprint(*TOWN_CODE))


# --------------------------------------------------------------------------- params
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


def eval_params(params, args: dict):
    """The evaluate params with the flow's arguments (``args``, by name: the CLI's) over them."""
    return with_overrides(params.evaluate, **{("route_kinds" if k == "kinds" else k): args.get(k) for k in OVERRIDES})


def checkpoint_sha(ep) -> str | None:
    from pipelines.sensors.dataset import file_sha256

    if ep.checkpoint is None or "learner" not in ep.agents:
        return None
    if not Path(ep.checkpoint).exists():
        raise FileNotFoundError(f"evaluate: checkpoint {ep.checkpoint} does not exist")
    return file_sha256(Path(ep.checkpoint))


# routes one after another in a reused worker process (its imports paid once, not per route; the same results:
# tests/test_isolated.py); a dead SUMO (or worker) is retried in a fresh process, then recorded as failed
evaluate_route = isolated_task("evaluate-route", evaluate_route_worker, on_exhausted=record_crash, reuse_process=True)


# --------------------------------------------------------------------------- the flow
def out_dir(root: Path, town: str, agent: str, route_set: str) -> Path:
    return root / town / agent / route_set


def route_fingerprint(route, agent: str, params, ep, ckpt_sha: str | None) -> str:
    scored = ep.model_dump(mode="json", include={"control_hz", "constant_speed_mps", "seed", "criteria", "trace_every_steps"})
    expert = params.expert.model_dump(mode="json") if agent == "expert" else None
    learner = (ckpt_sha, params.learner.controller.model_dump(mode="json"), code_fingerprint("pipelines/learner"),
               ep.device, ep.learner_control_hz, ep.learner_perceive_every) if agent == "learner" else None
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


def write_results(od: Path, routes: list, agent: str, town: str, kind: str, extra: dict) -> tuple[dict, list[dict]]:
    """A route set's ``results.json`` (leaderboard 1.0, with ``extra``: the checkpoint, the scenario) and
    ``routes.parquet`` from its routes' shards; returns (the results document, the route records)."""
    from pipelines.leaderboard.scoring import results_document, routes_table, set_records, write_json_atomic

    records = set_records([json.loads((od / "routes" / r.id / "meta.json").read_text())["outcome"] for r in routes])
    doc = {**results_document(records, len(routes), agent=agent, town=town, route_set=kind), **extra}
    write_json_atomic(od / "results.json", doc)
    write_parquet(od / "routes.parquet", routes_table(records, agent))
    return doc, records


@flow(name="evaluate")
def evaluate_flow(profile: str | None = None, agents: list[str] | None = None, kinds: list[str] | None = None,
                  town: str | None = None, net_path: str | None = None, routes_path: str | None = None,
                  replay: bool | None = None, max_routes_per_kind: int | None = None, mlflow: bool = True,
                  checkpoint: str | None = None, out: str | None = None, scenario_path: str | None = None,
                  scenario_traffic: str | None = None, name: str | None = None) -> dict:
    """Evaluate every agent on every route of the route sets; returns the leaderboard rows."""
    import polars as pl

    from pipelines.leaderboard.replay import summary_figure
    from pipelines.leaderboard.scoring import leaderboard, leaderboard_row

    params = load(profile)
    ep = eval_params(params, locals())
    root = Path(out) if out else EVAL_ROOT
    ckpt_sha = checkpoint_sha(ep)
    ckpt = {"path": str(ep.checkpoint), "sha256": ckpt_sha} if ckpt_sha else None
    label = {"learner": f"learner[{Path(str(ep.checkpoint)).parent.name}]"} if ckpt else {}
    town_name, town_dir, routes = resolve_routes(params, ep, town_roots())
    scenario = scenario_info(town_dir) if ep.scenario_path is not None else None
    sets = select_routes(routes, ep)
    if not sets:
        raise ValueError(f"town {town_name} has no routes of kinds {ep.route_kinds}")

    params_json, eval_json = params.model_dump(mode="json"), ep.model_dump(mode="json")
    jobs = [Job(f"{agent}/{r.id}", (out_dir(root, town_name, agent, kind) / "routes" / r.id,),
                route_fingerprint(r, agent, params, ep, ckpt_sha if agent == "learner" else None), route=r, agent=agent)
            for agent in ep.agents for kind, rs in sets.items() for r in rs]

    def route_args(j: Job) -> tuple:
        gif = out_dir(root, town_name, j.agent, j.route.kind) / "replays" / f"{j.route.id}.gif"
        return (str(town_dir), j.route.to_json(), j.agent, params_json, eval_json, str(j.shard), j.fp,
                route_seed(ep.seed, j.route.id), str(gif) if ep.replay else None)

    _, failed = fan_out(evaluate_route, jobs, route_args, ep.task_runner.retries, "routes", "route")
    raise_if_failed(failed, "route")

    rows = []
    for agent in ep.agents:
        docs = {}
        for kind, rs in sets.items():
            od = out_dir(root, town_name, agent, kind)
            extra = {**({"checkpoint": ckpt} if agent == "learner" else {}), **({"scenario": scenario} if scenario else {})}
            docs[kind], records = write_results(od, rs, agent, town_name, kind, extra)
            row = leaderboard_row(docs[kind], records, {"checkpoint_sha256": ckpt_sha} if agent == "learner" else None)
            if mlflow:
                row["mlflow_run_id"] = log_mlflow(docs[kind], agent, town_name, kind, [od / "results.json", od / "routes.parquet"],
                                                  label.get(agent, agent), ckpt if agent == "learner" else None)
            rows.append(row)
        save_figure(summary_figure(docs, agent), root / town_name / agent / "summary.png", dpi=90)
    board_path = root / town_name / "leaderboard.json"
    # the rows of agents / route sets this run did not evaluate are kept
    previous = json.loads(board_path.read_text()).get("rows", []) if board_path.exists() else None
    board = leaderboard(town_name, rows, previous, scenario)
    write_json(board_path, board)
    pl.DataFrame(board["rows"]).write_csv(root / town_name / "leaderboard.csv")
    return board


def evaluate(profile: str | None = None, **kwargs) -> dict:
    """Run the flow on the task runner named in ``evaluate.task_runner``."""
    params = load(profile)
    # bad input is one line before the flow starts (inside it Prefect would log a traceback first)
    ep = eval_params(params, kwargs)
    check_inputs(ep, params)
    if "learner" in ep.agents:  # a GPU asked for on a machine without one, before any route process starts
        from pipelines.learner.device import resolve_device

        resolve_device(ep.device)
    return evaluate_flow.with_options(task_runner=task_runner(params.evaluate.task_runner))(profile=profile, **kwargs)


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
    ap.add_argument("--name", help="name the results and MLflow runs (data/eval/<name>/, <agent>/<name>/<set>); default: "
                                   "the town, the network's file name, or the scenario's (its folder's when the .sumocfg "
                                   "is called run, osm, simulation...)")
    ap.add_argument("--max-routes", type=int, help="at most this many routes per route set")
    ap.add_argument("--no-replay", action="store_true", help="skip the GIF replays")
    ap.add_argument("--no-mlflow", action="store_true")
    args = ap.parse_args(argv)
    board = evaluate(args.profile, agents=args.agents, kinds=args.kinds, town=args.town, net_path=args.net,
                     routes_path=args.routes, replay=False if args.no_replay else None,
                     max_routes_per_kind=args.max_routes, mlflow=not args.no_mlflow, checkpoint=args.checkpoint,
                     out=args.out, scenario_path=args.scenario, scenario_traffic=args.scenario_traffic,
                     name=args.name)
    print_board(board)


if __name__ == "__main__":
    run_cli(main)
