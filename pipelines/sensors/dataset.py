"""The rendered dataset's on-disk contract: Arrow IPC shards, one row per frame.

A shard is an Arrow IPC *file* (random access, memory-mappable; uncompressed by default so
tensors are read zero-copy straight from the page cache). Tensor columns are
``fixed_size_list<dtype>[prod(shape)]`` (row-major), the LiDAR point cloud, when kept, a
variable ``list<float32>`` of x, y, z, class quadruples. The schema's metadata holds the
format tag and every tensor's shape and dtype, so a reader reshapes without guessing.

Columns: see :func:`shard_schema`; ``origin`` is ``original``, ``cf`` or ``random`` (the
random-edit control of a CF), an edited row carries its ``anchor_frame`` (the original frame
it was made from), ``cf_id`` (a random row: the CF it controls for) and ``anchor_sample_id``
(the ``sample_id`` of the step-2 row of its anchor frame; empty for original rows). ``pose_shift_m`` and
``pose_shift_deg``: a recovery view's shift off the logged pose (left and CCW positive; 0 for a logged view,
``pipelines.sensors.pose_shift``).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Iterable

import numpy as np
import pyarrow as pa

from pipelines.files import atomic_path
from pipelines.sensors.base import TensorSpec

SHARD_FORMAT = "cfd-sensors/3"  # 2: anchor_sample_id; 3: pose_shift_m, pose_shift_deg

META_COLUMNS: dict[str, pa.DataType] = {
    "sample_id": pa.string(), "source": pa.string(), "route_id": pa.string(), "town": pa.string(),
    "frame": pa.int64(), "step": pa.int64(), "time": pa.float64(), "origin": pa.string(), "anchor_frame": pa.int64(),
    "cf_id": pa.string(), "anchor_sample_id": pa.string(), "expert_brake": pa.float32(), "expert_target_speed": pa.float32(), "action_class": pa.int16(),
    "light_state": pa.int8(), "is_red_light": pa.bool_(), "stop_sign": pa.bool_(), "at_junction": pa.bool_(),
    "command": pa.int8(), "pose_shift_m": pa.float32(), "pose_shift_deg": pa.float32(),
}


class ShardError(RuntimeError):
    """A shard that cannot be read or does not match the contract (the message names the shard)."""


def shard_schema(tensors: dict[str, TensorSpec]) -> pa.Schema:
    """The Arrow schema of a sensor shard holding ``tensors`` (shapes and dtypes in its metadata)."""
    fields = [pa.field(k, t, nullable=False) for k, t in META_COLUMNS.items()]
    for name, spec in tensors.items():
        dt = pa.from_numpy_dtype(np.dtype(spec.dtype))
        fields.append(pa.field(name, pa.list_(dt) if spec.variable else pa.list_(dt, spec.size), nullable=False))
    shapes = {k: {"shape": list(v.shape), "dtype": v.dtype} for k, v in tensors.items()}
    return pa.schema(fields, metadata={"cfd_format": SHARD_FORMAT, "cfd_tensors": json.dumps(shapes)})


def tensor_specs(schema: pa.Schema, where: str = "") -> dict[str, TensorSpec]:
    """The tensor specs stored in a shard's schema; a ``ShardError`` for a file of another format."""
    md = schema.metadata or {}
    if md.get(b"cfd_format", b"").decode() != SHARD_FORMAT:
        raise ShardError(f"{where}: not a {SHARD_FORMAT} shard (format tag {md.get(b'cfd_format')!r})")
    try:
        raw = json.loads(md[b"cfd_tensors"])
        return {k: TensorSpec(tuple(v["shape"]), v["dtype"]) for k, v in raw.items()}
    except (KeyError, ValueError, TypeError) as e:
        raise ShardError(f"{where}: tensor metadata is corrupt: {e}") from None


def rows_to_batch(rows: list[dict], schema: pa.Schema) -> pa.RecordBatch:
    """An Arrow record batch of rendered rows (tensors flattened to lists)."""
    specs = tensor_specs(schema, "schema")
    cols = []
    for f in schema:
        if f.name in specs:
            spec = specs[f.name]
            arrs = [np.asarray(r[f.name], dtype=spec.dtype) for r in rows]
            if spec.variable:
                lens = np.array([a.size for a in arrs], np.int32)
                offsets = np.concatenate([[0], np.cumsum(lens)]).astype(np.int32)
                values = np.concatenate([a.ravel() for a in arrs]) if arrs else np.zeros(0, spec.dtype)
                cols.append(pa.ListArray.from_arrays(pa.array(offsets), pa.array(values)))
            else:
                for a, r in zip(arrs, rows):
                    if a.shape != spec.shape:
                        raise ValueError(f"row {r.get('sample_id')}: {f.name} has shape {a.shape}, schema says {spec.shape}")
                values = np.stack(arrs).reshape(-1)
                cols.append(pa.FixedSizeListArray.from_arrays(pa.array(values), spec.size))
        else:
            vals = [r[f.name] for r in rows]
            if f.type == pa.bool_():
                vals = [bool(v) for v in vals]
            cols.append(pa.array(vals, type=f.type))
    return pa.RecordBatch.from_arrays(cols, schema=schema)


def write_shard(path: Path, rows: Iterable[dict], schema: pa.Schema, batch_rows: int = 32,
                compression: str = "none") -> int:
    """Write rows to ``path`` atomically (temporary name, then rename). Returns the number of rows."""
    opts = pa.ipc.IpcWriteOptions(compression=None if compression == "none" else compression)
    n = 0
    with atomic_path(path) as tmp:
        with pa.OSFile(str(tmp), "wb") as sink, pa.ipc.new_file(sink, schema, options=opts) as w:
            buf: list[dict] = []
            for r in rows:
                buf.append(r)
                if len(buf) >= batch_rows:
                    w.write_batch(rows_to_batch(buf, schema))
                    n += len(buf)
                    buf = []
            if buf:
                w.write_batch(rows_to_batch(buf, schema))
                n += len(buf)
    return n


def open_shard(path: Path) -> pa.ipc.RecordBatchFileReader:
    """Memory-map a shard and check its footer, schema and every batch's structure (cheap: no tensor data is read)."""
    path = Path(path)
    if not path.exists():
        raise ShardError(f"shard {path} does not exist")
    try:
        reader = pa.ipc.open_file(pa.memory_map(str(path), "r"))
    except (pa.ArrowInvalid, pa.ArrowIOError, OSError) as e:
        raise ShardError(f"shard {path} is corrupt or truncated: {e}") from None
    specs = tensor_specs(reader.schema, f"shard {path}")
    for name, spec in specs.items():
        if name not in reader.schema.names:
            raise ShardError(f"shard {path}: tensor column {name!r} is missing")
    for name, typ in META_COLUMNS.items():
        if name not in reader.schema.names:
            raise ShardError(f"shard {path}: column {name!r} is missing")
        if reader.schema.field(name).type != typ:
            raise ShardError(f"shard {path}: column {name!r} has type {reader.schema.field(name).type}, expected {typ}")
    try:
        for b in range(reader.num_record_batches):
            reader.get_batch(b).validate()
    except (pa.ArrowInvalid, pa.ArrowIOError, OSError) as e:
        raise ShardError(f"shard {path}: record batch {b} is corrupt: {e}") from None
    return reader


def file_sha256(path: Path, chunk: int = 1 << 22) -> str:
    """SHA-256 of a file, read in chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()
