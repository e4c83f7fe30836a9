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
actor removed          a random slot holding an actor of that type, moved out of sight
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


def _draw_row(q: Query, pattern: EditPattern, rng: np.random.Generator, n_slots: int) -> np.ndarray:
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
        elif category == "removed":  # out of sight: the far corner of the actor's permitted box, on its side
            y_lo, y_hi = rng_of[f("y")]
            row[col[f("x")]] = rng_of[f("x")][1]
            row[col[f("y")]] = y_hi if abs(y_hi) >= abs(y_lo) else y_lo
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
        row, moved_m, reasons = realisable(q, _draw_row(q, pattern, rng, obs.n_slots), projector, ctx, cf, obs)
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
