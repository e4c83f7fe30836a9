"""The DiCE side of the CF search: the student as DiCE sees it, and one reused Dice explainer per worker.

DiCE (dice-ml 0.12, sklearn backend) asks the student through the sklearn interface. The
:class:`CanonicalStudent` answers on the canonical row (sorted by distance, actors beyond the
range dropped), the row the edited world would be observed as; with a
:class:`~pipelines.counterfactual.project.Projector`, DiCE's model is the
:class:`RealisableStudent`: the student on the projected, canonical sample.
:class:`DiceEngine` holds one Dice object and runs one query on it; the searcher
(:class:`~pipelines.counterfactual.search.CFSearcher`) runs it in a worker process
(:func:`dice_worker_main`) or inline.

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
import io

import numpy as np
import pandas as pd

from pipelines.counterfactual.constraints import canonical_block
from pipelines.counterfactual.params import CFParams
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import decimals_of
from pipelines.student.model import class_names, student_from_raw

OUTCOME = "action"  # the background's label column: the student's class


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


def dice_worker_main(conn, model_raw: bytes, background: pd.DataFrame, method: str, kwargs: dict, fast: bool,
                     obs: ObserveParams, projector, min_proba: tuple[float, ...], max_barren_rounds: int | None) -> None:
    """The DiCE worker process: one :class:`DiceEngine`, then one answer per query sent on ``conn`` until None."""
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
