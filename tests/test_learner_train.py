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


def make_trainer(frames: FrameSet, train_idx, epochs=2, seed=0, ema_decay=0.0) -> Trainer:
    torch.manual_seed(seed)
    model = LearnerModel(SIZE, SPEC)
    return Trainer(model, SPEC, TrainParams(batch_size=8, epochs=epochs, lr=2e-3, warmup_steps=2, threads=1, seed=seed,
                                            ema_decay=ema_decay), LossParams(), len(train_idx))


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


def test_the_weight_average_follows_its_rule_is_what_validation_scores_and_resumes_exactly(shards, tmp_path):
    frames = load_frames(shards, SPEC, progress=False)
    train, val = split_by_route(frames, 0.34, seed=0)
    plain, averaged = make_trainer(frames, train, epochs=2), make_trainer(frames, train, epochs=2, ema_decay=0.9)
    name = next(k for k, v in averaged.model.state_dict().items() if v.is_floating_point())
    expected = averaged.model.state_dict()[name].clone()
    rows = np.sort(train[:8])
    for step in range(3):
        plain.train_step(frames, rows)
        averaged.train_step(frames, rows)
        decay = min(0.9, (1.0 + step + 1) / (10.0 + step + 1))
        expected = decay * expected + (1 - decay) * averaged.model.state_dict()[name]
    torch.testing.assert_close(averaged.average[name], expected)
    # the steps themselves are the plain run's; validation scores the average and leaves the model's own weights
    assert all(torch.equal(a, b) for a, b in zip(plain.model.state_dict().values(), averaged.model.state_dict().values()))
    own = averaged.model.state_dict()[name].clone()
    assert averaged.validate(frames, val)["loss"] != plain.validate(frames, val)["loss"]
    assert torch.equal(averaged.model.state_dict()[name], own)
    averaged.use_average()
    assert torch.equal(averaged.model.state_dict()[name], averaged.average[name])

    straight = make_trainer(frames, train, epochs=2, ema_decay=0.9)
    for _ in range(2):
        straight.run_epoch(frames, train)
    first = make_trainer(frames, train, epochs=2, ema_decay=0.9)
    first.run_epoch(frames, train)
    path = save_checkpoint(tmp_path / "last.pt", first.model, "tiny", {}, {"epoch": 1}, first.state())
    resumed = make_trainer(frames, train, epochs=2, ema_decay=0.9)
    doc = read_checkpoint(path)
    resumed.model.load_state_dict(doc["state_dict"])
    resumed.load_state(doc["train_state"])
    resumed.run_epoch(frames, train)
    assert all(torch.equal(straight.average[k], v) for k, v in resumed.average.items())
    with pytest.raises(ValueError, match="no weight average"):
        make_trainer(frames, train, ema_decay=0.9).load_state({**doc["train_state"], "average": None})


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


def test_on_the_cpu_training_is_the_code_path_it_was(shards):
    """device cpu and auto (the CPU on a machine without a GPU) take bit for bit the steps of the training step
    as it was before devices (written out here: the batch's tensors as they are, the bare model), losses and weights."""
    from pipelines.learner.losses import learner_loss
    from pipelines.learner.spec import model_targets

    frames = load_frames(shards, SPEC, progress=False)
    train, _ = split_by_route(frames, 0.34, seed=0)
    batches = [np.sort(train[i:i + 8]) for i in range(0, 24, 8)]

    torch.manual_seed(0)
    model = LearnerModel(SIZE, SPEC)
    reference = make_trainer(frames, train)  # only its optimiser and schedule, on its own model below
    reference.optimizer = torch.optim.AdamW(model.parameters(), lr=2e-3, weight_decay=reference.params.weight_decay)
    reference.scheduler = torch.optim.lr_scheduler.LambdaLR(
        reference.optimizer, lambda s: schedule(s, 2, reference.total_steps, reference.params.min_lr_ratio))
    want = []
    for rows in batches:
        model.train()
        batch = frames.batch(rows)
        total, terms = learner_loss(model(model_inputs(batch, SPEC)), model_targets(batch), LossParams())
        reference.optimizer.zero_grad(set_to_none=True)
        total.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), reference.params.grad_clip)
        reference.optimizer.step()
        reference.scheduler.step()
        want.append(terms["loss"])

    for device in ("cpu", "auto"):
        torch.manual_seed(0)
        trainer = Trainer(LearnerModel(SIZE, SPEC), SPEC, TrainParams(batch_size=8, epochs=2, lr=2e-3, warmup_steps=2,
                                                                      threads=1, seed=0, device=device),
                          LossParams(), len(train))
        assert trainer.device == torch.device("cpu") or torch.cuda.is_available()
        if trainer.device.type != "cpu":
            continue  # auto on a GPU machine: not the CPU path
        assert [trainer.train_step(frames, rows)["loss"] for rows in batches] == want, device
        for (name, a), b in zip(model.state_dict().items(), trainer.model.state_dict().values()):
            assert torch.equal(a, b), (device, name)


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a CUDA GPU: nothing to refuse")
def test_a_gpu_asked_for_without_one_is_one_line():
    from pipelines.learner.device import DeviceError, Ranks, resolve_device
    from pipelines.params import ParamsError

    assert resolve_device("auto") == torch.device("cpu") == resolve_device("auto", Ranks(1, 2, 1))
    for name in ("cuda", "cuda:1"):
        with pytest.raises(DeviceError, match=f"device '{name}' asked for, but torch .* sees no CUDA GPU") as e:
            resolve_device(name)
        assert "\n" not in str(e.value) and isinstance(e.value, ParamsError)  # the CLIs print it as one line
    with pytest.raises(DeviceError, match="sees no CUDA GPU"):
        make_trainer_on("cuda")


