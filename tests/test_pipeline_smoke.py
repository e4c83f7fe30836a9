"""One smoke run of the whole DAG: a fresh copy of the repository, `dvc exp run -S profile=smoke` (the README's
path, as `make smoke`), then `dvc repro`, which must find nothing to do."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from .conftest import REPO


def _run(cmd, cwd, env, timeout=1200):
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout + proc.stderr


@pytest.fixture(scope="module")
def fresh_clone(tmp_path_factory):
    """The committed tree (as CI's clone) in a new directory, run by ``dvc exp run -S profile=smoke``: DVC rewrites
    params.yaml to set it, so a value YAML misreads once DVC drops its quotes fails here."""
    dst = tmp_path_factory.mktemp("clone") / "repo"
    files = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout.decode().split("\0")
    for f in filter(None, files):
        if (REPO / f).is_file():
            (dst / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / f, dst / f)
    env = {**os.environ, "GIT_AUTHOR_NAME": "ci", "GIT_AUTHOR_EMAIL": "ci@localhost", "GIT_COMMITTER_NAME": "ci",
           "GIT_COMMITTER_EMAIL": "ci@localhost", "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "MLFLOW_TRACKING_URI": f"sqlite:///{dst / 'mlflow.db'}"}
    for var in ("CFD_DATA", "CFD_PARAMS", "PREFECT_API_URL"):
        env.pop(var, None)
    git = ["git", "-c", "user.name=ci", "-c", "user.email=ci@localhost"]
    _run([*git, "init", "-q"], dst, env)
    _run([*git, "add", "-A"], dst, env)
    _run([*git, "commit", "-qm", "clone"], dst, env)
    _run([sys.executable, "-m", "flows.inputs"], dst, env)
    # DVC expands the fine-tunes from the top-level seeds and arms lists, not a profile's (dvc.yaml): set them here
    # (`make smoke` sets the seeds and keeps all four arms), and, as `make smoke`, run every stage's flow on one Prefect
    # server (flows.server). The class-matched arm is left out: it runs the cfdriver arm's code with another drop rule
    # (tests/test_arms.py), and its two stages cost a minute of the suite's ten
    out = _run([sys.executable, "-m", "flows.server", "--", sys.executable, "-m", "dvc", "exp", "run", "-S", "profile=smoke",
                "-S", "finetune.seeds=[0]", "-S", "finetune.arms=[finetuned,cfdriver,random]",
                "-S", "finetune.cf_arms=[cfdriver,random]"], dst, env)
    assert "prefect: server for this run at" in out and "Starting temporary server" not in out
    return dst, env, out


def test_repro_builds_every_stage_output(fresh_clone):
    dst, _, out = fresh_clone
    stages = yaml.safe_load((dst / "dvc.yaml").read_text())["stages"]
    for name, stage in stages.items():
        generated = "foreach" in stage or "matrix" in stage  # run as name@key
        assert f"Running stage '{name}{'@' if generated else chr(39)}" in out, name
    for town in ("Mini01", "Mini02", "Mini03"):
        assert (dst / "data" / "towns" / town / "routes.json").exists()
    report = json.loads((dst / "data" / "logs" / "step1" / "collection.json").read_text())
    assert report["routes"] >= 4 and report["frames"] > 100 and not report["failed"]


def test_second_repro_is_a_no_op(fresh_clone):
    dst, env, _ = fresh_clone
    out = _run([sys.executable, "-m", "dvc", "repro"], dst, env)
    assert "Running stage" not in out
    assert "up to date" in _run([sys.executable, "-m", "dvc", "status"], dst, env)


def test_changing_a_collect_param_dirties_only_collect_and_after(fresh_clone):
    dst, env, _ = fresh_clone
    original = (dst / "params.yaml").read_text()
    params = yaml.safe_load(original)
    params["profiles"]["smoke"]["collect"]["log_hz"] = 0.5
    (dst / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    try:
        status = json.loads(_run([sys.executable, "-m", "dvc", "status", "--json"], dst, env).strip().splitlines()[-1])
    finally:
        (dst / "params.yaml").write_text(original)
    assert "collect" in status and "towns" not in status


def test_render_has_cf_rows_from_the_relabel_linked_to_their_anchors(fresh_clone):
    """data/sensors: step-1, step-2 and CF rows; one CF row per valid realised CF, its anchor a step-2 row, its targets the relabel."""
    import numpy as np
    import polars as pl

    from pipelines.learner.dataset import SensorDataset

    dst, _, _ = fresh_clone
    data = dst / "data"
    manifests = {m.parent.name: json.loads(m.read_text()) for m in (data / "sensors").glob("*/manifest.json")}
    samples = pl.concat([pl.read_parquet(p) for p in sorted((data / "counterfactuals").rglob("cf_samples.parquet"))])
    valid = samples.filter(pl.col("valid") & (pl.col("cf_frame") >= 0))
    step1 = sum(pl.read_parquet(p).height for p in (data / "logs" / "step1").rglob("frames.parquet"))
    step2 = sum(pl.read_parquet(p).height for p in (data / "logs" / "step2").rglob("frames.parquet"))
    # the random-edit control: one frame per valid CF whose random edit was realised
    controls = pl.concat([pl.read_parquet(p) for p in sorted((data / "counterfactuals").rglob("random_samples.parquet"))])
    realised = controls.filter(pl.col("random_frame") >= 0)
    assert {k: m["frames"] for k, m in manifests.items()} == {"step1": step1, "step2": step2, "cf": valid.height,
                                                              "random": realised.height}
    assert [manifests[k]["frames_by_origin"] for k in ("step1", "step2", "cf", "random")] == [
        {"original": step1}, {"original": step2}, {"cf": valid.height}, {"random": realised.height}]
    assert valid.height > 0, "the smoke run realised no valid CF: nothing to check the CF rows against"
    assert controls.height == valid.height and realised.height > 0
    ds = SensorDataset(data / "sensors", columns=["sample_id", "origin", "source", "route_id", "anchor_frame", "cf_id",
                                                  "anchor_sample_id", "action_class", "waypoints"], verify=True)
    rows = [ds[i] for i in range(len(ds))]
    by_id = {r["sample_id"]: r for r in rows}
    cfs = [r for r in rows if r["origin"] == "cf"]
    assert len(cfs) == valid.height and all(r["source"] == "cf" for r in cfs)
    randoms = [r for r in rows if r["origin"] == "random"]
    assert len(randoms) == realised.height and all(r["source"] == "random" for r in randoms)
    cf_ids = {r["cf_id"] for r in cfs}
    for r in randoms:  # each control is of a rendered valid CF, at the same step-2 anchor
        assert r["cf_id"] in cf_ids and by_id[r["anchor_sample_id"]]["source"] == "step2"
    edited = {}
    for p in (data / "counterfactuals").rglob("cf_frames.parquet"):
        for f in pl.read_parquet(p).iter_rows(named=True):
            edited[(f["route_id"].removesuffix("#cf"), f["frame"])] = f
    want = {f"{s['query_key']}:{s['cf_index']}": s for s in valid.iter_rows(named=True)}
    for r in cfs:
        s = want[r["cf_id"]]
        anchor = by_id[r["anchor_sample_id"]]  # the link resolves to a rendered step-2 row of the same route and frame
        assert anchor["origin"] == "original" and anchor["source"] == "step2"
        assert anchor["route_id"] == r["route_id"] == s["route_id"] and r["anchor_frame"] == s["frame"]
        f = edited[(s["route_id"], s["cf_frame"])]
        assert r["action_class"] == s["expert_class"] == f["action_class"]  # the expert's relabel of the edited world
        np.testing.assert_allclose(r["waypoints"].numpy(), np.stack([f["wp_x"], f["wp_y"]], 1), atol=1e-4)


def test_learner_pretrained_and_driven_in_closed_loop_on_its_sensors(fresh_clone):
    """pretrain wrote a checkpoint and finite validation metrics; evaluate_learner drove every route with it, its
    results carrying the checkpoint's hash, without an agent error."""
    import hashlib
    import math

    from pipelines.leaderboard.outcome import END_AGENT_ERROR, END_SIMULATION_ERROR

    dst, _, _ = fresh_clone
    data = dst / "data"
    metrics = json.loads((data / "learner" / "pretrained" / "metrics.json").read_text())
    assert metrics["steps"] > 0 and math.isfinite(metrics["wp_l2_1"]) and metrics["val_frames"] > 0
    sha = hashlib.sha256((data / "learner" / "pretrained" / "model.pt").read_bytes()).hexdigest()
    results = sorted((data / "eval_learner" / "pretrained").glob("*/learner/*/results.json"))
    assert results, "evaluate_learner@pretrained wrote no results"
    for path in results:
        doc = json.loads(path.read_text())
        assert doc["checkpoint"]["sha256"] == sha
        records = doc["_checkpoint"]["records"]
        assert records and all(r["meta"]["end"] not in (END_AGENT_ERROR, END_SIMULATION_ERROR) for r in records), \
            [(r["status"], r["meta"].get("failure_reason")) for r in records]


def test_every_arm_fine_tuned_at_the_same_budget_and_steps_and_reported(fresh_clone):
    """finetune@<arm>-0: every arm from the pre-trained checkpoint, the same frames count and optimiser steps,
    cfdriver and random replacing the same k originals; the report's headline metrics are finite numbers."""
    import hashlib
    import math

    dst, _, _ = fresh_clone
    data = dst / "data"
    init = hashlib.sha256((data / "learner" / "pretrained" / "model.pt").read_bytes()).hexdigest()
    arms = yaml.safe_load((dst / "params.yaml").read_text())["finetune"]["arms"]
    m = {a: json.loads((data / "learner" / f"{a}_s0" / "metrics.json").read_text()) for a in arms}
    assert len({x["steps"] for x in m.values()}) == 1 and m[arms[0]]["steps"] > 0
    assert len({x["train_frames"] for x in m.values()}) == 1 and len({x["val_frames"] for x in m.values()}) == 1
    assert all(x["init_sha256"] == init and x["seed"] == 0 for x in m.values())
    assert sum(m["finetuned"]["frames_by_origin"].values()) == m["finetuned"]["train_frames"]
    k = m["cfdriver"]["k"]
    assert k > 0 and m["cfdriver"]["frames_by_origin"]["cf"] == m["random"]["frames_by_origin"]["random"] == k
    assert m["cfdriver"]["frames_by_origin"]["original"] == m["random"]["frames_by_origin"]["original"] == \
        m["finetuned"]["train_frames"] - k
    for a in arms:
        assert sorted((data / "eval_learner" / f"{a}_s0").glob("*/learner/*/results.json")), a
    head = json.loads((data / "report" / "metrics.json").read_text())
    assert {"expert", "pretrained", *arms, "cfdriver_vs_finetuned"} <= set(head)

    def leaves(d):
        for v in d.values():
            yield from (leaves(v) if isinstance(v, dict) else [v])

    values = list(leaves(head))  # per policy / comparison and route set; null only where a figure has no finite value
    assert values and all(v is None or (isinstance(v, (int, float)) and math.isfinite(v)) for v in values), head
    assert all(math.isfinite(head[a]["all"]["DS"]) for a in arms)
    assert math.isfinite(head["cfdriver_vs_finetuned"]["all"]["DS_diff"])
    for f in ("results.md", "table1.md", "table2.md", "comparisons.md", "policies.csv", "comparisons.json", "data_sizes.json",
              "figures/ds_by_policy.png", "figures/infractions_per_km.png"):
        assert (data / "report" / f).exists(), f


def test_exp_show_reads_the_experiments_headline_metrics(fresh_clone):
    """`dvc exp show` lists the smoke experiment with the report's figures (read from the cache), not `!`."""
    dst, env, _ = fresh_clone
    shown = json.loads(subprocess.run([sys.executable, "-m", "dvc", "exp", "show", "--json"], cwd=dst, env=env,
                                      capture_output=True, text=True, check=True, timeout=300).stdout)

    def revs(node):  # every {rev, data} entry of exp show's nested baseline / experiments / revs lists
        if isinstance(node, dict):
            if "rev" in node and "data" in node:
                yield node
            for v in node.values():
                yield from revs(v)
        elif isinstance(node, list):
            for v in node:
                yield from revs(v)

    figures = {r["rev"]: ((r.get("data") or {}).get("metrics") or {}).get("data/report/metrics.json", {}).get("data")
               for r in revs(shown)}
    committed = [rev for rev, d in figures.items() if rev != "workspace" and d and "expert" in d]
    assert committed, f"no experiment of `dvc exp show` has data/report/metrics.json: {sorted(figures)}"
