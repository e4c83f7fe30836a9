"""The expert decides exactly as it did on every recorded state of the smoke profile's step-1 drives.

The states, memories and decisions were recorded before the expert was split into pieces
(``tests/expert_replay.py`` says how and how to regenerate them); a change that moves any
waypoint, control, class, hazard or memory by one bit fails here.
"""

from __future__ import annotations

import pytest

from pipelines.expert import Expert, ExpertParams
from tests.expert_replay import REPLAY, decision, load


@pytest.fixture(scope="module")
def recorded():
    return load(REPLAY)


def test_the_recording_covers_the_smoke_drives(recorded):
    assert recorded["profile"] == "smoke" and len(recorded["routes"]) == 6
    assert sum(len(r["frames"]) for r in recorded["routes"]) > 2000
    hazards = {f[2]["hazard"] for r in recorded["routes"] for f in r["frames"]}
    assert len(hazards) >= 6  # signals, stop signs, leaders, turns, junctions, route end, ...


def test_every_recorded_decision_is_replayed_exactly(recorded):
    expert = Expert(ExpertParams.model_validate(recorded["expert_params"]))
    differ = []
    for r in recorded["routes"]:
        for k, (state, memory, want) in enumerate(r["frames"]):
            action, new_memory = expert.act(state, r["plan"], memory)
            got = decision(action, new_memory)
            if got != want:
                differ.append((r["route"], k, {f: (want[f], got[f]) for f in want if want[f] != got[f]}))
    assert not differ, f"{len(differ)} decisions differ; first: {differ[:3]}"
