"""The results page (``data/report/results.md``): everything a reader of the experiment needs, written by the report.

Pure functions of what :mod:`pipelines.report.experiment` computes (the family and seed rows, the
comparisons, the data sizes) and the run's settings; no figure on the page is typed by hand, so the
README and docs/results link to the page of a committed run instead of quoting it. Sections: the run,
the primary (route-level) comparisons, the power and its calculation from the run's own variance
components, the secondary (pair-level) comparisons, Tables 1 and 2 (every route set its own rows),
the data (budget, CF dose, validity), the class mix per arm and the validation metrics (seed means),
and what the result does not cover.
"""

from __future__ import annotations

import math

import numpy as np
import polars as pl

from pipelines.report.tables import ALL_ROUTES, comparisons_markdown, table1_markdown, table2_markdown

VALIDATION_KEYS = ("loss", "wp_l2_1", "wp_l2_10", "light_acc", "red_light_acc", "stop_sign_acc", "junction_acc")


def _f(v, digits: int = 2) -> str:
    return f"{v:.{digits}f}" if isinstance(v, (int, float)) and math.isfinite(v) else "–"


def _v(v) -> str:
    return "–" if v is None else str(v)


def _pct(v) -> str:
    return f"{100 * v:.1f} %" if isinstance(v, (int, float)) and math.isfinite(v) else "–"


def _table(header: list[str], body: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 2)) + "|"]
    return "\n".join(lines + ["| " + " | ".join(c) + " |" for c in body]) + "\n"


def run_section(run: dict, fams: pl.DataFrame, sizes: dict) -> str:
    """What ran: town, route sets and their routes, policies, arms, seeds, budget, steps, the CF dose."""
    sets = (fams.filter(pl.col("route_set") != ALL_ROUTES).group_by("route_set").agg(pl.col("n_routes").max())
            .sort("route_set").iter_rows())
    use = sizes.get("cf_use") or {}
    lines = [f"- held-out town **{run['town']}**, profile `{run['profile']}`; route sets: "
             + ", ".join(f"{s} ({n} routes)" for s, n in sets),
             f"- arms {', '.join(f'`{a}`' for a in run['arms'])} x seeds {run['seeds']} "
             f"({len(run['arms']) * len(run['seeds'])} fine-tunes), each from the pre-trained learner",
             f"- budget N = {use.get('budget')} frames per arm, {run['steps']} optimiser steps of {run['batch_size']} "
             f"at lr {run['lr']:g} for every arm",
             f"- CF dose: cf_share {'the data' if use.get('cf_share_param') is None else _pct(use['cf_share_param'])} "
             f"asked, k = {_v(use.get('k_used'))} of N used ({_pct(use.get('cf_share_used'))}); valid CFs on the "
             f"training routes: {_v(use.get('valid_cfs_available'))} (with a random control: "
             f"{_v(use.get('valid_cfs_with_control'))})"
             + (" — **k is capped by the valid CF yield**" if use.get("limited_by_yield") else "")]
    return "\n".join(lines) + "\n"


