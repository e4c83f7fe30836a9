"""CF quality: validity for the student and the expert, proximity, sparsity, diversity, realisation, yield.

All metrics are computed from the CF samples table (one row per CF; see
:mod:`pipelines.counterfactual.samples`) and the queries table (one row per query).

* ``student_validity``: share of the CFs DiCE returned that pass the constraint check
  and that the student (asked again on the canonical CF) puts in the target class;
* ``expert_validity``: share of those passing CFs that are ``valid``: their realisation makes the
  expert choose the target class, and another class than on the anchor's null edit (the edit
  caused it; refused edits count as not valid); ``expert_validity_realised`` the same among the
  CFs SUMO accepted; ``expert_validity_unattributed`` / ``n_valid_unattributed`` the paper's rule
  (the target class, whatever the null edit gives) and ``n_removed_by_null_edit`` the formerly
  valid CFs the null edit removes (so per edit kind as well); ``n_beyond_realisation_error``: the CFs
  that reach the target class but whose realisation lies beyond ``max_realisation_error`` (not valid
  either: :mod:`~pipelines.counterfactual.realise`);
* ``proximity_l1`` / ``proximity_l2``: distance query -> CF, each feature divided by its
  range in the training data;
* ``sparsity``: mean number of features changed;
* ``diversity``: mean pairwise normalised L1 distance among one query's passing CFs;
* ``realisation_error_m``: median and 90th percentile (finite values), and the share of
  realised CFs within ``max_realisation_error``;
* ``student_error_share_of_invalid``: of the realised CFs whose expert class is not the target, the share
  the student still puts in the target class on the edited world's observation
  (``student_realised``): the student's error off the factual data, not a failed realisation;
* ``valid_per_anchor``: expert-valid CFs per anchor frame (the yield);
* everything again per edit kind (signal, vehicle_moved, pedestrian_moved, inserted, removed, mixed)
  and per target class (``by_target_class``; with ``queries_found`` / ``queries`` searched for it);
* ``rejected``: the CFs DiCE returned that did not pass, by first reason (``not_realisable``: no lane /
  sidewalk for an actor or an overlap after projection; ``student``: the student does not give the
  target class, or not with ``min_target_proba``, on the projected canonical CF; ``surplus`` /
  ``duplicate``: beyond the ``total_cfs`` sparsest of the query; ``constraint``: a frozen feature or a
  range broken by DiCE itself); ``projection_m_median``: how far the projection moved actors of passing CFs;
* ``random_control`` (with the random-control table): per valid CF one random edit of the same kind
  (:mod:`~pipelines.counterfactual.control`): how many were drawn and realised, the share of realised ones
  whose expert class differs from the null edit's (``decision_changed_share``: what an edit of that kind does
  by chance; the valid CFs have 1 by definition) and reaches the CF's own class (``same_class_as_cf_share``),
  the expert's classes, and the same per edit kind.

Denominators: a CF *passes the constraint check* when it passed every step above; expert validity is
over those, and a refused or crashed realisation counts as not valid.
"""

from __future__ import annotations

import math

import numpy as np
import polars as pl

from pipelines.observe.schema import feature_names
from pipelines.student.model import class_names


def feature_scale(train_features: np.ndarray) -> np.ndarray:
    """Per-feature range in the training data (1 where constant): the scale of every CF distance."""
    rng = np.nanmax(train_features, axis=0) - np.nanmin(train_features, axis=0)
    return np.where(rng > 1e-6, rng, 1.0)


def proximity(q: np.ndarray, cf: np.ndarray, scale: np.ndarray) -> tuple[float, float, int]:
    """``(L1, L2, features changed)`` between a query and its CF, each feature divided by its scale."""
    d = (cf - q) / scale
    return float(np.abs(d).sum()), float(math.sqrt(float((d ** 2).sum()))), int((np.abs(cf - q) > 1e-4).sum())


def diversity(cfs: np.ndarray, scale: np.ndarray) -> float:
    """Mean pairwise scaled L1 distance among one query's CFs (nan for fewer than two)."""
    if len(cfs) < 2:
        return float("nan")
    d = [np.abs((cfs[i] - cfs[j]) / scale).sum() for i in range(len(cfs)) for j in range(i + 1, len(cfs))]
    return float(np.mean(d))


