"""Step 2-1 / 2-2: the expert drives again; at anchor frames DiCE CFs are searched, realised in SUMO, relabelled.

    python -m flows.counterfactuals [--profile smoke] [--towns Town01]

Per training-town route (its own process, like collect; world seed offset so traffic
differs from step 1): ``data/logs/step2/<town>/<route>/`` the factual raw log (step-1
schema) and ``data/counterfactuals/<town>/<route>/`` with ``cf_samples.parquet``,
``queries.parquet`` and the edited WorldStates as a raw log (``cf_frames``/``cf_actors``/
``cf_controls``/``cf_signals``, frame = ``cf_frame``); the random-edit control likewise
(``random_samples.parquet``, ``random_frames``/... with frame = ``random_frame``; empty
tables when ``counterfactual.random_control`` is off). Then ``data/cf_report/quality.json``
(DVC metrics), figures in ``data/cf_report/figures/`` and MLflow.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from prefect import flow

from flows.common import (DATA, Job, code_fingerprint, fan_out, fingerprint, isolated_task, load, mlflow_run,
                          raise_if_failed, route_seed, run_cli, shard_complete, stage_code, task_runner, write_json)
from flows.counterfactual_route import cf_route_worker
from flows.observe import OBS_ROOT
from flows.student import STUDENT_ROOT

TOWN_ROOT = DATA / "towns"
STEP2_ROOT = DATA / "logs" / "step2"
CF_ROOT = DATA / "counterfactuals"
REPORT_ROOT = DATA / "cf_report"  # metrics and figures apart from the shard directory (DVC outs must not overlap)
STEP2_SEED_OFFSET = 1000  # step-2 traffic differs from step 1 on the same routes


# one step-2 route in its own process, tried ``retries`` more times when it dies
cf_route = isolated_task("counterfactual-route", cf_route_worker)


def dice_inputs(params, obs, cf):
    """Background rows for DiCE and the per-feature scale of the distances, from the step-1 observations."""
    from flows.observe import read_observation_tables
    from pipelines.counterfactual.quality import feature_scale
    from pipelines.counterfactual.search import dice_background
    from pipelines.observe.schema import feature_names
    from pipelines.student.model import load_student, to_pandas_features

    student = load_student(STUDENT_ROOT / "student.json", obs.n_slots)
    X = to_pandas_features(read_observation_tables(OBS_ROOT, params.towns.train, obs.n_slots), feature_names(obs.n_slots))
    return student, dice_background(X, student, cf.background_rows, cf.seed), feature_scale(X.to_numpy())


@flow(name="counterfactuals")
def counterfactuals_flow(profile: str | None = None, towns: list[str] | None = None) -> dict:
    from flows.collect import plan_collection

    params = load(profile)
    obs, cf = params.observe, params.counterfactual
    student, background, scale = dice_inputs(params, obs, cf)
    params_json = params.model_dump(mode="json")
    obs_json, cf_json = obs.model_dump(mode="json"), cf.model_dump(mode="json")
    model_fp = fingerprint((STUDENT_ROOT / "student.json").read_text())
    code = code_fingerprint(*stage_code("counterfactuals"))
    jobs = []
    for j in plan_collection(params, towns):  # the step-1 routes: the factual log and the CFs of each
        fp = fingerprint(j.route.to_json(), params.world.model_dump(), params.expert.model_dump(), params.collect.log_hz,
                         obs.model_dump(), cf.model_dump(exclude={"task_runner"}), model_fp, code)
        jobs.append(Job(j.name, (STEP2_ROOT / j.town / j.route.id, CF_ROOT / j.town / j.route.id), fp, town=j.town,
                        route=j.route))

    def route_args(j: Job) -> tuple:
        log_shard, cf_shard = j.shards
        return (str(TOWN_ROOT / j.town), j.route.to_json(), params_json, obs_json, cf_json, str(STUDENT_ROOT / "student.json"),
                background, scale, str(log_shard), str(cf_shard), j.fp,
                route_seed(params.world.seed + STEP2_SEED_OFFSET, j.route.id))

    _, failed = fan_out(cf_route, jobs, route_args, cf.task_runner.retries, "routes", "route")
    done = [j for j in jobs if shard_complete(cf_shard_of(j), j.fp)]
    report = summarise(done, student, scale, obs, cf, params)
    report["failed"] = failed
    write_json(REPORT_ROOT / "quality.json", report)
    raise_if_failed(failed, "route")
    return report


def cf_shard_of(j: Job) -> Path:
    """The CF shard of a step-2 job (its shards: the factual log, then the CFs)."""
    _, cf_shard = j.shards
    return cf_shard


def summarise(done: list[Job], student, scale, obs, cf, params) -> dict:
    """CF quality over every finished route, figures, MLflow."""
    import polars as pl

    from pipelines.counterfactual.quality import cf_quality, finetune_shares, flat_metrics
    from pipelines.counterfactual.samples import (QUERY_SCHEMA, cf_samples_schema, check_queries, check_random_samples,
                                                  check_samples, random_samples_schema)

    def table(name, check, schema):
        parts = [check(pl.read_parquet(cf_shard_of(j) / f"{name}.parquet"), str(cf_shard_of(j))) for j in done]
        return pl.concat(parts) if parts else pl.DataFrame(schema=schema)

    samples = table("cf_samples", lambda df, w: check_samples(df, obs.n_slots, w), cf_samples_schema(obs.n_slots))
    queries = table("queries", check_queries, QUERY_SCHEMA)
    randoms = table("random_samples", lambda df, w: check_random_samples(df, obs.n_slots, w),
                    random_samples_schema(obs.n_slots))
    metas = [json.loads((cf_shard_of(j) / "meta.json").read_text()) for j in done]
    n_anchors = sum(m["n_anchors"] for m in metas)
    rep = cf_quality(samples, queries, n_anchors, scale, obs.n_slots, cf.max_realisation_error, randoms)
    rep.update(finetune_shares(rep, sum(m["summary"]["frames"] for m in metas)))
    rep["routes"] = len(done)
    figs = REPORT_ROOT / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    rep["figures"] = make_figures(done, samples, queries, student, obs, figs) if samples.height else []
    with mlflow_run("counterfactuals", f"counterfactuals-{params.profile}", {"stage": "counterfactuals", "profile": params.profile}):
        import mlflow

        mlflow.log_params({f"cf.{k}": (json.dumps(v) if isinstance(v, (dict, list)) else v) for k, v in cf.model_dump().items()})
        mlflow.log_metrics(flat_metrics(rep))
        artifact = REPORT_ROOT / "quality.mlflow.json"
        write_json(artifact, rep)
        mlflow.log_artifact(str(artifact))
        artifact.unlink()
        for f in rep["figures"]:
            mlflow.log_artifact(f, artifact_path="figures")
    return rep


def town_lanes(town: str) -> list:
    """The lanes of a town's static map, for the figures' road underlay (cached per town)."""
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles

    if town not in _LANES:
        files = TownFiles(TOWN_ROOT / town)
        _LANES[town] = load_static_map(town, files.net, files.layout).lanes
    return _LANES[town]


_LANES: dict[str, list] = {}


def make_figures(done, samples, queries, student, obs, out: Path, n_pairs: int = 4) -> list[str]:
    """BEV pairs for a handful of valid CFs and a decision-region slice (which ones:
    :func:`~pipelines.counterfactual.figures.pick_scene_cfs` / ``pick_slice``)."""
    import polars as pl

    from pipelines.collect.schema import LOG_TABLES, frame_state, read_log, read_table
    from pipelines.counterfactual.constraints import query_spec
    from pipelines.counterfactual.figures import decision_slice, pick_scene_cfs, pick_slice, scene_pair
    from pipelines.counterfactual.params import CFParams
    from pipelines.student.model import class_names

    cn = class_names()

    def state_of(tables, frame):
        fr = tables["frames"].filter(pl.col("frame") == frame)
        sub = {n: tables[n].filter(pl.col("frame") == frame) for n in ("actors", "controls", "signals")}
        return fr.row(0, named=True), frame_state(fr.row(0, named=True), sub["actors"], sub["controls"], sub["signals"])

    shard_of = {j.route.id: j.shards for j in done}
    written = []
    for i, row in enumerate(pick_scene_cfs(samples, queries, n_pairs).iter_rows(named=True)):
        ls, cs = shard_of[row["route_id"]]
        frow, fstate = state_of(read_log(ls), row["frame"])
        erow, estate = state_of({n: read_table(cs / f"cf_{n}.parquet", s) for n, s in LOG_TABLES.items()}, row["cf_frame"])
        hl = {e.get("actor_id") for e in json.loads(row["edits_json"]) if e.get("actor_id")}
        path = out / f"scene_{i}_{row['edit_kind']}.png"
        scene_pair(fstate, estate, f"{cn[frow['action_class']]} ({frow['hazard']})",
                   f"{cn[erow['action_class']]} ({erow['hazard']})", path, highlight=hl, lanes=town_lanes(fstate.town),
                   suptitle=f"{row['route_id']} frame {row['frame']}: {row['edit_kind']}, target {cn[row['target_class']]}")
        written.append(str(path))
    picked = pick_slice(samples, obs.n_slots)
    if picked is not None:
        q, cfs, fx, fy = picked
        spec = query_spec(q, obs.n_slots, CFParams(), obs)
        ranges = {f: spec.permitted_range.get(f, (-10.0, 50.0)) for f in (fx, fy)}
        path = out / "decision_slice.png"
        decision_slice(student, q, cfs, fx, fy, ranges, obs, path)
        written.append(str(path))
    return written


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile")
    ap.add_argument("--towns", nargs="*")
    args = ap.parse_args(argv)
    params = load(args.profile)
    rep = counterfactuals_flow.with_options(task_runner=task_runner(params.counterfactual.task_runner))(profile=args.profile,
                                                                                                   towns=args.towns)
    rnd = rep["random_control"]
    print(f"{rep['routes']} routes, {rep['n_anchors']} anchors, {rep['n_cfs']} CFs: student validity {rep['student_validity']:.3f}, "
          f"expert validity {rep['expert_validity']:.3f} (realised {rep['expert_validity_realised']:.3f}), "
          f"{rep['valid_per_anchor']:.2f} valid per anchor, valid CF share {rep['valid_cf_share_of_finetune_set']:.3f}; "
          f"{rep['n_valid']} valid of {rep['n_valid_unattributed']} by the target alone (the null edit removed "
          f"{rep['n_removed_by_null_edit']}, beyond max_realisation_error {rep['n_beyond_realisation_error']}); {rnd['n_realised']} random edits realised of {rnd['n_controls']}, "
          f"{rnd['decision_changed_share']:.2f} of them changed the decision")


if __name__ == "__main__":
    run_cli(main)
