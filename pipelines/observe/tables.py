"""Raw expert log shard -> observation table (one row per frame, fixed width, labelled)."""

from __future__ import annotations

import numpy as np
import polars as pl

from pipelines.collect.schema import world_states
from pipelines.observe.observe import StopMemory, observe
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import feature_names, table_schema
from pipelines.world.route import RoutePlan

LABEL_COLUMNS = {"action_class": pl.Int8, "hazard": pl.String}


def observation_schema(n_slots: int) -> dict:
    """The schema of an observation table with the expert's labels."""
    return table_schema(n_slots, LABEL_COLUMNS)


def observation_table(log_tables: dict[str, pl.DataFrame], plan: RoutePlan | None, params: ObserveParams) -> pl.DataFrame:
    """Filtered observations of one route's raw log, with the expert's action class and hazard."""
    names = feature_names(params.n_slots)
    memory = StopMemory(params)
    keys: dict[str, list] = {"route_id": [], "town": [], "frame": [], **{f"slot{k}_id": [] for k in range(params.n_slots)},
                             "action_class": [], "hazard": []}
    feats = []
    for row, state in world_states(log_tables):
        o = observe(state, plan, params, memory.update(state))
        keys["route_id"].append(row["route_id"])
        keys["town"].append(row["town"])
        keys["frame"].append(row["frame"])
        for k, sid in enumerate(o.slot_ids):
            keys[f"slot{k}_id"].append(sid)
        keys["action_class"].append(row["action_class"])
        keys["hazard"].append(row["hazard"])
        feats.append(o.features)
    block = np.stack(feats) if feats else np.zeros((0, len(names)), np.float32)
    data = {**keys, **{n: block[:, j] for j, n in enumerate(names)}}
    return pl.DataFrame(data, schema=observation_schema(params.n_slots)).select(list(observation_schema(params.n_slots)))