def _share(num: int, den: int) -> float:
    return float(num / den) if den else float("nan")


def _block(df: pl.DataFrame, max_err: float) -> dict:
    n = df.height
    passing = df.filter(pl.col("passes_check"))
    realised = passing.filter(pl.col("status") == "realised")
    valid = passing.filter(pl.col("valid"))
    unattributed = passing.filter(pl.col("valid_unattributed"))
    missed = realised.filter(~pl.col("valid_unattributed"))  # the expert did not give the target class
    err = realised["realisation_error_m"].to_numpy() if realised.height else np.zeros(0)
    fin = err[np.isfinite(err)]
    far = unattributed.filter(pl.col("realisation_error_m") > max_err)
    if "null_class" in far.columns:  # the null edit first: a CF it removes is counted there, not here
        far = far.filter((pl.col("null_class") >= 0) & (pl.col("expert_class") != pl.col("null_class")))
    beyond = far.height
    return {
        "n_cfs": n, "n_passing": passing.height, "n_realised": realised.height, "n_valid": valid.height,
        "n_beyond_realisation_error": beyond,
        "n_valid_unattributed": unattributed.height, "n_removed_by_null_edit": unattributed.height - valid.height - beyond,
        "student_validity": _share(passing.height, n),
        "expert_validity": _share(valid.height, passing.height),
        "expert_validity_realised": _share(valid.height, realised.height),
        "expert_validity_unattributed": _share(unattributed.height, passing.height),
        "proximity_l1": float(passing["l1"].mean()) if passing.height else float("nan"),
        "proximity_l2": float(passing["l2"].mean()) if passing.height else float("nan"),
        "sparsity": float(passing["sparsity"].mean()) if passing.height else float("nan"),
        "realisation_error_m_median": float(np.median(fin)) if len(fin) else float("nan"),
        "realisation_error_m_p90": float(np.percentile(fin, 90)) if len(fin) else float("nan"),
        "realised_within_tolerance": _share(int((err <= max_err).sum()), realised.height),
        "student_error_share_of_invalid": _share(
            int((missed["student_realised"] == missed["target_class"]).sum()), missed.height),
    }


EXPERT_VALIDITY_FLOOR = 0.6  # the expert validity the fine-tune arm needs to be worth running


def finetune_shares(rep: dict, factual_frames: int) -> dict:
    """How much the valid CFs weigh in the fine-tuning data, from a :func:`cf_quality` report and the step-2 frames.

    * ``valid_cf_share_of_finetune_set``: the CF share of the fine-tuning set (the paper's 32,711 of 267,447):
      valid CFs / (valid CFs + factual step-2 frames), i.e. every factual frame kept and every valid CF added;
    * ``valid_cf_share_equal_budget``: valid / factual, the share at an exactly equal budget (CF-Driver drops
      as many factual frames as it adds CFs), which is higher;
    * ``anchors_per_factual_frame``; ``meets_expert_validity_floor``: expert validity at least
      ``EXPERT_VALIDITY_FLOOR`` (False when no CF passed).
    """
    return {
        "factual_frames": factual_frames,
        "valid_cf_share_of_finetune_set": rep["n_valid"] / max(rep["n_valid"] + factual_frames, 1),
        "valid_cf_share_equal_budget": rep["n_valid"] / max(factual_frames, 1),
        "anchors_per_factual_frame": rep["n_anchors"] / max(factual_frames, 1),
        "meets_expert_validity_floor": bool(rep["expert_validity"] >= EXPERT_VALIDITY_FLOOR) if rep["n_passing"] else False,
    }


