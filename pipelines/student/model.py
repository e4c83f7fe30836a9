"""The student pi^T: an XGBoost classifier of the expert's action class from the filtered observation.

The model file is XGBoost's own JSON with the observation schema stored in the
booster's attributes, so a model trained on another observation schema is refused
on load with the columns that differ, rather than silently mis-reading inputs.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import polars as pl

from pipelines.expert import ActionClass
from pipelines.files import atomic_path
from pipelines.observe.schema import SCHEMA_VERSION, feature_names
from pipelines.student.params import StudentParams


def class_names() -> tuple[str, ...]:
    """Names of the action classes by index (the expert's ActionClass: 0 GO, 1 SLOW, 2 STOP)."""
    return tuple(m.name for m in sorted(ActionClass, key=int))


class StudentSchemaError(ValueError):
    """A student model whose input columns are not the current observation schema."""


def split_routes(route_ids: pl.Series, towns: pl.Series, fraction: float, seed: int) -> set[str]:
    """Validation routes: a seeded ``fraction`` of each town's routes (at least one, never all)."""
    rng = np.random.default_rng(seed)
    pairs = pl.DataFrame({"route_id": route_ids, "town": towns}).unique().sort(["town", "route_id"])
    val = set()
    for (town,), grp in pairs.group_by(["town"], maintain_order=True):
        ids = grp["route_id"].to_list()
        if len(ids) < 2:
            continue
        n = min(max(1, int(round(fraction * len(ids)))), len(ids) - 1)
        val.update(rng.choice(ids, size=n, replace=False).tolist())
    if not val:
        raise ValueError("need at least two routes in some town to hold routes out for validation")
    return val


def to_pandas_features(df: pl.DataFrame | pd.DataFrame, names: tuple[str, ...]) -> pd.DataFrame:
    """Feature block as a numpy-backed pandas frame (DiCE and XGBoost both want that)."""
    if isinstance(df, pl.DataFrame):
        return pd.DataFrame(df.select(list(names)).to_numpy().astype(np.float64), columns=list(names))
    return pd.DataFrame(df[list(names)].to_numpy(dtype=np.float64), columns=list(names))


def train_student(table: pl.DataFrame, labels: np.ndarray, params: StudentParams, n_slots: int = 4):
    """Fit the classifier on all rows of ``table`` (its feature columns) against ``labels`` (int class)."""
    from xgboost import XGBClassifier

    names = feature_names(n_slots)
    X = to_pandas_features(table, names)
    y = np.asarray(labels, dtype=np.int64)
    n_classes = len(class_names())
    if y.min() < 0 or y.max() >= n_classes:
        raise ValueError(f"action classes must be in 0..{n_classes - 1}, got {sorted(set(y.tolist()))}")
    present = np.unique(y)
    counts = np.bincount(y, minlength=n_classes).astype(np.float64)
    if params.balance_classes:
        w = np.where(counts > 0, len(y) / (len(present) * np.maximum(counts, 1)), 0.0)
        weights = w[y]
    else:
        weights = np.ones(len(y))
    missing = np.flatnonzero(counts == 0)
    if len(missing):  # keep the model 3-class (a class the logs never show gets weight-0 placeholder rows)
        X = pd.concat([X, X.iloc[[0] * len(missing)]], ignore_index=True)
        y = np.concatenate([y, missing])
        weights = np.concatenate([weights, np.zeros(len(missing))])
    model = XGBClassifier(
        n_estimators=params.n_estimators, max_depth=params.max_depth, learning_rate=params.learning_rate,
        subsample=params.subsample, colsample_bytree=params.colsample_bytree, min_child_weight=params.min_child_weight,
        objective="multi:softprob", num_class=n_classes, tree_method="hist", n_jobs=params.n_jobs,
        random_state=params.seed, eval_metric="mlogloss",
    )
    model.fit(X, y, sample_weight=weights)
    booster = model.get_booster()
    booster.set_attr(cfd_schema=SCHEMA_VERSION, cfd_features=json.dumps(list(names)), cfd_classes=json.dumps(list(class_names())))
    return model


def save_student(model, path: Path) -> None:
    """Write the student model (XGBoost JSON with its schema attributes) atomically."""
    with atomic_path(path, keep_suffix=True) as tmp:  # the temporary name keeps the suffix: xgboost picks the format from it
        model.save_model(str(tmp))


def load_student(path: Path, n_slots: int = 4, nthread: int = 1):
    """Load a model and check that it was trained on this observation schema.

    ``nthread`` 1 by default: stages run one student per worker process, and XGBoost's default
    (every core) made a 300-row predict 7x slower here (36 ms vs 4.9 ms, DiCE's batch size)."""
    from xgboost import XGBClassifier

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"student model {path} does not exist")
    model = XGBClassifier()
    model.load_model(str(path))
    check_student_schema(model, n_slots, str(path))
    return _with_threads(model, nthread)


def student_from_raw(raw: bytes, nthread: int = 1):
    """A model from ``Booster.save_raw("json")`` bytes (a DiCE worker gets the student this way)."""
    from xgboost import XGBClassifier

    model = XGBClassifier()
    model.load_model(bytearray(raw))
    return _with_threads(model, nthread)


def _with_threads(model, nthread: int):
    model.set_params(n_jobs=nthread)
    model.get_booster().set_param({"nthread": nthread})
    return model


def check_student_schema(model, n_slots: int, source: str) -> None:
    """Refuse a model trained on another observation schema, naming the columns that differ."""
    booster = model.get_booster()
    expected = list(feature_names(n_slots))
    got = booster.attr("cfd_features")
    if got is None:
        raise StudentSchemaError(f"{source}: the model carries no observation schema (not trained by this project)")
    got = json.loads(got)
    if booster.attr("cfd_schema") != SCHEMA_VERSION or got != expected:
        missing = [c for c in expected if c not in got]
        extra = [c for c in got if c not in expected]
        raise StudentSchemaError(
            f"{source}: trained on observation schema {booster.attr('cfd_schema')} with {len(got)} features, "
            f"expected {SCHEMA_VERSION} with {len(expected)}; missing {missing[:6]}, unexpected {extra[:6]}"
            + ("" if missing or extra else "; same columns in another order"))


def fidelity(y_true: np.ndarray, y_pred: np.ndarray, names: tuple[str, ...] | None = None) -> dict:
    """Accuracy, macro-F1, per-class precision/recall/F1/support and the confusion matrix (rows = expert)."""
    names = names or class_names()
    k = len(names)
    y_true = np.asarray(y_true, dtype=np.int64)
    y_pred = np.asarray(y_pred, dtype=np.int64)
    cm = np.zeros((k, k), dtype=np.int64)
    np.add.at(cm, (y_true, y_pred), 1)
    per_class = {}
    f1s = []
    for i, n in enumerate(names):
        tp = cm[i, i]
        prec = tp / cm[:, i].sum() if cm[:, i].sum() else 0.0
        rec = tp / cm[i].sum() if cm[i].sum() else 0.0
        f1 = 2 * prec * rec / (prec + rec) if prec + rec else 0.0
        per_class[n] = {"precision": float(prec), "recall": float(rec), "f1": float(f1), "support": int(cm[i].sum())}
        if cm[i].sum():  # macro over the classes that occur
            f1s.append(f1)
    return {"accuracy": float(np.trace(cm) / max(cm.sum(), 1)), "macro_f1": float(np.mean(f1s)) if f1s else 0.0,
            "n": int(cm.sum()), "per_class": per_class, "confusion": cm.tolist(), "classes": list(names)}
