"""flows/train.py finetune --arm: every arm from the pre-trained checkpoint, at the same budget and number of steps."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from pipelines.learner.checkpoint import read_checkpoint, save_checkpoint
from pipelines.sensors.dataset import file_sha256
from pipelines.learner.model import LearnerModel
from pipelines.learner.spec import input_spec
from pipelines.sensors.base import TensorSpec
from pipelines.sensors.dataset import META_COLUMNS, shard_schema, write_shard

torch.set_num_threads(1)


def tensors(spec) -> dict[str, TensorSpec]:
    t = {f"{n}_rgb": TensorSpec((h, w, 3), "uint8") for n, h, w in spec.cameras}
    t.update({"lidar_bev": TensorSpec(spec.lidar_shape, "uint8"), "speed": TensorSpec((1,), "float32"),
              "waypoints": TensorSpec((spec.n_waypoints, 2), "float32"),
              "density_map": TensorSpec((spec.grid_cells, spec.grid_cells, 7), "float32"),
              "target_point": TensorSpec((2,), "float32")})
    return t


def shard_rows(spec, source: str, origin: str, route: str, town: str, n: int, rng) -> list[dict]:
    out = []
    for i in range(n):
        cf_id = f"{route}@{i}:0" if origin != "original" else ""
        row = {k: 0 for k in META_COLUMNS}
        row.update(sample_id=f"{source}/{route}/{i}", source=source, route_id=route, town=town, frame=i, step=i,
                   time=i * 0.5, origin=origin, anchor_frame=i if cf_id else -1, cf_id=cf_id,
                   anchor_sample_id=f"step2/{route}/{i}" if cf_id else "", expert_brake=0.0, expert_target_speed=5.0,
                   action_class=(i % 3) if origin == "original" else 2 * (i % 2), light_state=3, is_red_light=False, stop_sign=False, at_junction=False, command=4)
        for name, ts in tensors(spec).items():
            row[name] = (rng.integers(0, 200, ts.shape).astype(np.uint8) if ts.dtype == "uint8"
                         else rng.normal(0, 1, ts.shape).astype(np.float32))
        out.append(row)
    return out


@pytest.fixture()
def data(tmp_path, monkeypatch):
    import flows.train as ft
    from pipelines.params import load_params

    from .conftest import REPO

    base = load_params(REPO / "params.yaml", profile="smoke")
    params = base.model_copy(update={
        "learner": base.learner.model_copy(update={"train": base.learner.train.model_copy(update={"batch_size": 8,
                                                                                                    "threads": 1})}),
        "finetune": base.finetune.model_copy(update={"steps": 3, "seeds": [0]})})
    spec = input_spec(params.sensors, params.learner.inputs)
    sensors, learner = tmp_path / "sensors", tmp_path / "learner"
    rng = np.random.default_rng(0)
    for town in ("TownA", "TownB"):
        for r in range(3):
            route = f"{town}_short_{r}"
            for source, origin, n in (("step2", "original", 12), ("cf", "cf", 3), ("random", "random", 2)):
                write_shard(sensors / source / town / f"{route}.arrow",
                            shard_rows(spec, source, origin, route, town, n, rng), shard_schema(tensors(spec)),
                            batch_rows=4, compression="lz4")
    model = LearnerModel(params.learner.model_size, spec)
    save_checkpoint(learner / "pretrained" / "model.pt", model, params.learner.size, params.sensors.model_dump(mode="json"),
                    {"epoch": 0})
    monkeypatch.setattr(ft, "load", lambda profile=None: params)
    monkeypatch.setattr(ft, "SENSOR_ROOT", sensors)
    monkeypatch.setattr(ft, "LEARNER_ROOT", learner)
    monkeypatch.setattr(ft, "PRETRAINED", learner / "pretrained" / "model.pt")
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path / 'mlflow.db'}")
    return ft, learner


def test_every_arm_takes_the_same_steps_on_the_same_budget(data):
    ft, learner = data
    init = file_sha256(learner / "pretrained" / "model.pt")
    m = {arm: ft.train_flow.fn("finetune", arm=arm, seed=0) for arm in ("finetuned", "cfdriver", "random")}
    # 6 routes, one per town held out: 4 training routes of 12 originals, 3 CFs and 2 controls
    for arm, x in m.items():
        assert x["steps"] == 3 and x["train_frames"] == x["budget"] == 48 and x["init_sha256"] == init
        assert x["arm"] == arm and x["seed"] == 0 and x["val_frames"] == 24
        saved = json.loads((learner / f"{arm}_s0" / "metrics.json").read_text())
        assert saved["frames_by_origin"] == x["frames_by_origin"]
        meta = read_checkpoint(learner / f"{arm}_s0" / "model.pt")["meta"]
        assert meta["step"] == 3 and meta["init_sha256"] == init and meta["arm"]["k"] == x["k"]
    k = m["cfdriver"]["k"]
    assert k == m["random"]["k"] == m["cfdriver"]["k_experiment"] > 0 and m["finetuned"]["k"] == 0
    # the finetuned arm is made from the step-2 originals alone: nothing of the CFs in its record
    assert m["finetuned"]["cf_share"] is None and m["finetuned"]["k_experiment"] is None
    assert m["finetuned"]["available"] == {"original": 48} and m["cfdriver"]["available"]["cf"] > 0
    assert m["cfdriver"]["frames_by_origin"] == {"original": 48 - k, "cf": k}
    assert m["random"]["frames_by_origin"] == {"original": 48 - k, "random": k}
    # the arms' dropped originals are the same (their sample ids' digest), and so are their validation routes
    plan = {a: read_checkpoint(learner / f"{a}_s0" / "model.pt")["meta"]["arm"] for a in m}
    assert plan["cfdriver"]["dropped_sha256"] == plan["random"]["dropped_sha256"] != plan["finetuned"]["dropped_sha256"]
    assert plan["cfdriver"]["val_routes"] == plan["random"]["val_routes"] == plan["finetuned"]["val_routes"]
    assert sum(plan["cfdriver"]["classes"]["dropped"].values()) == k


def test_arms_batches_differ_only_where_a_cf_or_control_replaced_an_original(data, monkeypatch):
    """On real shards through the flow: every optimiser step's batch, recorded as sample ids at their positions,
    is the same in every arm except at the positions a CF (cfdriver, cfdriver_matched) or its random control
    (random) took an original's place; cfdriver and random differ at the same positions, by a CF and its control."""
    from pipelines.learner.train import Trainer

    ft, learner = data
    seen: dict[str, list[list[tuple[str, str, str]]]] = {}
    step = Trainer.train_step

    def recording(self, frames, rows):
        seen[current].append([(str(frames.meta["sample_id"][r]), str(frames.meta["origin"][r]),
                               str(frames.meta["cf_id"][r])) for r in rows])
        return step(self, frames, rows)

    monkeypatch.setattr(Trainer, "train_step", recording)
    arms = ("finetuned", "cfdriver", "random", "cfdriver_matched")
    for current in arms:
        seen[current] = []
        ft.train_flow.fn("finetune", arm=current, seed=0, max_steps=8)  # 6 batches of 8 per epoch: 2 epochs
    base = seen["finetuned"]
    assert len(base) == 8 and {o for b in base for _, o, _ in b} == {"original"}
    assert len({s for b in base[:6] for s, _, _ in b}) == 48  # epoch 1 sees every original once
    for arm in arms[1:]:
        assert len(seen[arm]) == len(base)
        swapped = 0
        for b_base, b_arm in zip(base, seen[arm]):
            assert len(b_base) == len(b_arm)
            for (s0, _, _), (s1, o1, _) in zip(b_base, b_arm):
                if s0 != s1:  # only a replacement differs from the original at its position
                    assert o1 == ("random" if arm == "random" else "cf"), (arm, s0, s1)
                    swapped += 1
                else:
                    assert o1 == "original"
        assert swapped > 0
    for b_cf, b_rnd in zip(seen["cfdriver"], seen["random"]):
        for (s0, o0, c0), (s1, o1, c1) in zip(b_cf, b_rnd):
            assert (o0 == "cf") == (o1 == "random") and (s0 == s1 or c0 == c1)  # a CF and its control share a position