def power_section(comps: dict, level: float, power: float, target: float) -> str:
    """The power statement per seeded comparison and route set, the variance components and the calculation."""
    out = [f"The primary test pairs each route's mean over its seeds across the two arms and runs the paired t-test "
           f"over routes. Its power for a difference of {target:g} DS at level {level:.0%} is computed from the run's "
           f"own spread: the sd of the route-level paired differences (exact, noncentral t).\n"]
    for c in comps.values():
        for route_set, e in c["by_route_set"].items():
            r = e["by_route"]
            if r["sd_diff"] == 0.0:
                out.append(f"- **{c['a']} − {c['b']}, {route_set}**: every one of the {r['n']} routes differs by the "
                           f"same {_f(r['mean_diff'])} DS: no spread measured, so no power to state.")
                continue
            out.append(f"- **{c['a']} − {c['b']}, {route_set}**: sd of the route differences {_f(r['sd_diff'])} over "
                       f"{r['n']} routes → power {_f(r['power_at_target'])} for {target:g} DS; {power:.0%} power needs "
                       f"{_f(r['routes_for_target'], 0)} routes at this spread (detectable at {power:.0%}: "
                       f"{_f(r['detectable_difference'])} DS).")
    body = []
    seed_cols: list[str] = []
    for c in comps.values():
        for route_set, e in c["by_route_set"].items():
            v = e.get("variance")
            if not v:
                continue
            need = v.get("routes_for_target_by_seeds") or {}
            seed_cols = seed_cols or list(need)
            body.append([f"{c['a']} − {c['b']}", route_set, str(v["routes"]), _f(v["seeds_per_route"], 1),
                         _f(v["sigma2_between"], 1), _f(v["sigma2_within"], 1), _f(v["icc"]), _f(v["design_effect"]),
                         _f(v["effective_pairs"], 1), *(_f(need.get(s), 0) for s in seed_cols)])
    if body:
        out.append(f"\nVariance components of the paired differences d = a − b (one-way random effects, routes as "
                   f"groups) and the routes {power:.0%} power for {target:g} DS needs at S seeds per route:\n")
        out.append(_table(["Comparison", "Route set", "Routes", "Seeds/route", "σ²between", "σ²within", "ICC",
                           "Design effect", "Effective pairs", *(f"routes @S={s}" for s in seed_cols)], body))
    out.append(
        "\nThe calculation. With R routes and S seeds per route, a route's mean difference over its seeds has variance "
        "σ²between + σ²within / S, where σ²within = MS_within (the seed-to-seed spread of one route's difference: the "
        "fine-tuning seeds, the same traffic) and σ²between = max(0, (MS_between − MS_within) / S) (how much the "
        "routes' own differences vary). The mean over routes has variance (σ²between + σ²within / S) / R. More routes "
        "shrink both terms; more seeds only the second, so however many seeds a route runs the variance stays above "
        "σ²between / R (the `S=inf` column). A seed also costs a fine-tune of every arm, a route only its "
        "evaluations, so routes buy more than seeds unless σ²between is small against σ²within / S. The (route, seed) "
        "pairs are correlated within a route (ICC), so the N = R·S pairs carry N / (1 + (S − 1)·ICC) pairs' worth "
        "of information (the effective pairs): the pair-level test below overstates its precision by that design "
        "effect.\n")
    return "\n".join(out)


def class_mix_section(sizes: dict) -> str:
    """Per arm, the action-class shares of its training frames, swapped-in frames and dropped originals (seed means)."""
    mix = sizes.get("class_mix") or {}
    if not mix:
        return "No class counts in the arms' metrics.json (fine-tunes made before they were recorded).\n"
    names = list(dict.fromkeys(n for a in mix.values() for p in ("train", "swapped_in", "dropped")
                               for n in (a[p]["shares"] or {})))
    body = []
    for arm, a in mix.items():
        for part in ("train", "swapped_in", "dropped"):
            frames = a[part]["frames"]
            if not frames and part != "train":
                continue
            body.append([arm, part, str(a["seeds"]), _f(frames, 1), *(_pct(a[part]["shares"].get(n)) for n in names)])
    return _table(["Arm", "Frames", "Seeds", "Frames (mean)", *names], body)


def validation_section(arm_metrics: dict[str, dict], arms: list[str]) -> str:
    """Per arm, the seed means (and range) of its offline validation metrics on the held-out step-2 routes."""
    body = []
    for arm in arms:
        per = [m for name, m in arm_metrics.items() if name.rsplit("_s", 1)[0] == arm]
        cells = []
        for k in VALIDATION_KEYS:
            vals = [float(m[k]) for m in per if isinstance(m.get(k), (int, float)) and math.isfinite(m[k])]
            cells.append(f"{np.mean(vals):.3f} [{min(vals):.3f}, {max(vals):.3f}]" if vals else "–")
        body.append([arm, str(len(per)), *cells])
    return _table(["Arm", "Seeds", *VALIDATION_KEYS], body)


