"""The learner network and its objective: shapes, the map head's cells, every loss term by hand, one training step."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch

from pipelines.learner.losses import (YAW_ATTRIBUTE, NonFiniteLoss, attribute_loss, circular_l1, learner_loss,
                                      validation_metrics)
from pipelines.learner.model import LearnerModel, count_parameters
from pipelines.learner.params import SIZES, LossParams, ModelSize
from pipelines.learner.spec import OUTPUT_KEYS, InputSpec, SpecError, model_inputs

torch.set_num_threads(1)

TINY_SPEC = InputSpec(cameras=(("front", 32, 48),), lidar_shape=(2, 32, 32), lidar_hist_max=5, n_commands=6,
                      speed_scale=10.0, n_waypoints=4, grid_cells=8)
TINY_SIZE = ModelSize(width=16, heads=2, ffn=32, encoder_layers=1, decoder_layers=1, stem_channels=(8, 16),
                      map_channels=8, gru_hidden=16)
DEFAULT_SPEC = InputSpec(cameras=(("front", 96, 128), ("focus", 64, 64)), lidar_shape=(2, 64, 64), lidar_hist_max=5,
                         n_commands=6, speed_scale=10.0, n_waypoints=10, grid_cells=20)


def random_inputs(spec: InputSpec, batch: int) -> dict[str, torch.Tensor]:
    """Inputs of the spec's shapes, values in the ranges model_inputs produces."""
    inputs = {name: torch.rand(batch, 3, h, w) for name, h, w in spec.cameras}
    if spec.lidar_shape:
        inputs["lidar"] = torch.rand(batch, *spec.lidar_shape)
    commands = torch.eye(spec.n_commands)[torch.arange(batch) % spec.n_commands]
    inputs["measurements"] = torch.cat([torch.rand(batch, 1), commands], 1) if spec.speed_input else commands
    inputs["target_point"] = torch.randn(batch, 2) * 10
    return inputs


def expected_shapes(spec: InputSpec, batch: int) -> dict[str, tuple[int, ...]]:
    """The output shapes the spec's contract promises."""
    g = spec.grid_cells
    return {"waypoints": (batch, spec.n_waypoints, 2), "density_map": (batch, g, g, 7), "light": (batch, 4),
            "stop_sign": (batch,), "junction": (batch,)}


def random_targets(spec: InputSpec, batch: int) -> dict[str, torch.Tensor]:
    """Targets as model_targets gives them: a few occupied cells with encoded attributes in [0, 1]."""
    g = spec.grid_cells
    dmap = torch.zeros(batch, g, g, 7)
    dmap[:, 1:3, 2:4] = torch.rand(batch, 2, 2, 7) * 0.9 + 0.1
    return {"waypoints": torch.cumsum(torch.rand(batch, spec.n_waypoints, 2) + torch.tensor([1.0, 0.0]), 1),
            "density_map": dmap, "light": torch.arange(batch) % 4,
            "stop_sign": (torch.arange(batch) % 2).float(), "junction": ((torch.arange(batch) + 1) % 2).float()}


def test_tiny_model_output_keys_and_shapes():
    torch.manual_seed(0)
    model = LearnerModel(TINY_SIZE, TINY_SPEC)
    assert model.size == TINY_SIZE and model.spec == TINY_SPEC
    outputs = model(random_inputs(TINY_SPEC, 3))
    assert tuple(outputs) == OUTPUT_KEYS
    assert {k: tuple(v.shape) for k, v in outputs.items()} == expected_shapes(TINY_SPEC, 3)
    assert all(torch.isfinite(v).all() for v in outputs.values())


