"""One smoke run of the whole DAG: a fresh copy of the repository, `dvc repro` on the smoke profile, twice."""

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
    """The committed tree (as CI's clone) in a new directory, its params switched to the smoke profile."""
    dst = tmp_path_factory.mktemp("clone") / "repo"
    files = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout.decode().split("\0")
    for f in filter(None, files):
        if (REPO / f).is_file():
            (dst / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / f, dst / f)
    params = yaml.safe_load((dst / "params.yaml").read_text())
    params["profile"] = "smoke"
    (dst / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "MLFLOW_TRACKING_URI": f"sqlite:///{dst / 'mlflow.db'}"}
    for var in ("CFD_DATA", "CFD_PARAMS", "PREFECT_API_URL"):
        env.pop(var, None)
    git = ["git", "-c", "user.name=ci", "-c", "user.email=ci@localhost"]
    _run([*git, "init", "-q"], dst, env)
    _run([*git, "add", "-A"], dst, env)
    _run([*git, "commit", "-qm", "clone"], dst, env)
    _run([sys.executable, "-m", "flows.inputs"], dst, env)
    out = _run([sys.executable, "-m", "dvc", "repro"], dst, env)
    return dst, env, out


def test_repro_builds_every_stage_output(fresh_clone):
    dst, _, out = fresh_clone
    stages = yaml.safe_load((dst / "dvc.yaml").read_text())["stages"]
    for name in stages:
        assert f"Running stage '{name}'" in out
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
    params["profiles"]["smoke"]["collect"]["log_hz"] = 1.0
    (dst / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    try:
        status = json.loads(_run([sys.executable, "-m", "dvc", "status", "--json"], dst, env).strip().splitlines()[-1])
    finally:
        (dst / "params.yaml").write_text(original)
    assert "collect" in status and "towns" not in status
