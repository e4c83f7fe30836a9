"""What every flow shares: environment, params, task runners, isolated SUMO workers, atomic shards, MLflow."""

from __future__ import annotations

import atexit
import contextlib
import functools
import hashlib
import json
import os
import shutil
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipelines.files import atomic_path, fingerprint  # noqa: F401  (flows import fingerprint from here)

REPO = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("CFD_DATA", REPO / "data"))  # tests point it at a temporary directory

# offline machines: Prefect's telemetry fails noisily otherwise (docs/design.md, section 'Prefect notes')
os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
os.environ.setdefault("PREFECT_LOGGING_LEVEL", "WARNING")
# the temporary server can take long to start on a loaded machine (default 20 s timed out here)
os.environ.setdefault("PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS", "120")
os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO / ".numba_cache"))


class WorkerDied(RuntimeError):
    """The isolated process running a route (and its SUMO) died."""


def params_path() -> Path:
    return Path(os.environ.get("CFD_PARAMS", REPO / "params.yaml"))


def load(profile: str | None = None):
    from pipelines.params import load_params

    return load_params(params_path(), profile=profile)


def task_runner(spec):
    """The Prefect task runner named in params (``collect.task_runner`` and friends).

    ``process``: each task starts its own worker process (libsumo allows one world
    per process), so the tasks themselves run on threads; ``dask``: tasks run on
    the Dask cluster at ``dask_address`` (or a local one when it is unset).
    """
    if spec.kind == "dask":
        from prefect_dask import DaskTaskRunner

        if spec.dask_address:
            return DaskTaskRunner(address=spec.dask_address)
        return DaskTaskRunner(cluster_kwargs={"n_workers": spec.max_workers, "threads_per_worker": 1})
    from prefect.task_runners import ThreadPoolTaskRunner

    return ThreadPoolTaskRunner(max_workers=spec.max_workers)


class WorkerFailed(RuntimeError):
    """The isolated worker raised: the message carries its exception type, text and traceback."""


def run_isolated(fn, *args, **kwargs):
    """Run the module-level ``fn(*args, **kwargs)`` in a fresh interpreter and return its result.

    A crash there (SUMO taking the process down) raises :class:`WorkerDied`; an exception
    raised there comes back as :class:`WorkerFailed` with its text. A plain subprocess, so it
    works from Dask's daemonic worker processes too.
    """
    import pickle
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="cfd-worker-") as tmp:
        call, result = Path(tmp) / "call.pkl", Path(tmp) / "result.pkl"
        with open(call, "wb") as f:
            pickle.dump((_module_name(fn), fn.__qualname__, args, kwargs), f)
        proc = subprocess.run([sys.executable, "-m", "flows.isolated", str(call), str(result)], cwd=REPO)
        if not result.exists():
            raise WorkerDied(f"worker process for {fn.__qualname__} died (exit code {proc.returncode})")
        with open(result, "rb") as f:
            ok, value = pickle.load(f)
    if not ok:
        raise WorkerFailed(value)
    return value


class ReusedWorker:
    """A worker interpreter that runs calls one after another (``python -m flows.isolated --serve``), so that a
    stage of many short routes imports torch, SUMO and the pipelines once per worker, not once per route. Each call
    still drives its own world: the route's results are the same as in a fresh interpreter (tests/test_isolated.py).
    A worker that died, or whose call raised, is not used again."""

    def __init__(self):
        import subprocess
        import sys

        child_reads, self._calls = os.pipe()
        self._results, child_writes = os.pipe()
        self.proc = subprocess.Popen([sys.executable, "-m", "flows.isolated", "--serve", str(child_reads), str(child_writes)],
                                     cwd=REPO, pass_fds=(child_reads, child_writes))
        os.close(child_reads)
        os.close(child_writes)
        self._out, self._in = os.fdopen(self._calls, "wb"), os.fdopen(self._results, "rb")
        self.calls = 0

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def call(self, fn, *args, **kwargs):
        from flows.isolated import read_frame, write_frame

        self.calls += 1
        try:
            write_frame(self._out, (_module_name(fn), fn.__qualname__, args, kwargs))
        except BrokenPipeError:
            outcome = None
        else:
            outcome = read_frame(self._in)
        if outcome is None:
            self.close()
            raise WorkerDied(f"reused worker process for {fn.__qualname__} died (exit code {self.proc.returncode})")
        ok, value = outcome
        if not ok:
            self.close()
            raise WorkerFailed(value)
        return value

    def close(self) -> None:
        """End the worker (its input closes; it exits after the call it runs)."""
        for f in (self._out, self._in):
            with contextlib.suppress(OSError):
                f.close()
        with contextlib.suppress(Exception):
            self.proc.wait(timeout=60)


