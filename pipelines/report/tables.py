"""The report's tables from route records: DS/RC/IS with t intervals (Table 1), per-km rates with bootstrap CIs (Table 2).

Input records are the leaderboard 1.0 route records of ``results.json["_checkpoint"]["records"]``
(``pipelines.leaderboard.scoring.route_record``), each extended by the caller with ``"seed"`` and
``"route_set"``. The statistical unit is the route: a route run under several seeds is one unit
(its scores averaged over the seeds, its infractions and km summed), so repeated seeds of a route
do not pass for independent routes.
"""

from __future__ import annotations

import re
from collections import defaultdict

import numpy as np
import polars as pl

from pipelines.leaderboard.outcome import INFRACTION_KEYS
from pipelines.leaderboard.scoring import SCORE_KEYS, km_driven
from pipelines.report.stats import mean_ci, paired_test, pooled_rate_ci

ALL_ROUTES = "all"
SCORE_COLUMNS = {"DS": "score_composed", "RC": "score_route", "IS": "score_penalty"}
# Table 2's columns, in the leaderboard's order
INFRACTION_LABELS = {
    "collisions_pedestrian": "Ped. coll.",
    "collisions_vehicle": "Veh. coll.",
    "collisions_layout": "Layout coll.",
    "red_light": "Red light",
    "stop_infraction": "Stop sign",
    "outside_route_lanes": "Off-road",
    "route_dev": "Route dev.",
    "route_timeout": "Timeout",
    "vehicle_blocked": "Blocked",
}


def _required(record: dict, key: str):
    if key not in record:
        raise ValueError(f"route record {record.get('route_id')!r} has no {key!r} "
                         "(the caller adds it to the results.json record)")
    return record[key]


