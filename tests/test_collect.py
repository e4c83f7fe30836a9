"""Step-1 collection: identical logs for identical seeds (clean and with DART noise), schema checks, resume after a
killed run; the noise's labels, gates and fingerprints."""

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

import numpy as np
import polars as pl
import pytest

from pipelines.collect.schema import LOG_TABLES, SchemaError, read_log, read_table, world_states

from .conftest import REPO


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _collect_twice(mini_town, params_json: dict, out: Path) -> list[Path]:
    """The same short route collected twice with ``params_json``, each in its own fresh process."""
    from flows.collect_route import collect_route_worker
    from flows.common import run_isolated
    from pipelines.world.route import read_routes

    files, _, _ = mini_town
    route = next(r for r in read_routes(files.routes) if r.kind == "short")
    shards = []
    for i in range(2):
        shard = out / f"run{i}" / route.id
        run_isolated(collect_route_worker, str(files.dir), route.to_json(), params_json, str(shard), "fp", 11)
        shards.append(shard)
    return shards


def _noisy_params(smoke_params, **noise) -> dict:
    doc = smoke_params.model_dump(mode="json")
    doc["collect"]["noise"].update({"route_share": 1.0, **noise})
    return doc


@pytest.fixture(scope="module")
def two_runs(mini_town, smoke_params, tmp_path_factory):
    """The same route collected twice, clean, each in its own fresh process."""
    return _collect_twice(mini_town, {**smoke_params.model_dump(mode="json"),
                                      "collect": {**smoke_params.collect.model_dump(mode="json"),
                                                  "noise": {"route_share": 0.0}}}, tmp_path_factory.mktemp("runs"))


@pytest.fixture(scope="module")
def two_noisy_runs(mini_town, smoke_params, tmp_path_factory):
    """The same route collected twice with DART noise on (steering and pedals), each in its own fresh process."""
    return _collect_twice(mini_town, _noisy_params(smoke_params, steer_std=0.25, pedal_std=0.1, gap_s=2.0),
                          tmp_path_factory.mktemp("noisy"))


@pytest.mark.parametrize("runs", ["two_runs", "two_noisy_runs"])
def test_same_seed_same_bytes(runs, request):
    a, b = request.getfixturevalue(runs)
    for name in LOG_TABLES:
        assert _sha(a / f"{name}.parquet") == _sha(b / f"{name}.parquet"), f"{name} differs between runs"


def test_clean_drive_executes_its_labels(two_runs):
    frames = read_log(two_runs[0])["frames"]
    assert not frames["noisy"].any()
    for c in ("steer", "throttle", "brake"):
        assert (frames[f"exec_{c}"] == frames[c]).all()
    assert json.loads((two_runs[0] / "meta.json").read_text())["summary"]["noise"]["noisy"] is False


def test_noisy_drive_labels_with_the_expert_and_drifts(two_runs, two_noisy_runs):
    """Noisy frames execute the label plus noise; the others execute the label; the ego drifts farther off the line,
    within the gate's bound plus what the ego covers before the expert has steered back."""
    clean, noisy = read_log(two_runs[0])["frames"], read_log(two_noisy_runs[0])["frames"]
    flag = noisy["noisy"]
    assert 0 < flag.sum() < noisy.height
    on, off = noisy.filter(flag), noisy.filter(~flag)
    assert (on["exec_steer"] != on["steer"]).mean() > 0.9
    for c in ("steer", "throttle", "brake"):
        assert (off[f"exec_{c}"] == off[c]).all()
    assert noisy["ego_lateral"].abs().max() > clean["ego_lateral"].abs().max()
    assert noisy["ego_lateral"].abs().max() < 2.5
    meta = json.loads((two_noisy_runs[0] / "meta.json").read_text())["summary"]
    assert meta["noise"]["noisy"] and meta["noise"]["noisy_steps"] > 0 and meta["outcome"] == "goal"


def test_noisy_labels_are_the_experts_decision_in_the_logged_state(mini_town, two_noisy_runs):
    """The label of a noisy frame is what the expert decides in that frame's state (not the executed control)."""
    from pipelines.expert import Expert, ExpertMemory
    from pipelines.params import load_params
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes

    files, _, _ = mini_town
    tables = read_log(two_noisy_runs[0])
    rid = tables["frames"]["route_id"][0]
    plan = plan_route(read_net(files.net), next(r for r in read_routes(files.routes) if r.id == rid))
    expert = Expert(load_params(REPO / "params.yaml", profile="smoke").expert)
    checked = 0
    for row, state in world_states(tables):
        if not row["noisy"]:
            continue
        action, _ = expert.act(state, plan, ExpertMemory())
        assert action.control.steer == pytest.approx(row["steer"], abs=1e-9)
        checked += 1
    assert checked > 0


def test_log_schema_and_content(two_runs, smoke_params):
    tables = read_log(two_runs[0])
    frames = tables["frames"]
    assert frames.height > 25
    assert frames["frame"].to_list() == list(range(frames.height))
    # the smoke profile logs at 1 Hz of a 10 Hz simulation: 10 steps and 1 s between frames
    assert (smoke_params.collect.log_hz, smoke_params.world.step_length) == (1.0, 0.1)
    assert set(frames["step"].diff().drop_nulls().to_list()) == {10}
    assert frames["time"].diff().drop_nulls().round(6).unique().to_list() == [1.0]
    assert frames["ego_speed"].max() > 4.0
    assert set(frames["action_class"].unique().to_list()) >= {0, 2}, "a route through junctions has go and stop"
    assert tables["actors"].height > frames.height  # several actors per frame
    row, state = next(world_states(tables))
    assert state.ego.x == row["ego_x"] and len(state.actors) == tables["actors"].filter(pl.col("frame") == 0).height


