"""The report's statistics and tables against hand-computed numbers and scipy."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from pipelines.leaderboard.outcome import END_COMPLETED, END_TIMEOUT, INFRACTION_KEYS, Infraction, RouteOutcome
from pipelines.leaderboard.scoring import results_document, route_record
from pipelines.report.stats import (
    detectable_difference, half_width, mean_ci, paired_power, paired_test, pairs_needed, pooled_rate_ci, route_mean_sd,
    components_from_sds, routes_needed, variance_components,
)
from pipelines.report.tables import INFRACTION_LABELS, paired_comparison, policy_rows, table1_markdown, table2_markdown

T_975_DF1 = 12.706204736  # t(0.975, 1), from tables
T_975_DF2 = 4.302652730
T_975_DF3 = 3.182446305


# --------------------------------------------------------------------------- stats
def test_mean_ci_hand_case():
    mean, low, high = mean_ci([1, 2, 3, 4])
    sd = math.sqrt(((1.5**2) * 2 + (0.5**2) * 2) / 3)  # 1.2910
    assert mean == 2.5
    assert (high - low) / 2 == pytest.approx(T_975_DF3 * sd / 2, rel=1e-8)
    assert (high - low) / 2 == pytest.approx(2.054, abs=1e-3)
    assert half_width(2.0, 4) == pytest.approx(T_975_DF3, rel=1e-8)


def test_mean_ci_one_and_no_values():
    mean, low, high = mean_ci([7.0])
    assert mean == 7.0 and math.isnan(low) and math.isnan(high)
    assert all(math.isnan(v) for v in mean_ci([]))
    assert math.isnan(half_width(1.0, 1))


def test_paired_test_hand_case():
    res = paired_test([3, 5, 7], [1, 2, 3])  # d = 2, 3, 4: mean 3, sd 1
    assert res["n"] == 3 and res["mean_diff"] == 3.0 and res["sd_diff"] == 1.0
    assert res["ci_low"] == pytest.approx(3 - T_975_DF2 / math.sqrt(3), rel=1e-8)
    assert res["ci_high"] == pytest.approx(3 + T_975_DF2 / math.sqrt(3), rel=1e-8)
    assert res["p_ttest"] == pytest.approx(2 * stats.t.sf(3 / (1 / math.sqrt(3)), 2), rel=1e-10)
    assert res["p_wilcoxon"] == pytest.approx(0.25)  # exact: 2 * P(all 3 signs positive) = 2/8
    assert (res["n_a_greater"], res["n_a_less"], res["n_equal"]) == (3, 0, 0)


def test_paired_test_matches_scipy():
    rng = np.random.default_rng(4)
    a, b = rng.normal(50, 20, 17), rng.normal(45, 20, 17)
    res = paired_test(a, b)
    assert res["p_ttest"] == pytest.approx(stats.ttest_rel(a, b).pvalue, rel=1e-10)
    assert res["p_wilcoxon"] == pytest.approx(stats.wilcoxon(a, b).pvalue, rel=1e-10)
    assert res["mean_diff"] == pytest.approx(float(np.mean(a - b)))
    assert res["n_a_greater"] + res["n_a_less"] + res["n_equal"] == 17


def test_paired_test_equal_and_constant_differences():
    same = paired_test([10, 20, 30], [10, 20, 30])
    assert same["p_ttest"] == 1.0 and same["p_wilcoxon"] == 1.0
    assert same["mean_diff"] == 0.0 and same["n_equal"] == 3
    shifted = paired_test([12, 22, 32], [10, 20, 30])
    assert shifted["p_ttest"] == 0.0 and shifted["n_a_greater"] == 3
    single = paired_test([5.0], [3.0])
    assert single["mean_diff"] == 2.0 and math.isnan(single["ci_low"]) and math.isnan(single["p_ttest"])


def test_paired_test_refuses_unequal_lengths():
    with pytest.raises(ValueError, match="equal length"):
        paired_test([1, 2, 3], [1, 2])


def test_pooled_rate_ci():
    rate, low, high = pooled_rate_ci([1, 0, 2], [1.0, 2.0, 1.0])
    assert rate == pytest.approx(3 / 4)
    assert low <= rate <= high
    assert pooled_rate_ci([1, 0, 2], [1.0, 2.0, 1.0], seed=0) == (rate, low, high)
    assert pooled_rate_ci([1, 0, 2, 5, 1], [1.0, 2.0, 1.0, 3.0, 0.5], n_boot=500, seed=3) == \
        pooled_rate_ci([1, 0, 2, 5, 1], [1.0, 2.0, 1.0, 3.0, 0.5], n_boot=500, seed=3)
    assert all(math.isnan(v) for v in pooled_rate_ci([1, 2], [0.0, 0.0]))
    one = pooled_rate_ci([2], [4.0])
    assert one[0] == 0.5 and math.isnan(one[1]) and math.isnan(one[2])


def test_detectable_difference():
    ds = [detectable_difference(1.0, n) for n in range(2, 60)]
    assert all(x > y for x, y in zip(ds, ds[1:]))
    # R: power.t.test(delta = 1, sd = 1, power = 0.8, type = "paired") gives n = 9.93785
    assert detectable_difference(1.0, 9.93785) == pytest.approx(1.0, abs=1e-4)
    # large n: the normal approximation (z_0.975 + z_0.8) * sd / sqrt(n)
    assert detectable_difference(10.0, 10_000) == pytest.approx((1.959964 + 0.841621) * 10.0 / 100.0, rel=2e-3)
    assert detectable_difference(3.0, 20) == pytest.approx(3.0 * detectable_difference(1.0, 20))
    assert math.isnan(detectable_difference(1.0, 1))


def test_paired_power_inverts_detectable_difference_and_matches_r():
    for sd, n in ((1.0, 10), (15.0, 12), (25.0, 27)):
        assert paired_power(detectable_difference(sd, n), sd, n) == pytest.approx(0.8, abs=1e-8)
    # against simulated paired t-tests: 12 differences ~ N(11, 20^2), rejected at 5 %
    x = np.random.default_rng(0).normal(11.0, 20.0, (40_000, 12))
    t = x.mean(axis=1) / (x.std(axis=1, ddof=1) / math.sqrt(12))
    assert paired_power(11.0, 20.0, 12) == pytest.approx(float((np.abs(t) > stats.t.ppf(0.975, 11)).mean()), abs=0.01)
    assert paired_power(-11.0, 20.0, 12) == paired_power(11.0, 20.0, 12)
    assert math.isnan(paired_power(11.0, 20.0, 1)) and math.isnan(paired_power(11.0, math.nan, 10))


def test_variance_components_by_hand():
    """Three routes of two seeds: route means 1, 4, 7 (grand mean 4); within-route deviations of ±1."""
    v = variance_components([[0.0, 2.0], [3.0, 5.0], [6.0, 8.0]])
    ms_b = 2 * ((1 - 4) ** 2 + 0 + (7 - 4) ** 2) / 2  # S sum (mean_r - grand)^2 / (R - 1) = 18
    ms_w = (1 + 1) * 3 / (6 - 3)  # = 2
    assert (v["routes"], v["pairs"], v["seeds_per_route"], v["n0"]) == (3, 6, 2.0, 2.0)
    assert v["ms_between"] == pytest.approx(ms_b) and v["ms_within"] == pytest.approx(ms_w)
    assert v["sigma2_between"] == pytest.approx((ms_b - ms_w) / 2) and v["sigma2_within"] == pytest.approx(ms_w)
    icc = 8.0 / (8.0 + 2.0)
    assert v["icc"] == pytest.approx(icc) and v["design_effect"] == pytest.approx(1 + icc)
    assert v["effective_pairs"] == pytest.approx(6 / (1 + icc))
    # the sd of a route's mean over S seeds: what the route-level test sees
    assert route_mean_sd(8.0, 2.0, 2) == pytest.approx(np.std([1.0, 4.0, 7.0], ddof=1))
    # no between-route part beyond the seeds' noise: sigma2_between clipped at 0, ICC 0
    flat = variance_components([[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]])
    assert flat["sigma2_between"] == 0.0 and flat["icc"] == 0.0 and flat["effective_pairs"] == 6
    # one seed per route: the within part is not measured; one route: nothing is
    assert math.isnan(variance_components([[1.0], [2.0], [4.0]])["sigma2_within"])
    assert math.isnan(variance_components([[1.0, 2.0]])["ms_between"])


def test_components_from_the_two_sds_a_report_keeps_equal_the_anova():
    rng = np.random.default_rng(3)
    groups = [rng.normal(m, 5.0, 4) for m in rng.normal(0.0, 8.0, 9)]
    v = variance_components(groups)
    flat = np.concatenate(groups)
    w = components_from_sds(float(flat.std(ddof=1)), flat.size, float(np.std([g.mean() for g in groups], ddof=1)), 9)
    for k in ("ms_between", "ms_within", "sigma2_between", "sigma2_within", "icc", "design_effect", "effective_pairs"):
        assert w[k] == pytest.approx(v[k]), k
    with pytest.raises(ValueError, match="balanced"):
        components_from_sds(1.0, 10, 1.0, 3)


def test_more_seeds_stop_helping_at_the_between_route_floor():
    s2b, s2w = 60.0, 240.0
    need = [routes_needed(s2b, s2w, s, 11.0) for s in (1, 2, 5, 10, 100)]
    assert all(x >= y for x, y in zip(need, need[1:]))
    floor = routes_needed(s2b, s2w, math.inf, 11.0)
    assert floor == pairs_needed(math.sqrt(s2b), 11.0) and need[-1] >= floor
    assert routes_needed(s2b, s2w, 5, 11.0) == pairs_needed(math.sqrt(s2b + s2w / 5), 11.0)
    # at equal evaluations (routes x seeds = 60), one seed per route gives the smallest variance of the mean
    var = {s: (s2b + s2w / s) / (60 / s) for s in (1, 2, 3, 5)}
    assert min(var, key=var.get) == 1
    assert math.isnan(routes_needed(math.nan, 1.0, 2, 11.0))


# --------------------------------------------------------------------------- tables
def record(route_id: str, route_set: str, length_m: float, rc: float, kinds: list[str], seed: int = 1) -> dict:
    """A route record as results.json holds it (built by the scoring code, through JSON), plus seed and route set."""
    reached = rc >= 100.0
    infractions = [Infraction(k, 0.0, 0, 0.0, 0.0, k) for k in kinds]
    outcome = RouteOutcome(route_id, "Town05", route_set, length_m, infractions, rc, reached,
                           END_COMPLETED if reached else END_TIMEOUT, 60.0)
    rec = json.loads(json.dumps(results_document([route_record(outcome, 0)], 1)["_checkpoint"]["records"][0]))
    return {**rec, "seed": seed, "route_set": route_set}


BASELINE = [
    record("L1", "long", 2000, 100, ["collisions_vehicle"]),                # DS 60, km 2.0
    record("L2", "long", 1000, 50, ["red_light", "route_timeout"]),         # DS 35, km 0.5
    record("S1", "short", 500, 100, []),                                    # DS 100, km 0.5
    record("S2", "short", 500, 100, ["collisions_pedestrian", "stop_infraction"]),  # IS 0.4, DS 40, km 0.5
    record("S3", "short", 1000, 20, ["vehicle_blocked", "collisions_layout"]),      # IS 0.65, DS 13, km 0.2
]
CF = [
    record("L1", "long", 2000, 100, []),               # DS 100
    record("L2", "long", 1000, 100, ["red_light"]),    # DS 70
    record("S1", "short", 500, 100, []),               # DS 100
    record("S2", "short", 500, 100, []),               # DS 100
    record("S3", "short", 1000, 100, ["stop_infraction"]),  # DS 80
]


def rows_by_key(rows):
    return {(r["policy"], r["route_set"]): r for r in rows.iter_rows(named=True)}


def test_policy_rows_by_hand():
    rows = policy_rows({"baseline": BASELINE, "cf": CF})
    assert [(r["policy"], r["route_set"]) for r in rows.iter_rows(named=True)] == [
        ("baseline", "long"), ("baseline", "short"), ("baseline", "all"), ("cf", "long"), ("cf", "short"), ("cf", "all")]
    by = rows_by_key(rows)

    long = by[("baseline", "long")]
    assert (long["n_routes"], long["n_runs"]) == (2, 2)
    assert long["km_driven"] == pytest.approx(2.5)
    assert long["DS"] == pytest.approx(47.5) and long["RC"] == pytest.approx(75.0) and long["IS"] == pytest.approx(0.65)
    assert (long["DS_high"] - long["DS_low"]) / 2 == pytest.approx(T_975_DF1 * 25 / 2, rel=1e-8)  # n=2: t * |x1-x2| / 2
    assert long["red_light_per_km"] == pytest.approx(1 / 2.5)
    assert long["collisions_vehicle_per_km"] == pytest.approx(1 / 2.5)
    assert long["route_timeout_per_km"] == pytest.approx(1 / 2.5)
    assert long["collisions_pedestrian_per_km"] == 0.0
    # resamples: {L1, L1} -> 0.5 vehicle collisions per km, {L2, L2} -> 0, mixed -> 0.4
    assert (long["collisions_vehicle_per_km_low"], long["collisions_vehicle_per_km_high"]) == (0.0, 0.5)
    assert (long["red_light_per_km_low"], long["red_light_per_km_high"]) == (0.0, 2.0)

    short = by[("baseline", "short")]
    assert short["km_driven"] == pytest.approx(1.2)
    assert short["DS"] == pytest.approx(51.0) and short["RC"] == pytest.approx(220 / 3)
    assert short["IS"] == pytest.approx((1.0 + 0.4 + 0.65) / 3)
    assert (short["DS_high"] - short["DS_low"]) / 2 == pytest.approx(T_975_DF2 * math.sqrt(1983) / math.sqrt(3), rel=1e-8)
    for k in ("collisions_pedestrian", "stop_infraction", "vehicle_blocked", "collisions_layout"):
        assert short[f"{k}_count"] == 1 and short[f"{k}_per_km"] == pytest.approx(1 / 1.2)

    pooled = by[("baseline", "all")]
    assert pooled["n_routes"] == 5 and pooled["km_driven"] == pytest.approx(3.7)
    assert pooled["DS"] == pytest.approx((60 + 35 + 100 + 40 + 13) / 5)
    assert pooled["collisions_vehicle_per_km"] == pytest.approx(1 / 3.7)
    assert pooled["stop_infraction_per_km"] == pytest.approx(1 / 3.7)

    cf_all = by[("cf", "all")]
    assert cf_all["DS"] == pytest.approx(90.0) and cf_all["km_driven"] == pytest.approx(5.0)  # 2 + 1 + 0.5 + 0.5 + 1
    assert cf_all["red_light_per_km"] == pytest.approx(0.2) and cf_all["stop_infraction_per_km"] == pytest.approx(0.2)
    for r in rows.iter_rows(named=True):
        assert r["outside_route_lanes_per_km"] == 0.0 and r["route_dev_per_km"] == 0.0


def test_policy_rows_route_is_the_unit_over_seeds():
    runs = [record("L1", "long", 2000, 100, ["red_light"], seed=1), record("L1", "long", 2000, 50, [], seed=2),
            record("L2", "long", 1000, 100, [], seed=1)]
    row = rows_by_key(policy_rows({"p": runs}))[("p", "long")]
    assert (row["n_routes"], row["n_runs"]) == (2, 3)
    assert row["DS"] == pytest.approx(((70 + 50) / 2 + 100) / 2)  # L1's seeds averaged first
    assert row["km_driven"] == pytest.approx(2.0 + 1.0 + 1.0)
    assert row["red_light_per_km"] == pytest.approx(1 / 4.0)


def test_policy_rows_refuses_records_without_route_set():
    rec = {k: v for k, v in BASELINE[0].items() if k != "route_set"}
    with pytest.raises(ValueError, match="route_set"):
        policy_rows({"p": [rec]})


def test_markdown_tables():
    rows = policy_rows({"baseline": BASELINE, "cf": CF})
    t1 = table1_markdown(rows)
    lines = t1.splitlines()
    assert lines[0] == "| Policy | Route set | Routes | DS | RC | IS |"
    assert lines[2].startswith("| baseline | long | 2 | 47.50 ± 158.83 | 75.00 ± ")
    assert "| baseline | short | 3 | 51.00 ± 110.62 |" in t1
    assert "| cf | all | 5 | 90.00 ± " in t1
    assert len(lines) == 2 + 6 and t1 == table1_markdown(rows)

    t2 = table2_markdown(rows)
    assert set(INFRACTION_LABELS) == set(INFRACTION_KEYS)
    header = t2.splitlines()[0]
    assert header == "| Policy | Route set | km | " + " | ".join(INFRACTION_LABELS.values()) + " |"
    long = t2.splitlines()[2].split(" | ")
    assert long[:3] == ["| baseline", "long", "2.50"]
    assert long[3] == "0.00 [0.00, 0.00]"         # pedestrians
    assert long[4] == "0.40 [0.00, 0.50]"         # vehicles
    assert long[6] == "0.40 [0.00, 2.00]"         # red lights
    assert "0.27" in t2.splitlines()[4]           # baseline all: 1 vehicle collision / 3.7 km


def test_paired_comparison():
    res = paired_comparison(BASELINE, CF)
    ds_base, ds_cf = [60, 35, 100, 40, 13], [100, 70, 100, 100, 80]
    assert res["n"] == 5 and res["mean_diff"] == pytest.approx(np.mean(np.subtract(ds_base, ds_cf)))
    assert res["p_ttest"] == pytest.approx(stats.ttest_rel(ds_base, ds_cf).pvalue, rel=1e-10)
    assert res["p_wilcoxon"] == pytest.approx(stats.wilcoxon(ds_base, ds_cf).pvalue, rel=1e-10)
    assert (res["n_a_greater"], res["n_a_less"], res["n_equal"]) == (0, 4, 1)
    assert paired_comparison(BASELINE, list(reversed(CF)))["mean_diff"] == res["mean_diff"]  # paired by key, not order


def test_paired_comparison_refuses_mismatched_pairs():
    other_seed = CF[:4] + [{**CF[4], "seed": 2}]
    with pytest.raises(ValueError, match=r"only in a: \[\('S3', 1\)\]; only in b: \[\('S3', 2\)\]"):
        paired_comparison(BASELINE, other_seed)
    with pytest.raises(ValueError, match="twice"):
        paired_comparison(BASELINE + BASELINE[:1], CF)
    with pytest.raises(ValueError, match="metric"):
        paired_comparison(BASELINE, CF, metric="DS")


def test_pairs_needed_is_the_first_n_that_reaches_the_target():
    # detectable_difference(1.0, 9.93785) == 1.0 (above): 10 pairs detect a difference of one sd, 9 do not
    assert pairs_needed(1.0, 1.0) == 10
    assert detectable_difference(1.0, 9) > 1.0 >= detectable_difference(1.0, 10)
    n = pairs_needed(30.0, 11.0)
    assert detectable_difference(30.0, n) <= 11.0 < detectable_difference(30.0, n - 1)
    assert pairs_needed(30.0, 5.5) > 3.5 * n  # half the difference: about 4x the pairs
    assert math.isnan(pairs_needed(math.nan, 11.0))


def test_what_it_hits_counts_partner_by_geometry_per_policy():
    from pipelines.report.tables import collision_rows, collisions_markdown

    def collided(causes):
        infs = [Infraction("collisions_vehicle" if c["partner"] != "pole" else "collisions_layout", float(k), k, 0.0, 0.0,
                           "m", actor=f"a{k}", cause=c) for k, c in enumerate(causes)]
        return route_record(RouteOutcome("r", "T", "short", 500.0, infs, 50.0, False, END_TIMEOUT, 100.0), 0)

    seen = {"partner_predicted": True}
    missed = {"partner_predicted": False}
    records = {
        "learner": [collided([{"partner": "car", "geometry": "rear_end", "in_junction": False, "agent": missed},
                              {"partner": "car", "geometry": "rear_end", "in_junction": True, "agent": seen},
                              {"partner": "pole", "geometry": "front", "in_junction": False, "agent": missed}]),
                    route_record(RouteOutcome("q", "T", "short", 500.0, [], 100.0, True, END_COMPLETED, 50.0), 1)],
        "expert": [collided([{"partner": "pedestrian", "geometry": "front", "in_junction": True}])],
        "old": [collided([])],
    }
    rows = collision_rows(records)
    car = rows.filter((rows["policy"] == "learner") & (rows["partner"] == "car")).row(0, named=True)
    assert (car["geometry"], car["collisions"], car["in_junction"], car["map_predicted"]) == ("rear_end", 2, 1, 1)
    assert rows.filter(rows["policy"] == "expert")["map_predicted"].to_list() == [None]
    md = collisions_markdown(rows)
    assert "## learner" in md and "| car | 2 | 2 | 0 | 1 | 1 |" in md and "| pole | 1 | 0 | 1 | 0 | 0 |" in md
    assert "Map had it" not in md.split("## expert")[1].split("## learner")[0] and "Map had it" in md.split("## learner")[1]
    assert "## old" not in md and collisions_markdown(collision_rows({"x": []})) == "No collisions.\n"
