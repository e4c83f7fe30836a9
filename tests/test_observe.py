"""Filtered observation of hand-built scenes: ordering, padding, ego frame, forced stop line, schema."""

import math

import numpy as np
import polars as pl
import pytest

from pipelines.observe.observe import StopMemory, observe, observe_route
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import (
    PAD, PEDESTRIAN, SIGNAL, STATE_RED, STOP_SIGN, TWO_WHEELER, VEHICLE, ObservationSchemaError, check_frame,
    feature_names, read_observations, table_schema,
)
from pipelines.world.state import ActorKind, Actors, ControlKind, EgoState, TrafficControl, WorldState


def actor(aid, kind, x, y, yaw=0.0, speed=0.0, parked=False):
    return dict(id=aid, kind=int(kind), x=x, y=y, yaw=yaw, speed=speed, length=4.0, width=1.8, height=1.5, parked=parked)


def scene(actors, ego=None, controls=()):
    ego = ego or EgoState(0.0, 0.0, 0.0, 5.0, route_s=100.0)
    return WorldState(0.0, 0, "T", ego, Actors.from_records(actors), tuple(controls))


def test_nearest_four_in_distance_order_with_ego_frame():
    # ego at (10, 10) heading north: world +y is ego forward, world -x is ego left
    ego = EgoState(10.0, 10.0, math.pi / 2, 3.0, route_s=0.0)
    st = scene([actor("far", ActorKind.VEHICLE, 10, 40), actor("ahead", ActorKind.VEHICLE, 10, 20, yaw=math.pi / 2, speed=4),
                actor("left", ActorKind.PEDESTRIAN, 5, 10, speed=1.2), actor("bike", ActorKind.BICYCLE, 10, 2, yaw=-math.pi / 2),
                actor("fifth", ActorKind.MOTORCYCLE, 40, 10)], ego=ego)
    o = observe(st)
    assert o.slot_ids == ("left", "bike", "ahead", "far")  # 5, 8, 10, 30 m; "fifth" (30 m, later id) pushed out
    assert (o["s0_type"], o["s0_x"], o["s0_y"], o["s0_speed"]) == (PEDESTRIAN, 0.0, 5.0, pytest.approx(1.2))
    assert (o["s1_type"], o["s1_x"], o["s1_y"]) == (TWO_WHEELER, -8.0, 0.0)
    assert o["s1_yaw"] == pytest.approx(math.pi, abs=0.01)
    assert (o["s2_type"], o["s2_x"], o["s2_y"], o["s2_yaw"], o["s2_speed"]) == (VEHICLE, 10.0, 0.0, 0.0, 4.0)
    assert o["ego_speed"] == 3.0


def test_padding_parked_and_out_of_range():
    p = ObserveParams(sensor_range=30.0)
    st = scene([actor("v", ActorKind.VEHICLE, 12, -3.5), actor("parked", ActorKind.VEHICLE, 3, 4, parked=True),
                actor("gone", ActorKind.VEHICLE, 31, 0)])
    o = observe(st, params=p)
    assert o.slot_ids == ("v", "", "", "")
    for k in (1, 2, 3):
        assert [o[f"s{k}_{f}"] for f in ("type", "x", "y", "yaw", "speed", "state")] == [PAD, 30.0, 0, 0, 0, 0]
    assert o.features.dtype == np.float32 and len(o.features) == len(feature_names(4))


def test_next_stop_line_always_gets_a_slot_and_passed_ones_do_not():
    red = TrafficControl(ControlKind.SIGNAL, s=140.0, x=40.0, y=0.0, yaw=0.0, state="r", junction="J1", tls_id="J1", link_index=2)
    passed = TrafficControl(ControlKind.SIGNAL, s=95.0, x=-5.0, y=0.0, yaw=0.0, state="G", junction="J0", tls_id="J0", link_index=0)
    peds = [actor(f"p{i}", ActorKind.PEDESTRIAN, 2.0 + i, 4.0) for i in range(5)]
    o = observe(scene(peds, controls=(passed, red)))
    assert o.slot_ids == ("p0", "p1", "p2", "tls:J1:2")
    assert (o["s3_type"], o["s3_x"], o["s3_state"]) == (SIGNAL, 40.0, STATE_RED)
    assert (o["stop_kind"], o["stop_dist"]) == (SIGNAL, 40.0)


def test_stop_sign_served_only_after_stopping_near_it():
    stop = TrafficControl(ControlKind.STOP, s=110.0, x=10.0, y=0.0, yaw=0.0, state="s", junction="J2")
    frames = [scene([], ego=EgoState(x, 0.0, 0.0, v, route_s=100.0 + x), controls=(stop,))
              for x, v in [(0.0, 5.0), (1.0, 0.05), (4.0, 0.0), (6.0, 2.0)]]
    served = [o["stop_served"] for o in observe_route(frames)]
    assert served == [0.0, 0.0, 1.0, 1.0]  # stopped at 9 m (> 8 m) does not count; at 6 m it does
    assert observe(frames[0])["stop_kind"] == STOP_SIGN
    assert StopMemory().update(scene([])) is False


def test_schema_check_names_file_and_column(tmp_path):
    schema = table_schema(4)
    row = {c: [0.0] for c in feature_names(4)}
    row.update({"route_id": ["r"], "town": ["T"], "frame": [0], **{f"slot{k}_id": [""] for k in range(4)}})
    df = pl.DataFrame(row).cast({c: t for c, t in schema.items()})
    path = tmp_path / "obs.parquet"
    df.drop("s2_speed").write_parquet(path)
    with pytest.raises(ObservationSchemaError, match=r"obs\.parquet: column 's2_speed' is missing"):
        read_observations(path)
    with pytest.raises(ObservationSchemaError, match="'ego_speed' has type Float64"):
        check_frame(df.with_columns(pl.col("ego_speed").cast(pl.Float64)), schema, "x")
    df.write_parquet(tmp_path / "ok.parquet")
    assert read_observations(tmp_path / "ok.parquet").height == 1


def test_route_left_is_the_distance_to_the_route_end_capped_at_the_horizon():
    from tests.test_expert import straight_plan

    plan = straight_plan(400.0)
    p = ObserveParams(route_end_horizon=50.0)
    left = [observe(scene([], ego=EgoState(s, 0.0, 0.0, 5.0, route_s=s)), plan, p)["route_left"]
            for s in (100.0, 360.0, 399.5, 410.0)]
    assert left == [50.0, 40.0, pytest.approx(0.5), 0.0]
    assert observe(scene([]), None, p)["route_left"] == 50.0  # no route: nothing ends
