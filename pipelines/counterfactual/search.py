"""DiCE counterfactual search over the XGBoost student (dice-ml 0.12, sklearn backend).

One :class:`Query` per anchor frame: the factual observation, the student's class on
it and the target classes given by the rule ``CFParams.target_of``, an ordered list
per class (default GO -> STOP; SLOW -> STOP, then GO; STOP -> GO, then SLOW: teach
the learner hazards it did not see, and what holds it when a hazard is gone). The
first class is searched; the next only when DiCE gives no passing CF for it (from a
standstill at a bend, "moving again" is SLOW far more often than GO). DiCE runs in a
worker process (``isolation="process"``) that is killed when a query overruns
``time_budget_s``: that query is recorded as ``timeout`` (none found) and the next
query gets a fresh worker, so a hanging genetic search never stalls the stage.

With a :class:`~pipelines.counterfactual.project.Projector`, DiCE's model is the
:class:`~pipelines.counterfactual.dice_engine.RealisableStudent`: the student on the projected,
canonical sample. The DiCE side (the students DiCE asks, the reused explainer, the worker's
loop and why it is fast) is :mod:`~pipelines.counterfactual.dice_engine`.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing as mp
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from pipelines.counterfactual.constraints import (
    QuerySpec, canonical, check_counterfactual, project_to_spec, query_spec,
)
from pipelines.counterfactual.dice_engine import (
    OUTCOME, CanonicalStudent, DiceEngine, dice_worker_main, tuned_generate_kwargs,
)
from pipelines.counterfactual.params import CFParams
from pipelines.counterfactual.project import ProjectionFailed, edited_slots
from pipelines.observe.observe import round_features
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import feature_names, slot_col
from pipelines.student.model import class_names


@dataclass(frozen=True)
class Query:
    """One DiCE query: the anchor's observation, who is in its slots, the student's class and the target class."""

    key: str  # "<route_id>:<frame>"
    row: np.ndarray  # float64 features, feature_names order
    slot_ids: tuple[str, ...]
    query_class: int  # the student's class on the factual observation
    target_class: int  # the class searched for (the first of the rule's list, or a later one after a miss)
    spec: QuerySpec
    fallback_classes: tuple[int, ...] = ()  # the rule's further classes, tried in order when nothing passes


@dataclass
class Candidate:
    """One CF DiCE returned, after the constraint check and the student's second opinion."""

    raw: np.ndarray  # the CF (slot order of the query): DiCE's row, projected onto the world when a projector is given
    canonical: np.ndarray  # what the edited world should observe
    canonical_ids: tuple[str, ...]
    student_class: int  # student on the canonical CF
    reasons: list[str]  # constraint violations; empty when it passes
    dice_raw: np.ndarray | None = None  # the row exactly as DiCE returned it
    projection_m: float = 0.0  # largest distance the projection moved an actor
    target_proba: float = float("nan")  # student's probability of the target class on the canonical CF
    edited_slots: int = 0
    n_changed: int = 0  # features the CF changes

    @property
    def passes(self) -> bool:
        return not self.reasons


@dataclass
class QueryResult:
    """What the search gave for one query: its status, time, reason and the candidate CFs."""

    query: Query
    status: str  # found | none_found | timeout | error | no_realisable_feature
    elapsed_s: float
    reason: str = ""
    candidates: list[Candidate] = field(default_factory=list)

    @property
    def valid(self) -> list[Candidate]:
        return [c for c in self.candidates if c.passes]


def target_classes_of(query_class: int, params: CFParams) -> tuple[int, ...]:
    """The target classes of a query, in the order they are searched (``CFParams.target_of``)."""
    names = class_names()
    src = names[query_class]
    if src not in params.target_of:
        raise ValueError(f"target_of has no rule for class {src!r} (rules: {params.target_of})")
    return tuple(names.index(t) for t in params.target_of[src])



def make_query(key: str, row: np.ndarray, slot_ids: tuple[str, ...], model, cf: CFParams, obs: ObserveParams) -> Query:
    """Build the query of an anchor row: rounded features, the student's class and the first target class."""
    names = feature_names(obs.n_slots)
    row = np.asarray(row, dtype=np.float64)
    row = round_features(row, names, np.float64)  # float32 artefacts off: DiCE reads precision from the data
    qc = int(model.predict(pd.DataFrame(row[None, :], columns=list(names)))[0])
    first, *rest = target_classes_of(qc, cf)
    return Query(key, row, tuple(slot_ids), qc, first, query_spec(row, obs.n_slots, cf, obs), tuple(rest))


def dice_background(features: pd.DataFrame, model, rows: int, seed: int) -> pd.DataFrame:
    """A seeded sample of training observations labelled with the student's own class (what DiCE explains)."""
    df = features.sample(n=min(rows, len(features)), random_state=seed).reset_index(drop=True)
    names = list(features.columns)
    df = pd.DataFrame(round_features(df.to_numpy(np.float64), tuple(names), np.float64), columns=names)
    df[OUTCOME] = model.predict(df[names]).astype(np.int64)
    return df


