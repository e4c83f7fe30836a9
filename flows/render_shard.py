"""One source shard of ``flows.render`` in its isolated process (``flows.common.run_isolated``, one GL context a
process): the shard's frames read (a CF or random-edit shard joined to its anchors), rendered, written with a sidecar.
Kept free of Prefect, so that each shard's fresh interpreter does not import it (about 2 s of CPU a process here,
one per source shard)."""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

from flows.common import DATA, write_json

TOWN_ROOT = DATA / "towns"
# random: the random-edit control of the CFs, in the counterfactual stage's shards beside them (random_* tables)
SOURCE_ROOTS = {"step1": DATA / "logs" / "step1", "step2": DATA / "logs" / "step2", "cf": DATA / "counterfactuals",
                "random": DATA / "counterfactuals"}
ANCHOR_SOURCE = "step2"  # CFs are made at anchor frames of the step-2 drive
ORIGIN_OF_SOURCE = {"step1": "original", "step2": "original", "cf": "cf", "random": "random"}


class RenderError(RuntimeError):
    """A source shard that cannot be rendered (names the shard and the frame)."""


def read_source(shard_dir: Path, source: str, cf_valid_only: bool = True) -> dict:
    """The four log tables of a source shard; for ``cf`` the edited states of the selected CFs, for ``random``
    those of the realised random edits, with their links."""
    import polars as pl

    from pipelines.collect.schema import LOG_TABLES, SchemaError, read_log, read_table
    from pipelines.sensors.sources import cf_frames_to_render, missing_anchors, random_frames_to_render

    if ORIGIN_OF_SOURCE[source] == "original":
        return read_log(shard_dir)
    tables = {n: read_table(shard_dir / f"{source}_{n}.parquet", sch) for n, sch in LOG_TABLES.items()}
    path = shard_dir / f"{source}_samples.parquet"
    if not path.exists():
        raise SchemaError(f"{path}: file does not exist")
    if source == "cf":
        frames = cf_frames_to_render(pl.read_parquet(path), tables["frames"], cf_valid_only, str(shard_dir))
    else:
        frames = random_frames_to_render(pl.read_parquet(path), tables["frames"], str(shard_dir))
    if frames.height:
        anchor_dir = SOURCE_ROOTS[ANCHOR_SOURCE] / shard_dir.relative_to(SOURCE_ROOTS[source])
        anchors = read_table(anchor_dir / "frames.parquet", LOG_TABLES["frames"])
        lost = missing_anchors(frames, anchors)
        if lost:
            raise RenderError(f"shard {shard_dir}: CF {lost[0][0]}'s anchor frame {lost[0][1]} is not in {anchor_dir} "
                              f"({len(lost)} CFs without their anchor)")
    keep = frames["frame"].implode()
    tables = {n: t.filter(pl.col("frame").is_in(keep)) for n, t in tables.items() if n != "frames"}
    tables["frames"] = frames
    return tables


def render_worker(source: str, shard_dir: str, out: str, sensors_json: dict, fp: str) -> dict:
    """In a fresh process: one source shard -> one Arrow shard + sidecar."""
    import numpy as np
    from tqdm import tqdm

    from pipelines.collect.schema import world_states
    from pipelines.sensors.dataset import file_sha256, shard_schema, write_shard
    from pipelines.sensors.params import SensorsParams
    from pipelines.sensors.pose_shift import PoseShift, PoseShifter, apply_shift
    from pipelines.sensors.suite import FrameMeta, SensorSuite
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles

    t0 = time.perf_counter()
    shard_dir, out = Path(shard_dir), Path(out)
    params = SensorsParams.model_validate(sensors_json)
    tables = read_source(shard_dir, source, params.cf_valid_only)
    frames = tables["frames"]
    # <root>/<town>/<route>/: an empty shard (a route without valid CFs) is written, so the manifest is complete
    town, route_id = (frames["town"][0], frames["route_id"][0]) if frames.height else (shard_dir.parent.name, shard_dir.name)
    files = TownFiles(TOWN_ROOT / town)
    if not files.net.exists() or not files.layout.exists():
        raise RenderError(f"shard {shard_dir}: frame {frames['frame'][0]} is in town {town!r}, whose map "
                          f"({files.net} / {files.layout}) is absent: build the towns stage first")
    net = read_net(files.net)
    static_map = load_static_map(town, files.net, files.layout, net=net)
    routes = {r.id: r for r in read_routes(files.routes)}
    if route_id not in routes:
        raise RenderError(f"shard {shard_dir}: route {route_id!r} is not in {files.routes}")
    plan = plan_route(net, routes[route_id])
    suite = SensorSuite(params)
    origin = ORIGIN_OF_SOURCE[source]
    is_cf = origin != "original"  # an edited world (cf or random), linked to its anchor
    shift_p = params.pose_shift
    shifter = PoseShifter(shift_p, static_map) if shift_p.share > 0 and source in shift_p.sources else None
    shifted = 0

    def rows():
        nonlocal shifted
        for row, state in tqdm(world_states(tables), total=frames.height, desc=f"{source}/{route_id}", unit="frame",
                               leave=False, mininterval=1.0):
            # a CF row's targets are the expert's relabel of the edited world (its frame row in cf_frames)
            meta = FrameMeta(source=source, route_id=route_id, frame=int(row["frame"]),
                             origin=origin,
                             anchor_frame=int(row["anchor_frame"]) if is_cf else -1,
                             cf_id=str(row["cf_id"]) if is_cf else "", anchor_source=ANCHOR_SOURCE if is_cf else "",
                             expert_brake=float(row["brake"]),
                             expert_target_speed=float(row["target_speed"]), action_class=int(row["action_class"]))
            wp = np.stack([np.asarray(row["wp_x"]), np.asarray(row["wp_y"])], 1)
            shift = shifter.draw(state, route_id, meta.frame) if shifter is not None else PoseShift()
            if not shift.is_none:  # a recovery view: the expert's waypoints seen from the shifted ego
                state, wp = apply_shift(state, wp, shift)
                shifted += 1
                meta = dataclasses.replace(meta, pose_shift_m=shift.lateral_m, pose_shift_deg=math.degrees(shift.yaw_rad))
            yield suite.row(state, static_map, plan, wp, meta, waypoint_frame="ego")

    n = write_shard(out, rows(), shard_schema(suite.spec()), params.shard_batch_rows, params.compression)
    wall = time.perf_counter() - t0
    meta = {"fingerprint": fp, "rows": n, "bytes": out.stat().st_size, "sha256": file_sha256(out), "source": source,
            "origins": {origin: n}, "pose_shifted": shifted,
            "town": town, "route_id": route_id, "wall_s": wall, "fps": n / wall if n else 0.0}
    write_json(out.with_suffix(".json"), meta)
    return meta
