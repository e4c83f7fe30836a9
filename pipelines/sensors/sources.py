"""What the render stage reads: the counterfactual stage's output -> frames to render, one per CF.

The counterfactual stage writes, per route, ``cf_samples`` (one row per CF: the anchor
``frame`` of the step-2 log, ``query_key``, ``cf_index``, ``cf_frame``, ``valid`` (the
expert gives the target class on the edited world and the edit caused it, see
:mod:`pipelines.counterfactual.realise`), the expert's relabelled ``expert_class``...)
and the edited WorldStates as a raw log
(``cf_frames``/``cf_actors``/``cf_controls``/``cf_signals``, step-1 schema, ``frame`` =
``cf_frame``, ``route_id`` = ``<route>#cf``). The frames table of that log holds the
expert's relabel of the edited world (``wp_x``/``wp_y`` in the ego frame, ``brake``,
``target_speed``, ``action_class``, ``hazard``): those are the CF rows' learner targets.

:func:`cf_frames_to_render` joins the two: the edited frames of the selected CFs, each with
``cf_id`` (``<query_key>:<cf_index>``, unique over the dataset), ``anchor_frame`` (the
step-2 frame it was made from) and ``anchor_route`` (its step-2 route), checked so that a
CF without an edited state, or whose relabel disagrees with its sample row, is an error
naming the CF instead of a silently wrong row.

The random-edit control (:mod:`pipelines.counterfactual.control`) is written alike:
``random_samples`` (one row per valid CF, keyed by its ``query_key``/``cf_index``,
``random_frame`` in the ``random_*`` log, route id ``<route>#random``);
:func:`random_frames_to_render` gives every realised random edit's frame, its ``cf_id``
the id of the CF it controls for.
"""

from __future__ import annotations

import polars as pl

from pipelines.collect.schema import FRAMES_SCHEMA, SchemaError, check_schema

CF_SUFFIX = "#cf"  # the CF-states log's route id is the step-2 route id plus this
RANDOM_SUFFIX = "#random"  # likewise for the random-edit control's states
CF_SAMPLE_COLUMNS = {"route_id": pl.String, "town": pl.String, "frame": pl.Int32, "query_key": pl.String,
                     "cf_index": pl.Int32, "cf_frame": pl.Int32, "valid": pl.Boolean, "expert_class": pl.Int8,
                     "status": pl.String}
RANDOM_SAMPLE_COLUMNS = {"route_id": pl.String, "town": pl.String, "frame": pl.Int32, "query_key": pl.String,
                         "cf_index": pl.Int32, "random_frame": pl.Int32, "expert_class": pl.Int8, "status": pl.String}


def select_cfs(samples: pl.DataFrame, valid_only: bool = True) -> pl.DataFrame:
    """The CF samples to render: every CF with an edited world state, and only the valid ones by default."""
    keep = pl.col("cf_frame") >= 0
    if valid_only:
        keep = keep & pl.col("valid")
    return samples.filter(keep)


def cf_frames_to_render(samples: pl.DataFrame, cf_frames: pl.DataFrame, valid_only: bool = True,
                        where: str = "") -> pl.DataFrame:
    """The edited frames of the selected CFs (frame schema + ``cf_id``, ``anchor_frame``, ``anchor_route``), by cf_frame."""
    check_schema(samples, CF_SAMPLE_COLUMNS, f"{where}/cf_samples")
    check_schema(cf_frames, FRAMES_SCHEMA, f"{where}/cf_frames")
    bad_valid = samples.filter(pl.col("valid") & (pl.col("cf_frame") < 0))
    if bad_valid.height:
        r = bad_valid.row(0, named=True)
        raise SchemaError(f"{where}: CF {r['query_key']}:{r['cf_index']} is valid but has no edited world state (cf_frame -1)")
    return _edited_frames(select_cfs(samples, valid_only), cf_frames, "cf", where)


def random_frames_to_render(samples: pl.DataFrame, random_frames: pl.DataFrame, where: str = "") -> pl.DataFrame:
    """The edited frames of every realised random edit (as :func:`cf_frames_to_render`; ``cf_id``: the CF it controls for)."""
    check_schema(samples, RANDOM_SAMPLE_COLUMNS, f"{where}/random_samples")
    check_schema(random_frames, FRAMES_SCHEMA, f"{where}/random_frames")
    return _edited_frames(samples.filter(pl.col("random_frame") >= 0), random_frames, "random", where)


def _edited_frames(chosen: pl.DataFrame, frames: pl.DataFrame, log: str, where: str) -> pl.DataFrame:
    """The frames of the ``<log>_frames`` table the ``<log>_frame`` of the chosen sample rows point at, checked
    against them (see the module docstring); ``log``: cf or random."""
    frame_col, suffix = f"{log}_frame", {"cf": CF_SUFFIX, "random": RANDOM_SUFFIX}[log]
    chosen = chosen.select(
        cf_id=pl.col("query_key") + pl.lit(":") + pl.col("cf_index").cast(pl.String),
        cf_frame=pl.col(frame_col), anchor_frame=pl.col("frame"), anchor_route=pl.col("route_id"),
        sample_town=pl.col("town"), sample_expert_class=pl.col("expert_class"))
    dup = chosen.filter(pl.col("cf_frame").is_duplicated())
    if dup.height:
        raise SchemaError(f"{where}: {frame_col} {dup['cf_frame'][0]} belongs to more than one CF ({dup['cf_id'].to_list()})")
    joined = chosen.join(frames, left_on="cf_frame", right_on="frame", how="left", coalesce=False)
    missing = joined.filter(pl.col("frame").is_null())
    if missing.height:
        raise SchemaError(f"{where}: CF {missing['cf_id'][0]} points at {frame_col} {missing['cf_frame'][0]}, "
                          f"which is not in {log}_frames")
    wrong_route = joined.filter(pl.col("route_id") != pl.col("anchor_route") + suffix)
    if wrong_route.height:
        r = wrong_route.row(0, named=True)
        raise SchemaError(f"{where}: CF {r['cf_id']}: its edited frame is of route {r['route_id']!r}, "
                          f"its sample of {r['anchor_route']!r}")
    relabel = joined.filter(pl.col("action_class") != pl.col("sample_expert_class"))
    if relabel.height:
        r = relabel.row(0, named=True)
        raise SchemaError(f"{where}: CF {r['cf_id']}: the edited frame's action class {r['action_class']} differs from "
                          f"the sample's expert relabel {r['sample_expert_class']}")
    # the factual route id, so the route plan and the sample ids are the step-2 route's
    out = joined.with_columns(route_id=pl.col("anchor_route"), town=pl.col("sample_town"))
    return out.select([*FRAMES_SCHEMA, "cf_id", "anchor_frame", "anchor_route"]).sort("frame")


def missing_anchors(cf_frames: pl.DataFrame, anchor_frames: pl.DataFrame) -> list[tuple[str, int]]:
    """(cf_id, anchor_frame) of CF frames whose anchor frame is not in the step-2 log's frames table."""
    have = set(anchor_frames["frame"].to_list())
    return [(c, a) for c, a in zip(cf_frames["cf_id"].to_list(), cf_frames["anchor_frame"].to_list()) if a not in have]
