"""The experiment's report: Tables 1 and 2, paired comparisons of the arms, data sizes, figures, headline metrics.

    python -m flows.report

Reads ``data/eval/<town>/expert/<set>/results.json`` (the expert's rows),
``data/eval_learner/<policy>/<town>/learner/<set>/results.json`` for ``pretrained`` and every
``<arm>_s<seed>`` of ``finetune.arms`` x ``finetune.seeds`` (each route's traffic seed from
``routes/<id>/meta.json``), each arm's ``data/learner/<arm>_s<seed>/metrics.json`` and
``data/cf_report/quality.json``; ``<town>`` is ``evaluate.town`` or the held-out town. Writes
under ``data/report/``:

* ``results.md``: the results page (:mod:`pipelines.report.page`): the run, the route-level comparisons
  (primary), the power for ``report.target_difference`` from the run's own variance components and
  its calculation, the pair-level comparisons (secondary), Tables 1 and 2 with every route set its own
  rows, the data and CF dose, the class mix per arm and validation metrics (seed means), and what the
  result does not cover; a committed run's page is what the README links to;
* ``table1.md`` (DS / RC / IS, mean ± half-width of the t interval over routes, per policy and
  route set, then per seed), ``table2.md`` (infractions per km, bootstrap intervals),
  ``what_it_hits.md`` (each policy's collisions by partner and geometry, from their causes),
  ``policies.csv`` (every row of :func:`~pipelines.report.tables.policy_rows`: families, then
  each seed alone);
* ``comparisons.json`` / ``comparisons.md``: paired DS tests (``report.comparisons``) per route set,
  the route as the unit (``by_route``: each route's seeds averaged) and over (route, seed) pairs
  (``by_pair``), with half-width, detectable difference, power for the target and routes needed, and
  the variance components (``variance``);
* ``data_sizes.json``: frames by origin, budget, k and CF share per fine-tuned policy, CF validity, the CF
  dose (valid CFs available and used), the class mix per arm, the pre-trained checkpoints used;
* ``ds_by_policy.csv`` and ``infractions_by_policy.csv`` (DVC plots), ``figures/*.png``;
* ``metrics.json`` (DVC metrics): DS / RC / IS per policy and route set, and per comparison and route
  set the route-level DS difference, interval, p, power and routes needed, then the pair-level ones.

MLflow: one parent run in the ``cf-driver`` experiment with a nested run per policy, and under
each arm a nested run per seed.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from prefect import flow

from flows.common import DATA, load, mlflow_run, run_cli, save_figure, write_csv, write_json, write_text

REPORT_ROOT = DATA / "report"
EVAL_ROOT = DATA / "eval"
EVAL_LEARNER_ROOT = DATA / "eval_learner"
LEARNER_ROOT = DATA / "learner"
QUALITY = DATA / "cf_report" / "quality.json"
EXPERIMENT = "cf-driver"


def policy_roots(params) -> list[tuple[str, Path]]:
    """(policy, directory holding its ``<set>/results.json``) of every policy of the experiment, in report order."""
    town = params.evaluate.town or params.towns.test
    roots = [("expert", EVAL_ROOT / town / "expert"), ("pretrained", EVAL_LEARNER_ROOT / "pretrained" / town / "learner")]
    fp = params.finetune
    for arm in fp.arms:
        for seed in fp.seeds:
            name = f"{arm}_s{seed}"
            roots.append((name, EVAL_LEARNER_ROOT / name / town / "learner"))
    return roots


def read_policy(policy: str, root: Path) -> list[tuple[str, dict, dict[str, int]]]:
    """``(policy, results document, {route id: traffic seed})`` per route set under ``root``."""
    files = sorted(Path(root).glob("*/results.json"))
    if not files:
        raise FileNotFoundError(f"{root}: no <route set>/results.json for policy {policy} (run its evaluation first)")
    out = []
    for f in files:
        doc = json.loads(f.read_text())
        seeds = {}
        for r in doc["_checkpoint"]["records"]:
            meta = f.parent / "routes" / str(r["route_id"]) / "meta.json"
            if meta.exists():
                seeds[str(r["route_id"])] = int(json.loads(meta.read_text())["seed"])
        out.append((policy, doc, seeds))
    return out


def clean(obj):
    """JSON without NaN / inf (null instead): strict readers and DVC take it."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if hasattr(obj, "item"):  # numpy scalars
        return clean(obj.item())
    return obj


