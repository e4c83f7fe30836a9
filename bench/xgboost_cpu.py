"""xgboost-cpu against xgboost: the student trained by the project's own ``train_student`` in each, compared bit for bit.

    /venv/with/xgboost/bin/python     bench/xgboost_cpu.py fit A.npz   # each a venv of this project (scripts/setup.sh)
    /venv/with/xgboost-cpu/bin/python bench/xgboost_cpu.py fit B.npz
    python bench/xgboost_cpu.py compare A.npz B.npz [bench/results/xgboost_cpu.json]

Two cases, each trained with ``pipelines.student.model.train_student`` and queried with ``predict_proba``
and ``predict``:

* ``replay``: the observations of the recorded smoke step-1 states (tests/data/expert_replay.pkl.gz)
  labelled with the expert's action class, the student's params of params.yaml's default profile;
  queried on those rows and on 5,000 synthetic observations (the kind of rows DiCE asks about);
* ``synthetic``: tests/test_student.py's case (2,000 synthetic observations and their rule labels,
  40 trees of depth 5), queried on 800 others.

``compare`` exits 1 unless the model JSON (``save_raw("json")``, schema attributes included), the
probabilities and the predicted classes are identical to the byte.
"""

from __future__ import annotations

import hashlib
import importlib.metadata as md
import json
import os
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def _dists() -> dict[str, str]:
    out = {}
    for name in ("xgboost", "xgboost-cpu", "nvidia-nccl-cu12", "dice-ml"):
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            pass
    return out


def _cases():
    import polars as pl

    from pipelines.observe.observe import observe
    from pipelines.observe.params import ObserveParams
    from pipelines.observe.schema import feature_names
    from pipelines.observe.synthetic import random_observations, rule_label
    from pipelines.params import load_params
    from pipelines.student.params import StudentParams
    from tests.expert_replay import load

    params = load_params(REPO / "params.yaml")
    names = list(feature_names(params.observe.n_slots))
    rows, labels = [], []
    for r in load()["routes"]:
        for state, _memory, want in r["frames"]:
            rows.append(observe(state, r["plan"], params.observe).features.astype(np.float64))
            labels.append(want["action_class"])
    X = np.stack(rows)
    queries = np.concatenate([X, random_observations(5000, 7, params.observe)])
    yield "replay", pl.DataFrame(X, schema=names), np.asarray(labels), params.student, queries, params.observe.n_slots

    op = ObserveParams(n_slots=4)
    tr = random_observations(2000, 0, op)
    yield ("synthetic", pl.DataFrame(tr, schema=list(feature_names(4))), rule_label(tr, op),
           StudentParams(n_estimators=40, max_depth=5), random_observations(800, 1, op), 4)


def fit(out: str) -> None:
    """Train the student of every case in this interpreter's xgboost; save its model bytes and its answers."""
    sys.path.insert(0, str(REPO))
    import pandas as pd
    import xgboost

    from pipelines.observe.schema import feature_names
    from pipelines.student.model import train_student

    import pipelines

    from bench.host import shown_path

    def in_venv(path: str) -> str:  # where in the environment, not where the environment happened to be
        return "<venv>/" + os.path.relpath(path, sys.prefix)

    arrays, doc = {}, {"python": in_venv(sys.executable), "distributions": _dists(), "xgboost_module": xgboost.__version__,
                       "xgboost_file": in_venv(xgboost.__file__), "pipelines_file": shown_path(pipelines.__file__)}
    for name, table, y, sp, queries, n_slots in _cases():
        model = train_student(table, y, sp, n_slots=n_slots)
        q = pd.DataFrame(queries, columns=list(feature_names(n_slots)))
        raw = bytes(model.get_booster().save_raw("json"))
        arrays[f"{name}_model"] = np.frombuffer(raw, np.uint8)
        arrays[f"{name}_proba"] = model.predict_proba(q)
        arrays[f"{name}_pred"] = model.predict(q)
        doc[name] = {"train_rows": int(len(y)), "queries": int(len(queries)), "classes": np.bincount(y, minlength=3).tolist(),
                     "model_sha256": hashlib.sha256(raw).hexdigest(),
                     "proba_sha256": hashlib.sha256(arrays[f"{name}_proba"].tobytes()).hexdigest(),
                     "proba_dtype": str(arrays[f"{name}_proba"].dtype)}
    np.savez(out, meta=json.dumps(doc), **arrays)
    print(json.dumps(doc, indent=1))


def compare(a: str, b: str, out: str | None = None) -> None:
    """Exit 1 unless both runs made the same models, probabilities and classes, to the byte."""
    da, db = np.load(a), np.load(b)
    ma, mb = json.loads(str(da["meta"])), json.loads(str(db["meta"]))
    result = {"what": __doc__.split("\n")[0], "a": ma, "b": mb, "cases": {}}
    same_all = True
    for case in ("replay", "synthetic"):
        pa, pb = da[f"{case}_proba"], db[f"{case}_proba"]
        r = {"model_bytes_identical": bool(np.array_equal(da[f"{case}_model"], db[f"{case}_model"])),
             "proba_bytes_identical": pa.dtype == pb.dtype and pa.tobytes() == pb.tobytes(),
             "proba_max_abs_diff": float(np.max(np.abs(pa.astype(np.float64) - pb.astype(np.float64)))),
             "pred_identical": bool(np.array_equal(da[f"{case}_pred"], db[f"{case}_pred"])),
             "queries": int(len(pa))}
        r["identical"] = r["model_bytes_identical"] and r["proba_bytes_identical"] and r["pred_identical"]
        same_all &= r["identical"]
        result["cases"][case] = r
        print(f"{case}: {r}")
    result["identical"] = same_all
    print(f"{ma['distributions']} vs {mb['distributions']}: {'identical' if same_all else 'DIFFERENT'}")
    if out:
        Path(out).write_text(json.dumps(result, indent=1) + "\n")
    sys.exit(0 if same_all else 1)


if __name__ == "__main__":
    {"fit": fit, "compare": compare}[sys.argv[1]](*sys.argv[2:])
