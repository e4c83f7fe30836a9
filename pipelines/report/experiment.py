"""The experiment's report from its evaluations, as pure functions of the documents the flow reads.

Policies are named as their evaluation directories: ``expert`` (``data/eval``), ``pretrained``
and one ``<arm>_s<seed>`` per fine-tuned arm and seed (``data/eval_learner``). A policy's route
records (``results.json["_checkpoint"]["records"]``) get its ``route_set`` and a ``seed``: the
training seed of an ``<arm>_s<seed>`` policy, else the route's traffic seed
(``routes/<id>/meta.json`` "seed", the same for every policy on a route), kept as ``traffic_seed``
too. An arm's seeds are pooled into one policy named by the arm (:func:`by_family`): there the
route is the unit of :func:`~pipelines.report.tables.policy_rows`, its seeds averaged, and the
paired tests pair the (route, seed) runs of two arms.
"""

from __future__ import annotations

import math
import re

import polars as pl

from pipelines.leaderboard.outcome import INFRACTION_KEYS
from pipelines.report.stats import detectable_difference, pairs_needed
from pipelines.report.tables import ALL_ROUTES, INFRACTION_LABELS, paired_comparison, paired_route_comparison, policy_rows

SEEDED = re.compile(r"^(?P<arm>.+)_s(?P<seed>\d+)$")
DS = "score_composed"


def parse_policy(name: str) -> tuple[str, int | None]:
    """``cfdriver_s2`` -> (``cfdriver``, 2); ``expert`` -> (``expert``, None)."""
    m = SEEDED.match(name)
    return (m["arm"], int(m["seed"])) if m else (name, None)


def annotate(doc: dict, policy: str, route_seeds: dict[str, int]) -> list[dict]:
    """The route records of one results document with ``policy``, ``route_set``, ``seed`` and ``traffic_seed``."""
    route_set = doc.get("cfd", {}).get("route_set")
    if not route_set:
        raise ValueError(f"policy {policy}: a results document without cfd.route_set")
    _, seed = parse_policy(policy)
    out = []
    for r in doc["_checkpoint"]["records"]:
        rid = str(r["route_id"])
        traffic = route_seeds.get(rid)
        if seed is None and traffic is None:
            raise ValueError(f"policy {policy}: route {rid} ({route_set}) has no seed (routes/{rid}/meta.json)")
        out.append({**r, "policy": policy, "route_set": route_set, "seed": seed if seed is not None else traffic,
                    "traffic_seed": traffic})
    return out


def collect(entries) -> dict[str, list[dict]]:
    """``(policy, results document, {route id: traffic seed})`` entries -> annotated records by policy, in entry order."""
    out: dict[str, list[dict]] = {}
    for policy, doc, route_seeds in entries:
        out.setdefault(policy, []).extend(annotate(doc, policy, route_seeds))
    return out


def by_family(records: dict[str, list[dict]]) -> dict[str, list[dict]]:
    """Every ``<arm>_s<seed>`` policy's records pooled under ``<arm>``; unseeded policies as they are."""
    out: dict[str, list[dict]] = {}
    for policy, recs in records.items():
        out.setdefault(parse_policy(policy)[0], []).extend(recs)
    return out


def report_rows(records: dict[str, list[dict]], level: float = 0.95, n_boot: int = 2000, seed: int = 0) -> pl.DataFrame:
    """:func:`policy_rows` of every family (arms pooled over seeds) then of every seeded policy alone;
    ``seeds`` counts the training seeds a row pools (1 for an unseeded policy)."""
    groups = {**by_family(records), **{p: r for p, r in records.items() if parse_policy(p)[1] is not None}}
    rows = policy_rows(groups, level, n_boot, seed)
    seeds = {name: max(1, len({parse_policy(r["policy"])[1] for r in recs} - {None})) for name, recs in groups.items()}
    return rows.with_columns(pl.col("policy").replace_strict(seeds, return_dtype=pl.Int64).alias("seeds"))


def family_rows(rows: pl.DataFrame) -> pl.DataFrame:
    """The rows of the families (expert, pretrained, each arm pooled over its seeds)."""
    return rows.filter(~pl.col("policy").str.contains(r"_s\d+$"))