def ds_figure(ds_rows):
    """DS per policy (families) and route set, with the t intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    policies = list(dict.fromkeys(ds_rows["policy"].to_list()))
    sets = list(dict.fromkeys(ds_rows["route_set"].to_list()))
    fig, ax = plt.subplots(figsize=(1.6 + 1.4 * len(policies), 3.6))
    width = 0.8 / max(1, len(sets))
    for j, route_set in enumerate(sets):
        sub = {r["policy"]: r for r in ds_rows.filter(ds_rows["route_set"] == route_set).iter_rows(named=True)}
        x = np.arange(len(policies)) + (j - (len(sets) - 1) / 2) * width
        mean = np.array([sub[p]["DS"] if p in sub else np.nan for p in policies], float)
        low = np.array([sub[p]["low"] if p in sub and sub[p]["low"] is not None else np.nan for p in policies], float)
        high = np.array([sub[p]["high"] if p in sub and sub[p]["high"] is not None else np.nan for p in policies], float)
        err = np.vstack([np.nan_to_num(mean - low), np.nan_to_num(high - mean)])
        ax.bar(x, mean, width, yerr=err, capsize=3, label=route_set)
    ax.set_xticks(np.arange(len(policies)), policies)
    ax.set_ylabel("driving score (95% t interval)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8, ncols=len(sets))
    fig.tight_layout()
    return fig


def infractions_figure(inf_rows):
    """Per-km rates per infraction kind and policy (families, all routes), bootstrap intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from pipelines.report.tables import INFRACTION_LABELS

    policies = list(dict.fromkeys(inf_rows["policy"].to_list()))
    kinds = [k for k in INFRACTION_LABELS if k in set(inf_rows["infraction"].to_list())]
    fig, ax = plt.subplots(figsize=(2 + 1.1 * len(kinds), 3.6))
    width = 0.8 / max(1, len(policies))
    for j, policy in enumerate(policies):
        sub = {r["infraction"]: r for r in inf_rows.filter(inf_rows["policy"] == policy).iter_rows(named=True)}
        x = np.arange(len(kinds)) + (j - (len(policies) - 1) / 2) * width
        val = np.array([sub[k]["per_km"] if sub[k]["per_km"] is not None else np.nan for k in kinds], float)
        low = np.array([sub[k]["low"] if sub[k]["low"] is not None else np.nan for k in kinds], float)
        high = np.array([sub[k]["high"] if sub[k]["high"] is not None else np.nan for k in kinds], float)
        err = np.vstack([np.nan_to_num(np.clip(val - low, 0, None)), np.nan_to_num(np.clip(high - val, 0, None))])
        ax.bar(x, np.nan_to_num(val), width, yerr=err, capsize=2, label=policy)
    ax.set_xticks(np.arange(len(kinds)), [INFRACTION_LABELS[k] for k in kinds], rotation=30, ha="right")
    ax.set_ylabel("per km driven (95% bootstrap)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _save(fig, path: Path) -> None:
    save_figure(fig, path, dpi=100)


def _finite(d: dict) -> dict[str, float]:
    return {k: float(v) for k, v in d.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))}


