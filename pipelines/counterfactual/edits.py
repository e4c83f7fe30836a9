"""Edit planning: a counterfactual observation ``o'`` -> the world edits that realise it (pure functions).

Slot ``k`` of the CF is compared with slot ``k`` of its query (DiCE keeps the slot
order), and each difference becomes one edit in world coordinates:

=====================  =========================================================
query slot             CF slot                       edit
=====================  =========================================================
actor                  beyond ``sensor_range``       :class:`RemoveActor`
actor                  other x / y / speed           :class:`MoveActor` (heading kept; SUMO maps it
                                                     onto the nearest lane / sidewalk, keepRoute=2)
signal                 other state                   :class:`SetSignal` (one link of the tls)
padding                type 1..3, in range           :class:`InsertActor`
=====================  =========================================================

Edit kinds (for the quality breakdown): ``signal``, ``vehicle_moved`` (vehicles and
two-wheelers), ``pedestrian_moved``, ``inserted``, ``removed``; a CF with edits of
several kinds is ``mixed``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import (
    ACTOR_TYPES, CHAR_OF_STATE, PAD, PEDESTRIAN, SIGNAL, feature_names, slot_col,
)
from pipelines.world.state import EgoState, wrap_angle


class EditPlanError(ValueError):
    """A CF that no edit can realise (the reason is recorded on the CF)."""


@dataclass(frozen=True)
class MoveActor:
    """Edit: put an existing actor at another pose and speed."""

    actor_id: str
    slot_type: int
    x: float  # world, box centre
    y: float
    yaw: float  # world
    speed: float
    kind: str = "move"


@dataclass(frozen=True)
class InsertActor:
    """Edit: add a new actor (vehicle, two-wheeler or pedestrian) at a pose and speed."""

    actor_id: str
    slot_type: int
    x: float
    y: float
    yaw: float
    speed: float
    kind: str = "insert"


@dataclass(frozen=True)
class RemoveActor:
    """Edit: take an actor out of the world."""

    actor_id: str
    slot_type: int
    kind: str = "remove"


@dataclass(frozen=True)
class SetSignal:
    """Edit: switch one link of a traffic light to another state."""

    tls_id: str
    link_index: int
    state: str  # SUMO link character
    kind: str = "signal"


Edit = MoveActor | InsertActor | RemoveActor | SetSignal


def edit_category(e: Edit) -> str:
    """The category of one edit: signal, inserted, removed, vehicle_moved or pedestrian_moved."""
    if isinstance(e, SetSignal):
        return "signal"
    if isinstance(e, InsertActor):
        return "inserted"
    if isinstance(e, RemoveActor):
        return "removed"
    return "pedestrian_moved" if e.slot_type == PEDESTRIAN else "vehicle_moved"


def edit_kind(edits: list[Edit]) -> str:
    """The kind of a list of edits: their one category, ``mixed``, or ``none`` for the null edit."""
    cats = {edit_category(e) for e in edits}
    return cats.pop() if len(cats) == 1 else ("none" if not cats else "mixed")


def edits_to_json(edits: list[Edit]) -> list[dict]:
    """The edits as JSON-able dicts (stored with every CF sample)."""
    return [asdict(e) for e in edits]


def parse_signal_slot(slot_id: str) -> tuple[str, int]:
    """``(tls id, link index)`` of an observation slot id ``tls:<id>:<link>``."""
    if not slot_id.startswith("tls:"):
        raise EditPlanError(f"slot {slot_id!r} is not a signal")
    tls, link = slot_id[4:].rsplit(":", 1)
    return tls, int(link)


def plan_edits(query: np.ndarray, cf_row: np.ndarray, slot_ids: tuple[str, ...], ego: EgoState,
               obs: ObserveParams, new_id_prefix: str = "cf") -> list[Edit]:
    """The world edits turning the query's scene into the CF's (raises EditPlanError when impossible)."""
    names = feature_names(obs.n_slots)
    col = {n: j for j, n in enumerate(names)}
    edits: list[Edit] = []
    for k in range(obs.n_slots):
        g = lambda row, f: float(row[col[slot_col(k, f)]])  # noqa: E731
        tq, tc = int(g(query, "type")), int(round(g(cf_row, "type")))
        changed = any(abs(g(query, f) - g(cf_row, f)) > 1e-4 for f in ("type", "x", "y", "yaw", "speed", "state"))
        if not changed:
            continue
        if tq in ACTOR_TYPES:
            if tc != tq:
                raise EditPlanError(f"slot {k} changes type {tq} -> {tc}: an actor cannot change kind")
            if not slot_ids[k]:
                raise EditPlanError(f"slot {k} holds an actor but has no actor id")
            if math.hypot(g(cf_row, "x"), g(cf_row, "y")) > obs.sensor_range:
                edits.append(RemoveActor(slot_ids[k], tq))
                continue
            wx, wy = ego.to_world(g(cf_row, "x"), g(cf_row, "y"))
            edits.append(MoveActor(slot_ids[k], tq, float(wx), float(wy), float(wrap_angle(ego.yaw + g(cf_row, "yaw"))),
                                   max(g(cf_row, "speed"), 0.0)))
        elif tq == SIGNAL:
            st = int(round(g(cf_row, "state")))
            if st not in CHAR_OF_STATE:
                raise EditPlanError(f"slot {k}: signal state code {st} has no SUMO state")
            tls, link = parse_signal_slot(slot_ids[k])
            edits.append(SetSignal(tls, link, CHAR_OF_STATE[st]))
        elif tq == PAD:
            if tc == PAD:
                continue  # an empty slot stays empty, whatever DiCE wrote into its x/y
            if tc not in ACTOR_TYPES:
                raise EditPlanError(f"slot {k}: cannot insert an actor of type {tc}")
            if math.hypot(g(cf_row, "x"), g(cf_row, "y")) > obs.sensor_range:
                continue  # inserted out of sight: nothing to do
            wx, wy = ego.to_world(g(cf_row, "x"), g(cf_row, "y"))
            edits.append(InsertActor(f"{new_id_prefix}_{k}", tc, float(wx), float(wy),
                                     float(wrap_angle(ego.yaw + g(cf_row, "yaw"))), max(g(cf_row, "speed"), 0.0)))
        else:
            raise EditPlanError(f"slot {k} ({slot_ids[k]!r}) is a stop sign / yield line: it cannot be edited")
    if not edits:
        raise EditPlanError("the CF changes nothing a world edit can realise")
    return edits
