"""The fine-tuning arms: exactly equal budgets, the same dropped originals, k from cf_share and capped, one validation split."""

from __future__ import annotations

import numpy as np
import pytest

from pipelines.learner.arms import arm_plan, design
from pipelines.learner.frames import FrameSet, split_by_route

ARMS = ["finetuned", "cfdriver", "random"]


def meta(n_routes: int = 4, originals: int = 30, cfs: int = 4, controls: int = 3) -> dict:
    """Two towns of ``n_routes`` routes; per route ``originals`` step-2 frames, ``cfs`` CF frames and random
    controls for the first ``controls`` CFs of the route (cf_id = the CF's), on every route including held-out ones."""
    cols = {k: [] for k in ("sample_id", "route_id", "town", "origin", "source", "cf_id")}

    def add(sample, route, town, origin, source, cf_id):
        for k, v in zip(cols, (sample, route, town, origin, source, cf_id)):
            cols[k].append(v)

    for town in ("TownA", "TownB"):
        for r in range(n_routes):
            route = f"{town}_short_{r}"
            for i in range(originals):
                add(f"step2/{route}/{i}", route, town, "original", "step2", "")
            for c in range(cfs):
                add(f"cf/{route}/{c}", route, town, "cf", "cf", f"{route}@{c}:0")
            for c in range(controls):
                add(f"random/{route}/{c}", route, town, "random", "random", f"{route}@{c}:0")
    return {k: np.array(v, dtype=object) for k, v in cols.items()}


def plans(m, seed=0, arms=ARMS, **kw):
    d = design(m, arms, kw.pop("budget", None), kw.pop("cf_share", None), kw.pop("val_fraction", 0.25), 0)
    return d, {a: arm_plan(m, d, a, seed) for a in arms}


def origins(m, rows):
    return np.asarray(m["origin"])[rows]


def test_every_arm_has_exactly_the_budget_and_the_same_dropped_originals():
    m = meta()
    d, p = plans(m, seed=3)
    n = len(d.pool)
    assert d.budget == n and {len(x.train) for x in p.values()} == {n}
    assert d.k > 0
    kept = {a: set(x.train[origins(m, x.train) == "original"].tolist()) for a, x in p.items()}
    assert kept["cfdriver"] == kept["random"] and len(kept["cfdriver"]) == n - d.k
    assert set(p["finetuned"].train.tolist()) == set(d.pool.tolist())
    assert np.array_equal(p["cfdriver"].dropped, p["random"].dropped) and len(p["cfdriver"].dropped) == d.k
    assert set(p["cfdriver"].dropped.tolist()) == set(d.pool.tolist()) - kept["cfdriver"]
    assert p["finetuned"].frames_by_origin == {"original": n} and p["finetuned"].k == 0
    assert p["cfdriver"].frames_by_origin == {"original": n - d.k, "cf": d.k}
    assert p["random"].frames_by_origin == {"original": n - d.k, "random": d.k}


def test_random_frames_are_the_controls_of_the_cfdriver_cfs():
    m = meta()
    _, p = plans(m, seed=1)
    cf = p["cfdriver"].train[origins(m, p["cfdriver"].train) == "cf"]
    rnd = p["random"].train[origins(m, p["random"].train) == "random"]
    assert sorted(m["cf_id"][cf]) == sorted(m["cf_id"][rnd])


def test_k_follows_the_data_share_by_default():
    m = meta(cfs=4, controls=4)  # every CF has its control: nothing caps k
    d, _ = plans(m)
    n_cf_train = d.available["cf"]
    share = n_cf_train / (len(d.pool) + n_cf_train)
    assert d.cf_share_source == "data" and d.cf_share == pytest.approx(share)
    assert d.k == int(np.floor(share * len(d.pool) + 0.5))


@pytest.mark.parametrize("share", [0.0, 0.05, 0.08])
def test_k_follows_cf_share(share):
    m = meta()
    d, p = plans(m, cf_share=share)
    assert d.k == int(np.floor(share * d.budget + 0.5)) and d.cf_share_source == "params"
    assert p["cfdriver"].frames_by_origin.get("cf", 0) == d.k


