"""Sensors and targets against hand-built scenes with known answers; the dataset's shards and loader."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipelines.learner.dataset import SensorDataset
from pipelines.sensors.base import SensorError
from pipelines.sensors.camera import Camera, gl_available, intrinsics
from pipelines.sensors.dataset import ShardError, open_shard, shard_schema, write_shard
from pipelines.sensors.lidar import Lidar, bev_from_ranges, bev_histogram
from pipelines.sensors.params import CameraParams, LidarParams, SensorsParams, TargetsParams
from pipelines.sensors.scene import LAMP_OFFSETS, LAMP_DEPTH, HOUSING_DEPTH, Sem
from pipelines.sensors.suite import FrameMeta, SensorSuite
from pipelines.sensors.targets import LEFT, LIGHT_RED, density_map, route_keypoints, route_target, traffic_info
from pipelines.world.route import LaneSpan, PlannedControl, Route, RoutePlan
from pipelines.world.state import ActorKind, Actors, ControlKind, EgoState, TrafficControl, WorldState
from pipelines.world.static_map import LaneGeom, SignalHead, StaticMap

BACKENDS = ["numba"] + (["gl"] if gl_available() else [])


def straight_town(heads=()) -> StaticMap:
    lanes = [LaneGeom("e_0", "e", "sidewalk", np.array([[-60.0, -5.2], [160.0, -5.2]]), 2.0),
             LaneGeom("e_1", "e", "road", np.array([[-60.0, -1.6], [160.0, -1.6]]), 3.2),
             LaneGeom("e_2", "e", "road", np.array([[-60.0, 1.6], [160.0, 1.6]]), 3.2)]
    return StaticMap("Straight", lanes, {}, [np.array([[30.0, 12], [50, 12], [50, 25], [30, 25]])], np.array([10.0]),
                     np.zeros((0, 4)), np.zeros((0, 6)), list(heads), (-60.0, -40.0, 160.0, 40.0))


def actor(i, kind, x, y, yaw=0.0, length=4.6, width=1.9, height=1.5, speed=0.0):
    return dict(id=f"a{i}", kind=int(kind), x=x, y=y, yaw=yaw, speed=speed, length=length, width=width, height=height)


def frame(records, ego=EgoState(0.0, 0.0, 0.0, 0.0), tls=None, controls=(), step=7) -> WorldState:
    return WorldState(time=step * 0.5, step=step, town="Straight", ego=ego, actors=Actors.from_records(records),
                      controls=tuple(controls), tls_states=tls or {})


CAM = CameraParams(semantic=True)


@pytest.mark.parametrize("backend", BACKENDS)
def test_box_ahead_at_expected_pixels(backend):
    sm = straight_town()
    out = Camera(CAM, backend).render(frame([actor(0, ActorKind.VEHICLE, 10.0, 0.0)]), sm)
    sem, rgb = out["front_semantic"], out["front_rgb"]
    fx, fy, cx, cy = intrinsics(CAM)
    depth = 10.0 - 2.3 - CAM.x  # rear face of the box from the camera
    u0, u1 = cx - fx * 0.95 / depth, cx + fx * 0.95 / depth
    v_top, v_bottom = cy + fy * (CAM.z - 1.5) / depth, cy + fy * CAM.z / depth
    assert (u0, u1) == pytest.approx((140.07, 179.93), abs=0.01)
    inner = sem[int(v_top) + 2:int(v_bottom) - 1, int(u0) + 2:int(u1) - 1]
    assert (inner == Sem.VEHICLE).all()
    # the rear face is a vertical plane facing the camera: one flat shade of the vehicle colour
    face = rgb[int(v_top) + 2:int(v_bottom) - 1, int(u0) + 2:int(u1) - 1].reshape(-1, 3)
    assert len(np.unique(face, axis=0)) == 1 and face[0, 2] > face[0, 0]
    rows = slice(int(v_top) + 2, int(v_bottom) - 1)
    assert not (sem[rows, :int(u0) - 1] == Sem.VEHICLE).any()
    assert not (sem[rows, int(u1) + 2:] == Sem.VEHICLE).any()
    assert not (sem[int(v_bottom) + 2:] == Sem.VEHICLE).any()
    assert (sem[0] == Sem.NONE).all()  # sky on the top row


def test_box_ahead_lidar_range():
    lp = LidarParams()
    li = Lidar(lp)
    ranges, labels = li.scan(frame([actor(0, ActorKind.VEHICLE, 10.0, 0.0)]), straight_town())
    horiz = 10.0 - 2.3 - lp.x
    face = np.flatnonzero((li.elev > math.atan2(-lp.z, horiz) + 1e-3) & (li.elev < math.atan2(1.5 - lp.z, horiz) - 1e-3))
    assert len(face) >= 8
    np.testing.assert_allclose(ranges[face, 0], horiz / np.cos(li.elev[face]), rtol=0, atol=1e-9)
    assert (labels[face, 0] == Sem.VEHICLE).all()
    # the ray straight back sees no box: the lowest channels reach the ground at z/tan
    assert labels[0, len(li.az) // 2] == Sem.ROAD
    np.testing.assert_allclose(ranges[0, len(li.az) // 2], lp.z / math.sin(-li.elev[0]))
    pts = li.points(frame([actor(0, ActorKind.VEHICLE, 10.0, 0.0)]), straight_town())
    veh = pts[pts[:, 3] == Sem.VEHICLE]
    assert veh[:, 0].min() == pytest.approx(7.7, abs=1e-4) and np.abs(veh[:, 1]).max() <= 0.95 + 1e-4


def test_bev_from_ranges_equals_the_histogram_of_the_points():
    """The render path bins the scan without building its points: every cell must match bev_histogram of them."""
    lp = LidarParams()
    li = Lidar(lp)
    st = frame([actor(0, ActorKind.VEHICLE, 10.0, 0.0), actor(1, ActorKind.PEDESTRIAN, 6.0, 4.0, length=0.6, width=0.6,
                                                                height=1.8), actor(2, ActorKind.VEHICLE, -8.0, 2.0)])
    ranges, _ = li.scan(st, straight_town())
    rng = np.random.default_rng(0)
    noisy = np.where(rng.random(ranges.shape) < 0.2, np.inf, rng.uniform(0.0, lp.range_m * 1.1, ranges.shape))
    for r in (ranges, noisy):
        hit = r <= lp.range_m
        pts = (li.dirs[hit] * r[hit][:, None] + li.mount).astype(np.float32)
        want = bev_histogram(pts, lp)
        assert want.sum() > 100
        np.testing.assert_array_equal(bev_from_ranges(r, li.dirs, li.mount, lp), want)
    np.testing.assert_array_equal(li.render(st, straight_town())["lidar_bev"], bev_histogram(li.points(st, straight_town()), lp))


def test_the_bev_cast_no_farther_than_it_reads_equals_the_full_scans_on_a_real_town(mini_town, smoke_params):
    """render casts the rays only to bev_range (the BEV's farthest corner along the steepest ray): on a real town's
    traffic, buildings and parked cars every cell equals the histogram of the full-range scan's points."""
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.state import Control

    files, static_map, net = mini_town
    lp = LidarParams()
    li = Lidar(lp)
    assert li.bev_range < lp.range_m / 2
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "short"))
    compared = 0
    with World(files, smoke_params.world, seed=3, static_map=static_map) as world:
        state = world.start(plan)
        for step in range(120):
            if step % 20 == 0:
                full = bev_histogram(li.points(state, static_map), lp)
                np.testing.assert_array_equal(li.render(state, static_map)["lidar_bev"], full)
                compared += int(full.sum() > 100)
            state = world.step(Control(throttle=0.4))
    assert compared == 6 and len(state.actors) > 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_camera_drawing_the_boxes_built_for_a_wider_one_draws_what_it_would_alone(backend, mini_town, smoke_params):
    """The front camera (150 m) builds the frame's actor and lamp boxes; the focus camera (80 m, same point) takes
    those within its reach: its image equals the one drawn from boxes built for it alone, on a real town's traffic."""
    from pipelines.sensors import scene
    from pipelines.world.network import plan_route
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.state import Control

    files, static_map, net = mini_town
    front, focus = (Camera(c, backend) for c in smoke_params.sensors.all_cameras()[:2])
    assert front.params.max_distance > focus.params.max_distance and (front.params.x, front.params.y) == (focus.params.x, focus.params.y)
    plan = plan_route(net, next(r for r in read_routes(files.routes) if r.kind == "short"))
    with World(files, smoke_params.world, seed=3, static_map=static_map) as world:
        state = world.start(plan)
        for step in range(80):
            if step % 20 == 0:
                front.render(state, static_map)
                assert scene._last_dynamic[1].radius == front.params.max_distance
                shared = focus.render(state, static_map)["focus_rgb"]
                assert scene._last_dynamic[1].radius == front.params.max_distance  # focus took the front's boxes
                scene._last_dynamic = (((), None), None)
                np.testing.assert_array_equal(shared, focus.render(state, static_map)["focus_rgb"])
                assert scene._last_dynamic[1].radius == focus.params.max_distance
            state = world.step(Control(throttle=0.4))
    assert len(scene.scene_actors(state, static_map)) > 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_box_behind_another_is_hidden(backend):
    sm = straight_town()
    truck = actor(0, ActorKind.VEHICLE, 10.0, 0.0, length=6.0, width=2.5, height=3.2)
    walker = actor(1, ActorKind.PEDESTRIAN, 20.0, 0.0, length=0.6, width=0.6, height=1.8)
    cam, li = Camera(CAM, backend), Lidar(LidarParams())
    hidden = frame([truck, walker])
    assert not (cam.render(hidden, sm)["front_semantic"] == Sem.PEDESTRIAN).any()
    assert not (li.scan(hidden, sm)[1] == Sem.PEDESTRIAN).any()
    seen = frame([walker])  # the control: without the truck both sensors see the walker
    assert (cam.render(seen, sm)["front_semantic"] == Sem.PEDESTRIAN).sum() > 50
    assert (li.scan(seen, sm)[1] == Sem.PEDESTRIAN).sum() > 10


