"""What the committed runs say about sizing the experiment: variance components, routes needed, and their cost.

For each committed run under ``docs/results/<run>/`` with a ``comparisons.json`` and its stage timings
(``stage_seconds.json`` of ``scripts/commit_run.py``, or the older runs' ``stage_starts.txt``):
the between- and within-route variance of every comparison's paired DS differences (recovered exactly from the
pair-level and route-level sds the report kept: :func:`pipelines.report.stats.components_from_sds`), the
route-level power for the target at the run's own routes, the routes 80 % power needs at 1, 2, 3, 5, 10 and
infinitely many seeds per route, and the measured minutes per fine-tune and per evaluation of one policy on the
run's route set (from the stage start times), so that a sizing of ``towns.test_routes`` and ``finetune.seeds``
rests on committed numbers. Writes ``docs/results/power_from_runs.json`` and ``.md``.

    python scripts/power_from_runs.py [--runs experiment experiment_cdf3f96] [--arms 4]
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

STAGE = re.compile(r"^(\d\d):(\d\d):(\d\d) '([^']+)':")
END = re.compile(r"^end (\d\d):(\d\d):(\d\d)")
SEEDS = (1, 2, 3, 5, 10)


def stage_minutes(text: str) -> dict[str, float]:
    """Minutes of every stage of a ``stage_starts.txt``: from its start to the next stage's (or the end line)."""
    starts = []
    for line in text.splitlines():
        m = STAGE.match(line) or END.match(line)
        if m:
            t = int(m[1]) * 3600 + int(m[2]) * 60 + int(m[3])
            starts.append((m[4] if m.re is STAGE else None, t))
        elif line.startswith("#"):
            starts.append((None, None))  # a break between runs: the stage before it has no measured end
    out = {}
    for (name, t), (_, t_next) in zip(starts, starts[1:]):
        if name and t is not None and t_next is not None and t_next > t:
            out[name] = (t_next - t) / 60.0
    return out


def run_summary(run_dir: Path, target: float, arms: int) -> dict:
    """One run's variance components and power per comparison and route set, and its stage costs."""
    from pipelines.report.stats import components_from_sds, paired_power, routes_needed

    comps = json.loads((run_dir / "comparisons.json").read_text())
    out = {"run": run_dir.name, "comparisons": {}}
    for name, c in comps.items():
        for route_set, res in c["by_route_set"].items():
            pair = res.get("by_pair", res)  # the report's current layout, or the older one (pairs at the top)
            route = res["by_route"]
            if pair is None or pair["n"] % route["n"]:
                continue
            v = components_from_sds(pair["sd_diff"], pair["n"], route["sd_diff"], route["n"])
            v["power_at_target"] = paired_power(target, route["sd_diff"], route["n"])
            v["routes_for_target_by_seeds"] = {
                **{str(s): routes_needed(v["sigma2_between"], v["sigma2_within"], s, target) for s in SEEDS},
                "inf": routes_needed(v["sigma2_between"], v["sigma2_within"], math.inf, target)}
            out["comparisons"].setdefault(name, {})[route_set] = v
    starts, seconds = run_dir / "stage_starts.txt", run_dir / "stage_seconds.json"
    mins = None
    if seconds.exists():  # scripts/commit_run.py's timings
        mins = {k: v / 60.0 for k, v in json.loads(seconds.read_text())["stages"].items()}
    elif starts.exists():
        mins = stage_minutes(starts.read_text())
    if mins:
        fine = [m for s, m in mins.items() if s.startswith(("finetune@", "finetune_originals@"))]
        ev = [m for s, m in mins.items() if s.startswith("evaluate_finetuned@")]
        routes = next(iter(next(iter(out["comparisons"].values())).values()))["routes"] if out["comparisons"] else None
        out["cost"] = {"finetune_min": statistics.fmean(fine) if fine else None, "finetunes_timed": len(fine),
                       "evaluation_min": statistics.fmean(ev) if ev else None, "evaluations_timed": len(ev),
                       "routes_per_evaluation": routes,
                       "evaluation_min_per_route": statistics.fmean(ev) / routes if ev and routes else None}
        c = out["cost"]
        if c["finetune_min"] and c["evaluation_min_per_route"]:
            out["cost"]["by_design"] = {}
            for name, sets in out["comparisons"].items():
                for route_set, v in sets.items():
                    for s in (2, 3, 5):
                        r = v["routes_for_target_by_seeds"][str(s)]
                        if math.isfinite(r):
                            minutes = arms * s * (c["finetune_min"] + r * c["evaluation_min_per_route"])
                            out["cost"]["by_design"].setdefault(name, {}).setdefault(route_set, {})[str(s)] = {
                                "routes": r, "seeds": s, "arms": arms, "finetune_and_evaluation_min": minutes}
    return out


def markdown(summaries: list[dict], target: float) -> str:
    """The tables of ``summaries`` (one per run)."""
    lines = [f"# Sizing from the committed runs (target {target:g} DS, 80 % power, route-level paired t-test)\n",
             "Written by `python scripts/power_from_runs.py` from each run's comparisons.json and stage_starts.txt.\n"]
    for s in summaries:
        lines.append(f"## {s['run']}\n")
        lines.append("| comparison | route set | routes | seeds | σ²between | σ²within | ICC | power now | "
                     + " | ".join(f"routes @S={k}" for k in (*map(str, SEEDS), "inf")) + " |")
        lines.append("|---|---|" + "---:|" * (6 + len(SEEDS) + 1))
        for name, sets in s["comparisons"].items():
            for route_set, v in sets.items():
                need = v["routes_for_target_by_seeds"]
                lines.append(f"| {name} | {route_set} | {v['routes']} | {v['seeds_per_route']:.0f} | "
                             f"{v['sigma2_between']:.1f} | {v['sigma2_within']:.1f} | {v['icc']:.2f} | "
                             f"{v['power_at_target']:.2f} | " + " | ".join(f"{need[k]:.0f}" for k in need) + " |")
        c = s.get("cost")
        if c:
            lines.append(f"\nMeasured: a fine-tune {c['finetune_min']:.1f} min ({c['finetunes_timed']} timed), an "
                         f"evaluation of one policy on {c['routes_per_evaluation']} routes {c['evaluation_min']:.1f} min "
                         f"({c['evaluations_timed']} timed; {c['evaluation_min_per_route']:.2f} min per route).\n")
            for name, sets in (c.get("by_design") or {}).items():
                for route_set, by_s in sets.items():
                    lines.append(f"- {name}, {route_set}: " + "; ".join(
                        f"S={d['seeds']}: {d['routes']:.0f} routes, {d['finetune_and_evaluation_min']:.0f} min of "
                        f"fine-tunes and evaluations ({d['arms']} arms)" for d in by_s.values()))
        lines.append("")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="*", default=["experiment", "experiment_cdf3f96"])
    ap.add_argument("--target", type=float, default=11.0)
    ap.add_argument("--arms", type=int, default=4, help="arms of the run being sized (the cost figures)")
    ap.add_argument("--out", default=str(REPO / "docs" / "results" / "power_from_runs"))
    args = ap.parse_args()
    summaries = [run_summary(REPO / "docs" / "results" / r, args.target, args.arms) for r in args.runs]
    out = Path(args.out)
    out.with_suffix(".json").write_text(json.dumps({"target": args.target, "runs": summaries}, indent=1,
                                                   default=lambda x: None if not math.isfinite(x) else x) + "\n")
    out.with_suffix(".md").write_text(markdown(summaries, args.target))
    print(out.with_suffix(".md").read_text())


if __name__ == "__main__":
    main()
