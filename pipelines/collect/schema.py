"""The raw expert log: four tables per route shard, one schema each, checked on read.

* ``frames``   one row per logged frame: ego state, the expert's action (the label) and the
  control executed from that state (``exec_*``; it differs from the label, ``noisy`` true,
  only while DART noise is injected: pipelines/collect/noise.py);
* ``actors``   one row per actor per frame (parked cars included, ``parked`` true);
* ``controls`` the stop lines ahead on the route at that frame, with live state;
* ``signals``  every traffic light of the town at that frame (tls id, state string).

Logs written before the executed control was logged are still read: their ``exec_*``
columns are the label and ``noisy`` is false (:data:`FRAMES_FILLED`).

A frame is rebuilt into a :class:`~pipelines.world.state.WorldState` with
:func:`world_states`, so every later stage reads the same truth the expert saw.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import polars as pl

from pipelines.world.state import Actors, ControlKind, EgoState, TrafficControl, WorldState

N_WAYPOINTS = 10

FRAMES_SCHEMA = {
    "route_id": pl.String, "town": pl.String, "frame": pl.Int32, "step": pl.Int32, "time": pl.Float64,
    "ego_x": pl.Float64, "ego_y": pl.Float64, "ego_yaw": pl.Float64, "ego_speed": pl.Float64,
    "ego_accel": pl.Float64, "ego_yaw_rate": pl.Float64, "ego_steer": pl.Float64, "ego_length": pl.Float64,
    "ego_width": pl.Float64, "ego_route_s": pl.Float64, "ego_lateral": pl.Float64,
    "wp_x": pl.Array(pl.Float64, N_WAYPOINTS), "wp_y": pl.Array(pl.Float64, N_WAYPOINTS),
    "target_speed": pl.Float64, "steer": pl.Float64, "throttle": pl.Float64, "brake": pl.Float64,
    "action_class": pl.Int8, "hazard": pl.String, "hazard_actor": pl.String,
    "exec_steer": pl.Float64, "exec_throttle": pl.Float64, "exec_brake": pl.Float64, "noisy": pl.Boolean,
}
# the frames columns an older log may lack, and how they are filled on read: executed = labelled, no noise
FRAMES_FILLED = {"exec_steer": pl.col("steer"), "exec_throttle": pl.col("throttle"), "exec_brake": pl.col("brake"),
                 "noisy": pl.lit(False)}
ACTORS_SCHEMA = {
    "route_id": pl.String, "frame": pl.Int32, "actor_id": pl.String, "kind": pl.Int8, "x": pl.Float64,
    "y": pl.Float64, "yaw": pl.Float64, "speed": pl.Float64, "length": pl.Float64, "width": pl.Float64,
    "height": pl.Float64, "lane": pl.String, "parked": pl.Boolean,
}
CONTROLS_SCHEMA = {
    "route_id": pl.String, "frame": pl.Int32, "kind": pl.Int8, "s": pl.Float64, "x": pl.Float64, "y": pl.Float64,
    "yaw": pl.Float64, "state": pl.String, "junction": pl.String, "tls_id": pl.String, "link_index": pl.Int32,
    "lane_width": pl.Float64,
}
SIGNALS_SCHEMA = {"route_id": pl.String, "frame": pl.Int32, "tls_id": pl.String, "state": pl.String}

LOG_TABLES = {"frames": FRAMES_SCHEMA, "actors": ACTORS_SCHEMA, "controls": CONTROLS_SCHEMA, "signals": SIGNALS_SCHEMA}


class SchemaError(ValueError):
    """A table whose columns do not match its schema."""


def check_schema(df: pl.DataFrame, schema: dict, where: str, error: type[Exception] = SchemaError,
                 note: str = "") -> pl.DataFrame:
    """Raise ``error`` naming the file and the column when a column is missing or mistyped; return ``df`` in schema order."""
    for col, dtype in schema.items():
        if col not in df.columns:
            raise error(f"{where}: column {col!r} is missing{note}")
        if df.schema[col] != dtype:
            raise error(f"{where}: column {col!r} has type {df.schema[col]}, expected {dtype}{note}")
    return df.select(list(schema))


def read_table(path: Path, schema: dict) -> pl.DataFrame:
    """Read one log table and check it against ``schema``; a missing or mistyped column names the file."""
    path = Path(path)
    if not path.exists():
        raise SchemaError(f"{path}: file does not exist")
    try:
        df = pl.read_parquet(path)
    except Exception as e:  # polars raises ComputeError / OSError for a truncated file
        raise SchemaError(f"{path}: not a readable Parquet file ({type(e).__name__}: {e})") from e
    if schema is FRAMES_SCHEMA:
        df = fill_frames(df)
    return check_schema(df, schema, str(path))


def fill_frames(df: pl.DataFrame) -> pl.DataFrame:
    """A frames table with the columns of :data:`FRAMES_FILLED` it lacks (all or none: a log with only some is an error)."""
    missing = [c for c in FRAMES_FILLED if c not in df.columns]
    if not missing or len(missing) < len(FRAMES_FILLED):
        return df
    if not {"steer", "throttle", "brake"} <= set(df.columns):
        return df  # check_schema names the missing column
    return df.with_columns(**FRAMES_FILLED)


def read_log(shard_dir: Path) -> dict[str, pl.DataFrame]:
    """The four tables of one route shard."""
    return {name: read_table(Path(shard_dir) / f"{name}.parquet", schema) for name, schema in LOG_TABLES.items()}


class LogBuilder:
    """Accumulates the rows of one route's log in memory (a route is small) until it is written."""

    def __init__(self, route_id: str, town: str):
        self.route_id, self.town = route_id, town
        self.frames: list[dict] = []
        self.actors: dict[str, list] = {c: [] for c in ACTORS_SCHEMA}
        self.controls: list[dict] = []
        self.signals: list[dict] = []

    def add(self, frame: int, state: WorldState, action, executed=None, noisy: bool = False) -> None:
        """Log ``state`` and the expert's ``action`` (the label); ``executed`` is the control actually applied
        from ``state`` (None: the label itself)."""
        e = state.ego
        ex = action.control if executed is None else executed
        self.frames.append({
            "route_id": self.route_id, "town": self.town, "frame": frame, "step": state.step, "time": state.time,
            "ego_x": e.x, "ego_y": e.y, "ego_yaw": e.yaw, "ego_speed": e.speed, "ego_accel": e.accel,
            "ego_yaw_rate": e.yaw_rate, "ego_steer": e.steer, "ego_length": e.length, "ego_width": e.width,
            "ego_route_s": e.route_s, "ego_lateral": e.lateral,
            "wp_x": [float(v) for v in action.waypoints[:, 0]], "wp_y": [float(v) for v in action.waypoints[:, 1]],
            "target_speed": float(action.target_speed), "steer": float(action.control.steer),
            "throttle": float(action.control.throttle), "brake": float(action.control.brake),
            "action_class": int(action.action_class), "hazard": action.hazard.name.lower(),
            "hazard_actor": action.hazard_actor or "",
            "exec_steer": float(ex.steer), "exec_throttle": float(ex.throttle), "exec_brake": float(ex.brake),
            "noisy": bool(noisy),
        })
        a = state.actors
        n = len(a)
        cols = self.actors
        cols["route_id"].extend([self.route_id] * n)
        cols["frame"].extend([frame] * n)
        cols["actor_id"].extend(a.ids)
        cols["lane"].extend(a.lane)
        for c in ("kind", "x", "y", "yaw", "speed", "length", "width", "height", "parked"):
            cols[c].extend(getattr(a, c).tolist())
        for c in state.controls:
            self.controls.append({"route_id": self.route_id, "frame": frame, "kind": int(c.kind), "s": float(c.s),
                                  "x": c.x, "y": c.y, "yaw": c.yaw, "state": c.state, "junction": c.junction,
                                  "tls_id": c.tls_id, "link_index": c.link_index, "lane_width": c.lane_width})
        for tls_id, st in state.tls_states.items():
            self.signals.append({"route_id": self.route_id, "frame": frame, "tls_id": tls_id, "state": st})

    def tables(self) -> dict[str, pl.DataFrame]:
        return {
            "frames": pl.DataFrame(self.frames, schema=FRAMES_SCHEMA),
            "actors": pl.DataFrame(self.actors, schema=ACTORS_SCHEMA),
            "controls": pl.DataFrame(self.controls, schema=CONTROLS_SCHEMA),
            "signals": pl.DataFrame(self.signals, schema=SIGNALS_SCHEMA),
        }


