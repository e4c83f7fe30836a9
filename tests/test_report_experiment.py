"""The experiment report: its numbers equal the evaluation files they come from (a tiny fake eval tree)."""

from __future__ import annotations

import json
import math

import numpy as np
from scipy import stats
import pytest

from pipelines.leaderboard.outcome import END_COMPLETED, END_TIMEOUT, Infraction, RouteOutcome
from pipelines.leaderboard.scoring import results_document, route_record, write_json_atomic
from pipelines.report import experiment as ex
from pipelines.report.tables import ALL_ROUTES

TOWN = "Town05"
ROUTES = {"short": [("Town05_short_000", 500.0), ("Town05_short_001", 800.0), ("Town05_short_002", 600.0)],
          "tiny": [("Town05_tiny_000", 200.0), ("Town05_tiny_001", 250.0)]}
ARMS, SEEDS = ["finetuned", "cfdriver", "cfdriver_matched", "random"], [0, 1]
KINDS = ["collisions_vehicle", "red_light", "collisions_pedestrian", "stop_infraction", "collisions_layout"]


def traffic_seed(route_id: str) -> int:
    return 1000 + sum(map(ord, route_id))


def outcome(route_id: str, kind: str, length: float, rng) -> RouteOutcome:
    rc = float(rng.choice([100.0, rng.uniform(20, 99)]))
    infractions = [Infraction(k, 0.0, 0, 0.0, 0.0, k) for k in rng.choice(KINDS, rng.integers(0, 3), replace=False)]
    return RouteOutcome(route_id, TOWN, kind, length, infractions, rc, rc >= 100.0,
                        END_COMPLETED if rc >= 100.0 else END_TIMEOUT, 60.0)


def write_policy(root, rng) -> None:
    """``root/<set>/results.json`` and ``routes/<id>/meta.json`` as flows/evaluate.py writes them."""
    for kind, routes in ROUTES.items():
        od = root / kind
        records = []
        for i, (rid, length) in enumerate(routes):
            o = outcome(rid, kind, length, rng)
            records.append(route_record(o, i))
            meta = od / "routes" / rid / "meta.json"
            meta.parent.mkdir(parents=True)
            meta.write_text(json.dumps({"fingerprint": "x", "outcome": o.to_json(), "agent": "learner",
                                        "seed": traffic_seed(rid)}))
        write_json_atomic(od / "results.json", results_document(records, len(routes), agent="learner", town=TOWN,
                                                                route_set=kind))


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    data = tmp_path_factory.mktemp("data")
    rng = np.random.default_rng(11)
    roots = [("expert", data / "eval" / TOWN / "expert"), ("pretrained", data / "eval_learner" / "pretrained" / TOWN / "learner")]
    roots += [(f"{a}_s{s}", data / "eval_learner" / f"{a}_s{s}" / TOWN / "learner") for a in ARMS for s in SEEDS]
    for _, root in roots:
        write_policy(root, rng)
    for a in ARMS:
        for s in SEEDS:
            k = 0 if a == "finetuned" else 7
            origin = {"original": 100} if a == "finetuned" else {"original": 93, ("random" if a == "random" else "cf"): 7}
            swapped = {"GO": 0, "SLOW": 0, "STOP": 0} if a == "finetuned" else {"GO": 4 + s, "SLOW": 2, "STOP": 1 - s}
            dropped = swapped if a == "cfdriver_matched" else ({"GO": 3, "SLOW": 1, "STOP": 3} if k else swapped)
            m = {"arm": a, "seed": s, "budget": 100, "k": k, "k_experiment": 7, "cf_share": 0.122,
                 "cf_share_source": "params", "frames_by_origin": origin, "train_frames": 100, "val_frames": 20,
                 "steps": 8, "init_sha256": "ab", "wp_l2_10": 1.5 + s, "available": {"original": 300, "cf": 7, "random": 7,
                                                                                    "cf_with_control": 7},
                 "classes": {"train": {"GO": 40, "SLOW": 20, "STOP": 40}, "swapped_in": swapped, "dropped": dropped}}
            (data / "learner" / f"{a}_s{s}").mkdir(parents=True)
            (data / "learner" / f"{a}_s{s}" / "metrics.json").write_text(json.dumps(m))
    (data / "cf_report").mkdir()
    (data / "cf_report" / "quality.json").write_text(json.dumps({"n_cfs": 40, "n_valid": 9, "expert_validity": 0.225,
                                                                 "random_control": {"n_controls": 9, "n_realised": 8}}))
    return data, roots


