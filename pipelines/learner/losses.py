"""The learner's objective (InterFuser's L = w_pt L_pt + w_map L_map + w_tf L_tf) and its validation metrics.

Outputs are :class:`~pipelines.learner.model.LearnerModel`'s; targets are
:func:`~pipelines.learner.spec.model_targets`' (density map already InterFuser-encoded).

* ``L_pt``: mean L1 of the waypoints (m).
* ``L_map``: a heatmap loss. The occupancy term is the quality focal loss (GFL, Li et al. 2020) of the
  prob logit against the soft target prob (InterFuser's ``sqrt(0.5 / max(0.5, d))``, 0 on empty cells):
  ``|y - sigmoid(z)|^gamma * BCE(z, y)`` summed over all cells and divided by the number of occupied cells
  (target prob >= 0.01; at least 1), so the ~97 % of empty cells cannot drown the few occupied ones and
  easy cells fade out. The attribute term is the L1 of channels 1..6 over occupied cells only, the yaw's
  (channel 3, a fraction of a turn) on the circle (:func:`circular_l1`), each cell weighed by its target prob (the cells near an actor's centre, which the decoder reads, count most;
  0 without any). ``L_map`` is their sum. (InterFuser's MVTL1 weighed the L1 of occupied and empty cells
  equally; with 100 block queries it left the map blind: bench/results/map_decoding.json.)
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


IOU_PROB = 0.3  # a predicted cell is occupied at prob >= this: every cell of an actor up to ~11 m long has a target this high


def occupancy_loss(logit: Tensor, target_prob: Tensor, occupied: Tensor, gamma: float) -> Tensor:
    """Quality focal loss of the occupancy logits against the soft target prob, per occupied cell (module docstring)."""
    bce = F.binary_cross_entropy_with_logits(logit, target_prob, reduction="none")
    modulation = (torch.sigmoid(logit) - target_prob).abs().pow(gamma) if gamma else 1.0
    return (modulation * bce).sum() / occupied.sum().clamp(min=1)


YAW_ATTRIBUTE = 2  # the yaw's index among the attributes (map channel 3): InterFuser's ((yaw / pi + 2) mod 2) / 2


def circular_l1(pred: Tensor, target: Tensor) -> Tensor:
    """|pred - target| on a circle of circumference 1 (turns): at most 0.5, and 0.999 is 0.002 from 0.001.

    A car heading as the ego does has yaw 0, encoded as 0 or just below 1 on either side of the seam; a plain
    L1 learns their median (about 0.5 to 0.75: a car across the lane), which the controller read as a
    box across the ego's path beside every parked car (docs/results/learner_map_head).
    """
    d = torch.remainder(pred - target, 1.0)
    return torch.minimum(d, 1.0 - d)


def attribute_loss(attributes: Tensor, target_attributes: Tensor, target_prob: Tensor, occupied: Tensor) -> Tensor:
    """L1 of the six regressed attributes over occupied cells (the yaw's on the circle), weighed by target prob."""
    if not occupied.any():
        return attributes.new_zeros(())
    weight = target_prob[occupied]
    pred, target = attributes[occupied], target_attributes[occupied]
    error = (pred - target).abs()
    error = torch.cat([error[:, :YAW_ATTRIBUTE], circular_l1(pred[:, YAW_ATTRIBUTE:YAW_ATTRIBUTE + 1],
                                                             target[:, YAW_ATTRIBUTE:YAW_ATTRIBUTE + 1]),
                       error[:, YAW_ATTRIBUTE + 1:]], dim=1).mean(-1)
    return (weight * error).sum() / weight.sum()


def loss_normalizers(targets: dict[str, Tensor]) -> Tensor:
    """What the terms of :func:`learner_loss` divide by, as float64: samples (waypoints, traffic), occupied cells
    (occupancy, before its clamp at one) and their summed target prob (attributes)."""
    prob = targets["density_map"][..., 0]
    occupied = prob >= OCCUPIED_PROB
    return torch.stack([prob.new_tensor(len(prob), dtype=torch.float64), occupied.sum().double(),
                        prob[occupied].double().sum()])


def shard_shares(local: Tensor, total: Tensor, world: int) -> dict[str, float]:
    """One rank's shares of a batch split over ``world`` DDP ranks, times ``world``: ``local`` and ``total`` are
    :func:`loss_normalizers` of its shard (zeros for an empty one) and of the whole batch (their sum over the ranks).

    A term averaged over the shard (``samples``), or divided by its occupied cells (``occupied``, at least one) or
    target prob (``weight``), scaled by its share is the shard's part of the whole batch's term times ``world``; DDP
    averages the ranks' gradients, so the step's gradient is the whole batch's (up to float rounding), though the
    occupied cells are spread unevenly over the shards.
    """
    (samples, occupied, weight), (n, n_occupied, n_weight) = local.tolist(), total.tolist()
    if samples == 0:  # a rank without rows runs a sample of another rank's and adds nothing
        return {"samples": 0.0, "occupied": 0.0, "weight": 0.0}
    return {"samples": world * samples / n, "occupied": world * max(occupied, 1.0) / max(n_occupied, 1.0),
            "weight": world * weight / n_weight if n_weight > 0 else 0.0}


def learner_loss(outputs: dict[str, Tensor], targets: dict[str, Tensor], weights: LossParams,
                 shares: dict[str, float] | None = None) -> tuple[Tensor, dict[str, float]]:
    """The weighted total loss to minimise, and every term as a float (``loss`` is the total).

    ``shares``: a DDP rank's :func:`shard_shares`, which scale its terms (their mean over the ranks is the whole
    batch's); None: the batch is the whole batch. Raises :class:`NonFiniteLoss` when the total is NaN or infinite.
    """
    waypoints = (outputs["waypoints"] - targets["waypoints"]).abs().mean()

    pred_map, target_map = outputs["density_map"], targets["density_map"]
    occupied = target_map[..., 0] >= OCCUPIED_PROB
    map_prob = occupancy_loss(pred_map[..., 0], target_map[..., 0], occupied, weights.map_focal_gamma)
    map_attr = attribute_loss(pred_map[..., 1:], target_map[..., 1:], target_map[..., 0], occupied)

    light = F.cross_entropy(outputs["light"], targets["light"])
    stop_sign = F.binary_cross_entropy_with_logits(outputs["stop_sign"], targets["stop_sign"])
    junction = F.binary_cross_entropy_with_logits(outputs["junction"], targets["junction"])
    if shares is not None:
        waypoints, light, stop_sign, junction = (t * shares["samples"] for t in (waypoints, light, stop_sign, junction))
        map_prob, map_attr = map_prob * shares["occupied"], map_attr * shares["weight"]
    density_map = map_prob + map_attr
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

    A dataset's metric is therefore the batch-size-weighted mean of its batches' values, except ``map_iou``:
    the IoU of the occupied cells pooled over the batch (predicted: prob >= ``IOU_PROB``; target: prob >=
    ``OCCUPIED_PROB``), ``map_inter`` / ``map_union`` (cells per sample), so frames without objects neither
    count as 1.0 nor dilute it (``Trainer.validate`` pools it over the whole set from the two counts; 0 when
    neither map has an occupied cell). ``wp_l2_k`` is the mean Euclidean error (m) of waypoint ``k`` (1-based).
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
    predicted_cells, target_cells = prob >= IOU_PROB, target_prob >= OCCUPIED_PROB
    metrics["map_inter"] = (predicted_cells & target_cells).sum().item() / len(prob)
    metrics["map_union"] = (predicted_cells | target_cells).sum().item() / len(prob)
    metrics["map_iou"] = pooled_iou(metrics["map_inter"], metrics["map_union"])
    return metrics


def pooled_iou(intersection: float, union: float) -> float:
    """IoU from pooled cell counts (0 when the union is empty: no object was there to find)."""
    return intersection / union if union > 0 else 0.0
