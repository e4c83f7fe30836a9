"""xgboost-cpu against xgboost: the same student model, to the byte, and the same predictions.

    python bench/xgboost_cpu.py data OUT.npz             # the project's venv: real observations + the student's settings
    /other/venv/bin/python bench/xgboost_cpu.py fit OUT.npz RESULT.json   # in each venv (numpy, scikit-learn, xgboost*)
    python bench/xgboost_cpu.py compare A.json B.json     # identical model JSON and predict_proba bytes?

The observations are those of the recorded smoke step-1 states (tests/data/expert_replay.pkl.gz), labelled
with the expert's action class, weighted as ``train_student`` weights them; the classifier is built with
``train_student``'s own arguments (the student's params as in params.yaml's default profile).
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def data(out: str) -> None:
    """Observations, labels, weights and the classifier's arguments, from the project's own code."""
    sys.path.insert(0, str(REPO))
    from pipelines.observe.observe import observe
    from pipelines.params import load_params
    from tests.expert_replay import load

    params = load_params(REPO / "params.yaml")
    rows, labels = [], []
    for r in load()["routes"]:
        for state, _memory, want in r["frames"]:
            rows.append(observe(state, r["plan"], params.observe).features.astype(np.float64))
            labels.append(want["action_class"])
    X, y = np.stack(rows), np.asarray(labels, dtype=np.int64)
    counts = np.bincount(y, minlength=3).astype(np.float64)
    w = np.where(counts > 0, len(y) / (len(np.unique(y)) * np.maximum(counts, 1)), 0.0)[y]
    sp = params.student
    kwargs = dict(n_estimators=sp.n_estimators, max_depth=sp.max_depth, learning_rate=sp.learning_rate,
                  subsample=sp.subsample, colsample_bytree=sp.colsample_bytree, min_child_weight=sp.min_child_weight,
                  objective="multi:softprob", num_class=3, tree_method="hist", n_jobs=sp.n_jobs, random_state=sp.seed,
                  eval_metric="mlogloss")
    np.savez(out, X=X, y=y, w=w, kwargs=json.dumps(kwargs))
    print(f"{out}: {X.shape[0]} rows x {X.shape[1]} features, classes {np.bincount(y).tolist()}")


def fit(npz: str, out: str) -> None:
    """Train the classifier in this interpreter's xgboost; write hashes of its model and predictions."""
    import importlib.metadata as md

    import xgboost
    from xgboost import XGBClassifier

    d = np.load(npz)
    model = XGBClassifier(**json.loads(str(d["kwargs"])))
    model.fit(d["X"], d["y"], sample_weight=d["w"])
    raw = bytes(model.get_booster().save_raw("json"))
    proba = model.predict_proba(d["X"]).astype(np.float32)
    dist = [n for n in ("xgboost", "xgboost-cpu") if _installed(md, n)]
    doc = {"distribution": dist, "version": xgboost.__version__, "model_sha256": hashlib.sha256(raw).hexdigest(),
           "proba_sha256": hashlib.sha256(proba.tobytes()).hexdigest(), "rows": int(len(d["y"])),
           "accuracy_on_train": float((proba.argmax(1) == d["y"]).mean())}
    Path(out).write_text(json.dumps(doc, indent=1))
    print(json.dumps(doc))


def _installed(md, name: str) -> bool:
    try:
        md.version(name)
        return True
    except md.PackageNotFoundError:
        return False


def compare(a: str, b: str) -> None:
    """Exit 1 unless both runs made the same model and the same predictions."""
    da, db = json.loads(Path(a).read_text()), json.loads(Path(b).read_text())
    same = da["model_sha256"] == db["model_sha256"] and da["proba_sha256"] == db["proba_sha256"]
    print(f"{da['distribution']} {da['version']} vs {db['distribution']} {db['version']}: "
          f"{'identical model and predictions' if same else 'DIFFERENT'}")
    sys.exit(0 if same else 1)


if __name__ == "__main__":
    {"data": data, "fit": fit, "compare": compare}[sys.argv[1]](*sys.argv[2:])
