"""flows.common's per-route fan-out: finished jobs are skipped (a killed run resumes), failures are named, and the
four per-route stages run on it."""

from __future__ import annotations

import math
from pathlib import Path

from flows.common import Job, fan_out, write_shard


class Future:
    def __init__(self, fn, args):
        self.fn, self.args = fn, args

    def result(self):
        return self.fn(*self.args)


class FakeTask:
    """What fan_out asks of a Prefect task: ``submit(*args)`` returning something with ``result()``."""

    def __init__(self, fn):
        self.fn, self.calls = fn, []

    def submit(self, *args):
        self.calls.append(args)
        return Future(self.fn, args)


def test_finished_jobs_are_skipped_and_failures_named(tmp_path):
    done = write_shard(tmp_path / "done", {}, {"fingerprint": "fp"})
    stale = write_shard(tmp_path / "stale", {}, {"fingerprint": "old"})
    jobs = [Job("a", (tmp_path / "a",), "fp"), Job("done", (done,), "fp"), Job("stale", (stale,), "fp"),
            Job("half", (tmp_path / "b", done), "fp"), Job("neg", (tmp_path / "n",), "fp")]
    task = FakeTask(lambda retries, x: math.sqrt(x))
    todo, failed = fan_out(task, jobs, lambda j: (-1.0 if j.name == "neg" else 4.0,), 2, "jobs", "job")
    assert [j.name for j in todo] == ["a", "stale", "half", "neg"]
    assert all(c[0] == 2 for c in task.calls)  # the retries come first
    assert failed == [{"name": "neg", "error": "ValueError: math domain error"}]


def test_a_job_can_say_how_it_is_complete(tmp_path):
    def sidecar(out: Path, fp: str) -> bool:
        return out.with_suffix(".json").exists()

    (tmp_path / "x.json").write_text("{}")
    assert Job("x", (tmp_path / "x.arrow",), "fp", complete=sidecar).done
    assert not Job("x", (tmp_path / "x.arrow",), "fp").done


def test_the_four_per_route_stages_run_on_the_fan_out():
    import flows.collect
    import flows.counterfactuals
    import flows.evaluate
    import flows.render

    tasks = {"collect-route": flows.collect.collect_route, "counterfactual-route": flows.counterfactuals.cf_route,
             "render-shard": flows.render.render_shard, "evaluate-route": flows.evaluate.evaluate_route}
    for name, t in tasks.items():
        assert t.name == name and t.fn.__qualname__.startswith("isolated_task."), name
