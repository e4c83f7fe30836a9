"""Training the learner: frames decoded from real shards, the route split, the schedule, resume, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pipelines.learner.checkpoint import CheckpointError, load_checkpoint, read_checkpoint, save_checkpoint
from pipelines.learner.frames import FrameSet, load_frames, read_shard_frames, split_by_route
from pipelines.learner.losses import NonFiniteLoss
from pipelines.learner.model import LearnerModel
from pipelines.learner.params import LossParams, ModelSize, TrainParams
from pipelines.learner.spec import InputSpec, SpecError, model_inputs
from pipelines.learner.train import Trainer, schedule, total_steps
from pipelines.sensors.base import TensorSpec
from pipelines.sensors.dataset import META_COLUMNS, ShardError, shard_schema, write_shard

torch.set_num_threads(1)

SPEC = InputSpec(cameras=(("front", 16, 24),), lidar_shape=(2, 16, 16), lidar_hist_max=5, n_commands=6,
                 speed_scale=10.0, n_waypoints=4, grid_cells=8)
SIZE = ModelSize(width=16, heads=2, ffn=32, encoder_layers=1, decoder_layers=1, stem_channels=(8, 16), map_channels=8,
                 gru_hidden=16)
TENSORS = {"front_rgb": TensorSpec((16, 24, 3), "uint8"), "lidar_bev": TensorSpec((2, 16, 16), "uint8"),
           "speed": TensorSpec((1,), "float32"), "waypoints": TensorSpec((4, 2), "float32"),
           "density_map": TensorSpec((8, 8, 7), "float32"), "target_point": TensorSpec((2,), "float32")}


def rows(route: str, town: str, n: int, seed: int) -> list[dict]:
    """Rendered rows whose targets depend on the inputs (a bright image = a red light, the speed sets the waypoints)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        red = bool(rng.random() < 0.4)
        speed = float(rng.uniform(0, 8))
        img = rng.integers(0, 60, (16, 24, 3), dtype=np.uint8) + (150 if red else 0)
        dmap = np.zeros((8, 8, 7), np.float32)
        dmap[2, 3] = [0.8, 0.1, -0.2, 0.0, 4.5, 1.8, 3.0]
        step = 0.5 * max(speed, 0.5)
        row = {k: 0 for k in META_COLUMNS}
        row.update(sample_id=f"step1/{route}/{i}", source="step1", route_id=route, town=town, frame=i, step=i, time=i * 0.5,
                   origin="original", anchor_frame=-1, cf_id="", anchor_sample_id="", expert_brake=0.0,
                   expert_target_speed=speed, action_class=0, light_state=1 if red else 3, is_red_light=red,
                   stop_sign=False, at_junction=bool(i % 3 == 0), command=4,
                   front_rgb=img, lidar_bev=rng.integers(0, 5, (2, 16, 16), dtype=np.uint8),
                   speed=np.array([speed], np.float32),
                   waypoints=np.stack([np.arange(1, 5) * step, np.zeros(4)], 1).astype(np.float32),
                   density_map=dmap, target_point=np.array([30.0, 1.0], np.float32))
        out.append(row)
    return out


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    root = tmp_path_factory.mktemp("sensors") / "step1"
    paths = []
    for t, town in enumerate(("TownA", "TownB")):
        for r in range(3):
            route = f"{town}_short_{r}"
            path = root / town / f"{route}.arrow"
            write_shard(path, rows(route, town, 12, seed=10 * t + r), shard_schema(TENSORS), batch_rows=5, compression="lz4")
            paths.append(path)
    return paths


def test_shards_decode_into_arrays_of_the_spec(shards):
    frames = load_frames(shards, SPEC, progress=False)
    assert len(frames) == 72
    assert frames.arrays["front_rgb"].shape == (72, 16, 24, 3) and frames.arrays["front_rgb"].dtype == np.uint8
    assert frames.arrays["speed"].shape == (72,) and frames.arrays["light_state"].dtype == np.int8
    one = read_shard_frames(shards[0], SPEC)
    want = rows("TownA_short_0", "TownA", 12, seed=0)
    np.testing.assert_array_equal(one.arrays["front_rgb"][7], want[7]["front_rgb"])
    np.testing.assert_allclose(one.arrays["waypoints"][3], want[3]["waypoints"])
    assert one.meta["sample_id"][7] == "step1/TownA_short_0/7"


