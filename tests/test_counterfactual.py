"""CF search constraints, DiCE under a time budget, edit planning, and realisation in a real SUMO town."""

import math
import time

import numpy as np
import pandas as pd
import polars as pl
import pytest

from pipelines.counterfactual.constraints import canonical, check_counterfactual, query_spec
from pipelines.counterfactual.edits import (
    EditPlanError, InsertActor, MoveActor, RemoveActor, SetSignal, edit_kind, plan_edits,
)
from pipelines.counterfactual.params import CFParams
from pipelines.counterfactual.search import CFSearcher, dice_background, make_query
from pipelines.observe.observe import padding_slot
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import (
    PAD, PEDESTRIAN, SIGNAL, STATE_GREEN, STATE_RED, STOP_SIGN, VEHICLE, feature_names,
)
from pipelines.observe.synthetic import random_observations, rule_label
from pipelines.student.model import class_names, train_student
from pipelines.student.params import StudentParams
from pipelines.world.state import EgoState

OBS = ObserveParams()
NAMES = feature_names(4)


def row_of(slots, ego_speed=5.0, stop_kind=PAD, stop_dist=50.0):
    vals = [ego_speed, 13.9, 50.0, 0.0, stop_kind, stop_dist, 0.0, 50.0]
    for k in range(4):
        vals += slots[k] if k < len(slots) else padding_slot(OBS)
    return np.array(vals, dtype=np.float64)


SCENE = row_of([[VEHICLE, 12.0, 3.2, 3.14, 6.0, 0], [PEDESTRIAN, 15.0, -6.0, 1.57, 1.0, 0],
                [SIGNAL, 30.0, 0.0, 0.0, 0.0, STATE_GREEN]], stop_kind=SIGNAL, stop_dist=30.0)
IDS = ("veh1", "ped1", "tls:J3:2", "")


def test_only_realisable_features_vary_within_plausible_ranges():
    spec = query_spec(SCENE, 4, CFParams(), OBS)
    assert set(spec.features_to_vary) == {"s0_x", "s0_y", "s0_speed", "s1_x", "s1_y", "s1_speed", "s2_state",
                                          "s3_type", "s3_x", "s3_y", "s3_speed"}
    assert spec.permitted_range["s1_y"] == (-12.0, 0.0)  # the pedestrian keeps its side of the road
    assert spec.permitted_range["s2_state"] == (STATE_GREEN, STATE_RED)
    assert spec.permitted_range["s0_speed"] == (0.0, 15.0)
    stop_sign = row_of([[STOP_SIGN, 8.0, 0.0, 0.0, 0.0, 6]] * 4)
    assert query_spec(stop_sign, 4, CFParams(), OBS).empty


def test_check_rejects_frozen_out_of_range_and_non_integer_changes():
    spec = query_spec(SCENE, 4, CFParams(), OBS)
    cf = SCENE.copy()
    cf[NAMES.index("s2_state")] = STATE_RED
    assert check_counterfactual(SCENE, cf, spec, 4, CFParams()) == []
    frozen = cf.copy()
    frozen[NAMES.index("ego_speed")] = 0.0
    assert any("frozen feature ego_speed" in r for r in check_counterfactual(SCENE, frozen, spec, 4, CFParams()))
    heading = cf.copy()
    heading[NAMES.index("s0_yaw")] = 0.0
    assert any("frozen feature s0_yaw" in r for r in check_counterfactual(SCENE, heading, spec, 4, CFParams()))
    far = cf.copy()
    far[NAMES.index("s1_y")] = 3.0  # pedestrian jumps to the other side
    assert any("s1_y=3 outside" in r for r in check_counterfactual(SCENE, far, spec, 4, CFParams()))
    frac = cf.copy()
    frac[NAMES.index("s2_state")] = 2.5
    assert any("not an integer" in r for r in check_counterfactual(SCENE, frac, spec, 4, CFParams()))
    assert check_counterfactual(SCENE, SCENE, spec, 4, CFParams()) == ["no feature changed"]