class CFSearcher:
    """Runs queries through DiCE under a per-query time budget and checks every CF it returns."""

    def __init__(self, model, background: pd.DataFrame, cf: CFParams, obs: ObserveParams,
                 generate_kwargs: dict | None = None, fast: bool = True, projector=None):
        """``projector`` (a :class:`~pipelines.counterfactual.project.Projector` of the town): CFs are
        projected onto its lanes, inside DiCE's loop and again when checked (see :class:`RealisableStudent`)."""
        self.model = model
        self.projector = projector
        self.cf, self.obs = cf, obs
        self.min_proba = tuple(cf.min_proba(c) for c in class_names())
        # a "round" is one of the random method's feature-count rounds; genetic's generations are not capped
        self.max_barren_rounds = cf.max_barren_rounds if cf.method == "random" else None
        self.kwargs = dict(tuned_generate_kwargs(cf) if generate_kwargs is None else generate_kwargs)
        self.kwargs["total_CFs"] = max(cf.dice_total_cfs, cf.total_cfs)
        self.canonical_student = CanonicalStudent(model, obs.n_slots, obs)
        self.background = background
        self.fast = fast
        self._engine: DiceEngine | None = None
        self._proc = None
        self._conn = None
        self.restarts = 0
        self.n_queries = 0

    # -- the worker ---------------------------------------------------------
    def _start_worker(self) -> None:
        ctx = mp.get_context("spawn")  # no fork: the parent may hold a libsumo simulation and threads
        parent, child = ctx.Pipe()
        raw = bytes(self.model.get_booster().save_raw("json"))
        proc = ctx.Process(target=dice_worker_main, args=(child, raw, self.background, self.cf.method, self.kwargs, self.fast, self.obs,
                                                       self.projector, self.min_proba, self.max_barren_rounds),
                           daemon=True, name="dice-worker")
        proc.start()
        child.close()
        t0 = time.perf_counter()
        while not parent.poll(0.5):
            if not proc.is_alive() or time.perf_counter() - t0 > 300:
                proc.kill()
                raise RuntimeError(f"DiCE worker did not start (exit code {proc.exitcode})")
        status, msg = parent.recv()
        if status != "ready":
            proc.kill()
            raise RuntimeError(f"DiCE worker failed to start: {msg}")
        self._proc, self._conn = proc, parent

    def _kill_worker(self) -> None:
        if self._proc is not None:
            self._proc.kill()
            self._proc.join(5)
            self._conn.close()
        self._proc = self._conn = None

    def close(self) -> None:
        if self._proc is not None:
            try:
                self._conn.send(None)
                self._proc.join(2)
            except (BrokenPipeError, OSError):
                pass
            self._kill_worker()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def warm_up(self) -> None:
        """Start the worker (or build the inline engine) now, so start-up is not charged to a query."""
        if self.cf.isolation == "process":
            if self._proc is None:
                self._start_worker()
        elif self._engine is None:
            self._engine = DiceEngine(self.model, self.background, self.cf.method, self.kwargs, self.fast, self.obs,
                                      self.projector, self.min_proba, self.max_barren_rounds)

    # -- queries ------------------------------------------------------------
    def _run_dice(self, q: Query, seed: int, ctx=None) -> tuple[str, list[np.ndarray], str]:
        budget = self.cf.time_budget_s
        if self.cf.isolation == "inline":
            self.warm_up()
            t0 = time.perf_counter()
            try:
                rows = self._engine.run(q.row, q.target_class, q.spec.features_to_vary, q.spec.permitted_range, seed, ctx)
            except Exception as e:
                return "error", [], f"{type(e).__name__}: {e}"
            if time.perf_counter() - t0 > budget:  # inline cannot interrupt; still honour the budget in the record
                return "timeout", [], f"over the {budget:g} s budget (inline, not interrupted)"
            return "ok", rows, ""
        self.warm_up()
        self._conn.send((q.row, q.target_class, q.spec.features_to_vary, q.spec.permitted_range, seed, ctx))
        if not self._conn.poll(budget):
            self._kill_worker()
            self.restarts += 1
            return "timeout", [], f"no answer within the {budget:g} s budget: worker killed"
        try:
            status, payload = self._conn.recv()
        except EOFError:
            self._kill_worker()
            self.restarts += 1
            return "error", [], "DiCE worker died"
        return ("ok", payload, "") if status == "ok" else ("error", [], payload)

    def search(self, q: Query, factual=None) -> QueryResult:
        """DiCE's CFs for ``q``, each checked (and, with a projector and the anchor frame's ``factual``
        WorldState, projected onto the world, in DiCE's loop and after it); the ``total_cfs``
        sparsest passing ones are kept, the others are returned with the reason they were not kept."""
        self.n_queries += 1
        if q.spec.empty:
            return QueryResult(q, "no_realisable_feature", 0.0, "no slot holds an editable actor, signal or padding")
        ctx = projection_context(self.projector, q, factual)
        t0 = time.perf_counter()
        missed = []
        targets = (q.target_class, *q.fallback_classes)
        for target in targets:
            qt = dataclasses.replace(q, target_class=target)
            status, rows, reason = self._run_dice(qt, self.cf.seed + self.n_queries, ctx)
            if status != "ok":
                return QueryResult(qt, status, time.perf_counter() - t0, reason)
            cands = select_sparsest([self.verify(qt, r, ctx) for r in rows], self.cf.total_cfs)
            if any(c.passes for c in cands) or target == targets[-1]:
                break
            missed.append(f"{class_names()[target]} ({len(cands)} returned, none passing)")
        elapsed = time.perf_counter() - t0
        note = f"no passing CF for {', '.join(missed)}" if missed else ""
        if not cands:
            return QueryResult(qt, "none_found", elapsed, "; ".join(filter(None, [note, "DiCE returned no counterfactual"])))
        return QueryResult(qt, "found", elapsed, note, cands)

    def verify(self, q: Query, raw: np.ndarray, ctx=None) -> Candidate:
        """:func:`realisable`, then the student on the canonical CF, which must give the target class with
        probability >= ``min_target_proba``."""
        n = self.obs.n_slots
        dice_raw = round_features(raw, feature_names(n), np.float64)
        raw, moved_m, reasons = realisable(q, dice_raw, self.projector, ctx, self.cf, self.obs)
        reserve = (ctx.reserve, ctx.reserve_ids) if ctx is not None else (None, ())
        can, ids = canonical(raw, q.slot_ids, n, self.obs, *reserve)
        proba = self.canonical_student.predict_proba(raw[None, :], reserve[0])[0]
        sc = int(np.argmax(proba))
        p_target = float(proba[q.target_class])
        if sc != q.target_class:
            reasons.append(f"student predicts {class_names()[sc]} on the canonical CF, target {class_names()[q.target_class]}")
        elif p_target < self.min_proba[q.target_class]:
            reasons.append(f"student's probability of {class_names()[q.target_class]} is {p_target:.2f} "
                           f"< min_target_proba {self.min_proba[q.target_class]:g}")
        return Candidate(raw, can, ids, sc, reasons, dice_raw, moved_m, p_target, edited_slots(q.row, raw, n),
                         int((np.abs(raw - q.row) > 1e-4).sum()))


