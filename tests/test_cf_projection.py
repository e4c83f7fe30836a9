"""Projection of DiCE CFs onto realisable world positions (hand-built two-way road with sidewalks), and the
sparsest-first pick of a query's CFs."""

import math

import numpy as np
import pytest

from pipelines.counterfactual.params import CFParams
from pipelines.counterfactual.project import LaneSnapper, ProjectionFailed, Projector, edited_slots
from pipelines.counterfactual.search import Candidate, select_sparsest
from pipelines.observe.observe import padding_slot
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import PAD, PEDESTRIAN, VEHICLE, feature_names
from pipelines.world.state import ActorKind, Actors, EgoState, WorldState
from pipelines.world.static_map import LaneGeom

OBS = ObserveParams()
NAMES = feature_names(4)
CF = CFParams()
COL = {n: j for j, n in enumerate(NAMES)}

# an east-west road along y = 0: eastbound lane at y = -1.6, westbound at y = +1.6, sidewalks at y = +-5
LANES = [
    LaneGeom("E_0", "E", "road", np.array([[-100.0, -1.6], [100.0, -1.6]]), 3.2),
    LaneGeom("W_0", "W", "road", np.array([[100.0, 1.6], [-100.0, 1.6]]), 3.2),
    LaneGeom("S_side", "S", "sidewalk", np.array([[-100.0, -5.0], [100.0, -5.0]]), 2.0),
    LaneGeom("N_side", "N", "sidewalk", np.array([[100.0, 5.0], [-100.0, 5.0]]), 2.0),
]
SNAP = LaneSnapper(LANES)


def project_counterfactual(q, cf_row, slot_ids, state, snapper, cf, obs):
    p = Projector(snapper, cf, obs)
    return p.one(q, cf_row, p.context(state, slot_ids))
EGO = EgoState(0.0, -1.6, 0.0, 5.0)  # eastbound, on its lane centre


def world(*actors):
    recs = [dict(id=a, kind=int(k), x=x, y=y, yaw=yaw, speed=3.0, length=4.0, width=1.8, height=1.5) for a, k, x, y, yaw in actors]
    return WorldState(0.0, 0, "T", EGO, Actors.from_records(recs) if recs else Actors.empty())


def row_of(slots):
    vals = [5.0, 13.9, 50.0, 0.0, PAD, 50.0, 0.0, 50.0]
    for k in range(4):
        vals += slots[k] if k < len(slots) else padding_slot(OBS)
    return np.array(vals, dtype=np.float64)


def test_snapper_respects_lane_direction_and_distance():
    s = SNAP.snap(10.0, -0.5, 0.1, ("road",), 3.0, 0.785)
    assert (s.lane_id, s.y, s.dist) == ("E_0", -1.6, pytest.approx(1.1)) and s.yaw == pytest.approx(0.0)
    # heading west at the same point: only the westbound lane qualifies
    s = SNAP.snap(10.0, -0.5, math.pi, ("road",), 3.0, 0.785)
    assert s.lane_id == "W_0" and s.yaw == pytest.approx(math.pi)
    assert SNAP.snap(10.0, -9.0, 0.0, ("road",), 3.0, 0.785) is None  # off the road
    # pedestrians: either walking direction, facing the one nearest their heading
    s = SNAP.snap(3.0, -6.0, -0.2, ("sidewalk",), 3.0, None)
    assert s.lane_id == "S_side" and s.y == -5.0 and abs(s.yaw) < 1e-9


def test_moved_vehicle_snaps_onto_its_lane_and_the_row_takes_the_lane_heading():
    st = world(("v1", ActorKind.VEHICLE, 30.0, -1.6, 0.0))
    q = row_of([[VEHICLE, 30.0, 0.0, 0.0, 3.0, 0]])
    cf = q.copy()
    cf[COL["s0_x"]], cf[COL["s0_y"]], cf[COL["s0_yaw"]] = 8.0, 1.3, 0.0  # DiCE: 8 m ahead, 1.3 m left (between lanes)
    out, moved, slots = project_counterfactual(q, cf, ("v1", "", "", ""), st, SNAP, CF, OBS)
    assert slots == [0] and moved == pytest.approx(1.3)
    assert (out[COL["s0_x"]], out[COL["s0_y"]], out[COL["s0_yaw"]]) == (8.0, 0.0, 0.0)  # onto the ego's (eastbound) lane
    assert out[COL["s0_speed"]] == 3.0 and edited_slots(q, out, 4) == 1


