"""Isolated workers: a reused worker interpreter (``flows.common.ReusedWorker``) drives routes to the same results as a
fresh interpreter per route; a worker that dies or raises is never used again, and a task retries in a fresh one."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# workers import this module to run its functions: it imports nothing heavy at its top
from flows.common import ReusedWorker, WorkerDied, WorkerFailed, isolated_task, run_isolated

def worker_pid() -> tuple[int, bool]:
    """(the worker's pid, whether it is a reused worker)."""
    return os.getpid(), sys.argv[1:2] == ["--serve"]


def die() -> None:
    os._exit(3)  # as SUMO taking the process down does


def fail() -> None:
    raise ValueError("bad route")


def fail_when_reused() -> str:
    if worker_pid()[1]:
        raise RuntimeError("a SUMO error in the reused worker")
    return "fresh"


def test_a_reused_worker_keeps_its_process_across_calls():
    w = ReusedWorker()
    try:
        (pid1, reused1), (pid2, reused2) = w.call(worker_pid), w.call(worker_pid)
        assert pid1 == pid2 == w.proc.pid != os.getpid() and reused1 and reused2
    finally:
        w.close()
    assert w.proc.returncode == 0  # it ends when its input closes


def test_a_worker_that_dies_raises_worker_died_and_is_not_used_again():
    w = ReusedWorker()
    w.call(worker_pid)
    with pytest.raises(WorkerDied, match="exit code 3"):
        w.call(die)
    assert not w.alive


def test_a_call_that_raises_comes_back_with_its_text_and_ends_the_worker():
    w = ReusedWorker()
    with pytest.raises(WorkerFailed, match="ValueError: bad route"):
        w.call(fail)
    assert not w.alive and w.proc.returncode == 1


def test_a_task_retries_in_a_fresh_interpreter_after_its_reused_worker_failed():
    task = isolated_task("t", fail_when_reused, reuse_process=True)
    assert task.fn(1) == "fresh"
    with pytest.raises(Exception, match="reused worker"):
        task.fn(0)


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory, smoke_params) -> Path:
    """An untrained tiny learner for the smoke sensors: it drives badly, but deterministically."""
    import torch

    from pipelines.learner.checkpoint import save_checkpoint
    from pipelines.learner.model import LearnerModel
    from pipelines.learner.params import ModelSize
    from pipelines.learner.spec import input_spec

    torch.manual_seed(0)
    size = ModelSize(width=16, heads=2, ffn=32, encoder_layers=1, decoder_layers=1, stem_channels=(8, 16),
                     map_channels=8, gru_hidden=16)
    model = LearnerModel(size, input_spec(smoke_params.sensors, smoke_params.learner.inputs)).eval()
    return save_checkpoint(tmp_path_factory.mktemp("ckpt") / "model.pt", model, "tiny",
                           smoke_params.sensors.model_dump(mode="json"), {})


def test_routes_driven_one_after_another_in_a_reused_worker_equal_those_of_fresh_interpreters(
        mini_town, smoke_params, tiny_checkpoint, tmp_path):
    """The learner (torch, its GL camera) and the expert, each first in its own fresh interpreter, then one after
    another in one reused worker with the learner driven again last: every trace table and outcome is equal."""
    from flows.evaluate_route import comparable_result
    from flows.evaluate_route import evaluate_route_worker
    from pipelines.leaderboard.params import EvaluateParams
    from pipelines.world.route import read_routes

    files, _, _ = mini_town
    by_kind = {r.kind: r for r in reversed(read_routes(files.routes))}
    ep = EvaluateParams(checkpoint=str(tiny_checkpoint), learner_perceive_every=2).model_dump(mode="json")
    params_json = smoke_params.model_dump(mode="json")
    # the untrained learner drives the tiny route to its timeout (~700 steps); the expert completes it
    calls = [("learner", by_kind["tiny"]), ("expert", by_kind["tiny"])]

    def args(agent, route, run):
        shard = tmp_path / run / agent / route.id
        return (str(files.dir), route.to_json(), agent, params_json, ep, str(shard), "fp", 11, None), shard

    fresh = {}
    for agent, r in calls:
        a, shard = args(agent, r, "fresh")
        run_isolated(evaluate_route_worker, *a)
        fresh[agent, r.id] = comparable_result(shard)
    w = ReusedWorker()
    try:
        for k, (agent, r) in enumerate([*calls, calls[0]]):
            a, shard = args(agent, r, f"reused{k}")
            w.call(evaluate_route_worker, *a)
            outcome, tables = comparable_result(shard)
            want_outcome, want_tables = fresh[agent, r.id]
            assert outcome == want_outcome, (k, agent, r.id)
            assert tables.keys() == want_tables.keys() and len(tables["trace.parquet"]) > 20
            for name, t in tables.items():
                assert t.equals(want_tables[name]), (k, agent, r.id, name)
        assert w.calls == 3 and w.alive
    finally:
        w.close()
