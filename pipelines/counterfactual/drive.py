"""Step 2: the expert drives again; at anchor frames CFs are searched, realised in the world and relabelled.

Anchor rule: a logged frame (``collect.log_hz``) is an anchor when at least
``anchor_every_s`` simulated seconds passed since the previous anchor of the route,
the student's class on it is in ``anchor_classes`` and its observation has at least
``anchor_min_actors`` non-padding slots. The factual run is the step-2 raw log
(the same schema as step 1); the edited WorldStates go to a second log of the same
schema (``frame`` = ``cf_frame`` of the CF row), so sensors render both alike.
Every anchor with CFs to realise also realises the null edit (a CF is valid only
where the edit caused the expert's decision, :mod:`~pipelines.counterfactual.realise`),
and with ``random_control`` every valid CF gets a random edit of the same kind
(:mod:`~pipelines.counterfactual.control`): a row of its own and its edited
WorldState in a third log (``frame`` = ``random_frame``).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from pipelines.collect.drive import DriveSummary, route_outcome, route_time_budget, standstill_clock
from pipelines.collect.schema import LogBuilder
from pipelines.counterfactual.control import realise_random_controls
from pipelines.counterfactual.edits import edits_to_json
from pipelines.counterfactual.params import CFParams
from pipelines.counterfactual.quality import proximity
from pipelines.counterfactual.realise import AnchorFrame, Realisation, edit_caused, realise_at_anchor
from pipelines.counterfactual.search import CFSearcher, make_query
from pipelines.observe.observe import StopMemory, observe
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import PAD, feature_names, slot_col
from pipelines.student.model import class_names


@dataclass
class Step2Result:
    """Everything a step-2 drive produced: the factual log, the edited states and the CF, query and random rows."""

    factual: LogBuilder
    cf_states: LogBuilder
    random_states: LogBuilder
    cf_rows: list[dict] = field(default_factory=list)
    query_rows: list[dict] = field(default_factory=list)
    random_rows: list[dict] = field(default_factory=list)
    summary: DriveSummary | None = None
    n_anchors: int = 0
    timings: dict = field(default_factory=dict)


@dataclass(frozen=True)
class _DriveSetup:
    """What every anchor of one step-2 drive shares: the student, the CF searcher, the CF params, the per-feature
    scale of the distances and the route's world seed (which seeds the random-edit control)."""

    student: object
    searcher: CFSearcher
    cf: CFParams
    scale: np.ndarray
    route_seed: int


def is_anchor(obs_row: np.ndarray, student_class: int, t: float, last_anchor_t: float, cf: CFParams, n_slots: int) -> bool:
    """Whether this frame is an anchor for a CF search (spacing, the student's class, enough actors observed)."""
    if t - last_anchor_t < cf.anchor_every_s:
        return False
    if class_names()[student_class] not in cf.anchor_classes:
        return False
    names = feature_names(n_slots)
    n_present = sum(int(obs_row[names.index(slot_col(k, "type"))]) != PAD for k in range(n_slots))
    return n_present >= cf.anchor_min_actors


def _obs_cols(prefix: str, names, row) -> dict:
    if row is None:
        return {f"{prefix}_{n}": math.nan for n in names}
    return {f"{prefix}_{n}": float(v) for n, v in zip(names, row)}


def drive_with_counterfactuals(world, plan, expert, student, searcher: CFSearcher, log_hz: float,
                               obs: ObserveParams, cf: CFParams, scale: np.ndarray, progress=None,
                               route_seed: int = 0) -> Step2Result:
    """The expert's step-2 drive of one route with CFs at its anchor frames (``route_seed``: the world's seed,
    which also seeds the random-edit control)."""
    names = feature_names(obs.n_slots)
    route_id, town = plan.route.id, plan.route.town
    dt = world.params.step_length
    every = max(int(round(1.0 / (log_hz * dt))), 1)
    budget = route_time_budget(plan.length)
    res = Step2Result(LogBuilder(route_id, town), LogBuilder(f"{route_id}#cf", town),
                      LogBuilder(f"{route_id}#random", town))
    res.timings = timings = {"search": 0.0, "realise": 0.0, "random_control": 0.0, "drive": 0.0}
    setup = _DriveSetup(student, searcher, cf, scale, route_seed)
    memory = None  # the expert starts with an empty memory (ExpertMemory)
    stop_memory = StopMemory(obs)
    state = world.state()
    frame, last_anchor = 0, -math.inf
    standstill, outcome = standstill_clock(dt), "timeout"
    while True:
        t0 = time.perf_counter()
        action, new_memory = expert.act(state, plan, memory)
        served = stop_memory.update(state)
        if state.step % every == 0:
            res.factual.add(frame, state, action)
            o = observe(state, plan, obs, served)
            row = o.features.astype(np.float64)
            sc = int(student.predict(pd.DataFrame(row[None, :], columns=list(names)))[0])
            if is_anchor(row, sc, state.time, last_anchor, cf, obs.n_slots):
                last_anchor = state.time
                res.n_anchors += 1
                anchor = AnchorFrame(world, plan, expert, memory, state, action.control, served, obs)
                _anchor(anchor, action, o, frame, setup, res)
            frame += 1
        timings["drive"] += time.perf_counter() - t0
        outcome = route_outcome(state, plan, budget, standstill)
        if outcome is not None:
            break
        memory = new_memory
        world.advance(action.control)
        state = world.state()
        if progress is not None and int(state.ego.route_s) > progress.n:
            progress.update(int(state.ego.route_s) - progress.n)
    res.summary = DriveSummary(route_id, town, outcome, frame, state.step, state.time, plan.length, state.ego.route_s, timings)
    return res


