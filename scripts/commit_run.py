"""Copy a finished run's report into ``docs/results/<run>/``: the page, the tables, the tests, its dvc.lock, its timings.

    python scripts/commit_run.py RUN --clone DIR [--log DIR/pipeline.log]

``DIR`` is the clone the run ran in (``make pipeline``). Copied: everything ``flows.report`` wrote under
``data/report/`` (``results.md``, the page the README links to, the tables, ``what_it_hits.md``, ``comparisons.*``,
``data_sizes.json``, ``metrics.json``, ``policies.csv``, ``figures/*.png``), the pre-trained learner's
``metrics.json``, the run's ``dvc.lock`` (as ``run_dvc_lock.yaml``) and, from the run's log (``make pipeline
2>&1 | tee pipeline.log``), ``stage_seconds.json``: wall seconds per stage (``bench/smoke.py``'s parser of
the stages' Prefect log stamps) with the clone's commit. Nothing is computed here: every figure of the
committed run is one its report wrote.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

REPORT_FILES = ("results.md", "table1.md", "table2.md", "what_it_hits.md", "comparisons.md", "comparisons.json", "data_sizes.json",
                "metrics.json", "policies.csv")


def commit_run(run: str, clone: Path, log: Path | None, out_root: Path) -> Path:
    """Copy the run's files (module docstring) from ``clone`` into ``out_root / run``; returns that directory."""
    from bench.smoke import stage_seconds

    report = clone / "data" / "report"
    missing = [f for f in (*REPORT_FILES, "../../dvc.lock") if not (report / f).exists()]
    if missing:
        raise FileNotFoundError(f"{clone}: no {missing} (has the run's report stage finished?)")
    out = out_root / run
    out.mkdir(parents=True, exist_ok=True)
    for f in REPORT_FILES:
        shutil.copy(report / f, out / f)
    for png in sorted((report / "figures").glob("*.png")):
        shutil.copy(png, out / png.name)
    shutil.copy(clone / "dvc.lock", out / "run_dvc_lock.yaml")
    pre = clone / "data" / "learner" / "pretrained" / "metrics.json"
    if pre.exists():
        shutil.copy(pre, out / "learner_pretrained_metrics.json")
    if log is not None:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=clone, capture_output=True, text=True).stdout.strip()
        stages = stage_seconds(Path(log).read_text(errors="replace"))
        (out / "stage_seconds.json").write_text(json.dumps(
            {"commit": commit, "log": Path(log).name, "stages": stages,
             "total_s": round(sum(stages.values()), 1)}, indent=1) + "\n")
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="name of the run: docs/results/<run>/")
    ap.add_argument("--clone", required=True, type=Path, help="the clone the run ran in")
    ap.add_argument("--log", type=Path, help="the run's log (make pipeline 2>&1 | tee pipeline.log): stage timings")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results")
    args = ap.parse_args(argv)
    out = commit_run(args.run, args.clone, args.log, args.out)
    print(f"{out}: {', '.join(sorted(p.name for p in out.iterdir()))}")


if __name__ == "__main__":
    main()