def test_canonical_cf_drops_out_of_range_actors_and_resorts():
    cf = SCENE.copy()
    cf[NAMES.index("s0_x")] = 49.5
    cf[NAMES.index("s0_y")] = 8.0  # 50.1 m: out of the 50 m range -> removed
    cf[NAMES.index("s3_type")] = PEDESTRIAN
    cf[NAMES.index("s3_x")], cf[NAMES.index("s3_y")] = 5.0, 1.0  # inserted pedestrian, nearest of all
    can, ids = canonical(cf, IDS, 4, OBS)
    assert ids == ("new3", "ped1", "tls:J3:2", "")
    assert can[NAMES.index("s0_type")] == PEDESTRIAN and can[NAMES.index("s3_type")] == PAD


def test_canonical_cf_brings_the_reserve_into_vacated_slots_as_the_edited_world_observes():
    """A queue of five cars before a red light 40 m ahead: the slots hold the three nearest cars and the
    light (kept as the next stop line). Removing the leader or pushing it out of range, the edited world
    observes the fourth car in its place: the canonical CF with the frame's reserve says the same, row by
    row and in the vectorised form the student is asked on."""
    from pipelines.counterfactual.constraints import canonical_block
    from pipelines.observe.observe import observe, reserve_slots, round_features
    from pipelines.world.state import ActorKind, ControlKind, TrafficControl
    from tests.test_observe import actor, scene

    red = TrafficControl(ControlKind.SIGNAL, s=140.0, x=40.0, y=0.0, yaw=0.0, state="r", junction="J1",
                         tls_id="J1", link_index=2)
    cars = [actor(f"c{i}", ActorKind.VEHICLE, 8.0 + 6.0 * i, 0.0) for i in range(5)]  # 8, 14, 20, 26, 32 m
    factual = scene(cars, controls=(red,))
    o = observe(factual)
    row = round_features(o.features, NAMES, np.float64)  # as make_query: float32 artefacts off
    assert o.slot_ids == ("c0", "c1", "c2", "tls:J1:2")
    reserve, reserve_ids = reserve_slots(factual, o.slot_ids, OBS)
    assert reserve_ids == ("c3", "c4")
    # the query itself is its own canonical form: the reserve never displaces a slot, nor the light
    assert canonical(row, o.slot_ids, 4, OBS, reserve, reserve_ids)[0].tolist() == row.tolist()
    away = row.copy()
    away[NAMES.index("s0_x")] = 60.0  # the leader pushed out of range (removed when realised)
    moved = row.copy()
    moved[NAMES.index("s1_x")], moved[NAMES.index("s1_y")] = 45.0, 3.2  # c1 moved beyond the queue, still in range
    edited_away = observe(scene(cars[1:], controls=(red,)))
    c1 = dict(cars[1], x=45.0, y=3.2)
    edited_moved = observe(scene([cars[0], c1, *cars[2:]], controls=(red,)))
    for cf_row, edited in ((away, edited_away), (moved, edited_moved)):
        can, ids = canonical(cf_row, o.slot_ids, 4, OBS, reserve, reserve_ids)
        assert ids == edited.slot_ids
        np.testing.assert_allclose(can, edited.features, atol=1e-4)
        np.testing.assert_allclose(canonical_block(cf_row[None, :], 4, OBS, reserve)[0], can, atol=1e-9)
    assert edited_away.slot_ids == ("c1", "c2", "c3", "tls:J1:2")
    # without the reserve the vacated slot reads as padding: a road that is not there
    assert canonical(away, o.slot_ids, 4, OBS)[1] == ("c1", "c2", "tls:J1:2", "")