def _route_units(records: list[dict]) -> list[dict]:
    """One unit per (route set, route id): scores averaged over its seeds, counts and km summed."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in records:
        groups[(str(_required(r, "route_set")), str(r["route_id"]))].append(r)
    units = []
    for key in sorted(groups):
        runs = groups[key]
        unit = {name: float(np.mean([r["scores"][score] for r in runs])) for name, score in SCORE_COLUMNS.items()}
        unit["km"] = km_driven(runs)  # sum(RC/100 * route km), the scoring code's pooling
        unit.update({k: sum(len(r["infractions"][k]) for r in runs) for k in INFRACTION_KEYS})
        units.append(unit)
    return units


def _row(policy: str, route_set: str, records: list[dict], level: float, n_boot: int, seed: int) -> dict:
    units = _route_units(records)
    row = {"policy": policy, "route_set": route_set, "n_routes": len(units), "n_runs": len(records),
           "km_driven": sum(u["km"] for u in units)}
    for name in SCORE_COLUMNS:
        row[name], row[f"{name}_low"], row[f"{name}_high"] = mean_ci([u[name] for u in units], level)
    km = [u["km"] for u in units]
    for k in INFRACTION_KEYS:
        counts = [u[k] for u in units]
        row[f"{k}_count"] = int(sum(counts))
        row[f"{k}_per_km"], row[f"{k}_per_km_low"], row[f"{k}_per_km_high"] = pooled_rate_ci(counts, km, level, n_boot, seed)
    return row


def policy_rows(records_by_policy: dict[str, list[dict]], level: float = 0.95, n_boot: int = 2000,
                seed: int = 0) -> pl.DataFrame:
    """One row per (policy, route set) and an ``"all"`` row per policy: DS/RC/IS means with t intervals, per-km rates.

    Rows follow the dict's policy order, route sets sorted, ``"all"`` last. Columns: ``n_routes``
    (units), ``n_runs`` (records), ``km_driven``, ``DS``/``RC``/``IS`` with ``_low``/``_high``, and
    per infraction key ``<key>_count``, ``<key>_per_km`` with ``_low``/``_high`` (bootstrap over routes).
    """
    rows = []
    for policy, records in records_by_policy.items():
        by_set: dict[str, list[dict]] = defaultdict(list)
        for r in records:
            by_set[str(_required(r, "route_set"))].append(r)
        if ALL_ROUTES in by_set:
            raise ValueError(f"policy {policy!r}: route set name {ALL_ROUTES!r} is reserved for the pooled row")
        for route_set in sorted(by_set):
            rows.append(_row(policy, route_set, by_set[route_set], level, n_boot, seed))
        if records:
            rows.append(_row(policy, ALL_ROUTES, records, level, n_boot, seed))
    return pl.DataFrame(rows)


def _plus_minus(mean: float, low: float, high: float, digits: int) -> str:
    if not np.isfinite(low):  # fewer than 2 routes: no interval to show
        return f"{mean:.{digits}f} ± –"
    return f"{mean:.{digits}f} ± {(high - low) / 2.0:.{digits}f}"


def _bracket(value: float, low: float, high: float, digits: int) -> str:
    if not np.isfinite(value):
        return "–"
    if not np.isfinite(low):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _markdown(header: list[str], body: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 2)) + "|"]
    lines += ["| " + " | ".join(cells) + " |" for cells in body]
    return "\n".join(lines) + "\n"


def table1_markdown(rows: pl.DataFrame) -> str:
    """Table 1: policy | route set | routes | DS | RC | IS, each "mean ± half-width of the 95% t interval"."""
    body = [[r["policy"], r["route_set"], str(r["n_routes"]),
             _plus_minus(r["DS"], r["DS_low"], r["DS_high"], 2), _plus_minus(r["RC"], r["RC_low"], r["RC_high"], 2),
             _plus_minus(r["IS"], r["IS_low"], r["IS_high"], 3)]
            for r in rows.iter_rows(named=True)]
    return _markdown(["Policy", "Route set", "Routes", "DS", "RC", "IS"], body)


def table2_markdown(rows: pl.DataFrame) -> str:
    """Table 2: infractions per km driven, each "pooled rate [bootstrap interval]", one column per infraction kind."""
    body = [[r["policy"], r["route_set"], f"{r['km_driven']:.2f}",
             *(_bracket(r[f"{k}_per_km"], r[f"{k}_per_km_low"], r[f"{k}_per_km_high"], 2) for k in INFRACTION_LABELS)]
            for r in rows.iter_rows(named=True)]
    return _markdown(["Policy", "Route set", "km", *INFRACTION_LABELS.values()], body)


def _num(v, digits=2):
    return f"{v:.{digits}f}" if v is not None and np.isfinite(v) else "–"


def comparisons_markdown(comps: dict, unit: str = "by_route") -> str:
    """The paired DS comparisons (``comparisons`` of pipelines/report/experiment.py) as one table, for one unit:
    ``by_route`` (the primary test: each route's seeds averaged, n = routes; with the power for the target and the
    routes it needs) or ``by_pair`` (the secondary one over (route, seed) pairs, n = pairs). Per comparison and route
    set: n, mean difference with its interval, p-values, a>b / a<b / tie, what the experiment can resolve."""
    body = []
    for c in comps.values():
        for route_set, e in c["by_route_set"].items():
            r = e.get(unit)
            if r is None:
                continue
            cells = [f"{c['a']} − {c['b']}", route_set, str(r["n"]),
                     _bracket(r["mean_diff"], r["ci_low"], r["ci_high"], 2), _num(r["half_width"]),
                     _num(r["p_ttest"], 3), _num(r["p_wilcoxon"], 3), f"{r['n_a_greater']}/{r['n_a_less']}/{r['n_equal']}",
                     _num(r["detectable_difference"])]
            if unit == "by_route":
                cells += [_num(r["power_at_target"]), _num(r["routes_for_target"], 0)]
            else:
                cells += [_num(r["pairs_for_target"], 0)]
            body.append(cells)
    target = next(iter(comps.values()))["target_difference"] if comps else float("nan")
    n_name = "Routes" if unit == "by_route" else "Pairs"
    tail = ([f"Power for {target:g}", f"Routes for {target:g}"] if unit == "by_route" else [f"Pairs for {target:g}"])
    return _markdown(["Comparison (DS)", "Route set", n_name, "Mean difference [interval]", "Half-width",
                      "p (paired t)", "p (Wilcoxon)", "a>b / a<b / tie", "Detectable", *tail], body)


def _by_pair(records: list[dict], side: str) -> dict[tuple[str, object], dict]:
    out = {}
    for r in records:
        key = (str(r["route_id"]), _required(r, "seed"))
        if key in out:
            raise ValueError(f"paired_comparison: records {side} hold (route, seed) {key} twice")
        out[key] = r
    return out


def _matched_pairs(records_a: list[dict], records_b: list[dict], metric: str) -> tuple[dict, dict]:
    """Both sides keyed by (route id, seed), refused unless the metric is known and the pairs are the same."""
    if metric not in SCORE_KEYS:
        raise ValueError(f"paired_comparison: metric {metric!r} is not one of {SCORE_KEYS}")
    a, b = _by_pair(records_a, "a"), _by_pair(records_b, "b")
    if a.keys() != b.keys():
        only_a, only_b = sorted(a.keys() - b.keys(), key=str), sorted(b.keys() - a.keys(), key=str)
        raise ValueError(f"paired_comparison: the (route, seed) pairs differ; only in a: {only_a}; only in b: {only_b}")
    return a, b


def paired_comparison(records_a: list[dict], records_b: list[dict], metric: str = "score_composed",
                      level: float = 0.95) -> dict:
    """Paired test of a route score between two policies over the same (route id, seed) pairs (see ``paired_test``)."""
    a, b = _matched_pairs(records_a, records_b, metric)
    keys = sorted(a, key=str)
    result = paired_test([a[k]["scores"][metric] for k in keys], [b[k]["scores"][metric] for k in keys], level)
    result["metric"] = metric
    return result


def paired_route_comparison(records_a: list[dict], records_b: list[dict], metric: str = "score_composed",
                            level: float = 0.95) -> dict:
    """``paired_comparison`` with the route as the unit: each route's seeds averaged first, then paired over routes.

    The seeds of one route share its traffic and layout, so their differences are not independent: this is the
    conservative test (n = routes), beside the one over (route, seed) pairs.
    """
    a, b = _matched_pairs(records_a, records_b, metric)
    routes = sorted({route for route, _ in a})
    mean = {side: [float(np.mean([r["scores"][metric] for (route, _), r in recs.items() if route == rid])) for rid in routes]
            for side, recs in (("a", a), ("b", b))}
    result = paired_test(mean["a"], mean["b"], level)
    result["metric"] = metric
    return result


def differences_by_route(records_a: list[dict], records_b: list[dict], metric: str = "score_composed"
                         ) -> dict[str, list[float]]:
    """The paired differences a - b of ``metric`` grouped by route id, in seed order: one per (route, seed) pair."""
    a, b = _matched_pairs(records_a, records_b, metric)
    out: dict[str, list[float]] = {}
    for key in sorted(a, key=str):
        out.setdefault(key[0], []).append(float(a[key]["scores"][metric] - b[key]["scores"][metric]))
    return out


def route_means(records: list[dict], metric: str = "score_composed") -> dict[str, float]:
    """Each route's ``metric`` averaged over its runs (its seeds), by route id."""
    if metric not in SCORE_KEYS:
        raise ValueError(f"route_means: metric {metric!r} is not one of {SCORE_KEYS}")
    runs: dict[str, list[float]] = defaultdict(list)
    for r in records:
        runs[str(r["route_id"])].append(float(r["scores"][metric]))
    return {rid: float(np.mean(v)) for rid, v in sorted(runs.items())}


