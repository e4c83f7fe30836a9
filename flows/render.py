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
import json
import time
from pathlib import Path

from prefect import flow

from flows.common import (DATA, Job, code_fingerprint, fan_out, fingerprint, isolated_task, load, mlflow_run,
                          raise_if_failed, run_cli, stage_code, task_runner, write_json)
from flows.render_shard import SOURCE_ROOTS, render_worker

RENDER_ROOT = DATA / "sensors"
# dvc.yaml: render_finetune renders step 2, the CFs and their random-edit controls
STAGE_OF_SOURCE = {"step1": "render_pretrain", "step2": "render_finetune", "cf": "render_finetune",
                   "random": "render_finetune"}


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
