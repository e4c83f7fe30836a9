"""Step 1-2: the XGBoost student pi^T, trained on the training towns' observations, validated on unseen routes.

    python -m flows.student [--profile smoke]

Writes ``data/student/student.json`` (XGBoost JSON carrying the observation schema),
``data/student/fidelity.json`` (DVC metrics: accuracy, macro-F1, per-class P/R/F1,
confusion matrix, the validation routes), ``data/student/confusion.csv`` (DVC plot
data: one row per validation frame, expert vs student class) and logs the same to MLflow.
"""

from __future__ import annotations

import argparse
import time

from prefect import flow

from flows.common import DATA, load, mlflow_run, run_cli, write_csv, write_json
from flows.observe import OBS_ROOT

STUDENT_ROOT = DATA / "student"


@flow(name="student")
def student_flow(profile: str | None = None) -> dict:
    import polars as pl

    from flows.observe import read_observation_tables
    from pipelines.observe.schema import feature_names
    from pipelines.student.model import class_names, fidelity, save_student, split_routes, to_pandas_features, train_student

    params = load(profile)
    obs, sp = params.observe, params.student
    names = feature_names(obs.n_slots)
    table = read_observation_tables(OBS_ROOT, params.towns.train, obs.n_slots)
    val_routes = split_routes(table["route_id"], table["town"], sp.val_route_fraction, sp.seed)
    is_val = table["route_id"].is_in(sorted(val_routes))
    train, val = table.filter(~is_val), table.filter(is_val)
    t0 = time.perf_counter()
    model = train_student(train, train["action_class"].to_numpy(), sp, obs.n_slots)
    train_s = time.perf_counter() - t0
    pred = model.predict(to_pandas_features(val, names))
    rep = fidelity(val["action_class"].to_numpy(), pred)
    rep.update({
        "train_frames": train.height, "val_frames": val.height, "train_routes": train["route_id"].n_unique(),
        "val_routes": sorted(val_routes), "train_seconds": train_s,
        "meets_floor": bool(rep["accuracy"] >= sp.min_accuracy and rep["macro_f1"] >= sp.min_macro_f1),
        "floor": {"accuracy": sp.min_accuracy, "macro_f1": sp.min_macro_f1},
    })
    train_pred = model.predict(to_pandas_features(train, names))
    rep["train_accuracy"] = float((train_pred == train["action_class"].to_numpy()).mean())
    imp = model.get_booster().get_score(importance_type="gain")
    rep["top_features"] = dict(sorted(imp.items(), key=lambda kv: -kv[1])[:10])
    STUDENT_ROOT.mkdir(parents=True, exist_ok=True)
    save_student(model, STUDENT_ROOT / "student.json")
    write_json(STUDENT_ROOT / "fidelity.json", rep)
    cn = class_names()
    plot = pl.DataFrame({"route_id": val["route_id"], "frame": val["frame"],
                         "expert": [cn[i] for i in val["action_class"].to_list()], "student": [cn[int(i)] for i in pred]})
    write_csv(STUDENT_ROOT / "confusion.csv", plot)
    with mlflow_run("student", f"student-{params.profile}", {"stage": "student", "profile": params.profile}):
        import mlflow

        mlflow.log_params({f"student.{k}": v for k, v in sp.model_dump().items()})
        mlflow.log_params({"observe.n_slots": obs.n_slots, "observe.sensor_range": obs.sensor_range,
                           "train_frames": train.height, "val_frames": val.height})
        metrics = {"accuracy": rep["accuracy"], "macro_f1": rep["macro_f1"], "train_accuracy": rep["train_accuracy"]}
        for c, m in rep["per_class"].items():
            metrics.update({f"{c}.precision": m["precision"], f"{c}.recall": m["recall"], f"{c}.f1": m["f1"]})
        mlflow.log_metrics(metrics)
        mlflow.log_artifact(str(STUDENT_ROOT / "fidelity.json"))
        mlflow.log_artifact(str(STUDENT_ROOT / "student.json"))
    if not rep["meets_floor"]:
        print(f"warning: student fidelity below the floor: accuracy {rep['accuracy']:.3f}, macro-F1 {rep['macro_f1']:.3f}")
    return rep


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile")
    args = ap.parse_args(argv)
    rep = student_flow(profile=args.profile)
    print(f"student on {len(rep['val_routes'])} unseen routes ({rep['val_frames']} frames): accuracy {rep['accuracy']:.3f}, "
          f"macro-F1 {rep['macro_f1']:.3f}; per class " + ", ".join(f"{c} F1 {m['f1']:.3f}" for c, m in rep["per_class"].items()))


if __name__ == "__main__":
    run_cli(main)