@pytest.mark.parametrize("backend", BACKENDS)
def test_signal_head_lit_in_its_state(backend):
    head = SignalHead("J", 2, 20.0, -3.5, 3.0, math.pi)  # faces the ego
    sm = straight_town([head])
    cam = Camera(CAM, backend)
    fx, fy, cx, cy = intrinsics(CAM)

    def pixel(lamp):
        x = head.x - (HOUSING_DEPTH / 2 + LAMP_DEPTH) - CAM.x
        u = cx + fx * -head.y / x
        v = cy + fy * (CAM.z - head.z - LAMP_OFFSETS[lamp]) / x
        return int(v), int(u)

    red = cam.render(frame([], tls={"J": "GGrG"}), sm)["front_rgb"]
    assert tuple(red[pixel("red")]) == (255, 0, 0)
    assert tuple(red[pixel("green")]) != (0, 230, 0)
    green = cam.render(frame([], tls={"J": "rrGr"}), sm)["front_rgb"]
    assert tuple(green[pixel("green")]) == (0, 230, 0)
    assert tuple(green[pixel("red")]) != (255, 0, 0)
    assert ((red == (255, 0, 0)).all(-1)).sum() >= 4  # a few pixels, not one stray


def test_renders_deterministic_and_backends_agree():
    sm = straight_town([SignalHead("J", 0, 25.0, -3.5, 3.0, math.pi)])
    rng = np.random.default_rng(0)
    recs = [actor(i, rng.integers(0, 4), rng.uniform(-20, 60), rng.uniform(-6, 6), rng.uniform(-3, 3),
                  rng.uniform(0.6, 5), rng.uniform(0.6, 2), rng.uniform(1, 2)) for i in range(40)]
    st = frame(recs, tls={"J": "r"})
    a = SensorSuite(SensorsParams(camera_backend="numba")).render(st, sm)
    b = SensorSuite(SensorsParams(camera_backend="numba")).render(st, sm)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    if gl_available():
        g1 = SensorSuite(SensorsParams(camera_backend="gl")).render(st, sm)
        g2 = SensorSuite(SensorsParams(camera_backend="gl")).render(st, sm)
        np.testing.assert_array_equal(g1["front_rgb"], g2["front_rgb"])
        assert (g1["front_rgb"] == a["front_rgb"]).all(-1).mean() > 0.99


