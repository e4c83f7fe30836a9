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
:class:`RealisableStudent`: the student on the projected, canonical sample.

Speed (docs/design.md, section 'DiCE settings'; measured in bench/counterfactuals.py): one Dice object per
worker is reused for every query, the student predicts numpy blocks on one thread,
features are rounded so DiCE's precision is coarse, the random method draws
``sample_size`` samples per round instead of 1000, a target no round has reached in
``max_barren_rounds`` rounds is given up (:class:`BarrenSearch`), and the post-hoc
sparsity pass is off by default (sparsity comes from the random method changing one
feature at a time first).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import multiprocessing as mp
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from pipelines.counterfactual.constraints import (
    QuerySpec, canonical, canonical_block, check_counterfactual, project_to_spec, query_spec,
)
from pipelines.counterfactual.params import CFParams
from pipelines.counterfactual.project import ProjectionFailed, edited_slots
from pipelines.observe.observe import round_features
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import decimals_of, feature_names, slot_col
from pipelines.student.model import class_names, student_from_raw

OUTCOME = "action"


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


def tuned_generate_kwargs(p: CFParams) -> dict:
    """Our DiCE settings per method (see the module docstring for why)."""
    kw: dict = {"posthoc_sparsity_param": None if p.posthoc_sparsity == "none" else p.posthoc_sparsity_param}
    if p.posthoc_sparsity != "none":
        kw["posthoc_sparsity_algorithm"] = p.posthoc_sparsity
    if p.method == "random":
        kw["sample_size"] = p.sample_size
    elif p.method == "genetic":
        kw["maxiterations"] = p.genetic_maxiterations
    return kw


class CanonicalStudent:
    """The student as DiCE should see it: student(canonical(o')), behind the sklearn interface.

    DiCE edits slots in place, so a CF row can be out of distance order (an actor moved
    from slot 3 to 5 m ahead) or hold an actor beyond the sensor range; the edited world
    would be observed sorted and without it. Asking the student on the canonical row
    makes DiCE search for CFs that stay valid once re-observed. It also feeds XGBoost
    numpy (``inplace_predict``) rather than pandas, whose per-call conversion dominated
    DiCE's ~100 predict calls per query."""

    def __init__(self, model, n_slots: int, obs: ObserveParams):
        self.model = model
        self.booster = model.get_booster()
        self.classes_ = np.arange(int(model.n_classes_))
        self.n_slots, self.obs = n_slots, obs

    def predict_proba(self, X, reserve: np.ndarray | None = None) -> np.ndarray:
        """``reserve``: the anchor frame's next-nearest candidates (ProjectionContext.reserve), which move up
        into the slots a CF vacates."""
        can = canonical_block(np.asarray(X, dtype=np.float64), self.n_slots, self.obs, reserve)
        return np.asarray(self.booster.inplace_predict(np.ascontiguousarray(can, dtype=np.float32)))

    def predict(self, X) -> np.ndarray:
        return self.predict_proba(X).argmax(axis=1)


class RealisableStudent(CanonicalStudent):
    """The student on what the world would realise: student(canonical(project(o'))), per query.

    Most of what DiCE samples in the ego-frame box cannot be realised: a car off its lanes
    or facing against them, two actors on one spot. Projected afterwards, such CFs either
    fail or flip back (measured on two default-profile long routes before this model:
    413 of 536 queries found nothing that survived projection). Asked through the
    :class:`~pipelines.counterfactual.project.Projector` inside DiCE's loop, a sample
    counts for the target class only when it projects onto lanes without overlaps and the
    student gives the target class with at least ``min_target_proba`` on the projected,
    canonical row; any other sample reads as the query's own class. DiCE then keeps
    sampling until it finds CFs that survive the same projection afterwards (the checks
    after search are unchanged: they now confirm rather than filter). On the same two
    routes after it (with the ordered target rule): 0.50 valid CFs per anchor, from 0.19."""

    def __init__(self, model, n_slots: int, obs: ObserveParams, projector, min_proba: tuple[float, ...],
                 max_barren_rounds: int | None = None):
        super().__init__(model, n_slots, obs)
        self.projector = projector
        self.min_proba = tuple(min_proba) or (0.0,) * len(class_names())  # floor per class index (CFParams.min_proba)
        self.max_barren_rounds = max_barren_rounds  # CFParams.max_barren_rounds
        self.query = None  # (row, target class, query class, ProjectionContext) of the query being searched
        self.rounds = self.hits = 0  # of the query being searched

    def start(self, query: tuple | None) -> None:
        """Search ``query`` = (row, target class, query class, ProjectionContext) next; None: the plain student."""
        self.query = query
        self.rounds = self.hits = 0

    def predict_proba(self, X) -> np.ndarray:
        if self.query is None:
            return super().predict_proba(X)
        row, target, query_class, ctx = self.query
        X = np.asarray(X, dtype=np.float64)
        if len(X) > 1 and self.hits == 0 and self.max_barren_rounds is not None and self.rounds >= self.max_barren_rounds:
            raise BarrenSearch(f"no sample of the target class in {self.rounds} rounds")
        b = self.projector.block(row, X, ctx)
        proba = super().predict_proba(b.rows, ctx.reserve)
        bad = (b.fail != 0) | ((proba.argmax(axis=1) == target) & (proba[:, target] < self.min_proba[target]))
        proba[bad] = 0.0
        proba[bad, query_class] = 1.0
        if len(X) > 1:  # DiCE predicts the 1-row query itself once; every other call is a round of samples
            self.rounds += 1
            self.hits += int((proba.argmax(axis=1) == target).sum())
        return proba


