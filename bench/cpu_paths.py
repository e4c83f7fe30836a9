"""How much the CPU's SIMD path changes the expert: the recorded smoke drives (tests/data/expert_replay.pkl.gz)
replayed state by state and driven again in closed loop, on numpy's default path for this CPU and with its
AVX-512 targets disabled (the AVX2 path), each in its own process.

Per path it reports: decisions that differ from the recording in any bit and beyond the replay test's
tolerance, the largest relative difference of a continuous field, and for the closed-loop drives whether
each route ends the same way, the first frame whose decision differs and the largest ego position gap.

    python bench/cpu_paths.py          # ~2 min; writes bench/results/cpu_paths.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.host import numpy_simd, save  # noqa: E402
from tests.expert_replay import (  # noqa: E402
    AVX512_TARGETS, CONTINUOUS, REPLAY, decision, decision_differences, drive_smoke_routes, load)


def _values(v) -> tuple:
    return v if isinstance(v, tuple) else (v,)


def _max_relative(want: dict, got: dict) -> float:
    worst = 0.0
    for f in CONTINUOUS:
        for a, b in zip(_values(want[f]), _values(got[f]), strict=True):
            if a != b and math.isfinite(a) and math.isfinite(b):
                worst = max(worst, abs(a - b) / max(abs(a), abs(b)))
    return worst


def measure() -> dict:
    """This process's numpy path against the recording: the replay, then the closed-loop drives."""
    from pipelines.expert import Expert, ExpertParams

    doc = load(REPLAY)
    expert = Expert(ExpertParams.model_validate(doc["expert_params"]))
    n = bit = beyond = 0
    worst = 0.0
    for r in doc["routes"]:
        for state, memory, want in r["frames"]:
            action, new_memory = expert.act(state, r["plan"], memory)
            got = decision(action, new_memory)
            n, bit, beyond = n + 1, bit + (got != want), beyond + bool(decision_differences(want, got))
            worst = max(worst, _max_relative(want, got))
    recorded = {r["route"]: r for r in doc["routes"]}
    drives = {}
    for r in drive_smoke_routes():
        rec = recorded[r["route"]]["frames"]
        first_bit = next((k for k, (f, g) in enumerate(zip(rec, r["frames"])) if f[2] != g[2]), None)
        first_beyond = next((k for k, (f, g) in enumerate(zip(rec, r["frames"])) if decision_differences(f[2], g[2])), None)
        gap = max(math.hypot(f[0].ego.x - g[0].ego.x, f[0].ego.y - g[0].ego.y) for f, g in zip(rec, r["frames"]))
        drives[r["route"]] = {"frames_recorded": len(rec), "frames": len(r["frames"]),
                              "same_outcome": str(r["outcome"]) == str(recorded[r["route"]]["outcome"]),
                              "first_bit_different_decision": first_bit, "first_decision_beyond_tolerance": first_beyond,
                              "max_ego_position_gap_m": gap}
    return {"numpy_simd": numpy_simd()["found"],
            "replay": {"states": n, "bit_different": bit, "beyond_tolerance": beyond, "max_relative_difference": worst},
            "closed_loop": drives}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", action="store_true", help="measure this process's path and print it as JSON")
    ap.add_argument("--out", default=str(REPO / "bench" / "results" / "cpu_paths.json"))
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(measure()))
        return
    paths = {}
    for name, extra in (("default", {}), ("avx512_disabled", {"NPY_DISABLE_CPU_FEATURES": " ".join(AVX512_TARGETS)})):
        proc = subprocess.run([sys.executable, __file__, "--worker"], env={**os.environ, **extra},
                              capture_output=True, text=True, check=True)
        paths[name] = json.loads(proc.stdout.strip().splitlines()[-1])
        rp, cl = paths[name]["replay"], paths[name]["closed_loop"]
        print(f"{name} (numpy {'/'.join(paths[name]['numpy_simd'])}): {rp['bit_different']} of {rp['states']} recorded "
              f"decisions differ in some bit, {rp['beyond_tolerance']} beyond the tolerance, largest relative "
              f"difference {rp['max_relative_difference']:.1e}; closed loop: {sum(d['same_outcome'] for d in cl.values())}"
              f"/{len(cl)} routes end as recorded, largest ego gap {max(d['max_ego_position_gap_m'] for d in cl.values()):.1e} m")
    save(args.out, {"what": "the recorded smoke drives replayed and driven again per numpy SIMD path",
                    "recording": str(REPLAY.relative_to(REPO)), "paths": paths})


if __name__ == "__main__":
    main()