def file_records(root) -> dict[str, list[dict]]:
    return {p.parent.name: json.loads(p.read_text())["_checkpoint"]["records"] for p in sorted(root.glob("*/results.json"))}


def collected(roots):
    from flows.report import read_policy

    return ex.collect([e for policy, root in roots for e in read_policy(policy, root)])


def test_records_carry_route_set_and_the_right_seed(tree):
    _, roots = tree
    records = collected(roots)
    assert list(records) == [p for p, _ in roots]
    for r in records["expert"]:
        assert r["seed"] == r["traffic_seed"] == traffic_seed(r["route_id"])
    for r in records["cfdriver_s1"]:
        assert r["seed"] == 1 and r["traffic_seed"] == traffic_seed(r["route_id"])
    assert {r["route_set"] for r in records["random_s0"]} == set(ROUTES)


def test_rows_equal_the_evaluation_files(tree):
    _, roots = tree
    rows = ex.report_rows(collected(roots), n_boot=200)
    by = {(r["policy"], r["route_set"]): r for r in rows.iter_rows(named=True)}
    roots = dict(roots)
    for policy in ("expert", "pretrained", "cfdriver_s0", "random_s1"):
        files = file_records(roots[policy])
        for kind, recs in files.items():
            row = by[(policy, kind)]
            assert row["n_routes"] == row["n_runs"] == len(recs)
            for name, key in (("DS", "score_composed"), ("RC", "score_route"), ("IS", "score_penalty")):
                assert row[name] == pytest.approx(np.mean([r["scores"][key] for r in recs]))
            doc = json.loads((roots[policy] / kind / "results.json").read_text())
            assert row["DS"] == pytest.approx(doc["_checkpoint"]["global_record"]["scores"]["score_composed"])
        everything = [r for recs in files.values() for r in recs]
        km = sum(r["scores"]["score_route"] / 100 * r["meta"]["route_length"] / 1000 for r in everything)
        assert by[(policy, ALL_ROUTES)]["km_driven"] == pytest.approx(km)
        assert by[(policy, ALL_ROUTES)]["red_light_count"] == sum(len(r["infractions"]["red_light"]) for r in everything)
    # an arm pools its seeds: a route is one unit, its DS the mean over the seeds
    for arm in ARMS:
        per_seed = [file_records(roots[f"{arm}_s{s}"]) for s in SEEDS]
        for kind, routes in ROUTES.items():
            unit = [np.mean([next(r for r in f[kind] if r["route_id"] == rid)["scores"]["score_composed"] for f in per_seed])
                    for rid, _ in routes]
            row = by[(arm, kind)]
            assert row["DS"] == pytest.approx(np.mean(unit)) and row["n_routes"] == len(routes)
            assert row["n_runs"] == len(routes) * len(SEEDS) and row["seeds"] == len(SEEDS)
    assert by[("expert", ALL_ROUTES)]["seeds"] == 1