def world_states(tables: dict[str, pl.DataFrame]):
    """Yield ``(frame_row, WorldState)`` for every logged frame of one shard, in frame order."""
    frames = tables["frames"].sort("frame")
    actors = tables["actors"].partition_by("frame", as_dict=True, maintain_order=True)
    controls = tables["controls"].partition_by("frame", as_dict=True, maintain_order=True)
    signals = tables["signals"].partition_by("frame", as_dict=True, maintain_order=True)
    for row in frames.iter_rows(named=True):
        f = row["frame"]
        yield row, frame_state(row, actors.get((f,)), controls.get((f,)), signals.get((f,)))


def frame_state(row: dict, actors: pl.DataFrame | None, controls: pl.DataFrame | None,
                signals: pl.DataFrame | None) -> WorldState:
    """Rebuild the ``WorldState`` of one logged frame from its row and its actor, control and signal rows."""
    ego = EgoState(x=row["ego_x"], y=row["ego_y"], yaw=row["ego_yaw"], speed=row["ego_speed"], accel=row["ego_accel"],
                   yaw_rate=row["ego_yaw_rate"], steer=row["ego_steer"], length=row["ego_length"],
                   width=row["ego_width"], route_s=row["ego_route_s"], lateral=row["ego_lateral"])
    if actors is None or actors.height == 0:
        acts = Actors.empty()
    else:
        acts = Actors(ids=tuple(actors["actor_id"].to_list()), kind=actors["kind"].to_numpy().astype(np.int8),
                      x=actors["x"].to_numpy(), y=actors["y"].to_numpy(), yaw=actors["yaw"].to_numpy(),
                      speed=actors["speed"].to_numpy(), length=actors["length"].to_numpy(),
                      width=actors["width"].to_numpy(), height=actors["height"].to_numpy(),
                      lane=tuple(actors["lane"].to_list()), parked=actors["parked"].to_numpy())
    ctrls = () if controls is None else tuple(
        TrafficControl(ControlKind(r["kind"]), r["s"], r["x"], r["y"], r["yaw"], r["state"], r["junction"], r["tls_id"],
                       r["link_index"], r["lane_width"]) for r in controls.iter_rows(named=True))
    tls = {} if signals is None else dict(zip(signals["tls_id"].to_list(), signals["state"].to_list()))
    return WorldState(time=row["time"], step=row["step"], town=row["town"], ego=ego, actors=acts, controls=ctrls, tls_states=tls)
