"""Step-1 collection: identical logs for identical seeds, schema checks, resume after a killed run."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import polars as pl
import pytest

from pipelines.collect.schema import LOG_TABLES, SchemaError, read_log, read_table, world_states

from .conftest import REPO


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def two_runs(mini_town, smoke_params, tmp_path_factory):
    """The same route collected twice, each in its own fresh process."""
    from flows.collect import collect_route_worker
    from flows.common import run_isolated
    from pipelines.world.route import read_routes

    files, _, _ = mini_town
    route = next(r for r in read_routes(files.routes) if r.kind == "short")
    out = tmp_path_factory.mktemp("runs")
    shards = []
    for i in range(2):
        shard = out / f"run{i}" / route.id
        run_isolated(collect_route_worker, str(files.dir), route.to_json(), smoke_params.model_dump(mode="json"),
                     str(shard), "fp", 11)
        shards.append(shard)
    return shards


def test_same_seed_same_bytes(two_runs):
    a, b = two_runs
    for name in LOG_TABLES:
        assert _sha(a / f"{name}.parquet") == _sha(b / f"{name}.parquet"), f"{name} differs between runs"


def test_log_schema_and_content(two_runs):
    tables = read_log(two_runs[0])
    frames = tables["frames"]
    assert frames.height > 50
    assert frames["frame"].to_list() == list(range(frames.height))
    # 2 Hz logging at 10 Hz simulation: 5 steps and 0.5 s between frames
    assert set(frames["step"].diff().drop_nulls().to_list()) == {5}
    assert frames["time"].diff().drop_nulls().round(6).unique().to_list() == [0.5]
    assert frames["ego_speed"].max() > 4.0
    assert set(frames["action_class"].unique().to_list()) >= {0, 2}, "a route through junctions has go and stop"
    assert tables["actors"].height > frames.height  # several actors per frame
    row, state = next(world_states(tables))
    assert state.ego.x == row["ego_x"] and len(state.actors) == tables["actors"].filter(pl.col("frame") == 0).height


def test_schema_errors_name_file_and_column(two_runs, tmp_path):
    frames = pl.read_parquet(two_runs[0] / "frames.parquet")
    frames.drop("ego_speed").write_parquet(tmp_path / "frames.parquet")
    with pytest.raises(SchemaError, match=r"frames.parquet: column 'ego_speed' is missing"):
        read_table(tmp_path / "frames.parquet", LOG_TABLES["frames"])
    frames.with_columns(pl.col("frame").cast(pl.Float64)).write_parquet(tmp_path / "frames.parquet")
    with pytest.raises(SchemaError, match=r"column 'frame' has type Float64, expected Int32"):
        read_table(tmp_path / "frames.parquet", LOG_TABLES["frames"])
    (tmp_path / "frames.parquet").write_bytes(b"PAR1 truncated")
    with pytest.raises(SchemaError, match="not a readable Parquet file"):
        read_table(tmp_path / "frames.parquet", LOG_TABLES["frames"])


def test_killed_collection_resumes_keeping_finished_shards(mini_town, tmp_path):
    """Kill `python -m flows.collect` after its first shard, start it again: that shard is kept as is."""
    files, _, _ = mini_town
    data = tmp_path / "data"
    shutil.copytree(files.dir, data / "towns" / "Mini01")
    params = tmp_path / "params.yaml"
    text = (REPO / "params.yaml").read_text().replace("profile: default", "profile: smoke", 1)
    params.write_text(text.replace("max_workers: 2", "max_workers: 1", 1))
    env = {**os.environ, "CFD_DATA": str(data), "CFD_PARAMS": str(params)}
    cmd = [sys.executable, "-m", "flows.collect", "--towns", "Mini01"]
    root = data / "logs" / "step1" / "Mini01"
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and not list(root.glob("*/meta.json")):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = {p.parent.name: (p.stat().st_mtime_ns, _sha(p.parent / "frames.parquet")) for p in root.glob("*/meta.json")}
    assert done, "the first run finished no shard before the deadline"
    n_routes = 3
    assert len(done) < n_routes, "the kill came too late to test resuming"
    rerun = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    after = {p.parent.name: (p.stat().st_mtime_ns, _sha(p.parent / "frames.parquet")) for p in root.glob("*/meta.json")}
    assert len(after) == n_routes
    for name, before in done.items():
        assert after[name] == before, f"finished shard {name} was rewritten"
    assert not list(root.parent.rglob("*.tmp-*")), "leftovers of the killed write were not cleaned"
    report = json.loads((data / "logs" / "step1" / "collection.json").read_text())
    assert report["routes"] == n_routes and report["outcomes"].get("goal", 0) >= 1


def test_collection_fans_out_on_a_dask_cluster(mini_town, tmp_path):
    """collect.task_runner.kind: dask with a scheduler address runs the route tasks on that cluster."""
    from distributed import Client, LocalCluster

    files, _, _ = mini_town
    data = tmp_path / "data"
    shutil.copytree(files.dir, data / "towns" / "Mini01")
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        text = (REPO / "params.yaml").read_text().replace("profile: default", "profile: smoke", 1)
        text = text.replace("    kind: process ", "    kind: dask ", 1)
        text = text.replace("    dask_address: null ", f"    dask_address: {cluster.scheduler_address} ", 1)
        text = text.replace("      max_routes_per_town: 3", "      max_routes_per_town: 1", 1)
        assert cluster.scheduler_address in text
        params = tmp_path / "params.yaml"
        params.write_text(text)
        env = {**os.environ, "CFD_DATA": str(data), "CFD_PARAMS": str(params)}
        run = subprocess.run([sys.executable, "-m", "flows.collect", "--towns", "Mini01"], cwd=REPO, env=env,
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr[-2000:]
        prefixes = client.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.task_prefixes))
    assert prefixes, "no task reached the Dask scheduler"
    report = json.loads((data / "logs" / "step1" / "collection.json").read_text())
    assert report["routes"] == 1 and report["outcomes"] == {"goal": 1}