def test_density_map_cell_and_channels():
    p = TargetsParams()
    ego = EgoState(100.0, 50.0, 0.7, 3.0)
    wx, wy = ego.to_world(8.7, 2.3)  # cell (row 9, col 7) has its centre at (8.5, 2.5)
    px, py = ego.to_world(-1.5, -9.5)  # centre of the last cell (row 19, col 19)
    recs = [actor(0, ActorKind.VEHICLE, float(wx), float(wy), yaw=0.7 + 0.3, length=4.0, width=1.8, speed=5.0),
            actor(1, ActorKind.PEDESTRIAN, float(px), float(py), length=0.5, width=0.5, height=1.8, speed=1.2),
            actor(2, ActorKind.VEHICLE, *map(float, ego.to_world(40.0, 0.0)))]  # outside the grid
    m = density_map(WorldState(0, 0, "Straight", ego, Actors.from_records(recs)), None, p)
    assert m.shape == (20, 20, 7)
    np.testing.assert_allclose(m[9, 7], [1.0, 0.2, -0.2, 0.3, 4.0, 1.8, 5.0], atol=1e-5)
    np.testing.assert_allclose(m[19, 19], [1.0, 0.0, 0.0, -0.7, 0.5, 0.5, 1.2], atol=1e-5)
    # the car's box (4 m long, turned 0.3 rad) also covers cells ahead and behind, with lower prob
    assert 0 < m[7, 7, 0] < 1 and m[7, 7, 4] == pytest.approx(4.0)
    occupied = m[..., 0] > 0
    assert occupied.sum() < 20 and not occupied[:3].any()
    assert (m[~occupied] == 0).all()


