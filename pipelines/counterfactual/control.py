"""The random-edit control: for every valid CF, a world edit of the same kind drawn at random, not by DiCE.

A control arm the paper lacks: does the learner gain from *counterfactual* edits, or from
any edit of the scene? For each valid CF, at the same anchor, one random edit is drawn with
the CF's *edit pattern*: one edit per slot the CF edits, each of the same kind on an actor
of the same type (:func:`edit_pattern`):

=====================  ==================================================================
the CF's edit          the random edit
=====================  ==================================================================
actor moved            a random slot holding an actor of that type, moved to a uniform
                       point of its permitted box (within sight) at a uniform permitted speed
actor inserted         a random padding slot, an actor of that type at a uniform point and speed
actor removed          a random slot holding an actor of that type, moved to a uniform point
                       of the part of its permitted box out of sight (beyond ``sensor_range``)
                       at a uniform permitted speed
signal turned          a random signal slot, turned to a random other state
=====================  ==================================================================

The ranges are the search's own (``QuerySpec.permitted_range`` of the query, from
:mod:`~pipelines.counterfactual.constraints`), and every draw goes through the same
realisability rules as a DiCE CF (:func:`~pipelines.counterfactual.search.realisable`:
the range check, the projection onto lanes / sidewalks of the actor's direction, no
overlaps); a draw is kept when it passes them and its planned edits still have the CF's
pattern (a projection can carry an actor out of sight), else it is drawn again, up to
``random_control_attempts`` times. Draws are seeded by (``random_control_seed``, the route's
world seed, the CF id), so a run is reproducible and one CF's draw does not depend on
another's. The edit is realised by the same detours as the CFs
(:func:`~pipelines.counterfactual.realise.realise_at_anchor`, attributed against the anchor's
null edit) and labelled by the expert on the edited world: any class, a random edit has no target.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from pipelines.counterfactual.edits import Edit, EditPlanError, SetSignal, edit_category, plan_edits
from pipelines.counterfactual.params import CFParams
from pipelines.counterfactual.realise import NO_TARGET, AnchorFrame, Realisation, realise_at_anchor
from pipelines.counterfactual.search import Query, projection_context, realisable
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import CHAR_OF_STATE, PAD, SIGNAL, feature_names, slot_col
from pipelines.world.state import EgoState

EditPattern = tuple[tuple[str, int], ...]  # sorted (edit category, actor type or SIGNAL), one per edited slot


@dataclass(frozen=True)
class RandomDraw:
    """One random edit drawn for a valid CF (``row`` None: no draw kept the rules, see ``reason``)."""

    cf_id: str
    pattern: EditPattern
    row: np.ndarray | None  # the random o' after projection (query slot order): what is realised
    attempts: int
    projection_m: float = 0.0
    reason: str = ""


def edit_pattern(edits: list[Edit]) -> EditPattern:
    """The kinds of a CF's edits with the type of each edited actor (a signal counts as SIGNAL)."""
    return tuple(sorted((edit_category(e), SIGNAL if isinstance(e, SetSignal) else int(e.slot_type)) for e in edits))


def control_rng(seed: int, route_seed: int, cf_id: str) -> np.random.Generator:
    """The generator of one CF's random edit (crc32: a stable hash of the CF id across processes)."""
    return np.random.default_rng([seed, route_seed, zlib.crc32(cf_id.encode())])


def _slot_type_needed(category: str, actor_type: int) -> int:
    """The query slot type an edit of this kind starts from (an insertion fills a padding slot)."""
    return {"inserted": PAD, "signal": SIGNAL}.get(category, actor_type)


OUT_OF_SIGHT_DRAWS = 1000  # rejection draws of a removal's point before falling back to the box's far corner


def out_of_sight_point(x_rng: tuple[float, float], y_rng: tuple[float, float], sensor_range: float,
                       rng: np.random.Generator) -> tuple[float, float]:
    """A uniform point of the box ``x_rng`` x ``y_rng`` farther than ``sensor_range`` from the ego (a removal).

    Rejection sampling in the part of the box that can lie beyond the circle (``x >= sqrt(R^2 - y_max^2)``, the ranges
    put the box's far side at ``x = sensor_range``); the far corner on the wider side only if no draw gets out of sight
    (a box whose every point is in sight cannot be left by moving)."""
    (x_lo, x_hi), (y_lo, y_hi) = x_rng, y_rng
    y_max = max(abs(y_lo), abs(y_hi))
    reach = sensor_range ** 2 - y_max ** 2
    near = max(x_lo, float(np.sqrt(reach))) if reach > 0 else x_lo
    if x_lo < -sensor_range or near > x_hi:  # behind the ego too, or the shortcut box is empty: draw in the whole box
        near = x_lo
    for _ in range(OUT_OF_SIGHT_DRAWS):
        x, y = rng.uniform(near, x_hi), rng.uniform(y_lo, y_hi)
        if x * x + y * y > sensor_range ** 2:
            return float(x), float(y)
    return float(x_hi), float(y_hi if abs(y_hi) >= abs(y_lo) else y_lo)


