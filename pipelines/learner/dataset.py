"""A torch ``Dataset`` over the rendered Arrow IPC shards, memory-mapped.

Nothing is copied into memory up front: each shard is memory-mapped, only its footer and
batch headers are read at start, and an item copies just its own row's tensors out of
the mapped pages (which the kernel can drop again at any time). Readers are opened
lazily per process, so the dataset works with ``DataLoader(num_workers > 0)``.

A shard that is unreadable raises :class:`ShardError` naming it; with
``on_corrupt="skip"`` it is left out with a warning (listed in ``skipped``) and the
other shards stay usable. ``verify=True`` also compares each shard's SHA-256 with a
manifest (``manifest.json`` of each source, written by the render flow), which catches
damage inside tensor data that Arrow's structural checks cannot see.
"""

from __future__ import annotations

import json
import logging
from collections import OrderedDict
import warnings
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from pipelines.sensors.dataset import META_COLUMNS, ShardError, file_sha256, open_shard, tensor_specs

log = logging.getLogger(__name__)

STRING_COLUMNS = ("sample_id", "source", "route_id", "town", "origin", "cf_id", "anchor_sample_id")


def find_shards(root: Path) -> list[Path]:
    """Every sensor shard (``*.arrow``) under ``root``, sorted."""
    return sorted(Path(root).rglob("*.arrow"))