def l_route() -> RoutePlan:
    a = np.stack([np.arange(0, 50.0), np.zeros(50)], 1)
    b = np.stack([np.full(51, 50.0), np.arange(0, 51.0)], 1)
    pts = np.vstack([a, b])
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    spans = [LaneSpan(0, 48, "e_1", "e", 1, 3.2, 13.9), LaneSpan(48, 52, ":J_0_0", ":J_0", 0, 3.2, 8.0, junction="J"),
             LaneSpan(52, s[-1], "f_1", "f", 1, 3.2, 13.9)]
    route = Route("r", "Straight", "tiny", ("e", "f"), float(s[-1]), (0, 0), (50, 50))
    return RoutePlan(route, pts, s, spans, [PlannedControl(ControlKind.SIGNAL, 47.5, 47.5, 0, 0, "J", "J", 0, 3.2)])


def test_route_target_command_and_traffic_info():
    plan, p = l_route(), TargetsParams()
    ego = EgoState(20.0, 0.0, 0.0, 5.0, route_s=20.0)
    ctl = TrafficControl(ControlKind.SIGNAL, 47.5, 47.5, 0.0, 0.0, "r", "J", "J", 0)
    st = WorldState(0, 0, "Straight", ego, Actors.empty(), controls=(ctl,))
    tp, cmd = route_target(st, route_keypoints(plan, p), p)
    assert cmd == LEFT and tp == pytest.approx([28.0, 0.0])
    info = traffic_info(st, plan, p)
    assert info == {"light_state": LIGHT_RED, "is_red_light": 1, "stop_sign": 0, "at_junction": 0}
    inside = WorldState(0, 0, "Straight", EgoState(50.0, 0.0, math.pi / 2, 3.0, route_s=50.0), Actors.empty())
    assert traffic_info(inside, plan, p)["at_junction"] == 1
    assert traffic_info(inside, plan, p)["light_state"] == 0  # the passed signal no longer counts


def test_bad_inputs_give_clear_errors():
    with pytest.raises(ValueError, match="actor 'a0' has no valid length"):
        Actors.from_records([actor(0, ActorKind.VEHICLE, 5, 0, length=float("nan"))])
    st = frame([])
    with pytest.raises(SensorError, match=r"Straight step 7.*town map of 'Straight' is missing"):
        Lidar(LidarParams()).render(st, None)
    other = straight_town()
    other.town = "Town09"
    with pytest.raises(SensorError, match="static map is of town 'Town09'"):
        Camera(CAM, "numba").render(st, other)
    with pytest.raises(SensorError, match="expert waypoints have shape"):
        small_suite().row(st, straight_town(), l_route(), np.zeros((3, 2)), FrameMeta("step1", "r", 0))


