"""The experiment's report from its evaluations, as pure functions of the documents the flow reads.

Policies are named as their evaluation directories: ``expert`` (``data/eval``), ``pretrained``
and one ``<arm>_s<seed>`` per fine-tuned arm and seed (``data/eval_learner``). A policy's route
records (``results.json["_checkpoint"]["records"]``) get its ``route_set`` and a ``seed``: the
training seed of an ``<arm>_s<seed>`` policy, else the route's traffic seed
(``routes/<id>/meta.json`` "seed", the same for every policy on a route), kept as ``traffic_seed``
too. An arm's seeds are pooled into one policy named by the arm (:func:`by_family`): there the
route is the unit of :func:`~pipelines.report.tables.policy_rows`, its seeds averaged, and of the
primary paired test (:func:`comparisons`: each route's seeds averaged, paired across the arms by
route, every route set its own test, with its power for the target difference from the run's own
spread and the variance components that say how many routes and seeds it needs); the test over
(route, seed) pairs is the secondary one.
"""

from __future__ import annotations

import math
import re

import numpy as np
import polars as pl

from pipelines.leaderboard.outcome import INFRACTION_KEYS
from pipelines.report.stats import (
    detectable_difference, paired_power, pairs_needed, route_mean_sd, routes_needed, variance_components,
)
from pipelines.report.tables import (
    ALL_ROUTES, INFRACTION_LABELS, differences_by_route, paired_comparison, paired_route_comparison, policy_rows,
    route_mean_comparison,
)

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


SEED_OPTIONS = (1, 2, 3, 5, 10)  # seeds per route at which the report says how many routes a test needs


def _seeded(records: list[dict]) -> bool:
    return bool(records) and all(parse_policy(r["policy"])[1] is not None for r in records)


def comparisons(records: dict[str, list[dict]], pairs, level: float = 0.95, power: float = 0.8,
                target: float = 11.0) -> dict:
    """Paired DS tests of ``a`` vs ``b`` per route set (and over all of them), the route as the unit.

    Per route set, ``by_route`` is the primary test: each route's seeds averaged, then the paired t-test over
    routes (:func:`~pipelines.report.tables.paired_route_comparison`; against an unseeded policy such as
    ``pretrained``, each side's route means: :func:`~pipelines.report.tables.route_mean_comparison`), with
    ``half_width``, ``detectable_difference`` (the smallest difference it finds with ``power`` at the spread of
    the route means and this many routes), ``power_at_target`` (its power for ``target`` at that spread) and
    ``routes_for_target`` (the routes that spread needs for ``target``, at the run's seeds per route); all three nan
    when every route differs by the same amount (no spread measured).
    ``by_pair`` (both sides seeded) is the secondary test over (route, seed) pairs, which treats a route's seeds as
    independent. ``variance`` (both sides seeded): :func:`~pipelines.report.stats.variance_components` of the
    pairs' differences grouped by route, and ``routes_for_target_by_seeds``: the routes needed at 1, 2, 3, 5, 10
    and the run's seeds per route, and with infinitely many (``inf``: the floor set by the between-route part).
    """
    fams = by_family(records)
    out = {}
    for a, b in pairs:
        if a not in fams or b not in fams:
            continue
        seeded = _seeded(fams[a]) and _seeded(fams[b])
        sets = sorted({r["route_set"] for r in fams[a]} | {r["route_set"] for r in fams[b]})
        by_set = {}
        for route_set in [*sets, ALL_ROUTES]:
            ra = [r for r in fams[a] if route_set in (ALL_ROUTES, r["route_set"])]
            rb = [r for r in fams[b] if route_set in (ALL_ROUTES, r["route_set"])]
            if seeded:
                route = paired_route_comparison(ra, rb, DS, level)
            else:
                route = route_mean_comparison(ra, rb, DS, level)
            route = _resolving(route, level, power, target)
            route["power_at_target"] = paired_power(target, route["sd_diff"], route["n"], level)
            route["routes_for_target"] = route.pop("pairs_for_target")
            if route["sd_diff"] == 0.0:  # every route differs by the same amount: no spread measured, nothing to size
                route["power_at_target"] = route["routes_for_target"] = route["detectable_difference"] = math.nan
            entry = {"by_route": route, "by_pair": None, "variance": None}
            if seeded:
                entry["by_pair"] = _resolving(paired_comparison(ra, rb, DS, level), level, power, target)
                var = variance_components(list(differences_by_route(ra, rb, DS).values()))
                run_seeds = var["seeds_per_route"]
                options = sorted({*SEED_OPTIONS, int(round(run_seeds))}) if math.isfinite(run_seeds) else list(SEED_OPTIONS)
                var["routes_for_target_by_seeds"] = {
                    **{str(n): routes_needed(var["sigma2_between"], var["sigma2_within"], n, target, level, power)
                       for n in options},
                    "inf": routes_needed(var["sigma2_between"], var["sigma2_within"], math.inf, target, level, power)}
                var["route_mean_sd_model"] = (route_mean_sd(var["sigma2_between"], var["sigma2_within"], run_seeds)
                                              if math.isfinite(var["sigma2_within"]) else math.nan)
                entry["variance"] = var
            by_set[route_set] = entry
        out[f"{a}_vs_{b}"] = {"a": a, "b": b, "metric": "DS", "difference": "a - b", "level": level, "power": power,
                              "target_difference": target, "primary": "by_route", "seeded": seeded,
                              "by_route_set": by_set}
    return out


def _resolving(res: dict, level: float, power: float, target: float) -> dict:
    """A paired test's result with what it can resolve: half-width, detectable difference, n needed for ``target``."""
    res["half_width"] = (res["ci_high"] - res["ci_low"]) / 2.0
    sd = res["sd_diff"]
    res["detectable_difference"] = detectable_difference(sd, res["n"], level, power) if math.isfinite(sd) else math.nan
    res["pairs_for_target"] = pairs_needed(sd, target, level, power)
    return res


