"""Statistics of the experiment report: t intervals, paired tests, bootstrapped per-km rates, what n can resolve.

Definitions (documented in docs/results.md, "The experiment (Tables 1 and 2)", the statistics):

- ``mean_ci``: Student's t interval, mean ± t(1 - alpha/2, n-1) * sd / sqrt(n), sd with ddof=1.
- ``paired_test``: on d = a - b, the t interval of mean(d), the two-sided paired t-test and the
  two-sided Wilcoxon signed-rank test (zeros discarded, scipy's ``method="auto"``: exact null
  distribution for n <= 50 without ties or zeros, exhaustive permutations for n <= 13 with them,
  the normal approximation otherwise).
- ``pooled_rate_ci``: sum(counts) / sum(km), with a percentile bootstrap over routes.
- ``detectable_difference``: the exact power of the two-sided paired t-test from the noncentral t
  distribution (both rejection tails), solved for the mean difference.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize, stats

NAN = float("nan")


def half_width(sd: float, n: int, level: float = 0.95) -> float:
    """Half-width of the Student's t interval of a mean of n values with sample sd ``sd`` (nan for n < 2)."""
    if n < 2:
        return NAN
    return float(stats.t.ppf((1.0 + level) / 2.0, n - 1) * sd / math.sqrt(n))


