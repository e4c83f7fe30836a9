"""A CF is valid only where its edit caused the expert's decision (the null edit), and the random-edit control."""

import math

import numpy as np
import polars as pl
import pytest

from pipelines.counterfactual.control import control_rng, draw_random_edit, edit_pattern, realise_random_controls
from pipelines.counterfactual.params import CFParams
from pipelines.observe.schema import PEDESTRIAN, VEHICLE, feature_names
from pipelines.student.model import class_names

GO, SLOW, STOP = (class_names().index(c) for c in ("GO", "SLOW", "STOP"))
CF = CFParams()
ROUTE_SEED = 7


@pytest.fixture(scope="module")
def anchor(mini_town, smoke_params):
    """One anchor of Mini01's short route, the ego cruising (GO) with a pedestrian on the sidewalk behind it and
    three empty slots: four CFs realised with the anchor's null edit, and a random edit for each."""
    from pipelines.collect.schema import LogBuilder
    from pipelines.counterfactual.constraints import query_spec
    from pipelines.counterfactual.project import Projector
    from pipelines.counterfactual.realise import AnchorFrame, realise_at_anchor
    from pipelines.counterfactual.search import Query, projection_context
    from pipelines.expert import Expert
    from pipelines.observe.observe import observe, round_features
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes
    from tests.test_counterfactual import _drive

    files, static_map, net = mini_town
    obs = smoke_params.observe
    names = feature_names(obs.n_slots)
    col = {n: j for j, n in enumerate(names)}
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "short"))
    expert = Expert(smoke_params.expert)
    out = {}

    def cf_row(row, **changes):
        r = row.copy()
        for f, v in changes.items():
            r[col[f]] = v
        return r

    def hook(world, state, action, memory):
        o = observe(state, plan, obs)
        row = round_features(o.features.astype(np.float64), names, np.float64)
        assert int(row[col["s0_type"]]) == PEDESTRIAN and action.action_class == GO  # the scene the tests are about
        ped_x = row[col["s0_x"]]
        car_ahead = dict(s1_type=VEHICLE, s1_x=12.0, s1_y=0.0, s1_speed=0.0)
        items = [(row, cf_row(row, s0_x=ped_x + 1.0), o.slot_ids, GO),  # a step along the sidewalk: no reason to brake
                 (row, cf_row(row, **car_ahead), o.slot_ids, STOP),  # a car standing 12 m ahead
                 (row, cf_row(row, **car_ahead, s0_x=ped_x + 1.0), o.slot_ids, STOP),  # both
                 (row, cf_row(row, s0_x=50.0, s0_y=-12.0), o.slot_ids, GO)]  # the pedestrian out of sight: removed
        anchor = AnchorFrame(world, plan, expert, memory, state, action.control, False, obs)
        reals = realise_at_anchor(anchor, items, "cf25")
        out["strict"] = realise_at_anchor(anchor, items[1:2], "cf25s", null_class=reals[0].null_class,
                                          max_error_m=-1.0)[0]  # the car ahead again, a tolerance nothing meets
        q = Query("Mini01_short_000:25", row, o.slot_ids, GO, STOP, query_spec(row, obs.n_slots, CF, obs))
        projector = Projector.of_map(static_map, CF, obs)
        controlled = [(f"{q.key}:{j}", r) for j, r in enumerate(reals)]
        controls = realise_random_controls(anchor, q, controlled, projector, CF, ROUTE_SEED, reals[0].null_class, "rnd25")
        log = LogBuilder(f"{plan.route.id}#random", plan.route.town)
        for i, (_, r) in enumerate(controls):
            log.add(i, r.edited_state, r.expert_action)
        out.update(reals=reals, controls=controls, log=log, q=q, projector=projector,
                   ctx=projection_context(projector, q, state), ego=state.ego, frame=25,
                   relabel=[int(expert.act(r.edited_state, plan, memory)[0].action_class) for _, r in controls])

    _drive(files, static_map, plan, smoke_params, hook, n_steps=26, anchor_step=25)
    return out


def test_a_cf_whose_null_edit_gives_the_same_decision_is_not_valid(anchor):
    step, car, both, removed = anchor["reals"]
    assert all(r.status == "realised" for r in anchor["reals"]), [r.reason for r in anchor["reals"]]
    assert {r.null_class for r in anchor["reals"]} == {GO}  # the null edit: the same detour, nothing changed
    for r in (step, removed):  # the paper's rule holds (GO is the target), but the world without the edit says GO too
        assert r.reaches_target and r.expert_class == r.null_class and not r.valid
    for r in (car, both):  # the car ahead made the expert stop: the edit caused it
        assert r.expert_class == STOP and r.reaches_target and r.valid
        assert math.isfinite(r.realisation_error_m)  # the car inserted in the fork is in the edited world