def test_inserted_pedestrian_goes_onto_the_sidewalk_and_impossible_cfs_fail():
    st = world()
    q = row_of([])
    cf = q.copy()
    cf[COL["s0_type"]], cf[COL["s0_x"]], cf[COL["s0_y"]] = PEDESTRIAN, 6.0, 5.8  # world y 4.2: 0.8 m from N_side
    out, moved, _ = project_counterfactual(q, cf, ("", "", "", ""), st, SNAP, CF, OBS)
    assert out[COL["s0_y"]] == pytest.approx(6.6) and moved == pytest.approx(0.8)  # N_side is 6.6 m left of the ego lane
    far = cf.copy()
    far[COL["s0_y"]] = -10.0  # world y -11.6: 6.6 m beyond the south sidewalk
    with pytest.raises(ProjectionFailed, match="no sidewalk lane within 3 m"):
        project_counterfactual(q, far, ("", "", "", ""), st, SNAP, CFParams(snap_max_dist=3.0), OBS)
    far[COL["s0_y"]] = -20.0  # beyond the default radius too
    with pytest.raises(ProjectionFailed, match=f"no sidewalk lane within {CF.snap_max_dist:g} m"):
        project_counterfactual(q, far, ("", "", "", ""), st, SNAP, CF, OBS)
    onto_ego = q.copy()
    onto_ego[COL["s0_type"]], onto_ego[COL["s0_x"]], onto_ego[COL["s0_y"]] = VEHICLE, 1.0, 0.2
    with pytest.raises(ProjectionFailed, match="overlap the ego"):
        project_counterfactual(q, onto_ego, ("", "", "", ""), st, SNAP, CF, OBS)
    # a vehicle moved onto another one that stays where it is
    st2 = world(("v1", ActorKind.VEHICLE, 30.0, -1.6, 0.0), ("v2", ActorKind.VEHICLE, 12.0, -1.6, 0.0))
    q2 = row_of([[VEHICLE, 12.0, 0.0, 0.0, 3.0, 0], [VEHICLE, 30.0, 0.0, 0.0, 3.0, 0]])
    cf2 = q2.copy()
    cf2[COL["s1_x"]] = 13.5
    with pytest.raises(ProjectionFailed, match="overlap another actor"):
        project_counterfactual(q2, cf2, ("v2", "v1", "", ""), st2, SNAP, CF, OBS)


def _cand(q, row, slots, passes=True):
    return Candidate(row, row, ("",) * 4, 0, [] if passes else ["x"], row, 0.0, 0.9, slots, int((np.abs(row - q) > 1e-4).sum()))


def test_sparsest_passing_cfs_are_kept_and_the_rest_say_why():
    q = row_of([[VEHICLE, 30.0, 0.0, 0.0, 3.0, 0]])
    two = q.copy(); two[COL["s0_x"]] = 8.0; two[COL["s1_type"]] = PEDESTRIAN  # noqa: E702
    one_a = q.copy(); one_a[COL["s0_x"]] = 8.0  # noqa: E702
    one_b = q.copy(); one_b[COL["s0_x"]] = 9.0; one_b[COL["s0_speed"]] = 0.0  # noqa: E702
    dup = one_a.copy()
    bad = q.copy(); bad[COL["s0_x"]] = 7.0  # noqa: E702
    cands = select_sparsest([_cand(q, two, 2), _cand(q, one_b, 1), _cand(q, bad, 1, passes=False),
                             _cand(q, one_a, 1), _cand(q, dup, 1)], keep=2)
    kept = [c for c in cands if c.passes]
    assert [c.raw[COL["s0_x"]] for c in kept] == [9.0, 8.0]  # one-slot CFs first (DiCE order among equals... then fewer features)
    assert any("surplus" in r for r in cands[0].reasons) and any("duplicate" in r for r in cands[4].reasons)


