"""Benchmark of the learner's closed loop alone: x real time per route process, and each part's share.

    python bench/closed_loop.py [--data data] [--checkpoint PATH] [--town Town05] [--kind short] [--routes 2]
                                [--baseline OTHER_CHECKOUT] [--repeats 2] [--set FIELD=VALUE ...]
                                [--baseline-set FIELD=VALUE ...]

The measurement is ``bench/train.py``'s ``measure_closed_loop`` (the learner driving with its sensors rendered every
control step), without the training figures. Each measurement runs in its own process, as the evaluate flow runs a
route. With ``--baseline`` the same measurement runs on the code of another checkout of the project (e.g. the main
branch), alternating with this one ``--repeats`` times, so a comparison holds while the shared machine's speed
drifts: each figure is the median over repeats and routes, and ``ratio`` the median of the paired ratios
(this / baseline, same route and repeat). ``--set`` sets an ``evaluate`` field of this checkout's runs (e.g.
``learner_perceive_every=3``, ``learner_control_hz=5``); ``--baseline-set`` alone compares two settings on this
checkout (the baseline is then this checkout with them). Wall-clock figures (``x_real_time``: simulated seconds per second of
the loop) swing with the other jobs on the cores; ``x_real_time_cpu_with_start`` (per CPU second of the process,
the world's start included) swings less.

Prints and writes bench/results/closed_loop.json (or ``--out``).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench.host import save, shown_path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
TARGET_X_REAL_TIME = 20.0  # issue 20: at least x20 real time per route process
FIGURES = ("x_real_time", "x_real_time_with_start", "x_real_time_cpu_with_start")


RATES = ("learner_control_hz", "learner_perception_hz")  # perception: the control rate / learner_perceive_every


def child(repo: Path, data: str, checkpoint: str, town: str, kind: str, routes: int, overrides: dict) -> dict:
    """One measurement with the pipelines and flows of ``repo`` and this checkout's measure_closed_loop."""
    os.environ["CFD_DATA"] = data
    sys.path.insert(0, str(repo))
    spec = importlib.util.spec_from_file_location("closed_loop_measure", REPO / "bench" / "train.py")
    measure = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(measure)
    from flows.common import load

    params = load()
    if overrides:
        params = params.model_copy(update={"evaluate": params.evaluate.model_validate(
            {**params.evaluate.model_dump(), **overrides})})
    doc = measure.measure_closed_loop(params, Path(checkpoint), town, kind, routes)
    # the rates that ran (a baseline checkout from before a field runs its learner at control_hz)
    control = getattr(params.evaluate, "learner_control_hz", None) or params.evaluate.control_hz
    return {**doc, "learner_control_hz": control,
            "learner_perception_hz": control / getattr(params.evaluate, "learner_perceive_every", 1)}


def parse_sets(pairs: list[str]) -> dict:
    """``FIELD=VALUE`` strings -> evaluate overrides (values read as YAML: numbers, null, lists)."""
    import yaml

    out = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep:
            raise SystemExit(f"--set {pair!r}: expected FIELD=VALUE (an evaluate field, e.g. learner_perceive_every=3)")
        out[name.strip()] = yaml.safe_load(value)
    return out


def run_child(repo: Path, args, overrides: dict) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", str(repo), "--data", args.data,
           "--checkpoint", args.checkpoint, "--town", args.town, "--kind", args.kind, "--routes", str(args.routes)]
    cmd += [f"--set={k}={json.dumps(v)}" for k, v in overrides.items()]  # JSON is YAML: null, numbers, lists
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    doc = json.loads(out.strip().splitlines()[-1])
    return {**doc, "checkpoint": shown_path(doc["checkpoint"])}


def summary(runs: list[dict]) -> dict:
    """Medians over every route of every repeat: the figures and each part's share of the route's wall time."""
    routes = [r for run in runs for r in run["routes"]]
    doc = {k: statistics.median(r[k] for r in routes) for k in FIGURES}
    doc["share"] = {k: statistics.median(r["share"][k] for r in routes) for k in routes[0]["share"]}
    return doc


def commit_of(repo: Path) -> str:
    """The checked-out commit of ``repo`` (``unknown`` outside a git checkout)."""
    out = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return out.stdout.strip() if out.returncode == 0 else "unknown"