def route_mean_comparison(records_a: list[dict], records_b: list[dict], metric: str = "score_composed",
                          level: float = 0.95) -> dict:
    """Paired test over routes of each route's mean over its runs: for two policies that need not share seeds
    (a fine-tuned arm's seeds against the pre-trained policy's one run per route). Both must hold the same routes."""
    a, b = route_means(records_a, metric), route_means(records_b, metric)
    if a.keys() != b.keys():
        raise ValueError(f"route_mean_comparison: the routes differ; only in a: {sorted(a.keys() - b.keys())}; "
                         f"only in b: {sorted(b.keys() - a.keys())}")
    result = paired_test([a[k] for k in a], [b[k] for k in a], level)
    result["metric"] = metric
    return result


# --------------------------------------------------------------------------- what it hits
HIT_PARTNERS = ("car", "truck_bus", "two_wheeler", "pedestrian", "parked_car", "pole", "building", "unknown")
HIT_GEOMETRIES = ("rear_end", "hit_from_behind", "side", "head_on", "sideswipe", "front", "rear")


def collision_rows(records_by_policy: dict[str, list[dict]]) -> pl.DataFrame:
    """What each policy hits: one row per (policy, partner, geometry) with its count, the collisions in a junction,
    and, for the learner, those its object map had near the partner's true place in the 2 s before (null for
    policies that keep no map). Read from each record's ``meta.collisions`` (``pipelines.leaderboard.explain``)."""
    counts: dict[tuple, list[int]] = defaultdict(lambda: [0, 0, 0, 0])
    for policy, records in records_by_policy.items():
        for r in records:
            for c in r["meta"].get("collisions", []):
                n = counts[(policy, c.get("partner", "unknown"), c.get("geometry", ""))]
                n[0] += 1
                n[1] += bool(c.get("in_junction"))
                said = c.get("agent", {})
                if "partner_predicted" in said:
                    n[2] += 1
                    n[3] += bool(said["partner_predicted"])
    rows = [{"policy": p, "partner": k, "geometry": g, "collisions": n[0], "in_junction": n[1],
             "map_predicted": n[3] if n[2] else None} for (p, k, g), n in sorted(counts.items())]
    return pl.DataFrame(rows, schema={"policy": pl.String, "partner": pl.String, "geometry": pl.String,
                                      "collisions": pl.Int64, "in_junction": pl.Int64, "map_predicted": pl.Int64})