def make_trainer_on(device: str) -> Trainer:
    return Trainer(LearnerModel(SIZE, SPEC), SPEC, TrainParams(device=device), LossParams(), 10)


def test_shard_shares_make_the_mean_of_the_shards_losses_the_whole_batchs(shards):
    """Split over ranks, a batch whose shards hold different numbers of occupied map cells: the mean of the shards'
    plain losses is not the whole batch's (its map terms divide by each shard's own cells), the mean of their
    losses scaled by shard_shares is, up to float rounding, and so are its gradients; a rank without rows adds 0."""
    from pipelines.learner.device import Ranks
    from pipelines.learner.losses import learner_loss, loss_normalizers, shard_shares
    from pipelines.learner.spec import model_targets

    frames = load_frames(shards, SPEC, progress=False)
    frames.arrays["density_map"][::3] = 0.0  # frames without an object: the shards' occupied cells differ
    rows = np.arange(11)
    torch.manual_seed(0)
    model = LearnerModel(SIZE, SPEC)

    def loss_and_grads(index, shares=None):
        model.zero_grad()
        batch = frames.batch(index)
        total, terms = learner_loss(model(model_inputs(batch, SPEC)), model_targets(batch), LossParams(), shares)
        total.backward()
        return terms, torch.cat([p.grad.flatten() for p in model.parameters()])

    whole, whole_grad = loss_and_grads(rows)
    for world in (2, 3):
        parts = [Ranks(r, world).shard(rows) for r in range(world)]
        local = [loss_normalizers(model_targets(frames.batch(p))) for p in parts]
        assert len({float(n[1]) for n in local}) > 1  # uneven occupied cells
        total = sum(local)
        scaled = [loss_and_grads(p, shard_shares(n, total, world)) for p, n in zip(parts, local)]
        plain = [loss_and_grads(p)[0] for p in parts]
        for key in ("loss", "map_prob", "map_attr", "waypoints", "light"):
            assert np.mean([t[key] for t, _ in scaled]) == pytest.approx(whole[key], rel=1e-5), (world, key)
        assert np.mean([t["map_prob"] for t in plain]) != pytest.approx(whole["map_prob"], rel=1e-3)
        torch.testing.assert_close(sum(g for _, g in scaled) / world, whole_grad, rtol=1e-4, atol=1e-6)
    assert Ranks(1, 2).shard(rows[:1]).size == 0
    assert shard_shares(torch.zeros(3, dtype=torch.float64), total, 2) == {"samples": 0.0, "occupied": 0.0, "weight": 0.0}


@pytest.mark.skipif(not torch.distributed.is_available(), reason="this torch has no torch.distributed (no DDP)")
def test_two_ddp_ranks_on_the_cpu_take_the_steps_of_one_process(shards, tmp_path):
    """torchrun, two ranks, Gloo: every rank steps on its shard of each batch (shards of 4 and 3 rows, a last batch of
    one row), and after two epochs their weights are one model, the single-process run's up to float rounding, as
    are the epochs' loss terms; they ran on the CPU (device auto here)."""
    import subprocess
    import sys

    from tests.ddp_worker import EPOCHS, ddp_frames, ddp_trainer

    from .conftest import REPO

    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2",
           "-m", "tests.ddp_worker", str(tmp_path), *map(str, shards)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300,
                          env={**__import__("os").environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr[-3000:]
    ranks = [torch.load(tmp_path / f"rank{r}.pt", weights_only=False) for r in (0, 1)]

    frames, train = ddp_frames(shards)
    one = ddp_trainer(train)
    epochs = [one.run_epoch(frames, train).terms for _ in range(EPOCHS)]
    assert ranks[0]["world"] == 2 and ranks[0]["steps"] == ranks[1]["steps"] == one.step == 10
    for name, w in ranks[0]["state_dict"].items():
        assert torch.equal(w, ranks[1]["state_dict"][name]), name  # DDP keeps the ranks' replicas identical
        want = one.model.state_dict()[name]
        if name.endswith("in_proj_bias"):  # attention's key bias: its gradient is 0 but for rounding (softmax ignores
            keep = torch.ones_like(w, dtype=torch.bool)  # a score added to every key), which AdamW scales to lr steps
            keep[SIZE.width:2 * SIZE.width] = False
            w, want = w[keep], want[keep]
        torch.testing.assert_close(w, want, rtol=1e-4, atol=1e-6, msg=name)
    ddp = LearnerModel(SIZE, SPEC)
    ddp.load_state_dict(ranks[0]["state_dict"])
    inputs = model_inputs(frames.batch(np.arange(16)), SPEC)
    with torch.inference_mode():  # the key biases that differ change no output
        for key, got in ddp.eval()(inputs).items():
            torch.testing.assert_close(got, one.model.eval()(inputs)[key], rtol=1e-4, atol=1e-5, msg=key)
    for got, want in zip(ranks[0]["epochs"], epochs):
        for key in ("loss", "map_prob", "map_attr", "waypoints", "traffic", "grad_norm", "lr"):
            assert got[key] == pytest.approx(want[key], rel=1e-4), key