def test_logs_without_the_executed_control_are_read_as_clean(two_runs, tmp_path):
    """A frames table written before exec_* and noisy were logged reads with executed = label and no noise;
    one with only some of those columns is an error naming the first missing one."""
    from pipelines.collect.schema import FRAMES_FILLED

    frames = pl.read_parquet(two_runs[0] / "frames.parquet")
    frames.drop(list(FRAMES_FILLED)).write_parquet(tmp_path / "frames.parquet")
    old = read_table(tmp_path / "frames.parquet", LOG_TABLES["frames"])
    assert old.equals(frames.select(list(LOG_TABLES["frames"])))
    frames.drop("exec_brake").write_parquet(tmp_path / "frames.parquet")
    with pytest.raises(SchemaError, match=r"column 'exec_brake' is missing"):
        read_table(tmp_path / "frames.parquet", LOG_TABLES["frames"])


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
    assert 0 <= report["noisy_routes"] <= n_routes and report["noisy_steps"] <= report["steps"]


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


def test_noise_gates_share_and_fingerprints(mini_town, smoke_params, monkeypatch):
    """route_share draws a stable share of routes; a clean route's fingerprint ignores the noise params, a noisy
    one's follows them; the gates keep the noise off in junctions and past the lateral bound."""
    import dataclasses

    from flows.collect import plan_collection
    from pipelines.collect.noise import WORLD_HAZARDS, NoiseInjector, route_is_noisy
    from pipelines.expert.decision import Hazard

    assert WORLD_HAZARDS < {h.name for h in Hazard}, "the gate names a hazard the expert does not have"
    from pipelines.collect.params import NoiseParams
    from pipelines.world.route import read_routes
    from pipelines.world.network import plan_route

    half = NoiseParams(route_share=0.5)
    draws = [route_is_noisy(half, s) for s in range(400)]
    assert 0.4 < sum(draws) / 400 < 0.6 and draws == [route_is_noisy(half, s) for s in range(400)]
    assert not any(route_is_noisy(NoiseParams(), s) for s in range(50))
    assert all(route_is_noisy(NoiseParams(route_share=1.0), s) for s in range(50))

    files, _, net = mini_town
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "short"))
    inj = NoiseInjector(NoiseParams(route_share=1.0, max_lateral_m=0.5), plan, 3, 0.1)
    junction = next(sp for sp in plan.spans if sp.junction)
    from pipelines.world.state import Actors, EgoState, WorldState

    def state(s, lateral=0.0, speed=6.0):
        x, y, h = plan.point_at(s)
        ego = EgoState(x=x, y=y, yaw=h, speed=speed, accel=0.0, yaw_rate=0.0, steer=0.0, length=4.6, width=1.9,
                       route_s=s, lateral=lateral)
        return WorldState(time=0.0, step=0, town="Mini01", ego=ego, actors=Actors.empty(), controls=(), tls_states={})

    action = dataclasses.make_dataclass("A", ["hazard", "hazard_distance"])(Hazard.NONE, float("inf"))
    mid = 0.5 * (junction.s0 + junction.s1)
    assert inj.gate(state(mid), action) == "junction"
    assert inj.gate(state(junction.s0 - 5.0), action) == "junction"  # within the margin before its entry
    assert inj.gate(state(mid, speed=1.0), action) == "slow"
    free = next((s for s in np.arange(10.0, plan.length - 10.0, 1.0) if inj.gate(state(s), action) == ""), None)
    assert free is not None, "no stretch of the route where noise may run"
    assert inj.gate(state(free, lateral=0.6), action) == "lateral"
    near = dataclasses.replace(action, hazard=Hazard.VEHICLE, hazard_distance=5.0)
    assert inj.gate(state(free), near) == "hazard"
    px, py, ph = plan.point_at(free + 6.0)  # a pole at the kerb 6 m ahead, 1.8 m left of the route centre
    pole = np.array([[px - 1.8 * np.sin(ph), py + 1.8 * np.cos(ph), 0.15, 4.0]])
    with_pole = NoiseInjector(NoiseParams(route_share=1.0), plan, 3, 0.1, poles=pole)
    assert with_pole.gate(state(free), action) == "pole"
    assert with_pole.gate(state(free + 30.0), action) in ("", "junction")  # behind the ego: no gate

    def fps(noise: dict) -> dict:
        doc = smoke_params.model_dump(mode="json")
        doc["collect"]["noise"].update(noise)
        return {j.name: j.fp for j in plan_collection(type(smoke_params).model_validate(doc), ["Mini01"])}

    import flows.collect

    monkeypatch.setattr(flows.collect, "TOWN_ROOT", files.dir.parent)
    off, off2 = fps({"route_share": 0.0}), fps({"route_share": 0.0, "steer_std": 0.3})
    assert off == off2, "a clean route's shard must not depend on the noise params"
    on, on2 = fps({"route_share": 1.0}), fps({"route_share": 1.0, "steer_std": 0.3})
    assert all(on[k] != off[k] and on2[k] != on[k] for k in off)