def test_a_speed_blind_learner_predicts_the_same_at_every_speed():
    """Without the speed input the measurements are the command alone: the ego's own speed cannot reach a head."""
    spec = dataclasses.replace(TINY_SPEC, speed_input=False)
    assert spec.measurement_dim == spec.n_commands and "no speed input" in spec.describe()
    assert InputSpec.from_json({k: v for k, v in TINY_SPEC.to_json().items() if k != "speed_input"}).speed_input
    torch.manual_seed(0)
    model = LearnerModel(TINY_SIZE, spec).eval()
    g = torch.Generator().manual_seed(1)
    row = {"front_rgb": torch.randint(0, 255, (1, 32, 48, 3), generator=g, dtype=torch.uint8),
           "lidar_bev": torch.randint(0, 5, (1, 2, 32, 32), generator=g, dtype=torch.uint8),
           "command": torch.tensor([4]), "target_point": torch.tensor([[20.0, 1.0]])}
    with torch.no_grad():
        standing, driving = (model(model_inputs({**row, "speed": torch.tensor([v])}, spec)) for v in (0.0, 8.0))
        blind = model_inputs({**row, "speed": torch.tensor([8.0])}, spec)["measurements"]
    assert blind.tolist() == [[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]]
    for key in OUTPUT_KEYS:
        assert torch.equal(standing[key], driving[key]), key
    seeing = LearnerModel(TINY_SIZE, TINY_SPEC).eval()  # the default spec reads the speed: the outputs move with it
    with torch.no_grad():
        a, b = (seeing(model_inputs({**row, "speed": torch.tensor([v])}, TINY_SPEC))["waypoints"] for v in (0.0, 8.0))
    assert not torch.equal(a, b)


@pytest.mark.parametrize("name, batch", [("cpu", 2), ("paper", 1)])
def test_real_sizes_build_and_run_on_the_default_spec(name, batch):
    torch.manual_seed(0)
    model = LearnerModel(SIZES[name], DEFAULT_SPEC).eval()
    assert count_parameters(model) > 0
    with torch.no_grad():
        outputs = model(random_inputs(DEFAULT_SPEC, batch))
    assert tuple(outputs) == OUTPUT_KEYS
    assert {k: tuple(v.shape) for k, v in outputs.items()} == expected_shapes(DEFAULT_SPEC, batch)