_REUSED = threading.local()  # each task-runner thread its own worker: its calls run one at a time
_ALL_REUSED: list[ReusedWorker] = []
CALLS_PER_WORKER = 16  # then a fresh one: a learner's Town05 route leaves ~35 MB behind in it (bench/results/route_workers.json)


def run_reused(fn, *args, **kwargs):
    """:func:`run_isolated`, in this thread's :class:`ReusedWorker` (a new one when there is none alive, or it has
    run ``CALLS_PER_WORKER`` calls)."""
    worker = getattr(_REUSED, "worker", None)
    if worker is not None and worker.calls >= CALLS_PER_WORKER:
        worker.close()
    if worker is None or not worker.alive:
        worker = _REUSED.worker = ReusedWorker()
        _ALL_REUSED.append(worker)
        _ALL_REUSED[:] = [w for w in _ALL_REUSED if w.alive]
    return worker.call(fn, *args, **kwargs)


@atexit.register
def _close_reused() -> None:
    for w in _ALL_REUSED:
        w.close()


def _module_name(fn) -> str:
    """The module a worker imports ``fn`` from (``python -m flows.collect``: by its real name, not ``__main__``)."""
    import sys

    module = fn.__module__
    return sys.modules["__main__"].__spec__.name if module == "__main__" else module


class RetriesExhausted(RuntimeError):
    """Every attempt of a job failed: ``errors`` holds each attempt's ``"Type: message"``."""

    def __init__(self, errors: list[str]):
        super().__init__(f"failed {len(errors)} time(s): " + " | ".join(errors))
        self.errors = errors


def retrying(fn, retries: int, *args, **kwargs):
    """``fn(*args, **kwargs)``, tried again up to ``retries`` times when it raises (a route whose SUMO
    process died); :class:`RetriesExhausted` names every attempt's error when none succeeded."""
    errors = []
    for _attempt in range(retries + 1):
        try:
            return fn(*args, **kwargs)
        except Exception as e:  # noqa: BLE001 - WorkerDied, WorkerFailed, libsumo's TraCIException...
            errors.append(f"{type(e).__name__}: {e}")
    raise RetriesExhausted(errors)


def route_seed(base: int, route_id: str) -> int:
    """The traffic seed of a route: the same for every agent and stage that drives it with the same ``base``."""
    return (base * 1_000_003 + int(fingerprint(route_id), 16)) % (2**31 - 1)




def stage_code(stage: str) -> tuple[str, ...]:
    """The code a DVC stage depends on: its ``deps`` in dvc.yaml that are Python files or
    directories under ``flows/`` or ``pipelines/`` (one list, so shard fingerprints and DVC agree)."""
    import yaml

    deps = yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"][stage]["deps"]
    return tuple(d for d in deps if d.split("/")[0] in ("flows", "pipelines"))


