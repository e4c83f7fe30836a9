"""What the render stage reads: the counterfactual stage's output -> frames to render, one per CF.

The counterfactual stage writes, per route, ``cf_samples`` (one row per CF: the anchor
``frame`` of the step-2 log, ``query_key``, ``cf_index``, ``cf_frame``, ``valid``, the
expert's relabelled ``expert_class``...) and the edited WorldStates as a raw log
(``cf_frames``/``cf_actors``/``cf_controls``/``cf_signals``, step-1 schema, ``frame`` =
``cf_frame``, ``route_id`` = ``<route>#cf``). The frames table of that log holds the
expert's relabel of the edited world (``wp_x``/``wp_y`` in the ego frame, ``brake``,
``target_speed``, ``action_class``, ``hazard``): those are the CF rows' learner targets.

:func:`cf_frames_to_render` joins the two: the edited frames of the selected CFs, each with
``cf_id`` (``<query_key>:<cf_index>``, unique over the dataset), ``anchor_frame`` (the
step-2 frame it was made from) and ``anchor_route`` (its step-2 route), checked so that a
CF without an edited state, or whose relabel disagrees with its sample row, is an error
naming the CF instead of a silently wrong row.
"""

from __future__ import annotations

import polars as pl

from pipelines.collect.schema import FRAMES_SCHEMA, SchemaError, check_schema

CF_SUFFIX = "#cf"  # the CF-states log's route id is the step-2 route id plus this
CF_SAMPLE_COLUMNS = {"route_id": pl.String, "town": pl.String, "frame": pl.Int32, "query_key": pl.String,
                     "cf_index": pl.Int32, "cf_frame": pl.Int32, "valid": pl.Boolean, "expert_class": pl.Int8,
                     "status": pl.String}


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
    chosen = select_cfs(samples, valid_only).select(
        cf_id=pl.col("query_key") + pl.lit(":") + pl.col("cf_index").cast(pl.String),
        cf_frame=pl.col("cf_frame"), anchor_frame=pl.col("frame"), anchor_route=pl.col("route_id"),
        sample_town=pl.col("town"), sample_expert_class=pl.col("expert_class"))
    dup = chosen.filter(pl.col("cf_frame").is_duplicated())
    if dup.height:
        raise SchemaError(f"{where}: cf_frame {dup['cf_frame'][0]} belongs to more than one CF ({dup['cf_id'].to_list()})")
    joined = chosen.join(cf_frames, left_on="cf_frame", right_on="frame", how="left", coalesce=False)
    missing = joined.filter(pl.col("frame").is_null())
    if missing.height:
        raise SchemaError(f"{where}: CF {missing['cf_id'][0]} points at cf_frame {missing['cf_frame'][0]}, "
                          "which is not in cf_frames")
    wrong_route = joined.filter(pl.col("route_id") != pl.col("anchor_route") + CF_SUFFIX)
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