@pytest.mark.parametrize("bev_side", [64, 32, 16])  # BEV cells of 0.5, 1 and 2 m on the default 32 m extent
def test_a_lidar_return_lands_in_the_map_cell_that_holds_its_point(bev_side):
    """The map head reads the BEV at the map's own cells: a return at (x, y) is in the cell covering (x, y)."""
    spec = InputSpec(**{**DEFAULT_SPEC.to_json(), "cameras": (("front", 32, 48),), "lidar_shape": (2, bev_side, bev_side)})
    head = LearnerModel(TINY_SIZE, spec).map_head
    cell = 32.0 / bev_side
    for x, y in [(5.25, 2.25), (17.6, -9.9), (-1.9, 9.6), (0.3, -0.3)]:
        bev = torch.zeros(1, 2, bev_side, bev_side)
        bev[0, 1, int((28.0 - x) // cell), int((16.0 - y) // cell)] = 1.0
        cells = {(int(r), int(c)) for _, r, c in head.resample(bev)[0].nonzero().tolist()}
        row, col = int(18.0 - x) if x >= 0 else 19, int(10.0 - y)  # pipelines.sensors.targets' grid: row 0 at 17..18 m
        m = head.margin
        assert (row + m, col + m) in cells, (x, y)
        assert all(abs(r - row - m) <= 1 and abs(c - col - m) <= 1 for r, c in cells)  # a 2 m BEV cell spans 2 map cells
        if bev_side == 64:
            assert cells == {(row + m, col + m)}


def hand_case() -> tuple[dict, dict]:
    """One sample, 2 waypoints, a 2x2 map, numbers chosen so every term is easy to work out by hand."""
    log3 = math.log(3.0)
    dmap_out = torch.zeros(1, 2, 2, 7)
    dmap_out[0, :, :, 0] = torch.tensor([[log3, 0.0], [0.0, -log3]])  # sigmoid: 0.75, 0.5 / 0.5, 0.25
    dmap_out[0, 0, 0, 1:] = 0.3
    dmap_out[0, 0, 1, 1:] = 0.2
    dmap_out[0, 1, :, 1:] = 5.0  # attributes of empty cells: must not count
    dmap_target = torch.zeros(1, 2, 2, 7)
    dmap_target[0, 0, 0] = torch.tensor([1.0] + [0.1] * 6)
    dmap_target[0, 0, 1] = torch.tensor([0.5] + [0.2] * 6)
    outputs = {"waypoints": torch.tensor([[[1.0, 2.0], [3.0, 4.0]]]), "density_map": dmap_out,
               "light": torch.tensor([[0.0, log3, 0.0, 0.0]]), "stop_sign": torch.tensor([0.0]),
               "junction": torch.tensor([log3])}
    targets = {"waypoints": torch.tensor([[[0.0, 0.0], [3.0, 6.0]]]), "density_map": dmap_target,
               "light": torch.tensor([1]), "stop_sign": torch.tensor([1.0]), "junction": torch.tensor([0.0])}
    return outputs, targets


def test_every_loss_term_by_hand():
    outputs, targets = hand_case()
    total, terms = learner_loss(outputs, targets, LossParams())
    waypoints = (1 + 2 + 0 + 2) / 4
    # quality focal loss |y - p|^2 BCE(p, y) of the four cells (p 0.75, 0.5, 0.5, 0.25; y 1, 0.5, 0, 0) per occupied cell
    map_prob = (0.25 ** 2 * -math.log(0.75) + 0.0 + 0.5 ** 2 * math.log(2) + 0.25 ** 2 * -math.log(0.75)) / 2
    map_attr = (1.0 * 0.2 + 0.5 * 0.0) / 1.5  # per-cell mean L1 of the attributes, weighed by target prob
    light = -math.log(3 / 6)  # softmax of (0, log 3, 0, 0) at the red class
    stop_sign = -math.log(0.5)
    junction = -math.log(1 - 0.75)
    expected = {"waypoints": waypoints, "map_prob": map_prob, "map_attr": map_attr, "density_map": map_prob + map_attr,
                "light": light, "stop_sign": stop_sign, "junction": junction, "traffic": light + stop_sign + junction}
    expected["loss"] = 0.4 * waypoints + 0.4 * (map_prob + map_attr) + 1.0 * expected["traffic"]
    assert set(terms) == set(expected)
    for name, value in expected.items():
        assert terms[name] == pytest.approx(value, abs=1e-6), name
    assert float(total) == pytest.approx(expected["loss"], abs=1e-6)
    _, reweighted = learner_loss(outputs, targets, LossParams(waypoints=1.0, density_map=0.0, traffic=2.0))
    assert reweighted["loss"] == pytest.approx(waypoints + 2.0 * expected["traffic"], abs=1e-6)


def test_map_loss_without_occupied_cells_is_the_empty_term_alone():
    outputs, targets = hand_case()
    targets["density_map"].zero_()
    _, terms = learner_loss(outputs, targets, LossParams())
    # every cell empty: the focal terms p^2 BCE(p, 0), summed, divided by max(occupied cells, 1) = 1
    expected = 0.75 ** 2 * -math.log(0.25) + 2 * 0.5 ** 2 * math.log(2) + 0.25 ** 2 * -math.log(0.75)
    assert terms["map_prob"] == pytest.approx(expected, abs=1e-6)
    assert terms["map_attr"] == 0.0


def test_validation_metrics_by_hand():
    outputs, targets = hand_case()
    metrics = validation_metrics(outputs, targets)
    assert metrics["wp_l2_1"] == pytest.approx(math.sqrt(5), abs=1e-6)
    assert metrics["wp_l2_2"] == pytest.approx(2.0, abs=1e-6)
    assert metrics["light_acc"] == 1.0 and metrics["red_light_acc"] == 1.0
    assert metrics["stop_sign_acc"] == 0.0  # logit 0 is not a predicted stop sign
    assert metrics["junction_acc"] == 0.0
    assert metrics["map_prob_l1"] == pytest.approx((0.25 + 0.0 + 0.5 + 0.25) / 4, abs=1e-6)
    # predicted (prob >= 0.3) {(0,0), (0,1), (1,0)}, target {(0,0), (0,1)}
    assert metrics["map_iou"] == pytest.approx(2 / 3, abs=1e-6)
    assert (metrics["map_inter"], metrics["map_union"]) == (2.0, 3.0)
    targets["density_map"].zero_()
    outputs["density_map"][..., 0] = -5.0
    assert validation_metrics(outputs, targets)["map_iou"] == 0.0  # no object: nothing found, not a perfect 1.0


def test_map_iou_is_pooled_over_occupied_cells_not_averaged_per_frame():
    """An empty frame predicted empty adds nothing: it neither scores 1.0 nor dilutes the occupied frames' IoU."""
    outputs, targets = hand_case()
    empty_out = {k: v.clone() for k, v in outputs.items()}
    empty_out["density_map"][..., 0] = -5.0
    empty_target = {k: v.clone() for k, v in targets.items()}
    empty_target["density_map"].zero_()
    both_out = {k: torch.cat([outputs[k], empty_out[k]]) for k in outputs}
    both_target = {k: torch.cat([targets[k], empty_target[k]]) for k in targets}
    assert validation_metrics(both_out, both_target)["map_iou"] == pytest.approx(2 / 3, abs=1e-6)


@pytest.mark.parametrize("key, index, term", [("waypoints", (0, 1, 0), "waypoints"), ("light", (0, 2), "light"),
                                              ("density_map", (0, 0, 0, 4), "map_attr")])
def test_non_finite_loss_names_the_term(key, index, term):
    outputs, targets = hand_case()
    outputs[key][index] = float("nan")
    with pytest.raises(NonFiniteLoss, match=term):
        learner_loss(outputs, targets, LossParams())


def test_missing_input_key_raises_spec_error():
    model = LearnerModel(TINY_SIZE, TINY_SPEC)
    inputs = random_inputs(TINY_SPEC, 1)
    del inputs["lidar"]
    with pytest.raises(SpecError, match="'lidar'"):
        model(inputs)


def test_one_adamw_step_lowers_the_loss():
    torch.manual_seed(0)
    model = LearnerModel(TINY_SIZE, TINY_SPEC)
    inputs, targets = random_inputs(TINY_SPEC, 4), random_targets(TINY_SPEC, 4)
    optimiser = torch.optim.AdamW(model.parameters(), lr=1e-3)
    loss, before = learner_loss(model(inputs), targets, LossParams())
    loss.backward()
    optimiser.step()
    with torch.no_grad():
        _, after = learner_loss(model(inputs), targets, LossParams())
    assert after["loss"] < before["loss"]


def test_the_yaw_error_is_measured_on_the_circle():
    # InterFuser's yaw code is a fraction of a turn: 0.999 and 0.001 are both a car heading as the ego does
    assert circular_l1(torch.tensor([0.999, 0.25, 1.75]), torch.tensor([0.001, 0.75, 0.25])).tolist() == \
        pytest.approx([0.002, 0.5, 0.5], abs=1e-6)
    # fitting one yaw to cars just either side of the seam lands on the seam, not across the lane (plain L1: 0.5)
    occupied = torch.ones(2, dtype=torch.bool)
    targets = torch.zeros(2, 6)
    targets[:, YAW_ATTRIBUTE] = torch.tensor([0.02, 0.98])
    yaw = torch.full((1,), 0.4, requires_grad=True)
    opt = torch.optim.SGD([yaw], lr=0.05)
    for _ in range(200):
        opt.zero_grad()
        attributes = torch.zeros(2, 6).index_put((torch.arange(2), torch.full((2,), YAW_ATTRIBUTE)), yaw.expand(2))
        attribute_loss(attributes, targets, torch.ones(2), occupied).backward()
        opt.step()
    fitted = float(yaw.detach()) % 1.0
    assert min(fitted, 1.0 - fitted) < 0.03


def test_the_target_point_as_a_token_reaches_the_waypoints_through_the_encoder_only():
    """target_conditioning 'token': the GRU starts from zeros (no target encoder), the target point is one more
    encoder token, so it still moves every output that reads the encoder; 'gru_init' (InterFuser's, and every
    checkpoint saved before the field) keeps the GRU's target encoder and the state dict's keys."""
    size = TINY_SIZE.model_copy(update={"target_conditioning": "token"})
    torch.manual_seed(0)
    model = LearnerModel(size, TINY_SPEC).eval()
    assert model.waypoint_head.target_encoder is None and model.target_token is not None
    inputs = random_inputs(TINY_SPEC, 2)
    moved = dict(inputs, target_point=inputs["target_point"] + torch.tensor([5.0, -3.0]))
    with torch.no_grad():
        a, b = model(inputs), model(moved)
    for key in ("waypoints", "light"):
        assert not torch.allclose(a[key], b[key]), key
    assert {k: tuple(v.shape) for k, v in a.items()} == expected_shapes(TINY_SPEC, 2)
    old = LearnerModel(TINY_SIZE, TINY_SPEC)
    assert old.target_token is None and "waypoint_head.target_encoder.weight" in old.state_dict()
    assert ModelSize.model_validate(TINY_SIZE.model_dump(exclude={"target_conditioning"})).target_conditioning == "gru_init"
