"""`make smoke` from a fresh clone: the setup (a new venv) and the 17 smoke stages, timed; per-stage wall seconds.

    python bench/smoke.py [--keep DIR]      # writes bench/results/smoke.json

The clone is of the committed HEAD (``git clone`` of this repository into a temporary directory), so
uncommitted edits are not measured. The machine's 1-minute load average before and after is recorded:
on these shared machines it sets the time as much as the code does.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.host import save  # noqa: E402
STAGE = re.compile(r"^Running stage '([^']+)'")
STAMP = re.compile(r"^(\d\d):(\d\d):(\d\d\.\d+) \|")


def stage_seconds(log: str) -> dict[str, float]:
    """Wall seconds of each stage: from its first log stamp to the next stage's first (the last: to its last)."""
    starts, last = [], None
    current = None
    for line in log.splitlines():
        m = STAGE.match(line)
        if m:
            current = m.group(1)
            continue
        t = STAMP.match(line)
        if t:
            sec = int(t.group(1)) * 3600 + int(t.group(2)) * 60 + float(t.group(3))
            if current is not None:
                starts.append((current, sec))
                current = None
            last = sec
    ends = [s for _, s in starts[1:]] + [last]
    return {name: round(end - start, 1) for (name, start), end in zip(starts, ends)}


def timed(cmd: list[str], cwd: Path, log: Path) -> float:
    t0 = time.perf_counter()
    with open(log, "a") as f:
        proc = subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT)
    if proc.returncode:
        sys.exit(f"{' '.join(cmd)} failed (exit {proc.returncode}); log {log}")
    return time.perf_counter() - t0


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--keep", help="clone into this directory and keep it (default: a temporary one, removed)")
    args = ap.parse_args(argv)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    tmp = None if args.keep else tempfile.TemporaryDirectory(prefix="cfd-smoke-bench-")
    clone = Path(args.keep or tmp.name) / "repo"
    subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
    log = clone.parent / "smoke.log"
    env_note = {k: os.environ.get(k) for k in ("PREFECT_API_URL",) if os.environ.get(k)}
    load0 = os.getloadavg()[0]
    setup_s = timed(["make", "setup"], clone, log)
    dag_s = timed(["make", "smoke"], clone, log)
    stages = stage_seconds(log.read_text(errors="replace"))
    result = {"what": "make setup then make smoke in a fresh clone of HEAD (a new .venv; pip's cache as the machine has it)",
              "commit": head, "setup_s": round(setup_s, 1), "smoke_stages_s": round(dag_s, 1),
              "total_s": round(setup_s + dag_s, 1), "goal_s": 300, "stages": stages,
              "load_1min_before": round(load0, 2), "load_1min_after": round(os.getloadavg()[0], 2), "env": env_note}
    out = REPO / "bench" / "results" / "smoke.json"
    save(out, result)
    print(f"make smoke from a fresh clone of {head}: setup {setup_s:.0f} s + stages {dag_s:.0f} s = "
          f"{(setup_s + dag_s) / 60:.1f} min (goal 5 min); load {load0:.1f} -> {result['load_1min_after']:.1f}")
    for name, s in stages.items():
        print(f"  {name:34s} {s:6.1f} s")
    if tmp is not None:
        tmp.cleanup()
    return result


if __name__ == "__main__":
    main()
