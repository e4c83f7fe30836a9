"""Render stage: every logged frame of the step-1/step-2 logs and every edited world state of the CF
samples -> sensor + target rows in Arrow IPC shards (one shard per source log shard).

    python -m flows.render                 # every source of the active profile
    python -m flows.render --sources step1

Inputs (each optional: an absent directory is skipped):

* ``data/logs/step1/<town>/<route>/`` and ``data/logs/step2/<town>/<route>/``: the raw expert logs
  (``pipelines.collect.schema``: frames, actors, controls, signals + meta.json);
* ``data/counterfactuals/<town>/<route>/``: the counterfactual stage's output (``cf_samples`` + the
  edited WorldStates as a raw log ``cf_frames``/``cf_actors``/``cf_controls``/``cf_signals``, see
  :mod:`pipelines.sensors.sources`). One row per CF with an edited world (valid CFs only unless
  ``sensors.cf_valid_only`` is false), rendered from the edited world, its targets from the expert's
  relabel of it, ``origin`` cf, its ``cf_id``, ``anchor_frame`` and ``anchor_sample_id`` (the
  sample id of the step-2 row it was made from, checked to exist in ``data/logs/step2``).

Output ``data/sensors/<source>/<town>/<route>.arrow`` + a ``.json`` sidecar (fingerprint, rows,
sha256), and ``data/sensors/<source>/manifest.json`` over the source's shards (the DVC stages
render step 1, the pre-training data, apart from step 2 and its CFs, the fine-tuning data). A shard whose sidecar fingerprint
(sensors params + the source shard's fingerprint) matches is kept, so a killed run resumes
where it stopped; each shard renders in its own process (one GL context per process).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

from prefect import flow

from flows.common import (DATA, Job, code_fingerprint, fan_out, fingerprint, isolated_task, load, mlflow_run,
                          raise_if_failed, run_cli, stage_code, task_runner, write_json)

RENDER_ROOT = DATA / "sensors"
TOWN_ROOT = DATA / "towns"
# random: the random-edit control of the CFs, in the counterfactual stage's shards beside them (random_* tables)
SOURCE_ROOTS = {"step1": DATA / "logs" / "step1", "step2": DATA / "logs" / "step2", "cf": DATA / "counterfactuals",
                "random": DATA / "counterfactuals"}
ANCHOR_SOURCE = "step2"  # CFs are made at anchor frames of the step-2 drive
# dvc.yaml: render_finetune renders step 2, the CFs and their random-edit controls
STAGE_OF_SOURCE = {"step1": "render_pretrain", "step2": "render_finetune", "cf": "render_finetune",
                   "random": "render_finetune"}
ORIGIN_OF_SOURCE = {"step1": "original", "step2": "original", "cf": "cf", "random": "random"}


class RenderError(RuntimeError):
    """A source shard that cannot be rendered (names the shard and the frame)."""


def read_source(shard_dir: Path, source: str, cf_valid_only: bool = True) -> dict:
    """The four log tables of a source shard; for ``cf`` the edited states of the selected CFs, for ``random``
    those of the realised random edits, with their links."""
    import polars as pl

    from pipelines.collect.schema import LOG_TABLES, SchemaError, read_log, read_table
    from pipelines.sensors.sources import cf_frames_to_render, missing_anchors, random_frames_to_render

    if ORIGIN_OF_SOURCE[source] == "original":
        return read_log(shard_dir)
    tables = {n: read_table(shard_dir / f"{source}_{n}.parquet", sch) for n, sch in LOG_TABLES.items()}
    path = shard_dir / f"{source}_samples.parquet"
    if not path.exists():
        raise SchemaError(f"{path}: file does not exist")
    if source == "cf":
        frames = cf_frames_to_render(pl.read_parquet(path), tables["frames"], cf_valid_only, str(shard_dir))
    else:
        frames = random_frames_to_render(pl.read_parquet(path), tables["frames"], str(shard_dir))
    if frames.height:
        anchor_dir = SOURCE_ROOTS[ANCHOR_SOURCE] / shard_dir.relative_to(SOURCE_ROOTS[source])
        anchors = read_table(anchor_dir / "frames.parquet", LOG_TABLES["frames"])
        lost = missing_anchors(frames, anchors)
        if lost:
            raise RenderError(f"shard {shard_dir}: CF {lost[0][0]}'s anchor frame {lost[0][1]} is not in {anchor_dir} "
                              f"({len(lost)} CFs without their anchor)")
    keep = frames["frame"].implode()
    tables = {n: t.filter(pl.col("frame").is_in(keep)) for n, t in tables.items() if n != "frames"}
    tables["frames"] = frames
    return tables


def render_worker(source: str, shard_dir: str, out: str, sensors_json: dict, fp: str) -> dict:
    """In a fresh process: one source shard -> one Arrow shard + sidecar."""
    import numpy as np
    from tqdm import tqdm

    from pipelines.collect.schema import world_states
    from pipelines.sensors.dataset import file_sha256, shard_schema, write_shard
    from pipelines.sensors.params import SensorsParams
    from pipelines.sensors.pose_shift import PoseShift, PoseShifter, apply_shift
    from pipelines.sensors.suite import FrameMeta, SensorSuite
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles

    t0 = time.perf_counter()
    shard_dir, out = Path(shard_dir), Path(out)
    params = SensorsParams.model_validate(sensors_json)
    tables = read_source(shard_dir, source, params.cf_valid_only)
    frames = tables["frames"]
    # <root>/<town>/<route>/: an empty shard (a route without valid CFs) is written, so the manifest is complete
    town, route_id = (frames["town"][0], frames["route_id"][0]) if frames.height else (shard_dir.parent.name, shard_dir.name)
    files = TownFiles(TOWN_ROOT / town)
    if not files.net.exists() or not files.layout.exists():
        raise RenderError(f"shard {shard_dir}: frame {frames['frame'][0]} is in town {town!r}, whose map "
                          f"({files.net} / {files.layout}) is absent: build the towns stage first")
    net = read_net(files.net)
    static_map = load_static_map(town, files.net, files.layout, net=net)
    routes = {r.id: r for r in read_routes(files.routes)}
    if route_id not in routes:
        raise RenderError(f"shard {shard_dir}: route {route_id!r} is not in {files.routes}")
    plan = plan_route(net, routes[route_id])
    suite = SensorSuite(params)
    origin = ORIGIN_OF_SOURCE[source]
    is_cf = origin != "original"  # an edited world (cf or random), linked to its anchor
    shift_p = params.pose_shift
    shifter = PoseShifter(shift_p, static_map) if shift_p.share > 0 and source in shift_p.sources else None
    shifted = 0

    def rows():
        nonlocal shifted
        for row, state in tqdm(world_states(tables), total=frames.height, desc=f"{source}/{route_id}", unit="frame",
                               leave=False, mininterval=1.0):
            # a CF row's targets are the expert's relabel of the edited world (its frame row in cf_frames)
            meta = FrameMeta(source=source, route_id=route_id, frame=int(row["frame"]),
                             origin=origin,
                             anchor_frame=int(row["anchor_frame"]) if is_cf else -1,
                             cf_id=str(row["cf_id"]) if is_cf else "", anchor_source=ANCHOR_SOURCE if is_cf else "",
                             expert_brake=float(row["brake"]),
                             expert_target_speed=float(row["target_speed"]), action_class=int(row["action_class"]))
            wp = np.stack([np.asarray(row["wp_x"]), np.asarray(row["wp_y"])], 1)
            shift = shifter.draw(state, route_id, meta.frame) if shifter is not None else PoseShift()
            if not shift.is_none:  # a recovery view: the expert's waypoints seen from the shifted ego
                state, wp = apply_shift(state, wp, shift)
                shifted += 1
                meta = dataclasses.replace(meta, pose_shift_m=shift.lateral_m, pose_shift_deg=math.degrees(shift.yaw_rad))
            yield suite.row(state, static_map, plan, wp, meta, waypoint_frame="ego")

    n = write_shard(out, rows(), shard_schema(suite.spec()), params.shard_batch_rows, params.compression)
    wall = time.perf_counter() - t0
    meta = {"fingerprint": fp, "rows": n, "bytes": out.stat().st_size, "sha256": file_sha256(out), "source": source,
            "origins": {origin: n}, "pose_shifted": shifted,
            "town": town, "route_id": route_id, "wall_s": wall, "fps": n / wall if n else 0.0}
    write_json(out.with_suffix(".json"), meta)
    return meta


def plan_render(params, sources: list[str] | None = None) -> list[Job]:
    """The job of every source shard present: its source, the shard, the output shard and its fingerprint."""
    from pipelines.sensors.dataset import SHARD_FORMAT

    sp = params.sensors
    jobs = []
    for source in sources or sp.sources:
        code = code_fingerprint(*stage_code(STAGE_OF_SOURCE[source]))
        root = SOURCE_ROOTS[source]
        if not root.exists():
            continue
        for meta in sorted(root.rglob("meta.json")):
            shard = meta.parent
            if ".tmp-" in shard.name:
                continue
            rel = shard.relative_to(root)
            src_fp = json.loads(meta.read_text()).get("fingerprint", "") or fingerprint(meta.read_text())
            fp = fingerprint(sp.model_dump(mode="json"), source, src_fp, SHARD_FORMAT, code)
            jobs.append(Job(str(shard), (RENDER_ROOT / source / f"{rel}.arrow",), fp, source=source, src=shard,
                            complete=rendered))
    return jobs


def rendered(out: Path, fp: str) -> bool:
    side = out.with_suffix(".json")
    if not (out.exists() and side.exists()):
        return False
    try:
        return json.loads(side.read_text()).get("fingerprint") == fp
    except ValueError:
        return False


# one shard's sensors in its own process, tried ``retries`` more times when it dies
render_shard = isolated_task("render-shard", render_worker)


def write_manifest(jobs, source: str) -> dict:
    """``data/sensors/<source>/manifest.json``: every rendered shard of one source with its rows and SHA-256."""
    from pipelines.sensors.dataset import SHARD_FORMAT

    root = RENDER_ROOT / source
    shards, frames, size, by_origin, shifted = {}, 0, 0, {}, 0
    for j in jobs:
        if j.source != source or not j.done:
            continue
        m = json.loads(j.shard.with_suffix(".json").read_text())
        shards[str(j.shard.relative_to(root))] = {k: m[k] for k in ("rows", "bytes", "sha256", "source", "fingerprint")}
        frames += m["rows"]
        size += m["bytes"]
        for origin, n in m.get("origins", {}).items():
            by_origin[origin] = by_origin.get(origin, 0) + n
        shifted += m.get("pose_shifted", 0)
    doc = {"format": SHARD_FORMAT, "source": source, "shards": shards, "frames": frames, "frames_by_origin": by_origin,
           "pose_shifted_frames": shifted,
           "bytes": size, "mb_per_1000_frames": (size / 1e6) / frames * 1000 if frames else 0.0}
    root.mkdir(parents=True, exist_ok=True)
    write_json(root / "manifest.json", doc)
    return doc


@flow(name="render")
def render_flow(profile: str | None = None, sources: list[str] | None = None) -> dict:
    """Sensors and learner targets for every logged and counterfactual frame."""
    params = load(profile)
    sp = params.sensors
    jobs = plan_render(params, sources)
    sensors_json = sp.model_dump(mode="json")
    t0 = time.perf_counter()
    todo, failed = fan_out(render_shard, jobs, lambda j: (j.source, str(j.src), str(j.shard), sensors_json, j.fp),
                           sp.task_runner.retries, "shards", "shard")
    manifests = {source: write_manifest(jobs, source) for source in sorted({j.source for j in jobs})}
    report = {"shards": sum(len(m["shards"]) for m in manifests.values()), "rendered_now": len(todo) - len(failed),
              "frames": sum(m["frames"] for m in manifests.values()),
              "frames_by_source": {s: m["frames"] for s, m in manifests.items()},
              "bytes": sum(m["bytes"] for m in manifests.values()), "wall_s": time.perf_counter() - t0, "failed": failed}
    report["mb_per_1000_frames"] = (report["bytes"] / 1e6) / report["frames"] * 1000 if report["frames"] else 0.0
    with mlflow_run("render", "render/" + "+".join(manifests), tags={"profile": params.profile}) as _:
        import mlflow

        mlflow.log_params({"sources": ",".join(manifests), "cameras": ",".join(f"{c.name} {c.width}x{c.height}" for c in sp.all_cameras()),
                           "lidar_channels": sp.lidar.channels, "compression": sp.compression})
        mlflow.log_metrics({k: float(report[k]) for k in ("shards", "rendered_now", "frames", "bytes", "mb_per_1000_frames", "wall_s")})
    for source in manifests:
        write_json(RENDER_ROOT / source / "render.json", {**report, "frames_this_source": manifests[source]["frames"]})
    raise_if_failed(failed, "shard")
    return report


def render(sources: list[str] | None = None, profile: str | None = None) -> dict:
    params = load(profile)
    return render_flow.with_options(task_runner=task_runner(params.sensors.task_runner))(profile=profile, sources=sources)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sources", nargs="*", choices=list(SOURCE_ROOTS), help="default: the params' sensors.sources")
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    args = ap.parse_args(argv)
    r = render(args.sources, args.profile)
    print(f"rendered {r['shards']} shards ({r['rendered_now']} now), {r['frames']} frames, "
          f"{r['bytes'] / 1e6:.1f} MB ({r['mb_per_1000_frames']:.0f} MB per 1000 frames) in {r['wall_s']:.1f} s")


if __name__ == "__main__":
    run_cli(main)