def test_a_cf_realised_beyond_max_realisation_error_is_not_valid(anchor):
    car, strict = anchor["reals"][1], anchor["strict"]
    assert car.valid and car.realisation_error_m <= CF.max_realisation_error
    assert strict.status == "realised" and strict.reaches_target and strict.expert_class != strict.null_class
    assert strict.realisation_error_m > -1.0 and not strict.valid  # the expert stopped, but beyond the tolerance


def test_a_random_removal_is_drawn_out_of_sight_not_put_in_a_corner(anchor):
    from pipelines.counterfactual.control import _draw_row, out_of_sight_point
    from pipelines.observe.schema import slot_col

    q, obs = anchor["q"], anchor["projector"].obs
    names = feature_names(obs.n_slots)
    col = {n: j for j, n in enumerate(names)}
    pattern = (("removed", PEDESTRIAN),)
    rows = [_draw_row(q, pattern, np.random.default_rng(i), obs.n_slots, obs.sensor_range) for i in range(40)]
    box = {n: q.spec.permitted_range[slot_col(0, n)] for n in ("x", "y", "speed")}
    pts = np.array([[r[col["s0_x"]], r[col["s0_y"]], r[col["s0_speed"]]] for r in rows])
    assert (np.hypot(pts[:, 0], pts[:, 1]) > obs.sensor_range).all()  # out of sight: a removal
    for j, n in enumerate(("x", "y", "speed")):
        assert (pts[:, j] >= box[n][0]).all() and (pts[:, j] <= box[n][1]).all()
    assert len({tuple(p) for p in pts.round(6)}) == len(rows)  # drawn, not one corner
    assert np.ptp(pts[:, 1]) > 0.3 * (box["y"][1] - box["y"][0])  # spread over the out-of-sight band
    # the same rule alone: a vehicle's band on both sides of the road
    rng = np.random.default_rng(0)
    xy = np.array([out_of_sight_point((-10.0, 50.0), (-8.0, 8.0), 50.0, rng) for _ in range(200)])
    assert (np.hypot(xy[:, 0], xy[:, 1]) > 50.0).all() and (xy[:, 1] < 0).any() and (xy[:, 1] > 0).any()


def test_random_edits_have_the_kinds_and_counts_of_their_cfs(anchor):
    patterns = []
    for (draw, r), cf_real in zip(anchor["controls"], anchor["reals"]):
        assert draw.row is not None and r is not None and r.status == "realised", (draw.reason, r and r.reason)
        assert edit_pattern(r.edits) == edit_pattern(cf_real.edits) == draw.pattern
        assert r.edit_kind == cf_real.edit_kind and len(r.edits) == len(cf_real.edits)
        if cf_real.edit_kind != "removed":  # one pedestrian in the scene: the only one a removal can take
            assert r.edits != cf_real.edits  # drawn, not the CF's
        patterns.append(draw.pattern)
    assert patterns == [(("pedestrian_moved", PEDESTRIAN),), (("inserted", VEHICLE),),
                        (("inserted", VEHICLE), ("pedestrian_moved", PEDESTRIAN)), (("removed", PEDESTRIAN),)]


def test_a_random_edit_frame_is_labelled_by_the_expert_on_the_edited_world(anchor):
    from pipelines.sensors.sources import random_frames_to_render

    controls = anchor["controls"]
    assert [r.expert_class for _, r in controls] == anchor["relabel"]  # the expert asked again on each edited state
    assert all(r.null_class == GO and not r.reaches_target and not r.valid for _, r in controls)  # no target
    samples = pl.DataFrame({"route_id": "Mini01_short_000", "town": "Mini01", "frame": anchor["frame"],
                            "query_key": anchor["q"].key, "cf_index": list(range(len(controls))),
                            "random_frame": list(range(len(controls))),
                            "expert_class": [r.expert_class for _, r in controls], "status": "realised"},
                           schema_overrides={"frame": pl.Int32, "cf_index": pl.Int32, "random_frame": pl.Int32,
                                             "expert_class": pl.Int8})
    frames = random_frames_to_render(samples, anchor["log"].tables()["frames"], "test")
    assert frames["action_class"].to_list() == anchor["relabel"]
    assert frames["cf_id"].to_list() == [f"{anchor['q'].key}:{j}" for j in range(len(controls))]
    assert set(frames["route_id"]) == {"Mini01_short_000"} and set(frames["anchor_frame"]) == {anchor["frame"]}


def test_random_edits_are_deterministic_with_a_seed(anchor):
    q, projector, ctx, ego = anchor["q"], anchor["projector"], anchor["ctx"], anchor["ego"]
    realised = anchor["controls"][2][0]  # the mixed pattern: a car inserted and the pedestrian moved

    def draw(seed, cf_id):
        rng = control_rng(seed, ROUTE_SEED, cf_id)
        return draw_random_edit(q, cf_id, realised.pattern, ego, rng, projector, ctx, CF, projector.obs).row

    assert np.array_equal(draw(CF.random_control_seed, realised.cf_id), realised.row)  # the one realised, drawn again
    assert not np.array_equal(draw(CF.random_control_seed + 1, realised.cf_id), realised.row)  # another seed
    assert not np.array_equal(draw(CF.random_control_seed, f"{q.key}:9"), realised.row)  # another CF