def log_mlflow(params, rows, comps: dict, metrics: dict, files: list[Path]) -> str:
    """One parent run in ``cf-driver``; a nested run per policy (the "all" row), under each arm one per seed."""
    import mlflow

    from pipelines.report.experiment import family_rows, parse_policy
    from pipelines.report.tables import ALL_ROUTES

    fp, rp = params.finetune, params.report
    all_rows = {r["policy"]: r for r in rows.filter(rows["route_set"] == ALL_ROUTES).iter_rows(named=True)}
    by_set = {}
    for r in rows.iter_rows(named=True):
        if r["route_set"] != ALL_ROUTES:
            by_set.setdefault(r["policy"], {}).update({f"{r['route_set']}.{k}": r[k] for k in ("DS", "RC", "IS")})

    def policy_metrics(name: str) -> dict[str, float]:
        r = all_rows[name]
        keep = {k: v for k, v in r.items() if k not in ("policy", "route_set")}
        return _finite({**keep, **by_set.get(name, {})})

    town = params.evaluate.town or params.towns.test
    with mlflow_run(EXPERIMENT, f"experiment/{params.profile}", tags={"stage": "report", "profile": params.profile,
                                                                        "town": town}) as parent:
        mlflow.log_params({"arms": ",".join(fp.arms), "seeds": ",".join(map(str, fp.seeds)), "town": town,
                           "budget": fp.budget, "cf_share": fp.cf_share, "steps": fp.steps, "level": rp.level})
        for name, c in comps.items():
            for route_set, e in c["by_route_set"].items():
                for unit in ("by_route", "by_pair"):
                    if e[unit] is not None:
                        mlflow.log_metrics({f"{name}.{route_set}.{unit}.{k}": v for k, v in _finite(e[unit]).items()})
        for f in files:
            if f.exists():
                mlflow.log_artifact(str(f), artifact_path="figures" if f.suffix == ".png" else None)
        fams = family_rows(rows)
        for policy in fams.filter(fams["route_set"] == ALL_ROUTES)["policy"].to_list():
            with mlflow.start_run(run_name=policy, nested=True, tags={"policy": policy, "kind": "policy"}):
                mlflow.log_metrics(policy_metrics(policy))
                for seeded in [p for p in all_rows if parse_policy(p)[1] is not None and parse_policy(p)[0] == policy]:
                    seed = parse_policy(seeded)[1]
                    with mlflow.start_run(run_name=seeded, nested=True,
                                          tags={"policy": policy, "arm": policy, "seed": str(seed), "kind": "seed"}):
                        mlflow.log_params({"arm": policy, "seed": seed})
                        mlflow.log_metrics(policy_metrics(seeded))
        return parent.info.run_id