def test_edit_plan_of_each_kind_and_impossible_edits():
    ego = EgoState(100.0, 50.0, math.pi / 2, 5.0)  # heading north: ego x = world +y
    cf = SCENE.copy()
    cf[NAMES.index("s0_x")], cf[NAMES.index("s0_speed")] = 4.0, 0.0
    cf[NAMES.index("s1_x")], cf[NAMES.index("s1_y")] = 60.0, -6.0
    cf[NAMES.index("s2_state")] = STATE_RED
    cf[NAMES.index("s3_type")], cf[NAMES.index("s3_x")], cf[NAMES.index("s3_y")] = PEDESTRIAN, 6.0, 0.5
    edits = plan_edits(SCENE, cf, IDS, ego, OBS, "cfA")
    mv, rm, sig, ins = edits
    assert isinstance(mv, MoveActor) and (mv.x, mv.y, mv.speed) == (pytest.approx(100 - 3.2), pytest.approx(54.0), 0.0)
    assert isinstance(rm, RemoveActor) and rm.actor_id == "ped1"
    assert sig == SetSignal("J3", 2, "r")
    assert isinstance(ins, InsertActor) and ins.actor_id == "cfA_3" and ins.slot_type == PEDESTRIAN
    assert edit_kind(edits) == "mixed" and edit_kind([sig]) == "signal"
    only_pad_xy = SCENE.copy()
    only_pad_xy[NAMES.index("s3_x")] = 10.0  # an empty slot that stays empty: nothing to realise
    with pytest.raises(EditPlanError, match="changes nothing"):
        plan_edits(SCENE, only_pad_xy, IDS, ego, OBS)


@pytest.fixture(scope="module")
def student_and_background():
    X = random_observations(2000, 0)
    y = rule_label(X)
    m = train_student(pl.DataFrame(X, schema=list(NAMES)), y, StudentParams(n_estimators=40, max_depth=5))
    return m, dice_background(pd.DataFrame(X, columns=list(NAMES)), m, 1000, 0), X


def test_search_returns_checked_cfs_of_the_target_class(student_and_background):
    m, bg, X = student_and_background
    cf = CFParams(isolation="inline", time_budget_s=30.0, min_target_proba=0.6)
    s = CFSearcher(m, bg, cf, OBS)
    results = [s.search(make_query(f"q{i}", X[i], ("a", "b", "c", "d"), m, cf, OBS)) for i in range(6)]
    found = [r for r in results if r.status == "found"]
    assert len(found) >= 4
    for r in found:
        assert r.query.target_class != r.query.query_class
        for c in r.valid:  # passing CFs respect the spec and reach the target on the canonical form
            assert check_counterfactual(r.query.row, c.raw, r.query.spec, 4, cf) == []
            assert c.student_class == r.query.target_class


def test_a_query_whose_first_target_is_out_of_reach_is_searched_for_the_next(student_and_background):
    # the fixture's SLOW hangs on the junction distance and curvature, which no edit may change: from a STOP far
    # from junctions and bends, SLOW is out of reach and the rule's next class, GO, is searched instead
    m, bg, X = student_and_background
    cf = CFParams(isolation="inline", time_budget_s=30.0, min_target_proba=0.6,
                  target_of={"GO": "STOP", "SLOW": "STOP", "STOP": ["SLOW", "GO"]})
    s = CFSearcher(m, bg, cf, OBS)
    y = m.predict(pd.DataFrame(X, columns=list(NAMES)))
    far = (y == 2) & (X[:, NAMES.index("junction_dist")] >= 8.0) & (X[:, NAMES.index("curvature_ahead")] <= 0.6)
    results = [s.search(make_query(f"q{i}", X[i], ("a", "b", "c", "d"), m, cf, OBS)) for i in np.flatnonzero(far)[:4]]
    found = [r for r in results if r.status == "found"]
    assert found, [r.reason for r in results]
    for r in found:
        assert r.query.target_class == class_names().index("GO") and "no passing CF for SLOW" in r.reason
        assert all(c.student_class == r.query.target_class for c in r.valid)