def comparisons(records: dict[str, list[dict]], pairs, level: float = 0.95, power: float = 0.8,
                target: float = 11.0) -> dict:
    """Paired DS tests of ``a`` vs ``b`` over the same (route, seed) pairs, per route set and over all of them.

    Each entry is :func:`~pipelines.report.tables.paired_comparison` (mean difference a - b, its t
    interval, t and Wilcoxon p) with ``half_width`` of that interval and ``detectable_difference``,
    the smallest mean difference the paired t-test at ``level`` finds with ``power`` given the
    observed spread of the differences and n pairs: what this experiment can resolve; and
    ``pairs_for_target``, the pairs the same spread needs to detect a difference of ``target``;
    ``by_route`` holds the same with the route as the unit (its seeds averaged: the conservative test).
    """
    fams = by_family(records)
    out = {}
    for a, b in pairs:
        if a not in fams or b not in fams:
            continue
        sets = sorted({r["route_set"] for r in fams[a]} | {r["route_set"] for r in fams[b]})
        by_set = {}
        for route_set in [*sets, ALL_ROUTES]:
            ra = [r for r in fams[a] if route_set in (ALL_ROUTES, r["route_set"])]
            rb = [r for r in fams[b] if route_set in (ALL_ROUTES, r["route_set"])]
            res = _resolving(paired_comparison(ra, rb, DS, level), level, power, target)
            res["by_route"] = _resolving(paired_route_comparison(ra, rb, DS, level), level, power, target)
            by_set[route_set] = res
        out[f"{a}_vs_{b}"] = {"a": a, "b": b, "metric": "DS", "difference": "a - b", "level": level, "power": power,
                              "target_difference": target, "by_route_set": by_set}
    return out


def _resolving(res: dict, level: float, power: float, target: float) -> dict:
    """A paired test's result with what it can resolve: half-width, detectable difference, n needed for ``target``."""
    res["half_width"] = (res["ci_high"] - res["ci_low"]) / 2.0
    sd = res["sd_diff"]
    res["detectable_difference"] = detectable_difference(sd, res["n"], level, power) if math.isfinite(sd) else math.nan
    res["pairs_for_target"] = pairs_needed(sd, target, level, power)
    return res


def data_sizes(arm_metrics: dict[str, dict], quality: dict | None) -> dict:
    """Frames by origin, budget, k, CF share and steps of every fine-tuned policy; the CFs' validity from the
    counterfactual stage's quality report; whether budgets and steps are equal across the arms."""
    arms = {}
    for name, m in arm_metrics.items():
        arms[name] = {k: m.get(k) for k in ("arm", "seed", "budget", "k", "k_experiment", "cf_share", "cf_share_source",
                                            "frames_by_origin", "train_frames", "val_frames", "steps", "init_sha256")}
    q = quality or {}
    validity = {k: q.get(k) for k in ("n_queries", "n_cfs", "n_realised", "n_valid", "expert_validity",
                                      "expert_validity_realised", "valid_per_anchor", "valid_cf_share_of_finetune_set")}
    rc = q.get("random_control") or {}
    validity["random_control"] = {k: rc.get(k) for k in ("n_controls", "n_realised", "decision_changed_share",
                                                          "same_class_as_cf_share")}
    return {"arms": arms, "cf_validity": validity,
            "equal_budget": len({a["train_frames"] for a in arms.values()}) <= 1,
            "equal_steps": len({a["steps"] for a in arms.values()}) <= 1,
            "cf_share": sorted({a["cf_share"] for a in arms.values() if a["cf_share"] is not None})}


def ds_plot_rows(rows: pl.DataFrame) -> pl.DataFrame:
    """DS mean and interval per family and route set (``data/report/ds_by_policy.csv``)."""
    return family_rows(rows).select(
        "policy", "route_set", pl.col("DS"), pl.col("DS_low").alias("low"), pl.col("DS_high").alias("high"),
        pl.col("n_routes"), (pl.col("policy") + " / " + pl.col("route_set")).alias("label"))


def infraction_plot_rows(rows: pl.DataFrame) -> pl.DataFrame:
    """Per-km rate and interval per family and infraction kind, all routes (``data/report/infractions_by_policy.csv``)."""
    out = []
    for r in family_rows(rows).filter(pl.col("route_set") == ALL_ROUTES).iter_rows(named=True):
        for k in INFRACTION_KEYS:
            out.append({"policy": r["policy"], "infraction": k, "label": f"{r['policy']} / {INFRACTION_LABELS.get(k, k)}",
                        "per_km": r[f"{k}_per_km"], "low": r[f"{k}_per_km_low"], "high": r[f"{k}_per_km_high"],
                        "count": r[f"{k}_count"], "km_driven": r["km_driven"]})
    return pl.DataFrame(out)


def _num(v):
    return float(v) if v is not None and math.isfinite(float(v)) else None


def headline(rows: pl.DataFrame, comps: dict) -> dict:
    """``data/report/metrics.json``: DS/RC/IS of every family over all routes, each paired DS difference and its p."""
    out = {}
    for r in family_rows(rows).filter(pl.col("route_set") == ALL_ROUTES).iter_rows(named=True):
        out[r["policy"]] = {k: _num(r[k]) for k in ("DS", "RC", "IS")}
    for name, c in comps.items():
        res = c["by_route_set"][ALL_ROUTES]
        out[name] = {"DS_diff": _num(res["mean_diff"]), "p_ttest": _num(res["p_ttest"]),  # n and the rest: comparisons.json
                     "p_ttest_by_route": _num(res["by_route"]["p_ttest"])}
    return out