@flow(name="report")
def report_flow(profile: str | None = None, mlflow: bool = True) -> dict:
    """Read every evaluation of the experiment and write the report; returns the headline metrics."""
    from pipelines.report import experiment as ex
    from pipelines.report.page import results_markdown
    from pipelines.report.tables import (collision_rows, collisions_markdown, comparisons_markdown, table1_markdown,
                                         table2_markdown)

    params = load(profile)
    rp = params.report
    entries = [e for policy, root in policy_roots(params) for e in read_policy(policy, root)]
    records = ex.collect(entries)
    rows = ex.report_rows(records, rp.level, rp.n_boot, rp.seed)
    fams = ex.family_rows(rows)
    seeded = rows.filter(rows["policy"].str.contains(r"_s\d+$"))
    comps = ex.comparisons(records, rp.comparisons, rp.level, rp.power, rp.target_difference)
    arm_metrics = {}
    for arm in params.finetune.arms:
        for seed in params.finetune.seeds:
            path = LEARNER_ROOT / f"{arm}_s{seed}" / "metrics.json"
            if not path.exists():
                raise FileNotFoundError(f"{path} does not exist: fine-tune {arm} seed {seed} first")
            arm_metrics[f"{arm}_s{seed}"] = json.loads(path.read_text())
    quality = json.loads(QUALITY.read_text()) if QUALITY.exists() else None
    sizes = ex.data_sizes(arm_metrics, quality, params.finetune.cf_share)
    metrics = ex.headline(rows, comps)

    out = REPORT_ROOT
    (out / "figures").mkdir(parents=True, exist_ok=True)
    level = f"{rp.level:.0%}"
    t1 = (f"# Table 1: driving score, route completion, infraction score\n\nmean ± half-width of the {level} t interval "
          f"over routes (a route's seeds averaged)\n\n{table1_markdown(fams)}")
    if seeded.height:
        t1 += f"\n## Per seed\n\n{table1_markdown(seeded)}"
    write_text(out / "table1.md", t1)
    write_text(out / "table2.md", f"# Table 2: infractions per km driven\n\npooled rate [{level} bootstrap interval "
                                  f"over routes]\n\n{table2_markdown(fams)}")
    write_text(out / "what_it_hits.md", "# What each policy hits: collisions by partner and geometry\n\nfrom each "
                                        "collision's cause (partner, rear-end / side / head-on...; 'Map had it': the "
                                        "learner's object map had the partner within 2.5 m of its place in the 2 s "
                                        f"before)\n\n{collisions_markdown(collision_rows(records))}")
    write_csv(out / "policies.csv", rows)
    ds_rows, inf_rows = ex.ds_plot_rows(rows), ex.infraction_plot_rows(rows)
    write_csv(out / "ds_by_policy.csv", ds_rows)
    write_csv(out / "infractions_by_policy.csv", inf_rows)
    write_json(out / "comparisons.json", clean(comps))
    write_text(out / "comparisons.md", (
        f"# Paired comparisons of DS\n\n## The route as the unit (primary)\n\nEach route's seeds averaged, paired across "
        f"the arms by route; mean of a − b [{level} t interval]; 'Detectable': the smallest difference the paired "
        f"t-test finds with power {rp.power:.0%} at this spread and n; 'Power for {rp.target_difference:g}': its power "
        f"for the paper's gain; 'Routes for {rp.target_difference:g}': the routes the same spread needs\n\n"
        f"{comparisons_markdown(comps, 'by_route')}\n## (route, seed) pairs (secondary)\n\nEvery seed of a route a pair "
        f"of its own (the seeds share the route's traffic: too narrow by the design effect, results.md)\n\n"
        f"{comparisons_markdown(comps, 'by_pair')}"))
    fp, tp = params.finetune, params.learner.train
    run = {"title": f"Results of the experiment (profile {params.profile})", "town": params.evaluate.town or params.towns.test,
           "profile": params.profile, "arms": list(fp.arms), "seeds": list(fp.seeds), "steps": fp.steps,
           "batch_size": tp.batch_size, "lr": fp.lr}
    write_text(out / "results.md", results_markdown(run, fams, seeded, comps, sizes, arm_metrics, rp.level, rp.power,
                                                    rp.target_difference))
    write_json(out / "data_sizes.json", clean(sizes))
    _save(ds_figure(ds_rows), out / "figures" / "ds_by_policy.png")
    _save(infractions_figure(inf_rows), out / "figures" / "infractions_per_km.png")
    write_json(out / "metrics.json", clean(metrics))
    if mlflow:
        files = [out / n for n in ("results.md", "table1.md", "table2.md", "what_it_hits.md", "comparisons.md", "policies.csv",
                                   "comparisons.json", "data_sizes.json", "metrics.json")] + sorted((out / "figures").glob("*.png"))
        metrics = {**metrics, "mlflow_run_id": log_mlflow(params, rows, comps, metrics, files)}
    return metrics


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", help="params profile (default: params.yaml's 'profile')")
    ap.add_argument("--no-mlflow", action="store_true")
    args = ap.parse_args(argv)
    m = report_flow(args.profile, mlflow=not args.no_mlflow)
    print((REPORT_ROOT / "table1.md").read_text())
    print((REPORT_ROOT / "comparisons.md").read_text())
    for name, v in m.items():
        if "_vs_" in name:
            for route_set, r in v.items():
                print(f"{name} ({route_set}, {r['routes']} routes): DS difference {r['DS_diff']} [{r['low']}, {r['high']}], "
                      f"p {r['p_ttest']}, power for the target {r['power_at_target']}")


if __name__ == "__main__":
    run_cli(main)