def scene_of(row: np.ndarray):
    """The WorldState whose observation is ``row``, on the hand-built two-way road of test_cf_projection
    (ego on its eastbound lane), and the slot ids."""
    from pipelines.world.state import Actors, WorldState

    ego = EgoState(0.0, -1.6, 0.0, 5.0)
    kinds = {VEHICLE: 0, 2: 1, PEDESTRIAN: 3}  # slot type -> ActorKind
    recs, ids = [], []
    for k in range(4):
        t, x, y, yaw = (row[NAMES.index(f"s{k}_{f}")] for f in ("type", "x", "y", "yaw"))
        if int(t) in kinds:
            wx, wy = ego.to_world(x, y)
            recs.append(dict(id=f"a{k}", kind=kinds[int(t)], x=float(wx), y=float(wy), yaw=float(yaw), speed=3.0,
                             length=4.0, width=1.8, height=1.5))
        ids.append(f"a{k}" if int(t) in kinds else ("tls:J:0" if int(t) == SIGNAL else ""))
    return WorldState(0.0, 0, "T", ego, Actors.from_records(recs) if recs else Actors.empty()), tuple(ids)


def test_projection_in_the_loop_returns_only_realisable_cfs(student_and_background):
    """With a projector, DiCE searches on what the world would realise: every CF it returns projects onto a
    lane without overlaps, query after query (each with its own frame)."""
    from pipelines.counterfactual.project import Projector
    from tests.test_cf_projection import SNAP

    m, bg, X = student_and_background
    cf = CFParams(isolation="inline", time_budget_s=30.0, min_target_proba=0.6)
    proj = Projector(SNAP, cf, OBS)
    s = CFSearcher(m, bg, cf, OBS, projector=proj)
    n_found = n_cfs = 0
    for i in range(8):
        state, ids = scene_of(X[i])
        q = make_query(f"q{i}", X[i], ids, m, cf, OBS)
        r = s.search(q, state)
        n_found += r.status == "found"
        for c in r.candidates:
            n_cfs += 1
            assert not any("not realisable" in x for x in c.reasons), c.reasons
            if c.passes:  # of the class searched last (r.query: the rule's next class after a miss)
                t = r.query.target_class
                assert c.student_class == t and c.target_proba >= cf.min_proba(class_names()[t])
    assert n_found >= 3 and n_cfs >= 6


def test_barren_round_cap_gives_up_only_searches_that_found_nothing(student_and_background):
    """max_barren_rounds ends a target's search after that many rounds without one sample of it; a search
    with a hit by then runs on untouched (same seed, same samples), so it returns exactly the CFs it did
    without the cap."""
    from pipelines.counterfactual.project import Projector
    from tests.test_cf_projection import SNAP

    m, bg, X = student_and_background
    base = CFParams(isolation="inline", time_budget_s=30.0, min_target_proba=0.6, target_of={
        "GO": "STOP", "SLOW": "STOP", "STOP": "GO"})
    capped_cf = base.model_copy(update={"max_barren_rounds": 2})
    free, capped = (CFSearcher(m, bg, c, OBS, projector=Projector(SNAP, c, OBS)) for c in (base, capped_cf))
    same = given_up = 0
    for i in range(12):
        state, ids = scene_of(X[i])
        q = make_query(f"q{i}", X[i], ids, m, base, OBS)
        a, b = free.search(q, state), capped.search(q, state)
        rounds = capped._engine.backend_model.rounds
        if b.candidates:
            assert [c.raw.tolist() for c in b.candidates] == [c.raw.tolist() for c in a.candidates]
            same += 1
        else:
            assert b.status == "none_found" and rounds == 2  # gave up at the cap (DiCE would run ~one per feature)
            given_up += 1
    assert same >= 3 and given_up >= 1, (same, given_up)


