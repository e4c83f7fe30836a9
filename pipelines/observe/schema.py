"""The filtered observation ``o``: one fixed-width row per frame, documented column by column.

Every column is float32 except the key columns. Values are rounded (positions and
distances to 0.1 m, speeds to 0.1 m/s, headings and curvature to 0.01 rad) so that
the rows have few distinct values: the student does not need more resolution, and
DiCE's sampling and sparsity steps work in units of the data's decimal precision.

Key columns (identify the frame, never features):

==============  ======  =====================================================
route_id        str     route the frame belongs to
town            str     town name
frame           int32   frame index in the route's log
slot{k}_id      str     actor id / ``tls:<id>:<link>`` / ``ctl:<junction>`` in slot k, "" for padding
==============  ======  =====================================================

Feature columns (the student's input, in this order; ``FEATURES``):

==================  ====================================================================
ego_speed           ego speed, m/s (frozen in every counterfactual)
speed_limit         speed limit of the route lane under the ego, m/s
junction_dist       route distance to the next junction entry, m; 0 inside a junction;
                    capped at ``junction_horizon``
curvature_ahead     total |heading change| of the route over the next ``curvature_horizon`` m, rad
stop_kind           kind of the next stop line on the route: 0 none, 4 signal, 5 stop sign, 6 yield
stop_dist           route distance to that stop line, m, capped at ``sensor_range``
stop_served         1 when the ego already came to a stop at that stop-sign line, else 0
route_left          route distance left to the end of the route, m, capped at ``route_end_horizon``
s{k}_type           slot k type: 0 padding, 1 vehicle, 2 two-wheeler, 3 pedestrian,
                    4 signal, 5 stop sign, 6 yield line
s{k}_x, s{k}_y      position in the ego frame (x forward, y left), m; for stop lines the
                    centre of the stop line on the ego's lane
s{k}_yaw            heading relative to the ego's, rad in (-pi, pi]
s{k}_speed          speed, m/s (0 for stop lines)
s{k}_state          stop-line state: 0 not a signal, 1 green, 2 green minor (must yield),
                    3 yellow, 4 red, 5 off, 6 other (stop/yield link states)
==================  ====================================================================

Slots hold the ``n_slots`` nearest (Euclidean, ego centre) of: moving actors
(vehicles, two-wheelers, pedestrians; parked cars are static map, not actors) and the
stop lines ahead on the route, within ``sensor_range``, nearest first. The next stop
line on the route, when in range, always takes a slot (it replaces the farthest one):
the expert obeys it even when four pedestrians stand nearer. Padding (fewer
candidates than slots) fills the last slots with type 0, x = ``sensor_range``,
y = yaw = speed = state = 0: "nothing, as far as the sensors reach".

The extension columns (speed_limit ... stop_served) exist because the expert's
decision depends on them and the 4 slots cannot show them: it slows for turns and
junctions ahead (curvature, junction distance), stops at a stop sign until it has
stopped once (stop_served), obeys the next stop line wherever it is, and stops at the
end of its route (route_left; without it 333 of 7,872 realised CFs of the default run
asked the expert to drive on past the end of its route).
"""

from __future__ import annotations

from pathlib import Path

import polars as pl

SCHEMA_VERSION = "cfd-observation/2"  # /2: route_left

EXTENSION_FEATURES = ("ego_speed", "speed_limit", "junction_dist", "curvature_ahead", "stop_kind", "stop_dist", "stop_served",
                      "route_left")
SLOT_FIELDS = ("type", "x", "y", "yaw", "speed", "state")

# slot type codes
PAD, VEHICLE, TWO_WHEELER, PEDESTRIAN, SIGNAL, STOP_SIGN, YIELD_LINE = range(7)
ACTOR_TYPES = (VEHICLE, TWO_WHEELER, PEDESTRIAN)
LINE_TYPES = (SIGNAL, STOP_SIGN, YIELD_LINE)
TYPE_NAMES = {PAD: "padding", VEHICLE: "vehicle", TWO_WHEELER: "two_wheeler", PEDESTRIAN: "pedestrian",
              SIGNAL: "signal", STOP_SIGN: "stop_sign", YIELD_LINE: "yield"}

# signal state codes
STATE_NONE, STATE_GREEN, STATE_GREEN_MINOR, STATE_YELLOW, STATE_RED, STATE_OFF, STATE_OTHER = range(7)
_STATE_OF_CHAR = {"G": STATE_GREEN, "g": STATE_GREEN_MINOR, "y": STATE_YELLOW, "Y": STATE_YELLOW,
                  "r": STATE_RED, "u": STATE_RED, "o": STATE_OFF, "O": STATE_OFF}
# the SUMO character a counterfactual signal state is written back as
CHAR_OF_STATE = {STATE_GREEN: "G", STATE_GREEN_MINOR: "g", STATE_YELLOW: "y", STATE_RED: "r", STATE_OFF: "O"}

ROUNDING = {"x": 1, "y": 1, "yaw": 2, "speed": 1, "type": 0, "state": 0,
            "ego_speed": 1, "speed_limit": 1, "junction_dist": 1, "curvature_ahead": 2,
            "stop_kind": 0, "stop_dist": 1, "stop_served": 0, "route_left": 1}


def state_code(char: str) -> int:
    """The observation's integer code of a SUMO link state character."""
    return _STATE_OF_CHAR.get(char, STATE_OTHER)


def slot_col(k: int, field: str) -> str:
    """The column name of ``field`` in slot ``k`` (``s<k>_<field>``)."""
    return f"s{k}_{field}"


def feature_names(n_slots: int = 4) -> tuple[str, ...]:
    """Every feature column of an observation with ``n_slots`` slots, in order."""
    return EXTENSION_FEATURES + tuple(slot_col(k, f) for k in range(n_slots) for f in SLOT_FIELDS)


def decimals_of(feature: str) -> int:
    """Decimals a feature is rounded to."""
    return ROUNDING[feature.split("_", 1)[1] if feature[0] == "s" and feature[1].isdigit() else feature]


def key_columns(n_slots: int = 4) -> dict[str, pl.DataType]:
    """The key columns of an observation table (route, town, frame, the slots' actor ids)."""
    cols = {"route_id": pl.String, "town": pl.String, "frame": pl.Int32}
    cols.update({f"slot{k}_id": pl.String for k in range(n_slots)})
    return cols


def table_schema(n_slots: int = 4, extra: dict[str, pl.DataType] | None = None) -> dict[str, pl.DataType]:
    """Polars schema of an observation table (keys, features, then ``extra`` columns such as labels)."""
    schema = key_columns(n_slots)
    schema.update({f: pl.Float32 for f in feature_names(n_slots)})
    schema.update(extra or {})
    return schema


class ObservationSchemaError(ValueError):
    """A table or model whose columns do not match the observation schema."""


def check_frame(df: pl.DataFrame, schema: dict[str, pl.DataType], source: str) -> pl.DataFrame:
    """Raise naming ``source`` and the column when ``df`` misses or mistypes a column; return it in schema order."""
    from pipelines.collect.schema import check_schema

    return check_schema(df, schema, source, ObservationSchemaError, f" (schema {SCHEMA_VERSION})")


def read_observations(path: Path, n_slots: int = 4, extra: dict[str, pl.DataType] | None = None) -> pl.DataFrame:
    """Read an observation table and check it against its schema."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"observation file {path} does not exist")
    return check_frame(pl.read_parquet(path), table_schema(n_slots, extra), str(path))