def test_block_projection_matches_the_one_row_projection_row_by_row():
    # two cars and a pedestrian near the ego; random DiCE-like rows move them and fill the padding slot
    st = world(("v1", ActorKind.VEHICLE, 20.0, -1.6, 0.0), ("v2", ActorKind.VEHICLE, 35.0, 1.6, math.pi),
               ("p1", ActorKind.PEDESTRIAN, 10.0, -5.0, 0.0))
    q = row_of([[PEDESTRIAN, 10.0, -3.4, 0.0, 1.0, 0], [VEHICLE, 20.0, 0.0, 0.0, 3.0, 0],
                [VEHICLE, 35.0, 3.2, math.pi, 3.0, 0]])
    ids = ("p1", "v1", "v2", "")
    proj = Projector(SNAP, CF, OBS)
    ctx = proj.context(st, ids)
    rng = np.random.default_rng(0)
    X = np.repeat(q[None, :], 400, axis=0)
    for k in range(4):
        move = rng.random(400) < 0.5
        X[move, COL[f"s{k}_x"]] = rng.uniform(-10, 50, move.sum())
        X[move, COL[f"s{k}_y"]] = rng.uniform(-8, 8, move.sum()) if k else rng.uniform(-12, 0, move.sum())
    X[:, COL["s3_type"]] = rng.integers(0, 4, 400)
    b = proj.block(q, X, ctx)
    assert 0 < (b.fail == 0).sum() < 400 and len(set(b.fail.tolist())) >= 3  # the sample exercises several outcomes
    for i in range(400):
        try:
            row, moved, slots = proj.one(q, X[i], ctx)
        except ProjectionFailed as e:
            assert b.fail[i] != 0 and str(e) == b.reason(i, CF)
        else:
            assert b.fail[i] == 0 and np.array_equal(row, b.rows[i]) and moved == b.worst[i]
            assert slots == list(np.flatnonzero(b.placed[i]))


def test_realisable_student_counts_only_cfs_that_survive_projection():
    from pipelines.counterfactual.dice_engine import RealisableStudent

    class Ahead:  # a stand-in booster: STOP (2) when a vehicle is within 10 m ahead in the ego's lane, else GO
        def inplace_predict(self, X):
            x, y = X[:, COL["s0_x"]], X[:, COL["s0_y"]]
            stop = ((X[:, COL["s0_type"]] == VEHICLE) & (x > 0) & (x < 10) & (np.abs(y) < 1.0)).astype(np.float32)
            return np.stack([1 - stop, 0 * stop, stop], axis=1)

    class Model:
        n_classes_ = 3

        def get_booster(self):
            return Ahead()

    st = world(("v1", ActorKind.VEHICLE, 30.0, -1.6, 0.0))
    q = row_of([[VEHICLE, 30.0, 0.0, 0.0, 3.0, 0]])
    proj = Projector(SNAP, CF, OBS)
    rs = RealisableStudent(Model(), 4, OBS, proj, (0.0, 0.0, 0.6))
    rs.query = (q, 2, 0, proj.context(st, ("v1", "", "", "")))
    between = q.copy()
    between[COL["s0_x"]], between[COL["s0_y"]] = 7.0, 1.4  # between the lanes: snaps onto the ego's lane
    off_road = q.copy()
    off_road[COL["s0_x"]], off_road[COL["s0_y"]] = 7.0, -9.0  # 9 m right of the eastbound lane: not realisable
    onto_ego = q.copy()
    onto_ego[COL["s0_x"]], onto_ego[COL["s0_y"]] = 2.0, 0.0  # would overlap the ego
    rows = np.stack([q, between, off_road, onto_ego])
    raw = Ahead().inplace_predict(rows.astype(np.float32)).argmax(axis=1)
    assert raw.tolist() == [0, 0, 0, 2]  # the student alone: STOP only for the car on top of the ego
    assert rs.predict_proba(rows).argmax(axis=1).tolist() == [0, 2, 0, 0]  # on what the world would realise
    rs.query = None  # outside a query it is the canonical student
    assert rs.predict_proba(rows).argmax(axis=1).tolist() == [0, 0, 0, 2]