def test_query_with_no_possible_cf_is_none_found_and_overruns_are_cut(student_and_background):
    _, _, X = student_and_background
    y = rule_label(X)
    keep = y != 2  # a student that never says STOP: GO -> STOP has no counterfactual at all
    never_stop = train_student(pl.DataFrame(X[keep], schema=list(NAMES)), y[keep], StudentParams(n_estimators=20, max_depth=3))
    bg = dice_background(pd.DataFrame(X[keep], columns=list(NAMES)), never_stop, 500, 0)
    go_row = next(r for r, lab in zip(X[keep], y[keep]) if lab == 0)
    cf = CFParams(time_budget_s=20.0)
    with CFSearcher(never_stop, bg, cf, OBS) as s:
        s.warm_up()
        q = make_query("none", go_row, ("a", "b", "c", "d"), never_stop, cf, OBS)
        t0 = time.perf_counter()
        r = s.search(q)
        assert r.status == "none_found" and not r.candidates and time.perf_counter() - t0 < 20.0
    # genetic with a huge iteration budget on the impossible query: cut at the budget, worker replaced
    slow = CFParams(method="genetic", genetic_maxiterations=100000, time_budget_s=1.5)
    with CFSearcher(never_stop, bg, slow, OBS) as s:
        s.warm_up()
        t0 = time.perf_counter()
        r = s.search(make_query("hang", go_row, ("a", "b", "c", "d"), never_stop, slow, OBS))
        assert r.status == "timeout" and time.perf_counter() - t0 < 1.5 + 3.0
        assert s.restarts == 1


# -- realisation in a real SUMO town ---------------------------------------------------------------

def _drive(files, static_map, plan, params, hook=None, n_steps=60, anchor_step=25):
    """Expert closed loop; ``hook(world, state, action, memory)`` at ``anchor_step``; the states after it."""
    from pipelines.expert import Expert
    from pipelines.world.session import World

    expert = Expert(params.expert)
    out, extra = [], None
    with World(files, params.world, seed=5, static_map=static_map) as world:
        state, memory = world.start(plan), None
        for step in range(n_steps):
            action, new_memory = expert.act(state, plan, memory)
            if step == anchor_step and hook is not None:
                extra = hook(world, state, action, memory)
            memory = new_memory
            world.advance(action.control)
            state = world.state()
            if step >= anchor_step:
                a = state.actors
                out.append((state.ego.x, state.ego.y, state.ego.speed, a.ids, a.x.copy(), a.y.copy(), a.speed.copy(),
                            tuple(sorted(state.tls_states.items()))))
    return out, extra


def _edits_for(state, plan):
    """One edit of each kind on the live scene: move the nearest vehicle, turn a signal, insert a vehicle
    on the route ahead (outside junctions), remove the nearest pedestrian (or another vehicle)."""
    a, ego = state.actors, state.ego
    d = np.hypot(a.x - ego.x, a.y - ego.y)
    veh = [i for i in np.argsort(d) if a.kind[i] == 0 and not a.parked[i]]
    ped = [i for i in np.argsort(d) if a.kind[i] == 3]
    edits = []
    if veh:
        i = veh[0]
        edits.append(MoveActor(a.ids[i], VEHICLE, float(a.x[i] + 3 * math.cos(a.yaw[i])), float(a.y[i] + 3 * math.sin(a.yaw[i])),
                               float(a.yaw[i]), 2.0))
    tls = next(iter(sorted(state.tls_states)))
    edits.append(SetSignal(tls, 0, "r" if state.tls_states[tls][0] != "r" else "G"))
    s_ins = next(s for s in np.arange(ego.route_s + 12, plan.length, 2.0) if not plan.span_at(s).junction
                 and not plan.span_at(s + 6).junction and not plan.span_at(s - 6).junction)
    x, y, h = plan.point_at(float(s_ins))
    edits.append(InsertActor("cf_ins", VEHICLE, x, y, h, 3.0))
    removable = ped[:1] or veh[1:2]
    if removable:
        i = removable[0]
        edits.append(RemoveActor(a.ids[i], PEDESTRIAN if a.kind[i] == 3 else VEHICLE))
    return edits