def cf_quality(samples: pl.DataFrame, queries: pl.DataFrame, n_anchors: int, scale: np.ndarray,
               n_slots: int, max_realisation_error: float, random_samples: pl.DataFrame | None = None) -> dict:
    """The quality report (a flat-ish dict for DVC metrics and MLflow); ``random_samples``: the random control's."""
    out = _block(samples, max_realisation_error)
    names = feature_names(n_slots)
    cf_cols = [f"cf_{n}" for n in names]
    divs = []
    passing = samples.filter(pl.col("passes_check"))
    for _, grp in passing.group_by(["query_key"]):
        if grp.height >= 2:
            divs.append(diversity(grp.select(cf_cols).to_numpy(), scale))
    out["diversity"] = float(np.mean(divs)) if divs else float("nan")
    out["n_anchors"] = int(n_anchors)
    out["n_queries"] = queries.height
    out["valid_per_anchor"] = _share(out["n_valid"], n_anchors)
    status = queries["status"].value_counts()
    out["queries"] = {r["status"]: int(r["count"]) for r in status.iter_rows(named=True)}
    out["query_seconds_median"] = float(queries["elapsed_s"].median()) if queries.height else float("nan")
    out["rejected"] = rejection_counts(samples)
    if "projection_m" in samples.columns and passing.height:
        out["projection_m_median"] = float(passing["projection_m"].median())
    out["by_edit_kind"] = {}
    for (kind,), grp in passing.filter(pl.col("edit_kind") != "").group_by(["edit_kind"], maintain_order=True):
        out["by_edit_kind"][kind] = _block(grp, max_realisation_error)
    out["by_target_class"] = {}
    cn = class_names()
    for (t,), grp in samples.group_by(["target_class"], maintain_order=True):
        blk = _block(grp, max_realisation_error)
        qt = queries.filter(pl.col("target_class") == t)
        blk["queries"], blk["queries_found"] = qt.height, int((qt["status"] == "found").sum())
        out["by_target_class"][cn[int(t)]] = blk
    if random_samples is not None:
        out["random_control"] = random_control_quality(random_samples)
    return out


def _random_block(df: pl.DataFrame) -> dict:
    realised = df.filter(pl.col("status") == "realised")
    changed = realised.filter(pl.col("decision_changed"))
    same = changed.filter(pl.col("expert_class") == pl.col("cf_expert_class"))
    return {"n_controls": df.height, "n_drawn": df.filter(pl.col("status") != "not_drawn").height,
            "n_realised": realised.height, "n_decision_changed": changed.height,
            "decision_changed_share": _share(changed.height, realised.height),
            "same_class_as_cf_share": _share(same.height, realised.height)}


def random_control_quality(random_samples: pl.DataFrame) -> dict:
    """The random-edit control's counts: overall, the expert's classes and per edit kind of the CF it controls."""
    out = _random_block(random_samples)
    realised = random_samples.filter(pl.col("status") == "realised")
    cn = class_names()
    out["expert_classes"] = {cn[c]: int((realised["expert_class"] == c).sum()) for c in range(len(cn))}
    out["attempts_median"] = float(random_samples["attempts"].median()) if random_samples.height else float("nan")
    out["by_edit_kind"] = {kind: _random_block(grp) for (kind,), grp in
                           random_samples.group_by(["cf_edit_kind"], maintain_order=True)}
    return out


def rejection_reason(reason: str) -> str:
    """The category of a CF's check failure (not_realisable, student, surplus, duplicate, constraint)."""
    if reason.startswith("not realisable"):
        return "not_realisable"
    if reason.startswith("student"):
        return "student"
    if reason.startswith("surplus"):
        return "surplus"
    if reason.startswith("duplicate"):
        return "duplicate"
    return "constraint"


def rejection_counts(samples: pl.DataFrame) -> dict[str, int]:
    """How many CFs failed their check, by :func:`rejection_reason`."""
    out: dict[str, int] = {}
    for r in samples.filter(~pl.col("passes_check"))["check_reason"].to_list():
        k = rejection_reason(r)
        out[k] = out.get(k, 0) + 1
    return out


def flat_metrics(report: dict, prefix: str = "cf") -> dict[str, float]:
    """Scalars only, dotted names: for MLflow."""
    flat = {}
    for k, v in report.items():
        if isinstance(v, dict):
            for k2, v2 in flat_metrics(v, f"{prefix}.{k}").items():
                flat[k2] = v2
        elif isinstance(v, (int, float)) and not (isinstance(v, float) and math.isnan(v)):
            flat[f"{prefix}.{k}"] = float(v)
    return flat
