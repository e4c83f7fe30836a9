"""The learner's frames decoded once into memory, at the learner's resolution, and split by route.

Shuffled reads of compressed shards give a few hundred items per second here
(``bench/results/shard_compression.json``), fewer than the model trains on, so training
decodes every shard once (record batch by record batch, whole columns at a time) into
contiguous arrays and draws its batches from them. Only the columns the learner needs
are kept: the cameras and LiDAR of its input spec, speed, command, target point and the
targets; 30,000 default-profile frames take about 2 GB.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from pipelines.learner.spec import InputSpec, check_data_spec
from pipelines.sensors.dataset import ShardError, open_shard, tensor_specs

TARGET_TENSORS = ("waypoints", "density_map")
SCALAR_COLUMNS = {"command": np.int8, "light_state": np.int8, "stop_sign": np.bool_, "at_junction": np.bool_}
META_KEEP = ("sample_id", "route_id", "town", "origin", "source", "cf_id")


@dataclass
class FrameSet:
    """Frames as arrays: ``arrays`` maps column -> (N, ...) array; ``meta`` holds sample id, route, town, origin, source, cf id."""

    arrays: dict[str, np.ndarray]
    meta: dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.meta["sample_id"])

    def batch(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """The rows ``index`` of every array (what ``model_inputs`` and ``model_targets`` read)."""
        return {k: v[index] for k, v in self.arrays.items()}

    def subset(self, index: np.ndarray) -> FrameSet:
        return FrameSet({k: v[index] for k, v in self.arrays.items()}, {k: v[index] for k, v in self.meta.items()})

    @staticmethod
    def concat(parts: Sequence[FrameSet]) -> FrameSet:
        parts = [p for p in parts if len(p)]
        if not parts:
            raise ValueError("no frames to concatenate")
        return FrameSet({k: np.concatenate([p.arrays[k] for p in parts]) for k in parts[0].arrays},
                        {k: np.concatenate([p.meta[k] for p in parts]) for k in parts[0].meta})


def learner_columns(spec: InputSpec) -> tuple[str, ...]:
    """The tensor columns of a shard the learner reads."""
    return (*spec.sensor_keys(), "speed", "target_point", *TARGET_TENSORS)


def read_shard_frames(path: Path, spec: InputSpec | None, extra_meta: Sequence[str] = ()) -> FrameSet:
    """One shard's frames as arrays; a shard of another schema or shape is refused naming the shard and column.

    ``spec=None`` reads the metadata alone (``arrays`` empty, no tensor decoded): what a frame selection
    (``pipelines.learner.arms``) needs. ``extra_meta`` keeps more metadata columns beside ``META_KEEP``.
    """
    reader = open_shard(path)
    if spec is None:
        tensors, scalars = (), {}
    else:
        specs = tensor_specs(reader.schema, f"shard {path}")
        check_data_spec(spec, specs, f"shard {path}")
        tensors, scalars = learner_columns(spec), SCALAR_COLUMNS
    chunks: dict[str, list[np.ndarray]] = {k: [] for k in (*tensors, *scalars)}
    meta: dict[str, list] = {k: [] for k in dict.fromkeys((*META_KEEP, *extra_meta))}
    for b in range(reader.num_record_batches):
        batch = reader.get_batch(b)
        n = batch.num_rows
        try:
            for k in tensors:
                flat = batch.column(k).values.to_numpy(zero_copy_only=False)
                chunks[k].append(flat.reshape(n, *specs[k].shape).copy())
            for k, dt in scalars.items():
                chunks[k].append(batch.column(k).to_numpy(zero_copy_only=False).astype(dt))
            for k in meta:
                meta[k] += batch.column(k).to_pylist()
        except ShardError:
            raise
        except Exception as e:  # noqa: BLE001 - name the shard whatever Arrow raised
            raise ShardError(f"shard {path}: record batch {b} is unreadable: {e}") from None
    arrays = {k: (np.concatenate(v) if v else np.zeros((0,), np.float32)) for k, v in chunks.items()}
    if "speed" in arrays:
        arrays["speed"] = arrays["speed"].reshape(-1)
    return FrameSet(arrays, {k: np.array(v, dtype=object) for k, v in meta.items()})


def load_frames(shards: Iterable[Path], spec: InputSpec | None, progress: bool = True,
                extra_meta: Sequence[str] = ()) -> FrameSet:
    """Every frame of ``shards`` (empty shards skipped); raises ShardError if there is none at all.

    ``spec=None`` and ``extra_meta`` as in :func:`read_shard_frames` (the metadata alone)."""
    from tqdm import tqdm

    shards = list(shards)
    parts = [read_shard_frames(p, spec, extra_meta)
             for p in tqdm(shards, desc="decode shards", unit="shard", disable=not progress)]
    parts = [p for p in parts if len(p)]
    if not parts:
        raise ShardError(f"no frames in the {len(shards)} shards given")
    return FrameSet.concat(parts)


def split_by_route(frames: FrameSet, fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(train, validation) row indices; ``fraction`` of each town's routes (at least one if the town has two) is held out."""
    rng = np.random.default_rng(seed)
    held: set[str] = set()
    towns = frames.meta["town"]
    routes = frames.meta["route_id"]
    for town in sorted(set(towns)):
        rs = sorted(set(routes[towns == town]))
        k = int(round(fraction * len(rs)))
        if fraction > 0 and len(rs) >= 2:
            k = max(k, 1)
        held.update(rng.permutation(rs)[:k].tolist())
    val = np.array([r in held for r in routes])
    return np.flatnonzero(~val), np.flatnonzero(val)