def test_paired_comparisons_pair_route_and_seed(tree):
    _, roots = tree
    roots_d = dict(roots)
    comps = ex.comparisons(collected(roots), [("cfdriver", "finetuned"), ("cfdriver", "random")])
    assert set(comps) == {"cfdriver_vs_finetuned", "cfdriver_vs_random"}
    for b in ("finetuned", "random"):
        diffs = []
        for s in SEEDS:
            fa, fb = file_records(roots_d[f"cfdriver_s{s}"]), file_records(roots_d[f"{b}_s{s}"])
            for kind in ROUTES:
                ds_b = {r["route_id"]: r["scores"]["score_composed"] for r in fb[kind]}
                diffs += [r["scores"]["score_composed"] - ds_b[r["route_id"]] for r in fa[kind]]
        c = comps[f"cfdriver_vs_{b}"]
        assert c["primary"] == "by_route" and c["seeded"]
        res = c["by_route_set"][ALL_ROUTES]["by_pair"]
        assert res["n"] == len(diffs) == 5 * len(SEEDS)
        assert res["mean_diff"] == pytest.approx(np.mean(diffs))
        assert res["half_width"] == pytest.approx((res["ci_high"] - res["ci_low"]) / 2)
        assert res["detectable_difference"] > 0 and math.isfinite(res["p_ttest"])
        assert c["by_route_set"]["tiny"]["by_pair"]["n"] == 2 * len(SEEDS)
        assert c["by_route_set"]["tiny"]["by_route"]["n"] == 2 and c["by_route_set"]["short"]["by_route"]["n"] == 3
        # the route as the unit: each route's seeds averaged, then paired over the 5 routes (the same mean here,
        # every route having all seeds), a wider interval than the pairs' for the same spread
        by_route = c["by_route_set"][ALL_ROUTES]["by_route"]
        per_seed = np.reshape(diffs, (len(SEEDS), 5))
        per_route = per_seed.mean(axis=0)
        assert by_route["n"] == 5 and by_route["mean_diff"] == pytest.approx(per_route.mean())
        assert by_route["p_ttest"] == pytest.approx(stats.ttest_1samp(per_route, 0.0).pvalue, rel=1e-9)
        sd = per_route.std(ddof=1)
        assert by_route["sd_diff"] == pytest.approx(sd)
        assert by_route["power_at_target"] == pytest.approx(ex.paired_power(11.0, sd, 5))
        assert by_route["routes_for_target"] == ex.pairs_needed(sd, 11.0)
        # the variance components of the same differences, routes as groups
        v = c["by_route_set"][ALL_ROUTES]["variance"]
        ms_w = ((per_seed - per_route) ** 2).sum() / (5 * (len(SEEDS) - 1))
        ms_b = len(SEEDS) * ((per_route - per_route.mean()) ** 2).sum() / 4
        assert v["routes"] == 5 and v["seeds_per_route"] == len(SEEDS)
        assert v["sigma2_within"] == pytest.approx(ms_w) and v["sigma2_between"] == pytest.approx(max(0, (ms_b - ms_w) / 2))
        need = v["routes_for_target_by_seeds"]
        assert set(need) == {"1", "2", "3", "5", "10", "inf"}


def test_a_comparison_with_the_pretrained_policy_pairs_route_means(tree):
    """The pre-trained learner runs each route once and has no training seed: fine-tuned against it is tested over
    routes, each arm's route averaged over its seeds; no pair-level test, no variance components."""
    _, roots = tree
    roots_d = dict(roots)
    c = ex.comparisons(collected(roots), [("finetuned", "pretrained")])["finetuned_vs_pretrained"]
    assert not c["seeded"]
    pre = file_records(roots_d["pretrained"])
    fine = [file_records(roots_d[f"finetuned_s{s}"]) for s in SEEDS]
    for kind, routes in ROUTES.items():
        e = c["by_route_set"][kind]
        assert e["by_pair"] is None and e["variance"] is None
        d = [np.mean([next(r for r in f[kind] if r["route_id"] == rid)["scores"]["score_composed"] for f in fine])
             - next(r for r in pre[kind] if r["route_id"] == rid)["scores"]["score_composed"] for rid, _ in routes]
        assert e["by_route"]["n"] == len(routes) and e["by_route"]["mean_diff"] == pytest.approx(np.mean(d))