def _natural(name: str) -> list:
    """Sort key that orders the numbers inside names by value ("step 9" before "step 10")."""
    return [(0, int(t), "") if t.isdigit() else (1, 0, t) for t in re.split(r"(\d+)", name) if t]


def collisions_markdown(rows: pl.DataFrame) -> str:
    """One table per policy: partners down, geometries across, collision counts; the last columns the ones in a
    junction and (learners) the ones whose partner the map had."""
    if not rows.height:
        return "No collisions.\n"
    out = []
    for policy in sorted(set(rows["policy"]), key=_natural):
        sub = rows.filter(pl.col("policy") == policy)
        geoms = [g for g in HIT_GEOMETRIES if g in set(sub["geometry"])] + sorted(set(sub["geometry"]) - set(HIT_GEOMETRIES))
        partners = [p for p in HIT_PARTNERS if p in set(sub["partner"])] + sorted(set(sub["partner"]) - set(HIT_PARTNERS))
        has_map = sub["map_predicted"].null_count() < sub.height
        body = []
        for p in partners:
            pr = sub.filter(pl.col("partner") == p)
            cells = [str(int(pr.filter(pl.col("geometry") == g)["collisions"].sum())) for g in geoms]
            body.append([p.replace("_", " "), str(int(pr["collisions"].sum())), *cells, str(int(pr["in_junction"].sum())),
                         *([str(int(pr["map_predicted"].fill_null(0).sum()))] if has_map else [])])
        header = ["Partner", "All", *(g.replace("_", " ") for g in geoms), "In junction", *(["Map had it"] if has_map else [])]
        out.append(f"## {policy}\n\n" + _markdown(header, body))
    return "\n".join(out)