def test_k_is_capped_by_the_cfs_that_have_a_control():
    m = meta(cfs=4, controls=2)
    d, p = plans(m, cf_share=0.5)
    assert d.available["cf_with_control"] == d.available["random"] < d.available["cf"]
    assert d.k == d.available["cf_with_control"]
    assert p["cfdriver"].frames_by_origin["cf"] == p["random"].frames_by_origin["random"] == d.k
    assert len(p["cfdriver"].train) == len(p["random"].train) == len(p["finetuned"].train) == d.budget
    # without the random arm, every CF of the training routes counts
    d2, p2 = plans(m, arms=["finetuned", "cfdriver"], cf_share=0.5)
    assert d2.k == d2.available["cf"] > d.k and "cf_with_control" not in d2.available


def test_budget_below_the_pool_draws_that_many_and_above_it_is_capped():
    m = meta()
    d, p = plans(m, budget=50, cf_share=0.1)
    assert d.budget == 50 and d.k == 5 and {len(x.train) for x in p.values()} == {50}
    assert set(p["cfdriver"].train[origins(m, p["cfdriver"].train) == "original"].tolist()) < \
        set(p["finetuned"].train.tolist())
    d_big, p_big = plans(m, budget=10_000)
    assert d_big.budget == len(d_big.pool) and {len(x.train) for x in p_big.values()} == {len(d_big.pool)}


def test_validation_routes_are_the_same_for_every_arm_and_seed_and_never_trained_on():
    m = meta()
    routes = np.asarray(m["route_id"])
    sub = np.flatnonzero(m["origin"] == "original")
    _, held = split_by_route(FrameSet({}, {k: m[k][sub] for k in ("sample_id", "route_id", "town")}), 0.25, 0)
    want = sorted(set(routes[sub[held]].tolist()))
    assert len(want) == 2  # one route of each town
    seen = []
    for seed in (0, 1, 2):
        d, p = plans(m, seed=seed)
        assert d.val_routes == want
        for x in p.values():
            assert np.array_equal(x.val, d.val) and set(origins(m, x.val)) == {"original"}
            assert not set(routes[x.train].tolist()) & set(want)  # neither originals nor CF / random frames
        seen.append(d.val.tolist())
    assert seen[0] == seen[1] == seen[2]
    # held-out routes' CFs do not count towards the data share either
    d, _ = plans(m)
    assert d.available["cf"] == 4 * 6


def test_the_seed_sets_the_dropped_originals_reproducibly():
    m = meta()
    _, a = plans(m, seed=0)
    _, b = plans(m, seed=0)
    _, c = plans(m, seed=1)
    for arm in ARMS:
        assert np.array_equal(a[arm].train, b[arm].train)
    assert not np.array_equal(a["cfdriver"].dropped, c["cfdriver"].dropped)


def test_summary_and_bad_input():
    m = meta()
    d, p = plans(m, seed=2)
    s = p["random"].summary()
    assert s["arm"] == "random" and s["seed"] == 2 and s["k"] == d.k and s["budget"] == d.budget
    assert s["frames_by_origin"]["random"] == d.k and s["val_routes"] == d.val_routes
    with pytest.raises(ValueError, match="unknown arm"):
        design(m, ["cfdriver", "mystery"], None, None, 0.25, 0)
    with pytest.raises(ValueError, match="unknown arm"):
        arm_plan(m, d, "mystery", 0)
    bad = dict(m)
    bad.pop("cf_id")
    with pytest.raises(ValueError, match="cf_id"):
        design(bad, ARMS, None, None, 0.25, 0)
    dup = {k: v.copy() for k, v in m.items()}
    dup["cf_id"][np.flatnonzero(dup["origin"] == "cf")[:2]] = "same"
    with pytest.raises(ValueError, match="share the cf_id"):
        design(dup, ARMS, None, None, 0.25, 0)