def test_metadata_only_mode_reads_the_same_rows_and_no_tensor(shards):
    full = load_frames(shards, SPEC, progress=False)
    meta = load_frames(shards, None, progress=False, extra_meta=("action_class", "is_red_light"))
    assert meta.arrays == {} and len(meta) == len(full) == 72
    for k, v in full.meta.items():
        np.testing.assert_array_equal(meta.meta[k], v)
    want = rows("TownA_short_0", "TownA", 12, seed=0)
    assert list(meta.meta["is_red_light"][:12]) == [r["is_red_light"] for r in want]
    assert set(read_shard_frames(shards[0], None).meta) == set(full.meta)  # META_KEEP alone by default


def test_a_shard_of_another_shape_is_refused_naming_shard_and_column(shards, tmp_path):
    other = InputSpec(**{**SPEC.to_json(), "cameras": (("front", 32, 48),)})
    with pytest.raises(SpecError, match=r"shard .*TownA_short_0.arrow: front_rgb has shape \(16, 24, 3\)"):
        read_shard_frames(shards[0], other)
    bad = tmp_path / "bad.arrow"
    bad.write_bytes(b"not an arrow file")
    with pytest.raises(ShardError, match="bad.arrow"):
        read_shard_frames(bad, SPEC)


def test_validation_holds_out_whole_routes_per_town(shards):
    frames = load_frames(shards, SPEC, progress=False)
    train, val = split_by_route(frames, 0.34, seed=3)
    routes = frames.meta["route_id"]
    assert set(routes[train]).isdisjoint(routes[val])
    held = set(routes[val])
    assert len(held) == 2 and {r.split("_")[0] for r in held} == {"TownA", "TownB"}  # one per town
    assert len(train) + len(val) == len(frames)


def test_schedule_warms_up_then_decays_to_the_floor():
    assert schedule(0, 10, 100, 0.1) == pytest.approx(0.1)
    assert schedule(9, 10, 100, 0.1) == pytest.approx(1.0)
    assert schedule(10, 10, 100, 0.1) == pytest.approx(1.0)
    assert schedule(55, 10, 100, 0.1) == pytest.approx(0.1 + 0.9 * 0.5)
    assert schedule(100, 10, 100, 0.1) == pytest.approx(0.1)
    assert total_steps(100, TrainParams(batch_size=32, epochs=3)) == 12
    assert total_steps(100, TrainParams(batch_size=32, epochs=3, max_steps=5)) == 5


def make_trainer(frames: FrameSet, train_idx, epochs=2, seed=0) -> Trainer:
    torch.manual_seed(seed)
    model = LearnerModel(SIZE, SPEC)
    return Trainer(model, SPEC, TrainParams(batch_size=8, epochs=epochs, lr=2e-3, warmup_steps=2, threads=1, seed=seed),
                   LossParams(), len(train_idx))


def test_training_lowers_the_validation_loss(shards):
    frames = load_frames(shards, SPEC, progress=False)
    train, val = split_by_route(frames, 0.34, seed=0)
    trainer = make_trainer(frames, train, epochs=6)
    before = trainer.validate(frames, val)["loss"]
    for _ in range(6):
        stats = trainer.run_epoch(frames, train)
    after = trainer.validate(frames, val)
    assert stats.steps == 6 and trainer.step == 36 and stats.samples_per_s > 0
    assert after["loss"] < 0.8 * before
    assert {"wp_l2_1", "wp_l2_4", "red_light_acc", "map_iou", "loss_waypoints", "map_precision", "map_recall",
            "map_lane_phantoms"} <= set(after)
    assert 0.0 <= after["map_iou"] <= 1.0 and 0.0 <= after["map_recall"] <= 1.0