def _draw_row(q: Query, pattern: EditPattern, rng: np.random.Generator, n_slots: int,
              sensor_range: float) -> np.ndarray:
    """One random o' of ``q`` with ``pattern`` (the table of the module docstring), before the realisability rules."""
    names = feature_names(n_slots)
    col = {n: j for j, n in enumerate(names)}
    types = [int(q.row[col[slot_col(k, "type")]]) for k in range(n_slots)]
    rng_of = q.spec.permitted_range
    row = q.row.copy()
    used: set[int] = set()
    for category, actor_type in pattern:
        need = _slot_type_needed(category, actor_type)
        # slots needing the same query type share one candidate set, so a greedy pick never runs out
        k = int(rng.choice([k for k in range(n_slots) if types[k] == need and k not in used
                            and slot_col(k, "x" if need != SIGNAL else "state") in rng_of]))
        used.add(k)
        f = lambda name: slot_col(k, name)  # noqa: E731
        if category == "signal":
            lo, hi = rng_of[f("state")]
            cur = int(row[col[f("state")]])
            row[col[f("state")]] = rng.choice([s for s in sorted(CHAR_OF_STATE) if lo <= s <= hi and s != cur])
        elif category == "removed":  # a uniform point of the permitted box beyond sight, a uniform permitted speed
            row[col[f("x")]], row[col[f("y")]] = out_of_sight_point(rng_of[f("x")], rng_of[f("y")], sensor_range, rng)
            row[col[f("speed")]] = rng.uniform(*rng_of[f("speed")])
        else:  # moved or inserted: a uniform point of the permitted box at a uniform permitted speed
            if category == "inserted":
                row[col[f("type")]] = actor_type
            for name in ("x", "y", "speed"):
                row[col[f(name)]] = rng.uniform(*rng_of[f(name)])
    return row


def draw_random_edit(q: Query, cf_id: str, pattern: EditPattern, ego: EgoState, rng: np.random.Generator, projector,
                     ctx, cf: CFParams, obs: ObserveParams) -> RandomDraw:
    """A random o' of query ``q`` with the edit ``pattern``, realisable by the search's rules (module docstring);
    ``projector`` / ``ctx``: the town's Projector and the anchor's ProjectionContext (None: no projection)."""
    last = ""
    for attempt in range(1, cf.random_control_attempts + 1):
        drawn = _draw_row(q, pattern, rng, obs.n_slots, obs.sensor_range)
        row, moved_m, reasons = realisable(q, drawn, projector, ctx, cf, obs)
        if reasons:
            last = reasons[0]
            continue
        try:
            got = edit_pattern(plan_edits(q.row, row, q.slot_ids, ego, obs))
        except EditPlanError as e:
            last = str(e)
            continue
        if got == pattern:
            return RandomDraw(cf_id, pattern, row, attempt, moved_m)
        last = f"planned to {got}, not {pattern}"
    return RandomDraw(cf_id, pattern, None, cf.random_control_attempts,
                      reason=f"no draw of {cf.random_control_attempts} kept the rules and the pattern (last: {last})")


def realise_random_controls(anchor: AnchorFrame, q: Query, controlled: list[tuple[str, Realisation]], projector,
                            cf: CFParams, route_seed: int, null_class: int, id_prefix: str
                            ) -> list[tuple[RandomDraw, Realisation | None]]:
    """For every ``(cf_id, realisation)`` of a valid CF of query ``q``: its random edit, realised at the same
    ``anchor`` against the anchor's ``null_class`` (None where no draw was kept)."""
    ctx = projection_context(projector, q, anchor.factual)
    draws = [draw_random_edit(q, cf_id, edit_pattern(r.edits), anchor.factual.ego,
                              control_rng(cf.random_control_seed, route_seed, cf_id), projector, ctx, cf, anchor.obs)
             for cf_id, r in controlled]
    items = [(q.row, d.row, q.slot_ids, NO_TARGET) for d in draws if d.row is not None]
    reals = iter(realise_at_anchor(anchor, items, id_prefix=id_prefix, mode=cf.realise_mode,
                                   timeout_s=cf.detour_timeout_s, null_class=null_class))
    return [(d, next(reals) if d.row is not None else None) for d in draws]