class BarrenSearch(Exception):
    """Raised inside DiCE's loop to give up a target that no round has reached (``max_barren_rounds``)."""


class DiceEngine:
    """A Dice explainer over the student, reused for every query (lives in the worker process or inline).

    ``fast`` (our path) feeds DiCE the :class:`CanonicalStudent` and keeps pandas from building
    Arrow-backed string column indexes (DiCE looks columns up by name ~10^4 times a
    query); ``fast=False`` is dice-ml as it comes, for the benchmark's baseline."""

    def __init__(self, model, background: pd.DataFrame, method: str, generate_kwargs: dict, fast: bool = True,
                 obs: ObserveParams | None = None, projector=None, min_proba: tuple[float, ...] = (),
                 max_barren_rounds: int | None = None):
        import dice_ml

        names = [c for c in background.columns if c != OUTCOME]
        self.names = names
        self.method = method
        self.fast = fast
        self.kwargs = dict(generate_kwargs)
        data_kw = {"continuous_features_precision": {n: decimals_of(n) for n in names}} if fast else {}
        with self._pandas_mode():
            background = pd.DataFrame({c: background[c].to_numpy() for c in background.columns})
            data = dice_ml.Data(dataframe=background, continuous_features=names, outcome_name=OUTCOME, **data_kw)
            obs = obs or ObserveParams()
            if not fast:
                backend_model = model
            elif projector is not None:
                backend_model = RealisableStudent(model, obs.n_slots, obs, projector, min_proba, max_barren_rounds)
            else:
                backend_model = CanonicalStudent(model, obs.n_slots, obs)
            self.backend_model = backend_model
            self.dice = dice_ml.Dice(data, dice_ml.Model(model=backend_model, backend="sklearn"), method=method)

    def _pandas_mode(self):
        if not self.fast:
            return contextlib.nullcontext()
        import warnings

        warnings.filterwarnings("ignore", message=".*infer_string.*")
        return pd.option_context("future.infer_string", False)

    def run(self, row: np.ndarray, target: int, features_to_vary, permitted_range, seed: int,
            ctx=None) -> list[np.ndarray]:
        """DiCE's CFs for one query; ``ctx`` (a ProjectionContext) puts the projection in DiCE's loop."""
        if isinstance(self.backend_model, RealisableStudent):
            self.backend_model.start(None)  # the query's own class, on the plain canonical student
            qc = int(self.backend_model.predict(row[None, :])[0])
            self.backend_model.start(None if ctx is None else (row, int(target), qc, ctx))
        kw = dict(self.kwargs)
        if self.method == "kdtree":  # kdtree cannot combine continuous features with features_to_vary
            ftv, pr = "all", None
        else:
            ftv, pr = list(features_to_vary), {k: list(v) for k, v in permitted_range.items()}
        if self.method == "random":
            kw["random_seed"] = seed
        else:
            np.random.seed(seed)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()), self._pandas_mode():
            q = pd.DataFrame(row[None, :], columns=self.names)
            try:
                exp = self.dice.generate_counterfactuals(q, total_CFs=kw.pop("total_CFs"), desired_class=int(target),
                                                         features_to_vary=ftv, permitted_range=pr, verbose=False, **kw)
            except BarrenSearch:
                return []
            except Exception as e:  # dice raises when nothing is found for any query
                if "no counterfactuals found" in str(e).lower():
                    return []
                raise
        ex = exp.cf_examples_list[0]
        df = ex.final_cfs_df_sparse if ex.final_cfs_df_sparse is not None else ex.final_cfs_df
        if df is None or len(df) == 0:
            return []
        return [r for r in df[self.names].to_numpy(dtype=np.float64)]


def _worker_main(conn, model_raw: bytes, background: pd.DataFrame, method: str, kwargs: dict, fast: bool,
                 obs: ObserveParams, projector, min_proba: tuple[float, ...], max_barren_rounds: int | None) -> None:
    model = student_from_raw(model_raw)
    try:
        engine = DiceEngine(model, background, method, kwargs, fast, obs, projector, min_proba, max_barren_rounds)
    except Exception as e:
        conn.send(("error", f"{type(e).__name__}: {e}"))
        return
    conn.send(("ready", ""))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        row, target, ftv, pr, seed, ctx = msg
        try:
            conn.send(("ok", engine.run(row, target, ftv, pr, seed, ctx)))
        except Exception as e:
            conn.send(("error", f"{type(e).__name__}: {e}"))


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
        proc = ctx.Process(target=_worker_main, args=(child, raw, self.background, self.cf.method, self.kwargs, self.fast, self.obs,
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