@pytest.mark.parametrize("mode", ["reload", "fork"])
def test_each_edit_kind_realised_and_the_factual_run_continues_unchanged(mini_town, smoke_params, mode):
    from pipelines.counterfactual.realise import AnchorFrame, _detour, _in_forked_child, _restore_programs
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes

    files, static_map, net = mini_town
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "short"))
    records = {}

    def detour(world, state, action, memory):
        from pipelines.expert import Expert
        import tempfile
        from pathlib import Path

        expert = Expert(smoke_params.expert)
        anchor = AnchorFrame(world, plan, expert, memory, state, action.control, False, OBS)
        edits = _edits_for(state, plan)
        off_net = [MoveActor(edits[0].actor_id, VEHICLE, 1e4, 1e4, 0.0, 1.0)] if isinstance(edits[0], MoveActor) else []
        inserts = [e for e in edits if e.kind == "insert"]
        edits = [e for e in edits if e.kind != "insert"]
        if mode == "fork":
            for e in [edits, off_net, inserts]:
                got = _in_forked_child(lambda e=e: _detour(anchor, e, 2), 30)
                records[len(records)] = got
        else:
            snap = world.checkpoint(Path(tempfile.mkdtemp()) / "a.xml")
            for e in [edits, off_net, inserts]:
                programs = {}
                rec = _detour(anchor, e, 2, force_insert=False, programs=programs)
                _restore_programs(programs)
                world.load_state(snap)
                records[len(records)] = rec
        return None

    def checkpoint_only(world, state, action, memory):
        # the factual branch also continues from a loaded state
        # (docs/design.md, section 'Bit-exact replay with saveState and loadState')
        if mode == "reload":
            import tempfile
            from pathlib import Path

            world.checkpoint(Path(tempfile.mkdtemp()) / "a.xml")

    with_cf, _ = _drive(files, static_map, plan, smoke_params, detour)
    without_cf, _ = _drive(files, static_map, plan, smoke_params, checkpoint_only)
    assert len(with_cf) == len(without_cf) > 10
    for a, b in zip(with_cf, without_cf):
        assert a[0:3] == b[0:3] and a[3] == b[3] and a[7] == b[7]
        assert np.array_equal(a[4], b[4]) and np.array_equal(a[5], b[5]) and np.array_equal(a[6], b[6])
    real, refused, inserted = records[0], records[1], records[2]
    assert real.status == "realised", real.reason
    kinds = {e.kind for e in real.edits}
    assert {"move", "signal", "remove"} <= kinds
    assert math.isfinite(real.realisation_error_m) and real.realisation_error_m < 2.0
    assert inserted.status == "realised", inserted.reason
    # an inserted car SUMO did not place is not silently counted as realised (SUMO held it back in this scene)
    assert math.isfinite(inserted.realisation_error_m) == ("cf_ins" in inserted.edited_state.actors.ids)
    sig = next(e for e in real.edits if e.kind == "signal")
    assert real.edited_state.tls_states[sig.tls_id][sig.link_index] == sig.state
    for e in real.edits:
        if e.kind == "remove":
            assert e.actor_id not in real.edited_state.actors.ids
    assert real.expert_class in (0, 1, 2) and real.observation is not None
    if off_net_expected := refused.edits:
        assert refused.status == "refused" and "outside the network" in refused.reason, refused.reason
        assert off_net_expected[0].x == 1e4


def test_the_decision_slice_shows_a_query_whose_cfs_move_one_actor_only():
    from pipelines.counterfactual.figures import pick_slice

    def rows(key, q, cfs):
        return [{"query_key": key, "passes_check": True, **{f"q_{n}": float(v) for n, v in zip(NAMES, q)},
                 **{f"cf_{n}": float(v) for n, v in zip(NAMES, c)}} for c in cfs]

    mixed = [SCENE.copy() for _ in range(3)]
    for c in mixed:  # moves slot 0 and turns the signal: no single-slot slice holds these
        c[NAMES.index("s0_x")] += 5.0
        c[NAMES.index("s2_state")] = STATE_RED
    single = [SCENE.copy() for _ in range(2)]
    for j, c in enumerate(single):
        c[NAMES.index("s1_x")], c[NAMES.index("s1_y")] = 20.0 + j, -4.0
    samples = pl.DataFrame(rows("mixed", SCENE, mixed) + rows("single", SCENE, single))
    q, cfs, fx, fy = pick_slice(samples, 4)
    assert (fx, fy) == ("s1_x", "s1_y") and len(cfs) == 2 and np.array_equal(q, SCENE)
    assert pick_slice(pl.DataFrame(rows("mixed", SCENE, mixed)), 4) is None


