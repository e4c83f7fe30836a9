"""The XGBoost student: training, held-out routes, fidelity metrics, schema-checked model files."""

import numpy as np
import pandas as pd
import polars as pl
import pytest

from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import feature_names
from pipelines.observe.synthetic import random_observations, rule_label
from pipelines.student.model import (
    StudentSchemaError, fidelity, load_student, save_student, split_routes, train_student,
)
from pipelines.student.params import StudentParams

FAST = StudentParams(n_estimators=40, max_depth=5)


def _table(n, seed, n_slots=4):
    X = random_observations(n, seed, ObserveParams(n_slots=n_slots))
    return pl.DataFrame(X, schema=list(feature_names(n_slots))), rule_label(X, ObserveParams(n_slots=n_slots))


def test_student_learns_a_known_rule_and_reports_fidelity():
    tr, y = _table(2000, 0)
    va, yv = _table(800, 1)
    m = train_student(tr, y, FAST)
    rep = fidelity(yv, m.predict(pd.DataFrame(va.to_numpy().astype(np.float64), columns=va.columns)))
    assert rep["accuracy"] > 0.9 and rep["macro_f1"] > 0.85
    assert np.array(rep["confusion"]).sum() == 800 and set(rep["per_class"]) == {"GO", "SLOW", "STOP"}


def test_fidelity_numbers_on_a_hand_example():
    rep = fidelity(np.array([0, 0, 1, 2, 2, 2]), np.array([0, 1, 1, 2, 2, 0]))
    assert rep["confusion"] == [[1, 1, 0], [0, 1, 0], [1, 0, 2]]
    assert rep["accuracy"] == pytest.approx(4 / 6)
    assert rep["per_class"]["STOP"] == {"precision": 1.0, "recall": pytest.approx(2 / 3), "f1": pytest.approx(0.8), "support": 3}
    assert rep["per_class"]["GO"]["precision"] == pytest.approx(0.5)


def test_validation_routes_are_held_out_per_town_and_seeded():
    rid = pl.Series([f"T{t}_r{i}" for t in range(2) for i in range(10)] + ["T9_only"])
    town = pl.Series([f"T{t}" for t in range(2) for i in range(10)] + ["T9"])
    val = split_routes(rid, town, 0.2, seed=3)
    assert val == split_routes(rid, town, 0.2, seed=3)
    assert sum(v.startswith("T0") for v in val) == 2 and sum(v.startswith("T1") for v in val) == 2
    assert "T9_only" not in val  # a town's only route stays in training


def test_model_file_round_trip_and_other_schema_is_refused(tmp_path):
    tr, y = _table(600, 2)
    m = train_student(tr, y, FAST)
    path = tmp_path / "student.json"
    save_student(m, path)
    back = load_student(path)
    X = pd.DataFrame(tr.to_numpy().astype(np.float64), columns=tr.columns)
    assert (back.predict(X) == m.predict(X)).all()
    tr3, y3 = _table(600, 2, n_slots=3)
    save_student(train_student(tr3, y3, FAST, n_slots=3), tmp_path / "three.json")
    with pytest.raises(StudentSchemaError, match=r"three\.json: trained on observation schema .* 26 features, expected .* 32"):
        load_student(tmp_path / "three.json")
    with pytest.raises(ValueError, match="action classes must be in 0..2"):
        train_student(tr, np.full(len(y), 5), FAST)
