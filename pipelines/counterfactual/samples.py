"""CF samples, queries and random-control tables (docs/design.md, section 'Data contracts'): one row per CF / query / random edit.

CF samples columns: keys (route_id, town, anchor frame, query_key, cf_index,
cf_frame = frame of its edited WorldState in the CF-states log), the classes
(query_class, target_class and student_class: the student on the canonical CF),
the check (passes_check, check_reason), the realisation (status realised / refused /
not_planned / not_checked, reason, edit_kind, n_edits, edits_json, expert_class,
expert_hazard, realisation_error_m, student_realised: the student on the
observation of the edited world), the validity (null_class: the expert on the
anchor's null edit; valid_unattributed: the paper's rule, expert_class ==
target_class; valid: that, and expert_class != null_class, see
:mod:`~pipelines.counterfactual.realise`), distances (l1, l2, sparsity), then the
observations: ``q_<feature>`` the query o, ``cf_<feature>`` the CF o'
after projection onto the world (query slot order; what is realised),
``re_<feature>`` the observation of the edited world (NaN when not realised) and
``dice_<feature>`` the CF exactly as DiCE returned it. ``projection_m``: the largest
distance the projection moved an actor; ``target_proba``: the student's probability of
the target class on the canonical CF; ``edited_slots``: how many slots the CF edits.
The queries table has the anchor's ``null_class`` too.

Random-control samples (:mod:`~pipelines.counterfactual.control`): one row per valid CF,
keyed by the CF's (query_key, cf_index) and anchor frame, ``random_frame`` the frame of
its edited WorldState in the random-states log (-1: none); the CF's ``cf_edit_kind`` and
``cf_expert_class``; ``attempts`` (draws until one was kept); the realisation columns
as above (status ``not_drawn`` when no draw was kept); ``null_class`` and
``decision_changed`` (the expert's class differs from the null edit's); distances,
``projection_m``, ``edited_slots``; observations ``q_``, ``rnd_`` (the random o') and ``re_``.
"""

from __future__ import annotations

import polars as pl

from pipelines.observe.schema import ObservationSchemaError, check_frame, feature_names

CF_KEY_SCHEMA = {
    "route_id": pl.String, "town": pl.String, "frame": pl.Int32, "query_key": pl.String, "cf_index": pl.Int32,
    "cf_frame": pl.Int32, "query_class": pl.Int8, "target_class": pl.Int8, "student_class": pl.Int8,
    "passes_check": pl.Boolean, "check_reason": pl.String, "status": pl.String, "reason": pl.String,
    "edit_kind": pl.String, "n_edits": pl.Int32, "edits_json": pl.String, "expert_class": pl.Int8,
    "expert_hazard": pl.String, "realisation_error_m": pl.Float64, "student_realised": pl.Int8,
    "null_class": pl.Int8, "valid": pl.Boolean, "valid_unattributed": pl.Boolean,
    "l1": pl.Float64, "l2": pl.Float64, "sparsity": pl.Int32,
    "projection_m": pl.Float64, "target_proba": pl.Float64, "edited_slots": pl.Int32,
}
QUERY_SCHEMA = {
    "route_id": pl.String, "town": pl.String, "frame": pl.Int32, "query_key": pl.String, "query_class": pl.Int8,
    "expert_class": pl.Int8, "target_class": pl.Int8, "status": pl.String, "reason": pl.String,
    "elapsed_s": pl.Float64, "n_returned": pl.Int32, "n_passing": pl.Int32, "n_valid": pl.Int32, "null_class": pl.Int8,
}
RANDOM_KEY_SCHEMA = {
    "route_id": pl.String, "town": pl.String, "frame": pl.Int32, "query_key": pl.String, "cf_index": pl.Int32,
    "random_frame": pl.Int32, "query_class": pl.Int8, "cf_edit_kind": pl.String, "cf_expert_class": pl.Int8,
    "attempts": pl.Int32, "status": pl.String, "reason": pl.String, "edit_kind": pl.String, "n_edits": pl.Int32,
    "edits_json": pl.String, "expert_class": pl.Int8, "expert_hazard": pl.String, "realisation_error_m": pl.Float64,
    "student_realised": pl.Int8, "null_class": pl.Int8, "decision_changed": pl.Boolean,
    "l1": pl.Float64, "l2": pl.Float64, "sparsity": pl.Int32, "projection_m": pl.Float64, "edited_slots": pl.Int32,
}


def _with_observations(keys: dict, prefixes: tuple[str, ...], n_slots: int) -> dict:
    schema = dict(keys)
    for prefix in prefixes:
        schema.update({f"{prefix}_{n}": pl.Float64 for n in feature_names(n_slots)})
    return schema


def cf_samples_schema(n_slots: int) -> dict:
    """The CF samples table's columns."""
    return _with_observations(CF_KEY_SCHEMA, ("q", "cf", "re", "dice"), n_slots)


def random_samples_schema(n_slots: int) -> dict:
    """The random-control table's columns."""
    return _with_observations(RANDOM_KEY_SCHEMA, ("q", "rnd", "re"), n_slots)


def check_samples(df: pl.DataFrame, n_slots: int, source: str) -> pl.DataFrame:
    """Check a CF samples table against its schema (a clear error names ``source`` and the column)."""
    return check_frame(df, cf_samples_schema(n_slots), source)


def check_queries(df: pl.DataFrame, source: str) -> pl.DataFrame:
    """Check a queries table against its schema."""
    return check_frame(df, QUERY_SCHEMA, source)


def check_random_samples(df: pl.DataFrame, n_slots: int, source: str) -> pl.DataFrame:
    """Check a random-control samples table against its schema."""
    return check_frame(df, random_samples_schema(n_slots), source)


__all__ = ["CF_KEY_SCHEMA", "QUERY_SCHEMA", "RANDOM_KEY_SCHEMA", "ObservationSchemaError", "cf_samples_schema",
           "random_samples_schema", "check_samples", "check_queries", "check_random_samples"]