def mean_ci(values, level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the mean and its Student's t interval; the interval is nan for n < 2, all nan for n = 0."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return NAN, NAN, NAN
    mean = float(x.mean())
    if x.size == 1:  # one value says nothing about the spread: no interval rather than a zero-width one
        return mean, NAN, NAN
    hw = half_width(float(x.std(ddof=1)), x.size, level)
    return mean, mean - hw, mean + hw


def paired_test(a, b, level: float = 0.95) -> dict:
    """Compare paired samples (same (route, seed) pairs, same order): mean of a - b, its t interval, t and Wilcoxon p."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"paired_test: the samples must be 1-D and of equal length, got {a.shape} and {b.shape}")
    d = a - b
    n = d.size
    mean, low, high = mean_ci(d, level)
    sd = float(d.std(ddof=1)) if n > 1 else NAN
    return {
        "n": n,
        "mean_diff": mean,
        "ci_low": low,
        "ci_high": high,
        "sd_diff": sd,
        "p_ttest": _paired_t_p(d),
        "p_wilcoxon": _wilcoxon_p(d),
        "n_a_greater": int((d > 0).sum()),
        "n_a_less": int((d < 0).sum()),
        "n_equal": int((d == 0).sum()),
    }


def _paired_t_p(d: np.ndarray) -> float:
    """Two-sided p of the one-sample t-test of d against 0; a zero-spread d is decided without dividing by 0."""
    n = d.size
    if n < 2:
        return NAN
    sd = float(d.std(ddof=1))
    mean = float(d.mean())
    if sd == 0.0:  # every pair differs by the same amount: no evidence if it is 0, t = ±inf otherwise
        return 1.0 if mean == 0.0 else 0.0
    t_stat = mean / (sd / math.sqrt(n))
    return float(2.0 * stats.t.sf(abs(t_stat), n - 1))


def _wilcoxon_p(d: np.ndarray) -> float:
    """Two-sided Wilcoxon signed-rank p (zeros discarded); 1.0 when every difference is 0 (scipy gives nan)."""
    if d.size == 0:
        return NAN
    if not np.any(d != 0):
        return 1.0
    return float(stats.wilcoxon(d, zero_method="wilcox", alternative="two-sided", method="auto").pvalue)


def pooled_rate_ci(counts, km, level: float = 0.95, n_boot: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """(rate, low, high): sum(counts) / sum(km) over routes and its percentile bootstrap interval, resampling routes.

    0 km in total gives nan; fewer than 2 routes give a nan interval (a resample of one route has no
    spread). Resamples that drew only 0-km routes have no rate and are left out of the percentiles.
    """
    counts, km = np.asarray(counts, dtype=float), np.asarray(km, dtype=float)
    if counts.shape != km.shape or counts.ndim != 1:
        raise ValueError(f"pooled_rate_ci: counts and km must be 1-D and of equal length, got {counts.shape} and {km.shape}")
    total_km = float(km.sum())
    if counts.size == 0 or total_km <= 0.0:
        return NAN, NAN, NAN
    rate = float(counts.sum()) / total_km
    if counts.size < 2:
        return rate, NAN, NAN
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, counts.size, size=(n_boot, counts.size))
    boot_km = km[idx].sum(axis=1)
    drawn = boot_km > 0.0
    boot = counts[idx].sum(axis=1)[drawn] / boot_km[drawn]
    alpha = 1.0 - level
    low, high = np.percentile(boot, [100.0 * alpha / 2.0, 100.0 * (1.0 - alpha / 2.0)])
    return rate, float(low), float(high)


def detectable_difference(sd_diff: float, n: float, level: float = 0.95, power: float = 0.8) -> float:
    """Smallest paired mean difference the two-sided paired t-test at ``level`` detects with ``power``, for n pairs.

    Exact: power(delta) = P(|T'| > t(1 - alpha/2, n-1)) with T' noncentral t (df n-1, noncentrality
    delta * sqrt(n) / sd_diff), solved for delta. nan for n < 2.
    """
    if n < 2:
        return NAN
    if sd_diff == 0.0:
        return 0.0
    df = n - 1
    t_crit = stats.t.ppf((1.0 + level) / 2.0, df)

    def shortfall(ncp: float) -> float:
        far_tail = stats.nct.cdf(-t_crit, df, ncp)  # scipy gives nan once this underflows far below 1e-40
        return stats.nct.sf(t_crit, df, ncp) + (far_tail if math.isfinite(far_tail) else 0.0) - power

    upper = t_crit + stats.norm.ppf(power) + 1.0
    while shortfall(upper) < 0.0:  # few degrees of freedom need a noncentrality well above the normal guess
        upper *= 2.0
    ncp = optimize.brentq(shortfall, 0.0, upper, xtol=1e-10)
    return float(ncp * sd_diff / math.sqrt(n))


def pairs_needed(sd_diff: float, target: float, level: float = 0.95, power: float = 0.8, max_pairs: int = 100_000) -> float:
    """Fewest pairs at which :func:`detectable_difference` is at most ``target``: the (route, seed) pairs an
    experiment needs to detect a mean difference of ``target`` with ``power``. nan if the spread is unknown."""
    if not (math.isfinite(sd_diff) and target > 0):
        return NAN
    if sd_diff == 0.0:
        return 2.0
    low, high = 2, 4
    while detectable_difference(sd_diff, high, level, power) > target:
        if high >= max_pairs:
            return math.inf
        low, high = high, min(2 * high, max_pairs)
    while high - low > 1:  # detectable_difference falls with n: bisect for the first n that reaches the target
        mid = (low + high) // 2
        low, high = (mid, high) if detectable_difference(sd_diff, mid, level, power) > target else (low, mid)
    return float(high if detectable_difference(sd_diff, low, level, power) > target else low)


def paired_power(delta: float, sd_diff: float, n: float, level: float = 0.95) -> float:
    """Power of the two-sided paired (one-sample) t-test at ``level`` to detect a mean difference ``delta`` with n
    pairs of spread ``sd_diff``: P(|T'| > t(1 - alpha/2, n-1)), T' noncentral t (df n-1, ncp delta sqrt(n) / sd).
    nan for n < 2 or an unknown spread."""
    if n < 2 or not math.isfinite(sd_diff):
        return NAN
    if sd_diff == 0.0:
        return 1.0 if delta != 0 else 1.0 - level
    df = n - 1
    t_crit = stats.t.ppf((1.0 + level) / 2.0, df)
    ncp = abs(delta) * math.sqrt(n) / sd_diff
    far_tail = stats.nct.cdf(-t_crit, df, ncp)
    return float(stats.nct.sf(t_crit, df, ncp) + (far_tail if math.isfinite(far_tail) else 0.0))


def variance_components(groups) -> dict:
    """Between- and within-group variance of paired differences grouped by route (one-way random-effects ANOVA).

    ``groups``: one array per route of that route's differences d = a - b, one per seed. With R routes, N
    differences, n_r per route: MS_within = sum (d_rs - mean_r)^2 / (N - R), MS_between =
    sum n_r (mean_r - mean)^2 / (R - 1), n0 = (N - sum n_r^2 / N) / (R - 1) (the seeds per route when balanced);
    sigma2_within = MS_within (the seed-to-seed spread of a route's difference), sigma2_between =
    max(0, (MS_between - MS_within) / n0) (how much the routes' own differences vary). A route's mean over S seeds
    then has variance sigma2_between + sigma2_within / S: more seeds shrink only the second term, more routes both.
    ``icc`` = sigma2_between / (sigma2_between + sigma2_within); ``design_effect`` = 1 + (n0 - 1) icc;
    ``effective_pairs`` = N / design_effect (what the N correlated pairs are worth as independent ones).
    nan where the data cannot say (fewer than 2 routes, or no route with 2 seeds for the within part).
    """
    groups = [np.asarray(g, dtype=float) for g in groups if len(g)]
    r = len(groups)
    n_r = np.array([len(g) for g in groups], dtype=float)
    big_n = float(n_r.sum())
    out = {"routes": r, "pairs": int(big_n), "seeds_per_route": float(big_n / r) if r else NAN,
           "ms_between": NAN, "ms_within": NAN, "n0": NAN, "sigma2_between": NAN, "sigma2_within": NAN,
           "icc": NAN, "design_effect": NAN, "effective_pairs": NAN}
    if r < 2:
        return out
    means = np.array([g.mean() for g in groups])
    grand = float(np.concatenate(groups).mean())
    n0 = (big_n - float((n_r ** 2).sum()) / big_n) / (r - 1)
    ms_b = float((n_r * (means - grand) ** 2).sum() / (r - 1))
    out.update(ms_between=ms_b, n0=float(n0))
    if big_n - r < 1:  # one seed per route: the within-route spread is not measured
        return out
    ms_w = float(sum(((g - g.mean()) ** 2).sum() for g in groups) / (big_n - r))
    s2_b = max(0.0, (ms_b - ms_w) / n0)
    total = s2_b + ms_w
    icc = s2_b / total if total > 0 else 0.0
    deff = 1.0 + (n0 - 1.0) * icc
    out.update(ms_within=ms_w, sigma2_between=float(s2_b), sigma2_within=ms_w, icc=float(icc),
               design_effect=float(deff), effective_pairs=float(big_n / deff))
    return out


def route_mean_sd(sigma2_between: float, sigma2_within: float, seeds: float) -> float:
    """The sd of one route's mean difference over ``seeds`` seeds: sqrt(sigma2_between + sigma2_within / seeds)."""
    return float(math.sqrt(sigma2_between + sigma2_within / seeds)) if seeds > 0 else NAN


def routes_needed(sigma2_between: float, sigma2_within: float, seeds: float, target: float, level: float = 0.95,
                  power: float = 0.8) -> float:
    """Routes the route-level paired t-test needs to detect ``target`` with ``power`` when each route runs ``seeds``
    seeds (``seeds`` inf: the floor no number of seeds goes below, sigma2_between alone). nan if unknown."""
    if not (math.isfinite(sigma2_between) and math.isfinite(sigma2_within)):
        return NAN
    sd = math.sqrt(sigma2_between) if math.isinf(seeds) else route_mean_sd(sigma2_between, sigma2_within, seeds)
    return pairs_needed(sd, target, level, power)


def components_from_sds(sd_pairs: float, n_pairs: int, sd_routes: float, n_routes: int) -> dict:
    """:func:`variance_components` of a balanced run (``n_pairs / n_routes`` seeds per route) from what a paired
    report keeps: the sd of the (route, seed) differences and the sd of the route means of the differences.

    Exact for a balanced design: SS_total = (N - 1) sd_pairs^2 = SS_between + SS_within, SS_between =
    S (R - 1) sd_routes^2; MS_within = SS_within / (R (S - 1)), MS_between = S sd_routes^2."""
    r, big_n = int(n_routes), int(n_pairs)
    if r < 2 or big_n % r or big_n // r < 2:
        raise ValueError(f"components_from_sds: needs a balanced run of >= 2 routes and >= 2 seeds, got {big_n} pairs "
                         f"over {r} routes")
    s = big_n // r
    ss_b = s * (r - 1) * sd_routes ** 2
    ms_w = ((big_n - 1) * sd_pairs ** 2 - ss_b) / (r * (s - 1))
    ms_b = s * sd_routes ** 2
    s2_b = max(0.0, (ms_b - ms_w) / s)
    total = s2_b + ms_w
    icc = s2_b / total if total > 0 else 0.0
    deff = 1.0 + (s - 1) * icc
    return {"routes": r, "pairs": big_n, "seeds_per_route": float(s), "ms_between": ms_b, "ms_within": ms_w,
            "n0": float(s), "sigma2_between": s2_b, "sigma2_within": ms_w, "icc": icc, "design_effect": deff,
            "effective_pairs": big_n / deff}