def test_arm_refuses_sources_and_name(data):
    ft, _ = data
    with pytest.raises(ValueError, match="--arm"):
        ft.train_flow.fn("finetune", arm="cfdriver", seed=0, name="other")
    with pytest.raises(ValueError, match="--arm"):
        ft.train_flow.fn("pretrain", arm="cfdriver", seed=0)


def test_pretraining_keeps_its_best_epoch_by_driving_score(data, monkeypatch):
    """model.pt and metrics.json are the epoch with the best validation driving_score, not the last one: with a
    score that falls epoch by epoch, the first epoch is kept (last.pt still holds the last)."""
    import torch

    import pipelines.learner.train as lt
    from pipelines.learner.checkpoint import read_checkpoint

    ft, learner = data
    falling = iter(range(100, 0, -1))
    monkeypatch.setattr(lt, "driving_score", lambda val: float(next(falling)))
    m = ft.train_flow.fn("pretrain", sources=["step2"], name="pre", max_steps=24)
    kept, last = read_checkpoint(learner / "pre" / "model.pt"), read_checkpoint(learner / "pre" / "last.pt")
    history = kept["meta"]["history"]
    assert m["epochs"] == len(history) >= 2 and m["kept_epoch"] == 1
    assert m["loss"] == history[0]["val_loss"] != history[-1]["val_loss"]
    assert any(not torch.equal(v, last["state_dict"][k]) for k, v in kept["state_dict"].items())


def test_two_trainings_of_the_same_weights_are_one_file(data):
    """model.pt carries no wall-clock figure: the same training twice gives the same bytes (one SHA-256 in every
    evaluation's results), while metrics.json keeps the throughput."""
    ft, learner = data
    a = ft.train_flow.fn("finetune", arm="finetuned", seed=0)
    first = file_sha256(learner / "finetuned_s0" / "model.pt")
    (learner / "finetuned_s0" / "model.pt").rename(learner / "first.pt")
    for leftover in (learner / "finetuned_s0").iterdir():
        leftover.unlink()
    b = ft.train_flow.fn("finetune", arm="finetuned", seed=0)
    assert file_sha256(learner / "finetuned_s0" / "model.pt") == first
    assert a["train_samples_per_s"] > 0 and b["train_samples_per_s"] > 0
    meta = read_checkpoint(learner / "first.pt")["meta"]
    assert "train_samples_per_s" not in meta["metrics"] and all("train_samples_per_s" not in h for h in meta["history"])
