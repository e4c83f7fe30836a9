"""The expert decides as it did on every recorded state of the smoke profile's step-1 drives, on any x86-64 CPU.

The states, memories and decisions were recorded before the expert was split into pieces
(``tests/expert_replay.py`` says how and how to regenerate them). Discrete fields must match
exactly and continuous ones within ``REL_TOL`` (1e-9 relative): numpy's AVX2 and AVX-512 loops
differ in the last bit of a few results, while any real change to the expert moves them far more
(``test_a_change_far_below_any_real_one_fails_the_replay`` shows a 1e-7 change failing).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from pipelines.expert import ExpertParams
from bench.host import numpy_simd
from tests.conftest import REPO
from tests.expert_replay import AVX512_TARGETS, REL_TOL, REPLAY, load, replay


@pytest.fixture(scope="module")
def recorded():
    return load(REPLAY)


def test_the_recording_covers_the_smoke_drives(recorded):
    assert recorded["profile"] == "smoke" and len(recorded["routes"]) == 6
    assert sum(len(r["frames"]) for r in recorded["routes"]) > 2000
    hazards = {f[2]["hazard"] for r in recorded["routes"] for f in r["frames"]}
    assert len(hazards) >= 6  # signals, stop signs, leaders, turns, junctions, route end, ...


def test_every_recorded_decision_is_replayed(recorded):
    n, differ = replay(recorded)
    assert n == sum(len(r["frames"]) for r in recorded["routes"])
    assert not differ, f"{len(differ)} of {n} decisions differ on numpy SIMD {numpy_simd()['found']}; first: {differ[:3]}"


def test_a_change_far_below_any_real_one_fails_the_replay(recorded):
    """The tolerance cannot hide a change: the speed controller's gain moved by 1e-7 relative
    (a change of the 7th digit, 100x the tolerance) already changes most decisions."""
    params = ExpertParams.model_validate(recorded["expert_params"])
    nudged = params.model_copy(update={"speed_gain": params.speed_gain * (1 + 100 * REL_TOL)})
    n, differ = replay(recorded, nudged)
    assert len(differ) > n // 4, f"only {len(differ)} of {n} decisions moved"


def test_the_replay_holds_on_numpys_avx2_path_too():
    """The same replay in a process whose numpy may not use its AVX-512 loops (``NPY_DISABLE_CPU_FEATURES``):
    on an AVX-512 machine this runs the other SIMD path; the subprocess's own dispatch table proves it did."""
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": " ".join(AVX512_TARGETS)}
    proc = subprocess.run([sys.executable, "-m", "tests.expert_replay", "--check"], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert not set(got["simd"]["found"]) & set(AVX512_TARGETS), got["simd"]
    assert "X86_V3" in got["simd"]["found"] or "X86_V3" in got["simd"]["baseline"], got["simd"]  # AVX2 ran, not less
    assert got["states"] > 2000 and got["differ"] == 0, got