def small_suite() -> SensorSuite:
    return SensorSuite(SensorsParams(cameras=[CameraParams(width=64, height=48, semantic=True)], camera_backend="numba",
                                     lidar=LidarParams(channels=8, points_per_second=8 * 256 * 10)))


def write_rows(path, suite, n, origin="original"):
    sm, plan = straight_town(), l_route()
    rows = []
    for k in range(n):
        ego = EgoState(float(k), -1.6, 0.0, 4.0, route_s=float(k))
        st = frame([actor(0, ActorKind.VEHICLE, k + 12.0, -1.6, speed=3.0)], ego=ego, step=k)
        wp = np.stack([k + np.arange(1, 11.0), np.full(10, -1.6)], 1)
        meta = FrameMeta("step2", "r", k, origin, anchor_frame=k if origin == "cf" else -1, cf_id="c0" if origin == "cf" else "")
        rows.append(suite.row(st, sm, plan, wp, meta))
    schema = shard_schema(suite.spec())
    assert write_shard(path, rows, schema, batch_rows=3) == n
    return rows


def test_shards_round_trip_and_corruption(tmp_path):
    suite = small_suite()
    rows_a = write_rows(tmp_path / "a.arrow", suite, 5)
    write_rows(tmp_path / "b.arrow", suite, 4, origin="cf")
    ds = SensorDataset(tmp_path)
    assert len(ds) == 9
    item = ds[2]
    np.testing.assert_array_equal(item["front_rgb"].numpy(), rows_a[2]["front_rgb"])
    np.testing.assert_array_equal(item["density_map"].numpy(), rows_a[2]["density_map"])
    np.testing.assert_allclose(item["waypoints"].numpy()[:, 0], np.arange(1, 11.0))
    assert item["origin"] == "original" and ds[6]["origin"] == "cf" and ds[6]["anchor_frame"] == 1
    assert len(SensorDataset(tmp_path, origins=["cf"])) == 4
    # corrupt one shard: a clear error naming it; the other stays usable
    data = (tmp_path / "a.arrow").read_bytes()
    (tmp_path / "a.arrow").write_bytes(data[: len(data) // 2])
    with pytest.raises(ShardError, match=r"a\.arrow is corrupt or truncated"):
        SensorDataset(tmp_path)
    with pytest.warns(UserWarning, match="a.arrow"):
        ds = SensorDataset(tmp_path, on_corrupt="skip")
    assert len(ds) == 4 and ds[0]["sample_id"] == "step2/r/0/cf/c0" and len(ds.skipped) == 1
    (tmp_path / "junk.arrow").write_bytes(b"not arrow at all")
    with pytest.raises(ShardError, match="junk.arrow"):
        open_shard(tmp_path / "junk.arrow")


def _cf_tables(relabels=(2, 0, 2), valid=(True, False, True), cf_frames=(0, -1, 1)):
    """A CF-samples table (3 CFs of anchor 40) and the edited-states frames table the counterfactual stage writes."""
    import polars as pl

    from pipelines.collect.schema import FRAMES_SCHEMA
    from pipelines.counterfactual.samples import CF_KEY_SCHEMA

    rows = []
    for j, (cls, ok, cfr) in enumerate(zip(relabels, valid, cf_frames)):
        r = {c: None for c in CF_KEY_SCHEMA}
        r.update(route_id="R", town="Straight", frame=40, query_key="R:40", cf_index=j, cf_frame=cfr, valid=ok,
                 expert_class=cls, status="realised" if cfr >= 0 else "refused")
        rows.append(r)
    samples = pl.DataFrame(rows, schema=CF_KEY_SCHEMA)
    frames = []
    for cls, cfr in zip(relabels, cf_frames):
        if cfr < 0:
            continue
        f = {c: 0.0 for c, t in FRAMES_SCHEMA.items() if t == pl.Float64}
        f.update(route_id="R#cf", town="Straight", frame=cfr, step=80, wp_x=[float(cfr + 1)] * 10, wp_y=[0.0] * 10,
                 action_class=cls, hazard="pedestrian", hazard_actor="", ego_length=4.6, ego_width=1.9)
        frames.append(f)
    return samples, pl.DataFrame(frames, schema=FRAMES_SCHEMA)


def test_cf_source_joins_samples_to_their_edited_states():
    from pipelines.collect.schema import SchemaError
    from pipelines.sensors.sources import cf_frames_to_render, missing_anchors

    samples, frames = _cf_tables()
    out = cf_frames_to_render(samples, frames, valid_only=True, where="R")
    assert out["cf_id"].to_list() == ["R:40:0", "R:40:2"] and out["anchor_frame"].to_list() == [40, 40]
    assert out["route_id"].to_list() == ["R", "R"]  # the step-2 route, so the route plan and sample ids match
    assert out["wp_x"].to_list()[1][0] == 2.0  # the expert relabel of cf_frame 1, not the anchor's action
    assert missing_anchors(out, out.select(frame=out["anchor_frame"])) == []
    assert missing_anchors(out, out.select(frame=out["anchor_frame"] + 1)) == [("R:40:0", 40), ("R:40:2", 40)]
    samples, frames = _cf_tables(valid=(True, False, False))
    assert cf_frames_to_render(samples, frames, valid_only=False)["cf_id"].to_list() == ["R:40:0", "R:40:2"]
    assert cf_frames_to_render(samples, frames, valid_only=True).height == 1
    with pytest.raises(SchemaError, match=r"CF R:40:2: the edited frame's action class 2 differs from the sample's expert relabel 0"):
        s, f = _cf_tables()
        cf_frames_to_render(s.with_columns(expert_class=s["expert_class"].scatter(2, 0)), f, where="R")
    with pytest.raises(SchemaError, match="CF R:40:2 points at cf_frame 1, which is not in cf_frames"):
        s, f = _cf_tables()
        cf_frames_to_render(s, f.head(1), where="R")
    with pytest.raises(SchemaError, match="R/cf_samples: column 'cf_frame' is missing"):
        cf_frames_to_render(samples.drop("cf_frame"), frames, where="R")


@pytest.mark.parametrize("town", ["Town02", "Town03", "Town05"])
def test_every_signalled_approach_has_a_far_side_head_off_the_carriageway(town, tmp_path):
    """Waiting at the stop line, the near head is beside the car; the far-side head stands across the junction,
    ahead of the line and well inside the front camera's view, facing the approach, on no car lane. Where car lanes
    fill the right of the road ahead (a T-junction's far kerb) it stands left of the approach lane's line: with the
    right side alone 12 of Town02's 168 links, 29 of Town03's 188 and 19 of Town05's 137 had no head in view."""
    from pipelines.world.maps import build_map
    from pipelines.world.network import read_net
    from pipelines.world.recipes import TOWN_RECIPES
    from pipelines.world.static_map import _car_lane_segments, _on_car_lane, signal_heads_of

    net = read_net(build_map(TOWN_RECIPES[town], tmp_path / f"{town}.net.xml"))
    heads = signal_heads_of(net)
    near = [h for h in heads if not h.far_side]
    far = [h for h in heads if h.far_side]
    assert near and len(far) >= len(near) - 1  # Town03 keeps one link without: no free spot on either side
    lanes = _car_lane_segments(net)
    by_link = {(h.tls_id, h.link_index): h for h in near}
    for h in far:
        twin = by_link[(h.tls_id, h.link_index)]
        approach = twin.yaw - np.pi  # the heads face the traffic
        ahead = (h.x - twin.x) * np.cos(approach) + (h.y - twin.y) * np.sin(approach)
        across = -(h.x - twin.x) * np.sin(approach) + (h.y - twin.y) * np.cos(approach)
        assert ahead > 5.0, (h, twin)
        assert abs(np.degrees(np.arctan2(across, ahead))) < 30.0, (h, twin)  # the camera sees 50 degrees a side
        assert abs(np.sin(h.yaw - twin.yaw)) < 1e-9 and np.cos(h.yaw - twin.yaw) > 0  # both face the approach
        assert not _on_car_lane(lanes, h.x, h.y)


TWO_LANE_NODES = """<nodes>
    <node id="W" x="-80" y="0"/> <node id="J" x="0" y="0" type="traffic_light"/> <node id="E" x="80" y="0"/>
    <node id="N" x="0" y="80"/> <node id="S" x="0" y="-80"/>
</nodes>"""
TWO_LANE_EDGES = """<edges>
    <edge id="WJ" from="W" to="J" numLanes="2" sidewalkWidth="2.0"/> <edge id="JE" from="J" to="E" numLanes="2"/>
    <edge id="NJ" from="N" to="J" numLanes="1"/> <edge id="JS" from="J" to="S" numLanes="1"/>
</edges>"""


def test_the_near_heads_of_every_lane_stand_beyond_the_right_kerb(tmp_path):
    """A two-lane approach: the left lane's near head used to stand on the lane divider (a pole in the road); every
    near head now stands right of the carriageway, beside the sidewalk, and heads sharing that spot are spread."""
    from types import SimpleNamespace

    from tests.conftest import build_net
    from pipelines.sensors.scene import spread_signal_heads
    from pipelines.world.network import read_net
    from pipelines.world.static_map import NEAR_HEAD_KERB_M, signal_heads_of

    net = read_net(build_net(tmp_path, "two", TWO_LANE_NODES, TWO_LANE_EDGES))
    lanes = net.getEdge("WJ").getLanes()
    assert [ln.allows("passenger") for ln in lanes] == [False, True, True]  # sidewalk, two car lanes
    kerb_y = lanes[1].getShape()[-1][1] - lanes[1].getWidth() / 2  # WJ runs east: right is -y
    links = {i: ln.getIndex() for ln, _o, i in net.getTLS("J").getConnections() if ln.getEdge().getID() == "WJ"}
    heads = [h for h in signal_heads_of(net) if not h.far_side and h.link_index in links]
    assert sorted(set(links.values())) == [1, 2] and len(heads) == len(links)  # both lanes' links, one near head each
    assert all(h.y == pytest.approx(kerb_y - NEAR_HEAD_KERB_M, abs=1e-6) for h in heads)
    xy = spread_signal_heads(SimpleNamespace(signal_heads=heads))[:, :2]
    gaps = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))[np.triu_indices(len(xy), 1)]
    assert gaps.min() >= 0.49 and (xy[:, 1] <= kerb_y - NEAR_HEAD_KERB_M + 1e-6).all()  # side by side, outwards