class SensorDataset(Dataset):
    """A torch dataset over rendered sensor shards: memory-mapped, checked, with a few decoded batches cached."""
    def __init__(self, shards: Sequence[Path] | Path, columns: Sequence[str] | None = None, on_corrupt: str = "raise",
                 verify: bool = False, manifest: Path | None = None, transform: Callable[[dict], dict] | None = None,
                 origins: Sequence[str] | None = None, max_cached_batches: int = 4):
        root = None
        if isinstance(shards, (str, Path)):
            root = Path(shards)
            shards = find_shards(root)
        if on_corrupt not in ("raise", "skip"):
            raise ValueError("on_corrupt must be 'raise' or 'skip'")
        self.transform = transform
        self._readers: dict[int, object] = {}
        # the last few record batches read, over all shards: a compressed shard's batch is decompressed into
        # private memory, so the cache is bounded in batches, not one per shard (uncompressed batches are views)
        self._batch_cache: OrderedDict[tuple[int, int], object] = OrderedDict()
        self.max_cached_batches = max_cached_batches
        self.skipped: list[tuple[Path, str]] = []
        digests = {}
        if verify:
            # one manifest, or every per-source manifest under the root (data/sensors/<source>/manifest.json)
            manifests = [Path(manifest)] if manifest else (sorted(root.rglob("manifest.json")) if root else [])
            if not manifests or not all(m.exists() for m in manifests):
                raise ShardError(f"verify=True needs a manifest (the render flow's manifest.json); none found "
                                 f"{'at ' + str(manifest) if manifest else 'under ' + str(root)}")
            for m in manifests:
                base = m.parent.resolve()
                digests.update({str((base / k).resolve()): v["sha256"] for k, v in json.loads(m.read_text())["shards"].items()})
        self.paths: list[Path] = []
        batch_rows: list[np.ndarray] = []
        self.specs = None
        for path in map(Path, shards):
            try:
                if verify:
                    want = digests.get(str(path.resolve()))
                    if want is None:
                        raise ShardError(f"shard {path} is not in the manifest")
                    if file_sha256(path) != want:
                        raise ShardError(f"shard {path}: SHA-256 differs from the manifest (damaged)")
                reader = open_shard(path)
                specs = tensor_specs(reader.schema, f"shard {path}")
                if self.specs is None:
                    self.specs = specs
                elif specs != self.specs:
                    raise ShardError(f"shard {path}: tensor shapes differ from the first shard's ({self.paths[0]})")
                rows = np.array([reader.get_batch(b).num_rows for b in range(reader.num_record_batches)], np.int64)
            except ShardError as e:
                if on_corrupt == "raise":
                    raise
                warnings.warn(f"skipping {e}", stacklevel=2)
                self.skipped.append((path, str(e)))
                continue
            self.paths.append(path)
            batch_rows.append(rows)
        self.specs = self.specs or {}
        wanted = list(columns) if columns is not None else list(META_COLUMNS) + list(self.specs)
        unknown = [c for c in wanted if c not in META_COLUMNS and c not in self.specs]
        if unknown:
            raise KeyError(f"unknown columns {unknown}; available: {list(META_COLUMNS) + list(self.specs)}")
        self.columns = wanted
        # global index -> (shard, batch, row)
        idx = []
        for s, rows in enumerate(batch_rows):
            for b, n in enumerate(rows):
                idx.append(np.stack([np.full(n, s), np.full(n, b), np.arange(n)], 1))
        self.index = np.concatenate(idx) if idx else np.zeros((0, 3), np.int64)
        if origins is not None:
            keep = self._origin_mask(set(origins))
            self.index = self.index[keep]

    def _origin_mask(self, origins: set[str]) -> np.ndarray:
        parts, seen = [], set()
        for s, b, _ in self.index:
            if (s, b) in seen:
                continue
            seen.add((s, b))
            col = self._batch(int(s), int(b)).column("origin").to_pylist()
            parts.append(np.array([o in origins for o in col]))
        return np.concatenate(parts) if parts else np.zeros(0, bool)

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_readers"], d["_batch_cache"] = {}, OrderedDict()
        return d

    def __len__(self) -> int:
        return len(self.index)

    def _batch(self, s: int, b: int):
        cached = self._batch_cache.get((s, b))
        if cached is not None:
            self._batch_cache.move_to_end((s, b))
            return cached
        reader = self._readers.get(s)
        try:
            if reader is None:
                reader = self._readers[s] = open_shard(self.paths[s])
            batch = reader.get_batch(b)
        except ShardError:
            raise
        except Exception as e:  # noqa: BLE001 - name the shard whatever Arrow raised
            raise ShardError(f"shard {self.paths[s]}: cannot read record batch {b}: {e}") from None
        self._batch_cache[(s, b)] = batch
        while len(self._batch_cache) > self.max_cached_batches:
            self._batch_cache.popitem(last=False)
        return batch

    def __getitem__(self, i: int) -> dict:
        s, b, r = (int(v) for v in self.index[i])
        batch = self._batch(s, b)
        item = {}
        try:
            for name in self.columns:
                col = batch.column(name)
                if name in self.specs:
                    spec = self.specs[name]
                    if spec.variable:
                        vals = col[r].values.to_numpy(zero_copy_only=False)
                        item[name] = torch.from_numpy(vals.reshape(-1, *spec.shape[1:]).copy())
                    else:
                        flat = col.values.to_numpy(zero_copy_only=True)  # a view into the mapped file
                        row = flat[r * spec.size:(r + 1) * spec.size]
                        item[name] = torch.from_numpy(row.reshape(spec.shape).copy())
                else:
                    item[name] = col[r].as_py()
        except Exception as e:  # noqa: BLE001
            raise ShardError(f"shard {self.paths[s]}: row {r} of batch {b} is unreadable: {e}") from None
        return self.transform(item) if self.transform else item


def collate(items: list[dict]) -> dict:
    """Stack tensors, keep the rest as lists (sample ids, origins...); LiDAR points (variable) stay a list.

    Stacks with numpy: torch.stack of many small tensors spent ~40 ms per batch in its thread pool
    on this 2-core machine, numpy takes well under 1 ms.
    """
    out = {}
    for k in items[0]:
        v = [it[k] for it in items]
        if isinstance(v[0], torch.Tensor) and k != "lidar_points":
            out[k] = torch.from_numpy(np.stack([t.numpy() for t in v]))
        elif isinstance(v[0], (bool, int, float)):
            out[k] = torch.tensor(v)
        else:
            out[k] = v
    return out
