"""Recorded expert decisions: the world states of the smoke profile's step-1 drives and what the expert did.

``tests/data/expert_replay.pkl.gz`` holds, for every route the smoke profile's collect stage
drives (its training towns, route kinds and ``max_routes_per_town``, the same seeds), the route
plan and, at every control step of the closed-loop drive, the ``WorldState`` the expert saw, the
``ExpertMemory`` it was given and the ``ExpertAction`` and memory it returned.
``tests/test_expert_replay.py`` replays every state through today's expert and asserts the same
decisions: every discrete field (class, hazard, its actor, the memory) exactly, every continuous one
(waypoints, target speed, controls, hazard distance, desired acceleration) within ``REL_TOL``. That
tolerance, not bit-equality, is what makes the recording valid on any x86-64 CPU: numpy picks its SIMD
loops (AVX2 or AVX-512) by the CPU it finds, and so the last bit of some results; a real change to the
expert moves them by far more (the test shows it).

Regenerate (only when the expert's behaviour is meant to change, and say so in the commit)::

    nice -n 19 python -m tests.expert_replay
"""

from __future__ import annotations

import gzip
import json
import math
import pickle
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
REPLAY = REPO / "tests" / "data" / "expert_replay.pkl.gz"

# Continuous fields agree within this relative tolerance (or ABS_TOL near zero): the last-bit
# differences between numpy's SIMD paths are ~1e-16 relative; the smallest real change the test
# checks (a gain moved by 1e-7 relative) is 100x beyond it.
REL_TOL = 1e-9
ABS_TOL = 1e-12  # metres, m/s, m/s^2, radians: far below anything that changes a drive
CONTINUOUS = ("waypoints", "target_speed", "control", "hazard_distance", "desired_accel")
DISCRETE = ("action_class", "hazard", "hazard_actor", "memory")  # memory holds route positions copied from the plan
# numpy 2.4's x86 dispatch groups above AVX2 (X86_V3): disabling these at import leaves its AVX2 loops
AVX512_TARGETS = ("X86_V4", "AVX512_ICL", "AVX512_SPR")


def decision(action, memory) -> dict:
    """An expert decision as plain values, comparable with ``==`` (waypoints as a tuple of floats)."""
    return {
        "waypoints": tuple(float(v) for v in action.waypoints.ravel()),
        "target_speed": float(action.target_speed),
        "control": (float(action.control.steer), float(action.control.throttle), float(action.control.brake)),
        "action_class": int(action.action_class),
        "hazard": int(action.hazard),
        "hazard_actor": action.hazard_actor,
        "hazard_distance": float(action.hazard_distance),
        "desired_accel": float(action.desired_accel),
        "memory": (float(memory.stop_served_s), float(memory.lane_change_wait_s0)),
    }


def _close(a: float, b: float) -> bool:
    return a == b or math.isclose(a, b, rel_tol=REL_TOL, abs_tol=ABS_TOL)


def decision_differences(want: dict, got: dict) -> dict:
    """The fields of two decisions that differ: discrete ones at all, continuous ones beyond the tolerance."""
    differ = {f: (want[f], got[f]) for f in DISCRETE if want[f] != got[f]}
    for f in CONTINUOUS:
        a, b = want[f], got[f]
        pairs = zip(a, b, strict=True) if isinstance(a, tuple) else [(a, b)]
        if not all(_close(x, y) for x, y in pairs):
            differ[f] = (a, b)
    return differ


def replay(doc: dict, expert_params=None) -> tuple[int, list]:
    """Every recorded state through today's expert (or one with ``expert_params``):
    (states replayed, [(route, frame, differing fields), ...])."""
    from pipelines.expert import Expert, ExpertParams

    expert = Expert(expert_params or ExpertParams.model_validate(doc["expert_params"]))
    n, differ = 0, []
    for r in doc["routes"]:
        for k, (state, memory, want) in enumerate(r["frames"]):
            action, new_memory = expert.act(state, r["plan"], memory)
            n += 1
            fields = decision_differences(want, decision(action, new_memory))
            if fields:
                differ.append((r["route"], k, fields))
    return n, differ


def drive_smoke_routes():
    """Drive the smoke profile's step-1 routes with the expert, as its collect stage does; yield, per route,
    ``{"route", "town", "outcome", "plan", "frames": [(state, memory given, decision), ...]}``."""
    from flows.common import route_seed
    from pipelines.collect.drive import route_outcome, route_time_budget, standstill_clock
    from pipelines.expert import Expert, ExpertMemory
    from pipelines.params import load_params
    from pipelines.world.maps import build_map
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.recipes import TOWN_RECIPES
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles, build_town

    params = load_params(REPO / "params.yaml", profile="smoke")
    expert = Expert(params.expert)
    with tempfile.TemporaryDirectory(prefix="cfd-replay-") as tmp:
        root = Path(tmp)
        for town in params.towns.train:
            build_map(TOWN_RECIPES[town], root / f"{town}.net.xml")
            build_town(town, root / f"{town}.net.xml", params.towns, root / town)
            files = TownFiles(root / town)
            net = read_net(files.net)
            routes = [r for r in read_routes(files.routes) if r.kind in params.collect.route_kinds]
            for route in routes[: params.collect.max_routes_per_town]:
                plan = plan_route(net, route)
                frames = []
                with World(files, params.world, seed=route_seed(params.world.seed, route.id)) as world:
                    world.start(plan)
                    budget, memory = route_time_budget(plan.length), ExpertMemory()
                    standstill = standstill_clock(params.world.step_length)
                    state = world.state()
                    while True:
                        action, new_memory = expert.act(state, plan, memory)
                        frames.append((state, memory, decision(action, new_memory)))
                        memory = new_memory
                        outcome = route_outcome(state, plan, budget, standstill)
                        if outcome is not None:
                            break
                        world.advance(action.control)
                        state = world.state()
                yield {"route": route.id, "town": town, "outcome": outcome, "plan": plan, "frames": frames}


def record(out: Path = REPLAY) -> dict:
    """Drive the smoke profile's step-1 routes with the expert and store every state and decision."""
    from pipelines.params import load_params

    routes_out = []
    for r in drive_smoke_routes():
        routes_out.append(r)
        print(f"{r['route']}: {len(r['frames'])} states, {r['outcome']}")
    params = load_params(REPO / "params.yaml", profile="smoke")
    doc = {"profile": "smoke", "expert_params": params.expert.model_dump(mode="json"), "routes": routes_out}
    out.parent.mkdir(parents=True, exist_ok=True)
    with gzip.open(out, "wb", compresslevel=9) as f:
        pickle.dump(doc, f, protocol=pickle.HIGHEST_PROTOCOL)
    return doc


def load(path: Path = REPLAY) -> dict:
    """The recorded drives (see :func:`record`)."""
    with gzip.open(path, "rb") as f:
        return pickle.load(f)


if __name__ == "__main__":
    if sys.argv[1:] == ["--check"]:  # replay in this process; one JSON line (see test_expert_replay.py)
        from bench.host import numpy_simd

        n, differ = replay(load(REPLAY))
        print(json.dumps({"simd": numpy_simd(), "states": n, "differ": len(differ), "first": repr(differ[:1])}))
    else:
        doc = record()
        print(f"{REPLAY}: {sum(len(r['frames']) for r in doc['routes'])} states, {REPLAY.stat().st_size / 1e6:.2f} MB")