def test_quality_counts_the_cfs_beyond_max_realisation_error_apart_from_the_null_edits():
    from pipelines.counterfactual.quality import cf_quality
    from pipelines.counterfactual.samples import cf_samples_schema

    names = feature_names(4)
    # (valid, valid_unattributed, expert, null, error): valid; beyond the 2 m; removed by the null edit (and far)
    cases = [(True, True, STOP, GO, 0.5), (False, True, STOP, GO, 3.0), (False, True, STOP, STOP, 3.0)]
    rows = [{"query_key": "q", "cf_index": j, "target_class": STOP, "passes_check": True, "status": "realised",
             "edit_kind": "vehicle_moved", "valid": v, "valid_unattributed": u, "expert_class": e, "null_class": nc,
             "check_reason": "", "student_realised": STOP, "realisation_error_m": err, "l1": 1.0, "l2": 1.0,
             "sparsity": 1, **{f"cf_{n}": float(j) for n in names}} for j, (v, u, e, nc, err) in enumerate(cases)]
    samples = pl.DataFrame(rows, schema={k: v for k, v in cf_samples_schema(4).items() if k in rows[0]})
    queries = pl.DataFrame({"target_class": [STOP], "status": ["found"], "elapsed_s": [0.1]})
    rep = cf_quality(samples, queries, 1, np.ones(len(names)), 4, 2.0)
    assert (rep["n_valid"], rep["n_valid_unattributed"]) == (1, 3)
    assert (rep["n_beyond_realisation_error"], rep["n_removed_by_null_edit"]) == (1, 1)


def test_quality_counts_the_formerly_valid_cfs_the_null_edit_removes_by_kind():
    from pipelines.counterfactual.quality import cf_quality
    from pipelines.counterfactual.samples import cf_samples_schema, random_samples_schema

    names = feature_names(4)
    cases = [("signal", True, True, STOP), ("signal", False, True, STOP), ("inserted", False, True, STOP),
             ("inserted", False, False, GO), ("vehicle_moved", True, True, STOP)]
    rows = [{"query_key": "q", "cf_index": j, "target_class": STOP, "passes_check": True, "status": "realised",
             "edit_kind": kind, "valid": valid, "valid_unattributed": unattributed, "expert_class": e,
             "check_reason": "", "student_realised": STOP, "realisation_error_m": 0.5,
             "l1": 1.0, "l2": 1.0, "sparsity": 1,
             **{f"cf_{n}": float(j) for n in names}} for j, (kind, valid, unattributed, e) in enumerate(cases)]
    samples = pl.DataFrame(rows, schema={k: v for k, v in cf_samples_schema(4).items() if k in rows[0]})
    randoms = pl.DataFrame(
        [{"cf_edit_kind": "signal", "status": "realised", "expert_class": STOP, "cf_expert_class": STOP,
          "decision_changed": True, "attempts": 1},
         {"cf_edit_kind": "vehicle_moved", "status": "realised", "expert_class": GO, "cf_expert_class": STOP,
          "decision_changed": False, "attempts": 3},
         {"cf_edit_kind": "vehicle_moved", "status": "not_drawn", "expert_class": -1, "cf_expert_class": STOP,
          "decision_changed": False, "attempts": 200}],
        schema={k: v for k, v in random_samples_schema(4).items()
                if k in ("cf_edit_kind", "status", "expert_class", "cf_expert_class", "decision_changed", "attempts")})
    queries = pl.DataFrame({"target_class": [STOP], "status": ["found"], "elapsed_s": [0.1]})
    rep = cf_quality(samples, queries, 2, np.ones(len(names)), 4, 2.0, randoms)
    assert (rep["n_valid"], rep["n_valid_unattributed"], rep["n_removed_by_null_edit"]) == (2, 4, 2)
    assert rep["expert_validity"] == pytest.approx(2 / 5) and rep["expert_validity_unattributed"] == pytest.approx(4 / 5)
    kinds = {k: (b["n_valid_unattributed"], b["n_removed_by_null_edit"]) for k, b in rep["by_edit_kind"].items()}
    assert kinds == {"signal": (2, 1), "inserted": (1, 1), "vehicle_moved": (1, 0)}
    assert rep["student_error_share_of_invalid"] == 1.0  # the one CF the expert did not follow (GO for STOP)
    rnd = rep["random_control"]
    assert (rnd["n_controls"], rnd["n_drawn"], rnd["n_realised"], rnd["n_decision_changed"]) == (3, 2, 2, 1)
    assert rnd["same_class_as_cf_share"] == 0.5 and rnd["expert_classes"] == {"GO": 1, "SLOW": 0, "STOP": 1}
    assert rnd["by_edit_kind"]["vehicle_moved"]["n_realised"] == 1