def test_class_matched_arm_keeps_the_finetuned_class_mix_with_cfdrivers_cfs():
    """The CFs are mostly GO (class 0) and the originals spread over GO / SLOW / STOP: cfdriver shifts the mix to
    GO, cfdriver_matched drops originals of the CFs' classes and keeps the finetuned arm's mix exactly."""
    m = meta(originals=60, cfs=6, controls=6)
    origin = np.asarray(m["origin"])
    cls = np.where(origin == "original", np.arange(len(origin)) % 3, 0)
    cls[np.flatnonzero(origin == "cf")[::4]] = 2  # a few STOP CFs
    m["action_class"] = np.array(cls, dtype=object)
    arms = [*ARMS, "cfdriver_matched"]
    d, p = plans(m, seed=5, arms=arms)

    def mix(rows):
        return dict(zip(*np.unique(np.asarray(m["action_class"])[rows].astype(int), return_counts=True)))

    matched, cfdriver = p["cfdriver_matched"], p["cfdriver"]
    assert d.k > 10 and len(matched.train) == len(cfdriver.train) == d.budget
    assert set(matched.train[origins(m, matched.train) == "cf"]) == set(cfdriver.train[origins(m, cfdriver.train) == "cf"])
    assert matched.frames_by_origin == cfdriver.frames_by_origin and matched.k == d.k
    assert mix(matched.train) == mix(p["finetuned"].train)
    assert mix(cfdriver.train) != mix(p["finetuned"].train)
    assert mix(matched.dropped) == mix(cfdriver.train[origins(m, cfdriver.train) == "cf"])
    del m["action_class"]
    with pytest.raises(ValueError, match="action_class"):
        arm_plan(m, d, "cfdriver_matched", 5)


def test_arms_hold_the_same_originals_in_every_slot_but_the_replaced_ones():
    """train is in slot order: every arm's slot i holds the finetuned arm's original i unless a CF or control
    replaced it; cfdriver and random replace the same slots (with a CF and its own control), cfdriver_matched
    slots of the CFs' classes, each with a CF of the same class."""
    m = meta(originals=60, cfs=6, controls=6)
    origin = np.asarray(m["origin"])
    cls = np.where(origin == "original", np.arange(len(origin)) % 3, 0)
    cls[np.flatnonzero(origin == "cf")[::4]] = 2
    m["action_class"] = np.array(cls, dtype=object)
    m["action_class"][origin == "random"] = 1
    arms = [*ARMS, "cfdriver_matched"]
    for seed in (0, 4):
        d, p = plans(m, seed=seed, arms=arms)
        base = p["finetuned"].train
        assert d.k > 0 and len(p["finetuned"].replaced) == 0
        for arm in arms[1:]:
            x = p[arm]
            differs = np.flatnonzero(x.train != base)
            assert np.array_equal(differs, x.replaced) and len(differs) == d.k
            assert set(origins(m, x.train[x.replaced])) == {"random" if arm == "random" else "cf"}
            assert np.array_equal(np.sort(base[x.replaced]), x.dropped)
        assert np.array_equal(p["cfdriver"].replaced, p["random"].replaced)
        cf_ids = np.asarray(m["cf_id"])
        assert np.array_equal(cf_ids[p["cfdriver"].train[p["cfdriver"].replaced]],
                              cf_ids[p["random"].train[p["random"].replaced]])  # a CF and its control share a slot
        mt = p["cfdriver_matched"]
        c = np.asarray(m["action_class"]).astype(int)
        assert np.array_equal(c[mt.train[mt.replaced]], c[base[mt.replaced]])  # a slot keeps its class
        assert p["cfdriver"].dropped_sha256 == p["random"].dropped_sha256 != p["finetuned"].dropped_sha256
        assert p["cfdriver"].classes["swapped_in"] == p["cfdriver_matched"].classes["dropped"]
        assert p["cfdriver_matched"].classes["train"] == p["finetuned"].classes["train"]
        assert sum(p["cfdriver"].classes["swapped_in"].values()) == d.k