def test_mesh_primitives_build_the_triangles_of_their_stacked_formulation():
    """strip_triangles and wall_triangles fill their arrays in place: bit for bit the triangles stacked from the band's
    edges (np.linalg.norm's normals, hstack/stack), on polylines with repeated points and integer heights."""
    from pipelines.sensors.mesh import _vertex_normals, dedupe, strip_triangles, wall_triangles

    def stacked_strip(shape, left, right, z):
        shape = dedupe(shape)
        d = np.diff(shape, axis=0)
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        t = np.concatenate([d[:1], d[:-1] + d[1:], d[-1:]])
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
        nrm = np.stack([-t[:, 1], t[:, 0]], 1)
        np.testing.assert_array_equal(_vertex_normals(shape), nrm)
        za = np.full((len(shape), 1), z)
        a3, b3 = np.hstack([shape + nrm * left, za]), np.hstack([shape + nrm * right, za])
        return np.concatenate([np.stack([a3[:-1], b3[:-1], b3[1:]], 1), np.stack([a3[:-1], b3[1:], a3[1:]], 1)])

    def stacked_wall(p, q, z0, z1):
        n = len(p)
        lo_p, hi_p = np.hstack([p, np.full((n, 1), z0)]), np.hstack([p, np.full((n, 1), z1)])
        lo_q, hi_q = np.hstack([q, np.full((n, 1), z0)]), np.hstack([q, np.full((n, 1), z1)])
        return np.concatenate([np.stack([lo_p, lo_q, hi_q], 1), np.stack([lo_p, hi_q, hi_p], 1)])

    rng = np.random.default_rng(0)
    for n in (3, 4, 7, 40):
        line = np.cumsum(rng.normal(0.0, 5.0, (n, 2)), 0) + 1000.0
        line[n // 2] = line[n // 2 - 1]  # a repeated point
        for left, right, z in ((1.6, -1.6, 0), (0.075, -0.075, 0.02), (3.0, 0.5, 0.15)):
            np.testing.assert_array_equal(strip_triangles(line, left, right, z), stacked_strip(line, left, right, z))
        for z0, z1 in ((0, 12), (0.0, 0.15)):
            np.testing.assert_array_equal(wall_triangles(line, z0, z1), stacked_wall(line[:-1], line[1:], z0, z1))