def projection_context(projector, q: Query, factual=None):
    """The projection context of ``q``'s anchor frame (None without a projector or a frame: nothing is projected)."""
    return projector.context(factual, q.slot_ids) if projector is not None and factual is not None else None


def realisable(q: Query, raw: np.ndarray, projector, ctx, cf: CFParams, obs: ObserveParams
               ) -> tuple[np.ndarray, float, list[str]]:
    """A CF row as the world can realise it: rounded, checked against ``q``'s spec and (a projector and ``ctx``)
    projected onto the world and re-checked with the edited slots' heading free. Returns the row, the largest
    projection distance (m) and the reasons it breaks the rules (empty: it keeps them)."""
    n = obs.n_slots
    raw = round_features(raw, feature_names(n), np.float64)
    if cf.method == "kdtree":
        raw = project_to_spec(q.row, raw, q.spec, n)
    reasons = check_counterfactual(q.row, raw, q.spec, n, cf)
    moved_m = 0.0
    if not reasons and projector is not None and ctx is not None:
        try:
            raw, moved_m, slots = projector.one(q.row, raw, ctx)
        except ProjectionFailed as e:
            reasons.append(f"not realisable: {e}")
        else:
            reasons += check_counterfactual(q.row, raw, with_headings_free(q.spec, slots, n), n, cf)
    return raw, moved_m, reasons


def with_headings_free(spec: QuerySpec, slots: list[int], n_slots: int) -> QuerySpec:
    """``spec`` with the heading of the given slots allowed to change (a projected actor takes its lane's heading)."""
    extra = [slot_col(k, "yaw") for k in slots if slot_col(k, "yaw") not in spec.features_to_vary]
    rng = dict(spec.permitted_range)
    rng.update({f: (-math.pi, math.pi) for f in extra})
    return QuerySpec(spec.features_to_vary + tuple(extra), rng)


def select_sparsest(cands: list[Candidate], keep: int) -> list[Candidate]:
    """Keep the ``keep`` passing candidates that edit the fewest slots, then change the fewest features
    (DiCE's order breaks ties); a duplicate of a kept CF, or one beyond ``keep``, gets the reason."""
    order = sorted(range(len(cands)), key=lambda i: (not cands[i].passes, cands[i].edited_slots, cands[i].n_changed, i))
    seen: set[bytes] = set()
    kept = 0
    for i in order:
        c = cands[i]
        if not c.passes:
            continue
        key = np.round(c.canonical, 3).tobytes()
        if key in seen:
            c.reasons.append("duplicate of another CF of this query after projection")
        elif kept >= keep:
            c.reasons.append(f"surplus: not among the {keep} sparsest passing CFs of this query")
        else:
            kept += 1
        seen.add(key)
    return cands