def test_quality_report_counts_on_a_hand_built_samples_table():
    """Six CFs of two queries: four pass (three realised, one refused), two of them valid; of the one
    realised invalid CF, the student still gives the target on the edited world (its own error)."""
    from pipelines.counterfactual.quality import cf_quality
    from pipelines.counterfactual.samples import cf_samples_schema

    base = {c: (0.0 if t in (pl.Float64,) else 0) for c, t in cf_samples_schema(4).items()
            if t not in (pl.String, pl.Boolean)}
    rows = []
    for j, (qk, passes, status, valid, s_re, err, kind) in enumerate([
            ("a", True, "realised", True, 2, 0.5, "signal"), ("a", True, "realised", True, 2, 1.0, "vehicle_moved"),
            ("a", True, "realised", False, 2, 3.0, "vehicle_moved"), ("b", True, "refused", False, -1, math.inf, "inserted"),
            ("b", False, "not_checked", False, -1, math.inf, ""), ("b", False, "not_checked", False, -1, math.inf, "")]):
        rows.append({**base, "query_key": qk, "cf_index": j, "target_class": 2, "passes_check": passes, "status": status,
                     "valid": valid, "valid_unattributed": valid,
                     "student_realised": s_re, "realisation_error_m": err, "edit_kind": kind,
                     "check_reason": "" if passes else "surplus: beyond", "l1": 1.0, "l2": 0.5, "sparsity": 2,
                     "cf_s0_x": float(j), "route_id": "r", "town": "T", "reason": "", "edits_json": "[]",
                     "expert_hazard": ""})
    samples = pl.DataFrame(rows)
    queries = pl.DataFrame({"target_class": [2, 2], "status": ["found", "found"], "elapsed_s": [0.1, 0.3]})
    rep = cf_quality(samples, queries, 4, np.ones(len(NAMES)), 4, 2.0)
    assert (rep["n_cfs"], rep["n_passing"], rep["n_realised"], rep["n_valid"]) == (6, 4, 3, 2)
    assert rep["expert_validity"] == 0.5 and rep["expert_validity_realised"] == pytest.approx(2 / 3)
    assert rep["student_error_share_of_invalid"] == 1.0
    assert rep["realised_within_tolerance"] == pytest.approx(2 / 3) and rep["realisation_error_m_median"] == 1.0
    assert rep["valid_per_anchor"] == 0.5 and rep["rejected"] == {"surplus": 2}
    assert rep["by_edit_kind"]["vehicle_moved"]["expert_validity"] == 0.5
    assert rep["by_target_class"]["STOP"]["queries_found"] == 2


def test_a_signal_program_that_cannot_be_restored_is_an_error():
    """Reload mode puts back the programs of the signals a detour switched; one SUMO refuses is raised, not
    swallowed (the factual run would go on with the edited signal)."""
    from pipelines.counterfactual.realise import _restore_programs

    _restore_programs({})  # nothing switched: nothing to do
    with pytest.raises(RuntimeError, match="no_such_tls"):
        _restore_programs({"no_such_tls": "0"})


def test_finetune_shares_of_the_valid_cfs():
    from pipelines.counterfactual.quality import finetune_shares

    rep = {"n_valid": 10, "n_anchors": 40, "n_passing": 20, "expert_validity": 0.5}
    got = finetune_shares(rep, 90)
    assert got["valid_cf_share_of_finetune_set"] == 0.1 and got["valid_cf_share_equal_budget"] == 10 / 90
    assert got["anchors_per_factual_frame"] == 40 / 90 and got["factual_frames"] == 90
    assert not got["meets_expert_validity_floor"]
    assert finetune_shares({**rep, "expert_validity": 0.6}, 90)["meets_expert_validity_floor"]
    assert not finetune_shares({**rep, "n_passing": 0, "expert_validity": 1.0}, 0)["meets_expert_validity_floor"]
