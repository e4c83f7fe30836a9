"""The learner's objective (InterFuser's L = w_pt L_pt + w_map L_map + w_tf L_tf) and its validation metrics.

Outputs are :class:`~pipelines.learner.model.LearnerModel`'s; targets are
:func:`~pipelines.learner.spec.model_targets`' (density map already InterFuser-encoded).

* ``L_pt``: mean L1 of the waypoints (m).
* ``L_map``: InterFuser's MVTL1 map loss. The occupancy term weighs occupied cells (target prob >= 0.01)
  and empty cells equally: the mean of the L1 of sigmoid(prob logit) over each set (only the set that
  is present when the batch lacks the other; InterFuser instead halves the lone term). The attribute
  term is the L1 of channels 1..6 over occupied cells (0 without any). ``L_map`` is their sum.
* ``L_tf``: cross-entropy of the 4 light classes + binary cross-entropy of the stop-sign and junction logits.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor

from pipelines.learner.params import LossParams
from pipelines.sensors.targets import LIGHT_RED

OCCUPIED_PROB = 0.01  # InterFuser's threshold between an occupied and an empty target cell


class NonFiniteLoss(RuntimeError):
    """The total loss is NaN or infinite (the message names the terms that are)."""


def _occupancy_loss(prob: Tensor, target_prob: Tensor, occupied: Tensor) -> Tensor:
    """L1 of the predicted occupancy probability, occupied and empty cells weighted equally."""
    error = (prob - target_prob).abs()
    terms = [error[cells].mean() for cells in (occupied, ~occupied) if cells.any()]
    return torch.stack(terms).mean()


def _attribute_loss(attributes: Tensor, target_attributes: Tensor, occupied: Tensor) -> Tensor:
    """L1 of the six regressed attributes over occupied cells only (empty cells have none to regress)."""
    if not occupied.any():
        return attributes.new_zeros(())
    return (attributes[occupied] - target_attributes[occupied]).abs().mean()


def learner_loss(outputs: dict[str, Tensor], targets: dict[str, Tensor],
                 weights: LossParams) -> tuple[Tensor, dict[str, float]]:
    """The weighted total loss to minimise, and every term as a float (``loss`` is the total).

    Raises :class:`NonFiniteLoss` when the total is NaN or infinite.
    """
    waypoints = (outputs["waypoints"] - targets["waypoints"]).abs().mean()

    pred_map, target_map = outputs["density_map"], targets["density_map"]
    occupied = target_map[..., 0] >= OCCUPIED_PROB
    map_prob = _occupancy_loss(torch.sigmoid(pred_map[..., 0]), target_map[..., 0], occupied)
    map_attr = _attribute_loss(pred_map[..., 1:], target_map[..., 1:], occupied)
    density_map = map_prob + map_attr

    light = F.cross_entropy(outputs["light"], targets["light"])
    stop_sign = F.binary_cross_entropy_with_logits(outputs["stop_sign"], targets["stop_sign"])
    junction = F.binary_cross_entropy_with_logits(outputs["junction"], targets["junction"])
    traffic = light + stop_sign + junction

    total = weights.waypoints * waypoints + weights.density_map * density_map + weights.traffic * traffic
    terms = {"loss": total, "waypoints": waypoints, "density_map": density_map, "map_prob": map_prob,
             "map_attr": map_attr, "traffic": traffic, "light": light, "stop_sign": stop_sign, "junction": junction}
    values = {name: float(term.detach()) for name, term in terms.items()}
    if not math.isfinite(values["loss"]):
        # name the innermost terms that broke, else the total itself (finite terms that overflowed in the sum)
        leaves = ("waypoints", "map_prob", "map_attr", "light", "stop_sign", "junction")
        bad = [f"{name}={values[name]}" for name in leaves if not math.isfinite(values[name])]
        raise NonFiniteLoss(f"learner loss is not finite: {', '.join(bad) or 'loss=' + str(values['loss'])}")
    return total, values


@torch.no_grad()
def validation_metrics(outputs: dict[str, Tensor], targets: dict[str, Tensor]) -> dict[str, float]:
    """One batch's validation metrics, each a mean over the batch's samples.

    A dataset's metric is therefore the batch-size-weighted mean of its batches' values. ``map_iou`` is
    the mean of per-sample IoUs (1.0 for a sample with neither predicted nor target objects), not a
    pooled IoU; ``wp_l2_k`` is the mean Euclidean error (m) of waypoint ``k`` (1-based).
    """
    metrics: dict[str, float] = {}
    step_errors = (outputs["waypoints"] - targets["waypoints"]).norm(dim=-1).mean(0)
    for step, error in enumerate(step_errors.tolist(), 1):
        metrics[f"wp_l2_{step}"] = error

    predicted_light = outputs["light"].argmax(1)
    metrics["light_acc"] = (predicted_light == targets["light"]).float().mean().item()
    metrics["red_light_acc"] = ((predicted_light == LIGHT_RED) == (targets["light"] == LIGHT_RED)).float().mean().item()
    for key in ("stop_sign", "junction"):
        metrics[f"{key}_acc"] = ((outputs[key] > 0) == (targets[key] > 0.5)).float().mean().item()

    prob, target_prob = torch.sigmoid(outputs["density_map"][..., 0]), targets["density_map"][..., 0]
    metrics["map_prob_l1"] = (prob - target_prob).abs().mean().item()
    predicted_cells, target_cells = (prob > 0.5).flatten(1), (target_prob >= OCCUPIED_PROB).flatten(1)
    intersection = (predicted_cells & target_cells).sum(1).float()
    union = (predicted_cells | target_cells).sum(1).float()
    iou = torch.where(union > 0, intersection / union.clamp(min=1), torch.ones_like(union))
    metrics["map_iou"] = iou.mean().item()
    return metrics