@functools.lru_cache(maxsize=None)  # sources do not change during a run; evaluate asks once per route
def code_fingerprint(*paths: str) -> str:
    """Hash of the Python sources under ``paths`` (relative to the repo): part of every shard's
    fingerprint, so a stage DVC reruns for a code change redoes its shards instead of keeping
    them, while a killed run with unchanged code still resumes."""
    h = hashlib.sha256()
    for rel in paths:
        root = REPO / rel
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for f in files:
            h.update(str(f.relative_to(REPO)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


# -- atomic shards ------------------------------------------------------------
SHARD_META = "meta.json"


def shard_complete(shard: Path, fp: str) -> bool:
    meta = Path(shard) / SHARD_META
    if not meta.exists():
        return False
    try:
        return json.loads(meta.read_text()).get("fingerprint") == fp
    except ValueError:
        return False


def write_shard(shard: Path, tables: dict, meta: dict) -> Path:
    """Write tables (name -> polars DataFrame) and meta into ``shard`` all at once: tmp dir, then rename."""
    shard = Path(shard)
    tmp = shard.with_name(f".{shard.name}.tmp-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    for name, df in tables.items():
        df.write_parquet(tmp / f"{name}.parquet", compression="zstd", statistics=False)
    (tmp / SHARD_META).write_text(json.dumps(meta, indent=1, sort_keys=True))
    if shard.exists():
        shutil.rmtree(shard)
    os.replace(tmp, shard)
    return shard


def prune_shards(root: Path, keep: set[str]) -> list[str]:
    """Remove shards not in ``keep`` and leftovers of killed writes; returns what was removed."""
    removed = []
    if not Path(root).exists():
        return removed
    for p in Path(root).rglob("*"):
        if p.is_dir() and ".tmp-" in p.name:
            shutil.rmtree(p, ignore_errors=True)
            removed.append(str(p))
    for meta in list(Path(root).rglob(SHARD_META)):
        shard = meta.parent
        if str(shard.relative_to(root)) not in keep:
            shutil.rmtree(shard, ignore_errors=True)
            removed.append(str(shard))
    return removed


def write_json(path: Path, doc) -> None:
    """Write a JSON document atomically (sorted keys; numpy scalars as floats)."""
    write_text(path, json.dumps(doc, indent=1, sort_keys=True, default=float))


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically (temporary name, then rename: :func:`pipelines.files.atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_csv(path: Path, table) -> None:
    """Write a polars DataFrame (or a list of row dicts) as CSV atomically."""
    import polars as pl

    with atomic_path(path) as tmp:
        (table if isinstance(table, pl.DataFrame) else pl.DataFrame(table)).write_csv(tmp)


def write_parquet(path: Path, table) -> None:
    """Write a polars DataFrame as Parquet atomically."""
    with atomic_path(path) as tmp:
        table.write_parquet(tmp)


def save_figure(fig, path: Path, **savefig_kwargs) -> None:
    """Save a matplotlib figure atomically and close it."""
    import matplotlib.pyplot as plt

    with atomic_path(path, keep_suffix=True) as tmp:
        fig.savefig(tmp, **savefig_kwargs)
    plt.close(fig)


# -- MLflow -------------------------------------------------------------------
def mlflow_uri() -> str:
    """Local store in the repo unless MLFLOW_TRACKING_URI says otherwise (absolute: survives dvc exp --temp)."""
    return os.environ.get("MLFLOW_TRACKING_URI", f"sqlite:///{REPO / 'mlflow.db'}")


# MLflow 3 opens an experiment without this tag on its GenAI (traces) view; ours are model-training experiments,
# shown on the runs table (the UI's ExperimentKind.CUSTOM_MODEL_DEVELOPMENT)
EXPERIMENT_KIND_TAG, EXPERIMENT_KIND = "mlflow.experimentKind", "custom_model_development"


@contextlib.contextmanager
def mlflow_run(experiment: str, run_name: str, tags: dict | None = None):
    import mlflow

    mlflow.set_tracking_uri(mlflow_uri())
    exp = mlflow.set_experiment(experiment)
    if exp.tags.get(EXPERIMENT_KIND_TAG) != EXPERIMENT_KIND:
        mlflow.set_experiment_tag(EXPERIMENT_KIND_TAG, EXPERIMENT_KIND)
    with mlflow.start_run(run_name=run_name, tags=tags or {}) as run:
        yield run


def run_cli(main, argv=None) -> None:
    """Run a flow's ``main``; bad input (params, towns, routes, tables) ends with one clear line, exit 2."""
    import sys

    from pipelines.collect.schema import SchemaError
    from pipelines.params import ParamsError
    from pipelines.world.network import NetworkError
    from pipelines.world.route import RouteError
    from pipelines.world.town import TownError

    if getattr(main, "__module__", "") == "__main__" and sys.modules["__main__"].__spec__ is not None:
        # `python -m flows.x`: run the imported module's main, so flows, tasks and workers carry
        # their real module name (Dask workers and isolated workers import them by it)
        import importlib

        main = getattr(importlib.import_module(sys.modules["__main__"].__spec__.name), main.__name__)
    try:
        main(argv)
    except (ParamsError, NetworkError, RouteError, SchemaError, TownError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)


def wait_for(futures: dict, total: int, desc: str, unit: str) -> list[dict]:
    """Wait for ``{name: Prefect future}``, with a progress bar over all ``total`` jobs (finished ones count
    as done); a failing job is recorded as ``{"name", "error"}`` and the others go on."""
    from tqdm import tqdm

    failed = []
    with tqdm(total=total, initial=total - len(futures), desc=desc, unit=unit) as bar:
        for name, fut in futures.items():
            try:
                fut.result()
            except Exception as e:  # noqa: BLE001 - recorded; the other jobs go on
                failed.append({"name": name, "error": f"{type(e).__name__}: {e}"})
            bar.update(1)
    return failed


# -- the per-route fan-out -----------------------------------------------------
@dataclass(frozen=True)
class Job:
    """One job of a per-route stage: done when each of its ``shards`` carries ``fp`` (checked by ``complete``)."""

    name: str  # in the progress bar and the failed list: the route id, "<agent>/<route id>", the source shard
    shards: tuple[Path, ...]  # what the job writes
    fp: str
    town: str = ""
    route: Any = None  # the Route it drives (collect, counterfactuals, evaluate)
    agent: str = ""  # evaluate
    source: str = ""  # render: the source it renders (step1, step2, cf, random) ...
    src: Path | None = None  # ... and the source shard it reads
    complete: Callable[[Path, str], bool] = shard_complete  # render: the Arrow shard's sidecar

    @property
    def shard(self) -> Path:
        """The shard it writes (the first: the counterfactual stage writes its factual log, then its CFs)."""
        return self.shards[0]

    @property
    def done(self) -> bool:
        return all(self.complete(s, self.fp) for s in self.shards)


def isolated_task(name: str, worker, on_exhausted=None, reuse_process: bool = False):
    """The Prefect task ``name``: ``worker(*args)`` in its own process (:func:`run_isolated`, a crashed SUMO takes only
    that process down), tried ``retries`` more times; when every attempt failed, ``on_exhausted(errors, *args)`` is
    its result if given (evaluate records the route as crashed), else the task fails with :class:`RetriesExhausted`.
    With ``reuse_process`` the first attempt runs in the thread's :class:`ReusedWorker` and retries in fresh ones."""
    from prefect import task

    def run(retries: int, *args) -> dict:
        first = [run_reused if reuse_process else run_isolated]

        def attempt(*a):  # any retry in a fresh interpreter
            return (first.pop() if first else run_isolated)(*a)

        try:
            return retrying(attempt, retries, worker, *args)
        except RetriesExhausted as e:
            if on_exhausted is None:
                raise
            return on_exhausted(e.errors, *args)

    return task(name=name)(run)


def fan_out(task, jobs: list[Job], args: Callable[[Job], tuple], retries: int, desc: str,
            unit: str) -> tuple[list[Job], list[dict]]:
    """Submit ``task(retries, *args(job))`` for every job not done yet (a killed run resumes) and wait for them, one
    progress bar over all ``jobs``; returns (the jobs run, the failed ones as ``{"name", "error"}``)."""
    todo = [j for j in jobs if not j.done]
    futures = [task.submit(retries, *args(j)) for j in todo]
    return todo, wait_for({j.name: fut for j, fut in zip(todo, futures)}, len(jobs), desc, unit)


def raise_if_failed(failed: list[dict], what: str) -> None:
    """After the stage's report is written: fail the stage naming every failed job."""
    if failed:
        raise RuntimeError(f"{len(failed)} {what}(s) failed: " + "; ".join(f"{f['name']}: {f['error']}" for f in failed))