def data_section(sizes: dict) -> str:
    """Budget equality and the CF stage's validity counts."""
    v = sizes.get("cf_validity") or {}
    rc = v.get("random_control") or {}
    lines = [f"- equal budget in every arm and seed: {sizes.get('equal_budget')}; equal steps: {sizes.get('equal_steps')}",
             f"- CF stage: {_v(v.get('n_cfs'))} CFs, {_v(v.get('n_realised'))} realised, {_v(v.get('n_valid'))} valid "
             f"(expert validity {_f(v.get('expert_validity'), 3)}); not valid because the null edit gives the same "
             f"decision: {_v(v.get('n_removed_by_null_edit'))}, because realised beyond max_realisation_error: "
             f"{_v(v.get('n_beyond_realisation_error'))}",
             f"- random controls: {_v(rc.get('n_controls'))} drawn for the valid CFs, {_v(rc.get('n_realised'))} realised, "
             f"{_pct(rc.get('decision_changed_share'))} of them changed the expert's decision"]
    return "\n".join(lines) + "\n"


def not_covered_section(sizes: dict, run: dict) -> str:
    """The variance the run does not sample, said plainly."""
    inits = sizes.get("init_checkpoints") or []
    one = "One pre-trained checkpoint" if len(inits) <= 1 else f"{len(inits)} pre-trained checkpoints (not one!)"
    return "\n".join([
        f"- **{one}** ({len(inits)} distinct: {', '.join(i[:12] for i in inits) or '–'}): every arm "
        "and seed is fine-tuned from the same pre-trained learner, so no interval here includes the variation between "
        "pre-training runs; another pre-trained learner can give another difference (`finetune` has one init).",
        f"- **One held-out town** ({run['town']}) and its route sets: the intervals cover routes of that town, not towns.",
        "- **One traffic draw per route**: every policy and seed drives a route in the same traffic (its seed in "
        "routes/<id>/meta.json), so the within-route variance is the fine-tuning seeds' (dropped originals, batch "
        "order), not traffic's.",
        "- **One data set**: the expert logs, the student, the CFs and their rendering ran once; their variation is "
        "not sampled.",
    ]) + "\n"


def results_markdown(run: dict, fams: pl.DataFrame, seeded: pl.DataFrame, comps: dict, sizes: dict,
                     arm_metrics: dict[str, dict], level: float, power: float, target: float) -> str:
    """The whole results page (module docstring); ``run``: town, profile, arms, seeds, steps, batch_size, lr, title."""
    lv = f"{level:.0%}"
    parts = [
        f"# {run.get('title', 'Results of the experiment')}\n",
        "Written by `python -m flows.report` (pipelines/report/page.py) from the run's evaluation files; every figure "
        "here is also in the machine-readable files beside it (comparisons.json, data_sizes.json, policies.csv, "
        "metrics.json).\n",
        "## The run\n", run_section(run, fams, sizes),
        f"## The comparisons, the route as the unit (primary)\n\nDS of a − b: each route's seeds averaged, paired "
        f"across the arms by route; mean [{lv} t interval]; 'Detectable': the smallest difference the test finds with "
        f"power {power:.0%} at this spread and n; every route set its own test ('all' pools them).\n",
        comparisons_markdown(comps, "by_route"),
        "## Power\n", power_section(comps, level, power, target),
        "## The comparisons over (route, seed) pairs (secondary)\n\nEvery seed of a route as a pair of its own: the "
        "seeds share the route's traffic, so these intervals are too narrow by the design effect above.\n",
        comparisons_markdown(comps, "by_pair"),
        f"## Table 1: driving score, route completion, infraction score\n\nmean ± half-width of the {lv} t interval "
        f"over routes (a route's seeds averaged), every route set its own rows\n", table1_markdown(fams),
    ]
    if seeded.height:
        parts += ["\nPer seed:\n", table1_markdown(seeded)]
    parts += [f"\n## Table 2: infractions per km driven\n\npooled rate [{lv} bootstrap interval over routes]\n",
              table2_markdown(fams),
              "\n## Data\n", data_section(sizes),
              "\n## Class mix per arm (expert action classes, seed means)\n", class_mix_section(sizes),
              "\n## Validation on the held-out step-2 routes (seed mean [min, max])\n",
              validation_section(arm_metrics, run["arms"]),
              "\n## What the result does not cover\n", not_covered_section(sizes, run)]
    return "\n".join(parts)