def test_report_flow_writes_every_output_from_the_files(tree, monkeypatch, tmp_path):
    import polars as pl

    import flows.report as fr
    from pipelines.params import load_params

    from .conftest import REPO

    data, roots = tree
    base = load_params(REPO / "params.yaml")
    params = base.model_copy(update={"finetune": base.finetune.model_copy(update={"seeds": SEEDS}),
                                     "report": base.report.model_copy(update={"n_boot": 200})})
    monkeypatch.setattr(fr, "load", lambda profile=None: params)
    for name, path in (("EVAL_ROOT", data / "eval"), ("EVAL_LEARNER_ROOT", data / "eval_learner"),
                       ("LEARNER_ROOT", data / "learner"), ("QUALITY", data / "cf_report" / "quality.json"),
                       ("REPORT_ROOT", tmp_path / "report")):
        monkeypatch.setattr(fr, name, path)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path / 'mlflow.db'}")
    metrics = fr.report_flow.fn(mlflow=True)
    out = tmp_path / "report"
    for f in ("results.md", "table1.md", "table2.md", "comparisons.md", "policies.csv", "comparisons.json", "data_sizes.json",
              "ds_by_policy.csv",
              "infractions_by_policy.csv", "metrics.json", "figures/ds_by_policy.png", "figures/infractions_per_km.png"):
        assert (out / f).exists(), f
    head = json.loads((out / "metrics.json").read_text())
    expert = [r for recs in file_records(dict(roots)["expert"]).values() for r in recs]
    comp_names = {f"{a}_vs_{b}" for a, b in params.report.comparisons}
    assert set(head) == {"expert", "pretrained", *ARMS, *comp_names}
    assert head["expert"]["all"]["DS"] == pytest.approx(np.mean([r["scores"]["score_composed"] for r in expert]))
    assert set(head["cfdriver_vs_finetuned"]) == {*ROUTES, ALL_ROUTES}
    comps = json.loads((out / "comparisons.json").read_text())
    for name in comp_names:
        for route_set, h in head[name].items():
            r = comps[name]["by_route_set"][route_set]["by_route"]
            assert h["DS_diff"] == pytest.approx(r["mean_diff"]) and h["routes"] == r["n"]
            assert h["p_ttest"] == pytest.approx(r["p_ttest"])
    policies = pl.read_csv(out / "policies.csv")
    assert set(policies["policy"]) == {"expert", "pretrained", *ARMS, *(f"{a}_s{s}" for a in ARMS for s in SEEDS)}
    md = (out / "comparisons.md").read_text()
    route_md, pair_md = md.split("## (route, seed) pairs")
    for unit, text in (("by_route", route_md), ("by_pair", pair_md)):
        rows = [line for line in text.splitlines() if line.startswith("| ") and " − " in line]
        want = [(c, k, e[unit]) for c in comps.values() for k, e in c["by_route_set"].items() if e[unit] is not None]
        assert len(rows) == len(want), unit
        for c, route_set, r in want:  # comparisons.json is written with sorted keys: find each row by its cells
            head_cells = f"| {c['a']} − {c['b']} | {route_set} | {r['n']} | {r['mean_diff']:.2f} "
            assert sum(line.startswith(head_cells) for line in rows) == 1, (unit, head_cells)
    # the results page: the run's numbers, from the same files
    page = (out / "results.md").read_text()
    for heading in ("## The comparisons, the route as the unit (primary)", "## Power", "## Table 1", "## Table 2",
                    "## Class mix per arm", "## What the result does not cover"):
        assert heading in page, heading
    r = comps["cfdriver_vs_finetuned"]["by_route_set"]["short"]["by_route"]
    assert f"**cfdriver − finetuned, short**: sd of the route differences {r['sd_diff']:.2f} over {r['n']} routes" in page
    assert "| cfdriver | short |" in page and "| cfdriver | tiny |" in page
    assert "k = 7 of N used (7.0 %)" in page and "12.2 % asked" in page and "k is capped by the valid CF yield" in page
    assert "**One pre-trained checkpoint** (1 distinct: ab)" in page
    sizes = json.loads((out / "data_sizes.json").read_text())
    assert sizes["equal_budget"] and sizes["equal_steps"] and sizes["arms"]["random_s1"]["frames_by_origin"]["random"] == 7
    assert sizes["cf_validity"]["n_valid"] == 9
    use = sizes["cf_use"]
    assert (use["k_wanted"], use["k_used"], use["valid_cfs_available"], use["limited_by_yield"]) == (12, 7, 7, True)
    mix = sizes["class_mix"]["cfdriver"]
    assert mix["seeds"] == 2 and mix["swapped_in"]["shares"]["GO"] == pytest.approx(np.mean([4 / 7, 5 / 7]))
    assert sizes["class_mix"]["cfdriver_matched"]["dropped"] == sizes["class_mix"]["cfdriver_matched"]["swapped_in"]
    assert sizes["init_checkpoints"] == ["ab"]
    assert "| cfdriver | all |" in (out / "table1.md").read_text()
    ds = pl.read_csv(out / "ds_by_policy.csv")
    assert set(ds["policy"]) == {"expert", "pretrained", *ARMS}
    # MLflow: the parent run with a nested run per policy and per seed, the experiment on the runs table
    import mlflow

    client = mlflow.MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    exp = client.get_experiment_by_name("cf-driver")
    assert exp.tags["mlflow.experimentKind"] == "custom_model_development"
    runs = client.search_runs([exp.experiment_id])
    parent = next(r for r in runs if r.info.run_id == metrics["mlflow_run_id"])
    children = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert {r.info.run_name for r in children} == {"expert", "pretrained", *ARMS}
    cfd = next(r for r in children if r.info.run_name == "cfdriver")
    seeds = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == cfd.info.run_id]
    assert sorted(r.data.tags["seed"] for r in seeds) == ["0", "1"]
    assert cfd.data.metrics["DS"] == pytest.approx(head["cfdriver"]["all"]["DS"])
    assert parent.data.metrics["cfdriver_vs_finetuned.short.by_route.mean_diff"] == pytest.approx(
        head["cfdriver_vs_finetuned"]["short"]["DS_diff"])


