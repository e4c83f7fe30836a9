"""The fine-tuning arms of the experiment at an exactly equal data budget, chosen from frame metadata alone.

The pool is the step-2 original frames (``origin`` original) of the training routes; the
validation routes are held out of it first with :func:`~pipelines.learner.frames.split_by_route`
(the learner's own split, seeded by ``learner.train.seed``, not by the arm's seed), so every arm
and every seed validates on the same step-2 routes, and no frame of a held-out route (original,
CF or random edit) is trained on.

With ``N`` the budget (the pool's size, or ``finetune.budget`` when smaller) and ``k`` the frames
replaced:

* **finetuned**: ``N`` originals;
* **cfdriver**: ``N - k`` of those originals and ``k`` valid CF frames;
* **random**: the same ``N - k`` originals (the same ``k`` dropped) and the random-edit controls of
  exactly those ``k`` CFs (one control per CF, same anchor and edit kind: :mod:`pipelines.counterfactual.control`);
* **cfdriver_matched**: the same ``k`` CFs as cfdriver, but the ``k`` originals it drops are drawn class by
  class to match the CFs' expert action classes (GO / SLOW / STOP), so its training set keeps the finetuned
  arm's class mix exactly: the control for "the CFs help (or hurt) by their content, not by shifting the mix".

``k = round(cf_share * N)``, ``cf_share`` None meaning the share the data gives,
``n_cf / (n_original + n_cf)`` over the training routes; ``k`` is capped by the CFs available,
and when the random arm is in the experiment, by the CFs that have a realised random control
(the CF frames are drawn among those, so each random frame is paired with a CF frame the
cfdriver arm trains on and both arms have the same ``k``). The seed draws (one stream, the same
draws whatever the arm) the ``N`` originals when the budget is smaller than the pool, the ``k``
dropped among them and the ``k`` CFs; the Trainer's batch order takes the seed too.

Only the frames differ: an arm's ``train`` is in *slot* order (:func:`arm_plan`), the finetuned arm's
originals in the seed's order, each replaced original's slot taken by its replacement. The Trainer
shuffles positions by ``(seed, epoch)``, so at one seed every arm's batches hold the same originals
at the same positions except where a CF (cfdriver, cfdriver_matched) or its control (random) took a
slot; cfdriver and random replace the same slots, cfdriver_matched slots of the CFs' own classes.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from pipelines.learner.frames import FrameSet, split_by_route
from pipelines.learner.params import ARM_NAMES

SELECTION_STREAM = 271_828  # the selection's random stream, apart from the Trainer's (seed, epoch) batch orders
ARM_EXTRA_META = ("action_class",)  # frame metadata beside frames.META_KEEP that an arm reads (cfdriver_matched)


@dataclass(frozen=True)
class Design:
    """What every arm of one experiment shares: the split, the pool, the budget and k."""

    val: np.ndarray  # rows of the validation originals (held-out routes)
    val_routes: list[str]
    pool: np.ndarray  # rows of the training originals
    cfs: np.ndarray  # rows of the CF frames k is drawn from (paired with a control when the random arm is on)
    controls: np.ndarray  # rows of the random control of each of ``cfs`` (same order), or empty
    budget: int  # N
    k: int
    cf_share: float  # the share k was computed from
    cf_share_source: str  # "params" or "data"
    available: dict[str, int]  # training-route frames by kind: original, cf, random, cf_with_control


@dataclass(frozen=True)
class ArmPlan:
    """One arm at one seed: the rows it trains and validates on (indices into the metadata given)."""

    arm: str
    seed: int
    train: np.ndarray
    val: np.ndarray
    dropped: np.ndarray  # the originals the cfdriver and random arms replace (empty for finetuned), sorted
    k: int  # frames of this arm that are not originals (0 for finetuned)
    design: Design
    frames_by_origin: dict[str, int] = field(default_factory=dict)
    replaced: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # the slots of train not an original
    classes: dict[str, dict[str, int]] = field(default_factory=dict)  # action classes of train / swapped_in / dropped
    dropped_sha256: str = ""  # of the dropped originals' sample ids: equal for arms that drop the same originals

    def summary(self) -> dict:
        """JSON-able record of the plan (checkpoint meta, metrics.json). The finetuned arm's holds nothing of the CFs
        (k_experiment, cf_share None): it is made without them (:func:`arm_schedule`) and depends on none of them."""
        d = self.design
        cf = self.arm != "finetuned"
        return {"arm": self.arm, "seed": self.seed, "budget": d.budget, "k": self.k, "k_experiment": d.k if cf else None,
                "cf_share": d.cf_share if cf else None, "cf_share_source": d.cf_share_source if cf else None,
                "available": dict(d.available) if cf else {"original": d.available["original"]},
                "frames_by_origin": dict(self.frames_by_origin), "train_frames": int(len(self.train)),
                "val_frames": int(len(self.val)), "val_routes": list(d.val_routes),
                "classes": {part: dict(c) for part, c in self.classes.items()}, "dropped_sha256": self.dropped_sha256}


def _check_meta(meta: dict) -> None:
    need = ("origin", "route_id", "town", "cf_id", "sample_id")
    missing = [k for k in need if k not in meta]
    if missing:
        raise ValueError(f"arms: frame metadata has no {missing} (frames.META_KEEP)")
    sizes = {k: len(meta[k]) for k in need}
    if len(set(sizes.values())) != 1:
        raise ValueError(f"arms: metadata columns differ in length: {sizes}")


def design(meta: dict, arms: list[str], budget: int | None, cf_share: float | None, val_fraction: float,
           split_seed: int) -> Design:
    """The split, the pool, N and k of an experiment with ``arms`` (see the module docstring)."""
    _check_meta(meta)
    unknown = [a for a in arms if a not in ARM_NAMES]
    if unknown:
        raise ValueError(f"arms: unknown arm(s) {unknown} (known: {', '.join(ARM_NAMES)})")
    origin = np.asarray(meta["origin"]).astype(str)
    routes = np.asarray(meta["route_id"]).astype(str)
    originals = np.flatnonzero(origin == "original")
    if not len(originals):
        raise ValueError("arms: no original frames to fine-tune on")
    sub = FrameSet({}, {k: np.asarray(meta[k])[originals] for k in ("sample_id", "route_id", "town")})
    tr, va = split_by_route(sub, val_fraction, split_seed)
    pool, val = np.sort(originals[tr]), np.sort(originals[va])
    val_routes = sorted(set(routes[val].tolist()))
    held = np.isin(routes, val_routes)
    cf_rows = np.flatnonzero((origin == "cf") & ~held)
    random_rows = np.flatnonzero((origin == "random") & ~held)
    cf_ids = np.asarray(meta["cf_id"]).astype(str)
    for rows, what in ((cf_rows, "CF"), (random_rows, "random-edit")):
        ids, counts = np.unique(cf_ids[rows], return_counts=True)
        if (counts > 1).any():
            raise ValueError(f"arms: {what} frames share the cf_id {ids[counts > 1][0]!r}")
    if "random" in arms:
        control_of = {c: r for c, r in zip(cf_ids[random_rows], random_rows)}
        cfs = np.array([r for r in cf_rows if cf_ids[r] in control_of], dtype=np.int64)
        controls = np.array([control_of[cf_ids[r]] for r in cfs], dtype=np.int64)
    else:
        cfs, controls = cf_rows.astype(np.int64), np.zeros(0, np.int64)
    big_n = len(pool) if budget is None else min(budget, len(pool))
    if cf_share is None:
        share, source = (len(cf_rows) / (len(pool) + len(cf_rows))), "data"
    else:
        share, source = float(cf_share), "params"
    k = min(int(np.floor(share * big_n + 0.5)), len(cfs), big_n)
    available = {"original": int(len(pool)), "cf": int(len(cf_rows)), "random": int(len(random_rows)),
                 "cf_with_control": int(len(controls)) if "random" in arms else None}
    return Design(val, val_routes, pool, cfs, controls, big_n, k, share, source,
                  {a: v for a, v in available.items() if v is not None})


def arm_plan(meta: dict, d: Design, arm: str, seed: int) -> ArmPlan:
    """The rows of ``arm`` at ``seed``, in slot order: every arm draws the same (originals, dropped, CFs) from the seed.

    ``train`` is not sorted: its position ``i`` is a *slot*. The seed orders the budget's originals once
    (``order[:budget]``, the finetuned arm's ``train``); every other arm holds the same original in every slot but
    the ``k`` it replaces, whose slot takes its replacement (a CF, or the random control paired with that CF). The
    Trainer shuffles positions with ``(seed, epoch)`` alone, so at a seed every arm's batch ``b`` holds the same
    originals at the same positions and the arms differ only where a CF or control took an original's slot.
    """
    if arm not in ARM_NAMES:
        raise ValueError(f"arms: unknown arm {arm!r} (known: {', '.join(ARM_NAMES)})")
    if arm == "random" and d.k and not len(d.controls):
        raise ValueError("arms: the random arm needs the design made with it (its controls are paired with the CFs)")
    rng = np.random.default_rng([int(seed), SELECTION_STREAM])
    order = rng.permutation(d.pool)  # the budget's originals first, the dropped ones the last k of them
    pick = rng.permutation(len(d.cfs))[: d.k]
    slots = order[: d.budget].astype(np.int64)  # slot i holds this original in the finetuned arm
    train = slots.copy()
    if arm == "finetuned":
        replaced, k = np.zeros(0, np.int64), 0
    elif arm == "cfdriver_matched":
        replaced, cf_order = _class_matched_slots(meta, slots, d.cfs[pick])
        train[replaced], k = d.cfs[pick][cf_order], d.k
    else:
        replaced = np.arange(d.budget - d.k, d.budget, dtype=np.int64)  # the last k slots: the same for both arms
        train[replaced], k = (d.cfs[pick] if arm == "cfdriver" else d.controls[pick]), d.k
    dropped = np.sort(slots[replaced])
    origin = np.asarray(meta["origin"]).astype(str)
    names, counts = np.unique(origin[train], return_counts=True)
    classes = {}
    if "action_class" in meta:
        classes = {part: class_counts(meta, rows) for part, rows in
                   (("train", train), ("swapped_in", train[replaced]), ("dropped", dropped))}
    digest = hashlib.sha256("\n".join(sorted(np.asarray(meta["sample_id"])[dropped].astype(str))).encode()).hexdigest()
    return ArmPlan(arm, int(seed), train, d.val, dropped, int(k), d,
                   {str(a): int(c) for a, c in zip(names, counts)}, np.sort(replaced), classes, digest)


def class_counts(meta: dict, rows: np.ndarray) -> dict[str, int]:
    """Frames of ``rows`` by the expert's action class (GO / SLOW / STOP), every class listed."""
    from pipelines.student.model import class_names

    cls = np.asarray(meta["action_class"])[rows].astype(np.int64)
    return {name: int((cls == i).sum()) for i, name in enumerate(class_names())}


def _class_matched_slots(meta: dict, slots: np.ndarray, cf_rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(slots replaced, order of ``cf_rows`` into them): of the budget's originals (``slots``, in the seed's order),
    the last ones of each action class, as many as the CFs swapped in have of that class, each slot taken by a CF
    of its own class: dropping them keeps the budget's class mix."""
    if "action_class" not in meta:
        raise ValueError("arms: cfdriver_matched needs the frames' action_class (load them with ARM_EXTRA_META)")
    cls = np.asarray(meta["action_class"]).astype(np.int64)
    slot_cls, cf_cls = cls[slots], cls[cf_rows]
    replaced, cf_order = [], []
    for c in sorted(set(cf_cls.tolist())):
        want = np.flatnonzero(cf_cls == c)
        of_class = np.flatnonzero(slot_cls == c)
        if len(of_class) < len(want):
            raise ValueError(f"arms: cfdriver_matched: {len(want)} CFs of class {c} but only {len(of_class)} originals "
                             "of it in the budget to drop")
        replaced.append(of_class[len(of_class) - len(want):])
        cf_order.append(want)
    if not replaced:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(replaced).astype(np.int64), np.concatenate(cf_order).astype(np.int64)


def arm_schedule(meta: dict, finetune, train, arm: str, seed: int, max_steps: int | None = None):
    """``arm`` at ``seed`` with its schedule: (its :class:`ArmPlan` at the experiment's equal budget, the train params
    it runs with). Every arm takes exactly ``finetune.steps`` optimiser steps (``max_steps`` instead when given) at the
    ``finetune`` learning rate and warm-up, the rest of ``train``'s schedule, and its batch order from ``seed``.

    The finetuned arm's plan is made from the originals alone (``meta`` may hold only the step-2 frames: the originals
    come first in every arm's metadata, so its rows and their order are the same either way), so its fine-tune
    depends on neither the CF frames nor ``finetune.cf_share`` / ``finetune.arms`` (dvc.yaml: finetune_originals)."""
    from pipelines.learner.train import steps_per_epoch

    if arm == "finetuned":  # originals only: neither the CFs, the other arms nor cf_share choose its frames
        d = design(meta, ["finetuned"], finetune.budget, 0.0, train.val_route_fraction, train.seed)
    else:
        d = design(meta, finetune.arms, finetune.budget, finetune.cf_share, train.val_route_fraction, train.seed)
    plan = arm_plan(meta, d, arm, seed)
    steps = max_steps or finetune.steps
    return plan, train.model_copy(update={"lr": finetune.lr, "warmup_steps": finetune.warmup_steps, "max_steps": steps,
                                          "seed": seed,
                                          "epochs": -(-steps // steps_per_epoch(len(plan.train), train.batch_size))})