def data_sizes(arm_metrics: dict[str, dict], quality: dict | None, cf_share_param: float | None = None) -> dict:
    """Frames by origin, budget, k, CF share and steps of every fine-tuned policy; the CFs' validity from the
    counterfactual stage's quality report; whether budgets and steps are equal across the arms; ``cf_use``: the
    valid CFs the training routes offered (with a random control: the cap when the random arm runs), the k used
    and the share that gives against the share asked for; ``class_mix``: per arm, the seed means of the action-class
    shares of its training frames, the frames it swapped in and the originals it dropped; ``init_checkpoints``:
    the distinct pre-trained checkpoints (SHA-256) the arms started from."""
    arms = {}
    for name, m in arm_metrics.items():
        arms[name] = {k: m.get(k) for k in ("arm", "seed", "budget", "k", "k_experiment", "cf_share", "cf_share_source",
                                            "frames_by_origin", "train_frames", "val_frames", "steps", "init_sha256",
                                            "available", "classes", "dropped_sha256")}
    q = quality or {}
    validity = {k: q.get(k) for k in ("n_queries", "n_cfs", "n_realised", "n_valid", "expert_validity",
                                      "expert_validity_realised", "valid_per_anchor", "valid_cf_share_of_finetune_set",
                                      "n_beyond_realisation_error", "n_removed_by_null_edit")}
    rc = q.get("random_control") or {}
    validity["random_control"] = {k: rc.get(k) for k in ("n_controls", "n_realised", "decision_changed_share",
                                                          "same_class_as_cf_share")}
    return {"arms": arms, "cf_validity": validity,
            "equal_budget": len({a["train_frames"] for a in arms.values()}) <= 1,
            "equal_steps": len({a["steps"] for a in arms.values()}) <= 1,
            "cf_share": sorted({a["cf_share"] for a in arms.values() if a["cf_share"] is not None}),
            "cf_use": cf_use(arm_metrics, cf_share_param), "class_mix": class_mix(arm_metrics),
            "init_checkpoints": sorted({m.get("init_sha256") or "" for m in arm_metrics.values()} - {""})}


def cf_use(arm_metrics: dict[str, dict], cf_share_param: float | None) -> dict:
    """The CF dose of the experiment: what was asked (``cf_share`` param, None = the data's share), what the
    training routes offered and what every arm used (k of the budget)."""
    cf_arms = [m for m in arm_metrics.values() if m.get("arm") != "finetuned" and m.get("k_experiment") is not None]
    m = cf_arms[0] if cf_arms else {}  # the finetuned arm is made without the CFs: its record holds none of them
    available = m.get("available") or {}
    budget, k = m.get("budget"), m.get("k_experiment")
    share = m.get("cf_share")
    wanted = int(math.floor(share * budget + 0.5)) if share is not None and budget else None
    return {"cf_share_param": cf_share_param, "cf_share_target": share, "cf_share_source": m.get("cf_share_source"),
            "budget": budget, "k_wanted": wanted, "k_used": k,
            "cf_share_used": (k / budget) if k is not None and budget else None,
            "valid_cfs_available": available.get("cf"), "valid_cfs_with_control": available.get("cf_with_control"),
            "originals_available": available.get("original"),
            "limited_by_yield": bool(wanted is not None and k is not None and k < wanted)}


def class_mix(arm_metrics: dict[str, dict]) -> dict:
    """Per arm, per part (``train``, ``swapped_in``, ``dropped``): the seed means of each action class's share
    and of the part's frames, with the seeds averaged (arms without class counts are left out)."""
    by_arm: dict[str, list[dict]] = {}
    for name, m in arm_metrics.items():
        if m.get("classes"):
            by_arm.setdefault(parse_policy(name)[0], []).append(m["classes"])
    out = {}
    for arm, per_seed in by_arm.items():
        parts = {}
        for part in ("train", "swapped_in", "dropped"):
            counts = [c.get(part) or {} for c in per_seed]
            names = list(dict.fromkeys(n for c in counts for n in c))
            totals = [sum(c.values()) for c in counts]
            shares = {n: float(np.mean([c.get(n, 0) / t for c, t in zip(counts, totals) if t])) if any(totals) else None
                      for n in names}
            parts[part] = {"frames": float(np.mean(totals)) if totals else 0.0, "shares": shares}
        out[arm] = {"seeds": len(per_seed), **parts}
    return out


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
    """``data/report/metrics.json``: DS/RC/IS of every family per route set, and per comparison and route set the
    route-level DS difference with its interval, p, power for the target and routes it needs, then the pair-level
    difference and p (``dvc metrics show`` prints them)."""
    out: dict = {}
    for r in family_rows(rows).iter_rows(named=True):
        out.setdefault(r["policy"], {})[r["route_set"]] = {k: _num(r[k]) for k in ("DS", "RC", "IS")}
    for name, c in comps.items():
        out[name] = {}
        for route_set, e in c["by_route_set"].items():
            route, pair = e["by_route"], e["by_pair"]
            out[name][route_set] = {
                "DS_diff": _num(route["mean_diff"]), "low": _num(route["ci_low"]), "high": _num(route["ci_high"]),
                "p_ttest": _num(route["p_ttest"]), "routes": route["n"], "power_at_target": _num(route["power_at_target"]),
                "routes_for_target": _num(route["routes_for_target"]),
                **({"DS_diff_pairs": _num(pair["mean_diff"]), "p_ttest_pairs": _num(pair["p_ttest"])} if pair else {})}
    return out