def test_commit_run_copies_what_the_report_wrote_with_the_lock_and_stage_timings(tmp_path):
    import subprocess
    import sys

    from .conftest import REPO

    sys.path.insert(0, str(REPO / "scripts"))
    from commit_run import REPORT_FILES, commit_run

    clone = tmp_path / "clone"
    report = clone / "data" / "report"
    (report / "figures").mkdir(parents=True)
    for f in REPORT_FILES:
        (report / f).write_text(f"{f} of the run")
    (report / "figures" / "ds_by_policy.png").write_bytes(b"png")
    (clone / "dvc.lock").write_text("schema: '2.0'\n")
    subprocess.run(["git", "init", "-q"], cwd=clone, check=True)
    log = tmp_path / "pipeline.log"
    log.write_text("Running stage 'towns':\n10:00:00.000 | INFO | flow\n10:00:30.000 | INFO | done\n"
                   "Running stage 'report':\n10:01:00.000 | INFO | flow\n10:01:05.500 | INFO | done\n")
    out = commit_run("run1", clone, log, tmp_path / "docs")
    for f in REPORT_FILES:
        assert (out / f).read_text() == f"{f} of the run"
    assert (out / "ds_by_policy.png").read_bytes() == b"png" and (out / "run_dvc_lock.yaml").exists()
    timing = json.loads((out / "stage_seconds.json").read_text())
    assert timing["stages"] == {"towns": 60.0, "report": 5.5}
    (report / "results.md").unlink()
    with pytest.raises(FileNotFoundError, match="results.md"):
        commit_run("run2", clone, None, tmp_path / "docs")


def test_no_spread_states_no_power():
    """Every route differing by the same amount: the route-level sd is 0 and the report sizes nothing from it."""
    from pipelines.leaderboard.scoring import route_record

    def recs(policy, ds_by_route):
        out = []
        for rid, rc in ds_by_route.items():
            o = RouteOutcome(rid, TOWN, "tiny", 200.0, [], rc, rc >= 100.0, END_COMPLETED if rc >= 100 else END_TIMEOUT, 60.0)
            out.append({**json.loads(json.dumps(route_record(o, 0))), "policy": policy, "route_set": "tiny", "seed": 0})
        return out

    records = {"cfdriver_s0": recs("cfdriver_s0", {"a": 100.0, "b": 100.0}),
               "finetuned_s0": recs("finetuned_s0", {"a": 100.0, "b": 100.0})}
    r = ex.comparisons(records, [("cfdriver", "finetuned")])["cfdriver_vs_finetuned"]["by_route_set"]["tiny"]["by_route"]
    assert r["sd_diff"] == 0.0 and math.isnan(r["power_at_target"]) and math.isnan(r["routes_for_target"])