def test_a_resumed_run_takes_the_same_next_steps(shards, tmp_path):
    frames = load_frames(shards, SPEC, progress=False)
    train, _ = split_by_route(frames, 0.34, seed=0)
    straight = make_trainer(frames, train, epochs=3)
    for _ in range(3):
        straight.run_epoch(frames, train)

    first = make_trainer(frames, train, epochs=3)
    first.run_epoch(frames, train)
    path = save_checkpoint(tmp_path / "last.pt", first.model, "tiny", {}, {"epoch": 1}, first.state())
    torch.manual_seed(123)  # a new process: other RNG state, fresh model
    resumed = make_trainer(frames, train, epochs=3, seed=0)
    doc = read_checkpoint(path)
    resumed.model.load_state_dict(doc["state_dict"])
    resumed.load_state(doc["train_state"])
    assert (resumed.epoch, resumed.step) == (1, first.step)
    for _ in range(2):
        resumed.run_epoch(frames, train)
    for (name, a), b in zip(straight.model.state_dict().items(), resumed.model.state_dict().values()):
        assert torch.equal(a, b), name


def test_a_nan_loss_stops_before_any_update(shards):
    frames = load_frames(shards, SPEC, progress=False)
    train, _ = split_by_route(frames, 0.34, seed=0)
    trainer = make_trainer(frames, train)
    frames.arrays["waypoints"][train[:40]] = np.nan
    before = {k: v.clone() for k, v in trainer.model.state_dict().items()}
    with pytest.raises(NonFiniteLoss, match="waypoints"):
        trainer.run_epoch(frames, train)
    assert all(torch.equal(before[k], v) for k, v in trainer.model.state_dict().items())


def test_a_checkpoint_of_another_size_or_spec_is_refused_naming_both(tmp_path):
    model = LearnerModel(SIZE, SPEC)
    path = save_checkpoint(tmp_path / "m.pt", model, "tiny", {"cameras": []}, {"epoch": 0})
    loaded = load_checkpoint(path, "tiny", SIZE, SPEC)
    x = {"front_rgb": np.zeros((1, 16, 24, 3), np.uint8), "lidar_bev": np.zeros((1, 2, 16, 16), np.uint8),
         "speed": np.zeros(1), "command": np.array([4]), "target_point": np.zeros((1, 2))}
    with torch.inference_mode():
        torch.testing.assert_close(loaded.model(model_inputs(x, SPEC))["waypoints"],
                                   model.eval()(model_inputs(x, SPEC))["waypoints"])
    bigger = SIZE.model_copy(update={"width": 32})
    with pytest.raises(CheckpointError, match=r"size 'tiny' \(width 16.*asked for is 'other' \(width 32"):
        load_checkpoint(path, "other", bigger, SPEC)
    other = InputSpec(**{**SPEC.to_json(), "cameras": (("front", 32, 48),)})
    with pytest.raises(CheckpointError, match=r"trained on front 16x24.*given are front 32x48"):
        load_checkpoint(path, "tiny", SIZE, other)
    (tmp_path / "junk.pt").write_bytes(b"junk")
    with pytest.raises(CheckpointError, match="junk.pt is unreadable"):
        load_checkpoint(tmp_path / "junk.pt")


def test_driving_score_rewards_each_part_and_the_best_epoch_is_kept(shards):
    from pipelines.learner.train import driving_score

    base = {"map_precision": 0.5, "map_recall": 0.5, "red_light_acc": 0.9, **{f"wp_l2_{k}": 1.0 for k in range(1, 11)}}
    assert driving_score(base) == pytest.approx((0.5 + 0.9 + 0.5) / 3)
    for better in ({"map_recall": 0.7}, {"red_light_acc": 0.95}, {"wp_l2_3": 0.5}):
        assert driving_score({**base, **better}) > driving_score(base)
    assert driving_score({**base, "wp_l2_10": 0.1}) == driving_score(base)  # beyond the controller's 3 s

    frames = load_frames(shards, SPEC, progress=False)
    train, val = split_by_route(frames, 0.34, seed=0)
    trainer = make_trainer(frames, train, epochs=3)
    trainer.run_epoch(frames, train)
    assert trainer.keep_best({**base, "map_recall": 0.9})
    kept = {k: v.clone() for k, v in trainer.model.state_dict().items()}
    trainer.run_epoch(frames, train)
    assert not trainer.keep_best(base)  # a worse epoch is not kept
    assert trainer.state()["best"]["epoch"] == 1
    assert trainer.restore_best() == 1
    assert all(torch.equal(v, kept[k]) for k, v in trainer.model.state_dict().items())