def _anchor(anchor: AnchorFrame, action, o, frame: int, setup: _DriveSetup, res: Step2Result) -> None:
    """Search the CFs of one anchor frame (its expert ``action`` and observation ``o``), realise the passing ones
    and their random-edit controls, and add their rows and edited states to ``res``."""
    student, cf, scale, timings = setup.student, setup.cf, setup.scale, res.timings
    names = feature_names(anchor.obs.n_slots)
    route_id, town = anchor.plan.route.id, anchor.plan.route.town
    key = f"{route_id}:{frame}"
    t0 = time.perf_counter()
    q = make_query(key, o.features, o.slot_ids, student, cf, anchor.obs)
    qr = setup.searcher.search(q, anchor.factual)
    q = qr.query  # with the target class the CFs were found for
    t1 = time.perf_counter()
    timings["search"] += t1 - t0
    passing = [c for c in qr.candidates if c.passes]
    items = [(q.row, c.raw, q.slot_ids, q.target_class) for c in passing]
    reals = realise_at_anchor(anchor, items, id_prefix=f"cf{frame}", mode=cf.realise_mode, timeout_s=cf.detour_timeout_s,
                              max_error_m=cf.max_realisation_error)
    null_class = reals[0].null_class if reals else -1  # every realisation of the anchor carries it
    timings["realise"] += time.perf_counter() - t1
    real_of = {id(c): r for c, r in zip(passing, reals)}
    controlled = []  # (cf_id, realisation) of the valid CFs: each gets a random edit of the same kind
    for j, c in enumerate(qr.candidates):
        r = real_of.get(id(c))
        l1, l2, sp = proximity(q.row, c.raw, scale)
        if r is not None and r.valid:
            controlled.append((f"{key}:{j}", r))
        res.cf_rows.append({
            "route_id": route_id, "town": town, "frame": frame, "query_key": key, "cf_index": j,
            "cf_frame": _add_state(res.cf_states, r),
            "query_class": q.query_class, "target_class": q.target_class, "student_class": c.student_class,
            "passes_check": c.passes, "check_reason": "; ".join(c.reasons),
            **_realisation_cols(r, student, names), "null_class": null_class,
            "valid": bool(r is not None and r.valid), "valid_unattributed": bool(r is not None and r.reaches_target),
            "l1": l1, "l2": l2, "sparsity": sp,
            "projection_m": c.projection_m, "target_proba": c.target_proba, "edited_slots": c.edited_slots,
            **_obs_cols("q", names, q.row), **_obs_cols("cf", names, c.raw),
            **_obs_cols("re", names, r.observation if r is not None else None), **_obs_cols("dice", names, c.dice_raw),
        })
    res.query_rows.append({
        "route_id": route_id, "town": town, "frame": frame, "query_key": key, "query_class": q.query_class,
        "expert_class": int(action.action_class), "target_class": q.target_class, "status": qr.status, "reason": qr.reason,
        "elapsed_s": qr.elapsed_s, "n_returned": len(qr.candidates), "n_passing": len(passing),
        "n_valid": len(controlled), "null_class": null_class,
    })
    if cf.random_control and controlled:
        t2 = time.perf_counter()
        controls = realise_random_controls(anchor, q, controlled, setup.searcher.projector, cf, setup.route_seed,
                                           null_class, id_prefix=f"rnd{frame}")
        timings["random_control"] += time.perf_counter() - t2
        for (cf_id, cf_real), (draw, r) in zip(controlled, controls):
            l1, l2, sp = proximity(q.row, draw.row, scale) if draw.row is not None else (math.nan, math.nan, 0)
            res.random_rows.append({
                "route_id": route_id, "town": town, "frame": frame, "query_key": key,
                "cf_index": int(cf_id.rsplit(":", 1)[1]), "random_frame": _add_state(res.random_states, r),
                "query_class": q.query_class, "cf_edit_kind": cf_real.edit_kind, "cf_expert_class": cf_real.expert_class,
                "attempts": draw.attempts,
                **(_realisation_cols(r, student, names) if r is not None
                   else {**_realisation_cols(None, student, names), "status": "not_drawn", "reason": draw.reason}),
                "null_class": null_class,
                "decision_changed": bool(r is not None and edit_caused(r.expert_class, null_class)),
                "l1": l1, "l2": l2, "sparsity": sp, "projection_m": draw.projection_m, "edited_slots": len(draw.pattern),
                **_obs_cols("q", names, q.row), **_obs_cols("rnd", names, draw.row),
                **_obs_cols("re", names, r.observation if r is not None else None),
            })


def _add_state(log: LogBuilder, r: Realisation | None) -> int:
    """Log the edited world of a realisation; its frame in ``log`` (-1: nothing to log)."""
    if r is None or r.edited_state is None:
        return -1
    frame = len(log.frames)
    log.add(frame, r.edited_state, r.expert_action)
    return frame


def _realisation_cols(r: Realisation | None, student, names) -> dict:
    """The columns a CF or random row takes from its realisation (``r`` None: not realised, the CF not checked)."""
    if r is None:
        return {"status": "not_checked", "reason": "", "edit_kind": "", "n_edits": 0, "edits_json": "[]",
                "expert_class": -1, "expert_hazard": "", "realisation_error_m": math.inf, "student_realised": -1}
    s_re = -1
    if r.observation is not None:
        s_re = int(student.predict(pd.DataFrame(r.observation[None, :], columns=list(names)))[0])
    return {"status": r.status, "reason": r.reason, "edit_kind": r.edit_kind, "n_edits": len(r.edits),
            "edits_json": json.dumps(edits_to_json(r.edits)), "expert_class": r.expert_class,
            "expert_hazard": r.expert_hazard, "realisation_error_m": r.realisation_error_m, "student_realised": s_re}