def rates_of(runs: list[dict]) -> dict:
    """The learner's control and perception rates of a set of runs (a run from before a rate existed: control's)."""
    first = runs[0]
    return {k: first.get(k, first["learner_control_hz"]) for k in RATES}


def rates_text(s: dict) -> str:
    return f"control {s['learner_control_hz']:g} Hz, perception {s['learner_perception_hz']:g} Hz"


def describe(name: str, s: dict) -> str:
    return (f"{name}: x{s['x_real_time']:.1f} real time (x{s['x_real_time_with_start']:.1f} with the start, "
            f"x{s['x_real_time_cpu_with_start']:.1f} per CPU second); shares "
            + ", ".join(f"{k} {v:.0%}" for k, v in s["share"].items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")))
    ap.add_argument("--checkpoint", default=None, help="default: <data>/learner/pretrained/model.pt")
    ap.add_argument("--town", default="Town05")
    ap.add_argument("--kind", default="short")
    ap.add_argument("--routes", type=int, default=2)
    ap.add_argument("--baseline", type=Path, default=None, help="another checkout of the project to compare with")
    ap.add_argument("--repeats", type=int, default=2, help="measurements of each checkout, alternating")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="an evaluate field of this checkout's runs (repeatable; default: the params')")
    ap.add_argument("--baseline-set", action="append", default=[], metavar="FIELD=VALUE",
                    help="an evaluate field of the baseline's runs; without --baseline, the baseline is this checkout so")
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results" / "closed_loop.json",
                    help="the JSON written (default bench/results/closed_loop.json)")
    ap.add_argument("--child", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    os.environ["CFD_DATA"] = args.data  # committed paths name the data root as data/ (bench.host.shown_path)
    args.checkpoint = args.checkpoint or str(Path(args.data) / "learner" / "pretrained" / "model.pt")
    if args.child is not None:
        print(json.dumps(child(args.child, args.data, args.checkpoint, args.town, args.kind, args.routes,
                               parse_sets(args.set)), default=float))
        return
    if not Path(args.checkpoint).exists():
        raise SystemExit(f"no checkpoint at {args.checkpoint}: train one (dvc repro pretrain) or pass --checkpoint")
    baseline = args.baseline.resolve() if args.baseline else (REPO if args.baseline_set else None)
    trees = {"this": REPO} | ({"baseline": baseline} if baseline else {})
    rates = {"this": parse_sets(args.set), "baseline": parse_sets(args.baseline_set)}
    runs: dict[str, list[dict]] = {name: [] for name in trees}
    for k in range(args.repeats):
        for name, repo in (reversed(trees.items()) if k % 2 else trees.items()):  # alternate which goes first
            runs[name].append(run_child(repo, args, rates[name]))
            print(f"repeat {k + 1}/{args.repeats} {name}: " + ", ".join(
                f"{r['route']} x{r['x_real_time']:.1f}" for r in runs[name][-1]["routes"]), flush=True)
    result = {"town": args.town, "kind": args.kind, "routes_per_run": args.routes, "repeats": args.repeats,
              "checkpoint": shown_path(args.checkpoint), "target_x_real_time": TARGET_X_REAL_TIME,
              "this": {**rates_of(runs["this"]), "evaluate_set": rates["this"], **summary(runs["this"]),
                       "runs": runs["this"]}}
    print(describe(f"this checkout ({rates_text(result['this'])})", result["this"]))
    if baseline:
        result["baseline"] = {"commit": commit_of(trees["baseline"]), **rates_of(runs["baseline"]),
                              "evaluate_set": rates["baseline"], **summary(runs["baseline"]), "runs": runs["baseline"]}
        pairs = [(a, b) for ra, rb in zip(runs["this"], runs["baseline"]) for a, b in zip(ra["routes"], rb["routes"])]
        result["ratio"] = {k: statistics.median(a[k] / b[k] for a, b in pairs) for k in FIGURES}
        print(describe(f"baseline ({rates_text(result['baseline'])})", result["baseline"]))
        print("this / baseline (median of paired ratios): " + ", ".join(f"{k} {v:.2f}" for k, v in result["ratio"].items()))
    result["meets_target"] = result["this"]["x_real_time"] >= TARGET_X_REAL_TIME
    save(args.out, result)


if __name__ == "__main__":
    main()
