"""The one atomic writer: a file appears under its name complete or not at all (temporary name, then rename)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: Path | str, keep_suffix: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` to write to; renamed onto ``path`` when the block ends, removed if it raises.

    The temporary name is hidden and marked ``.tmp-<pid>`` (a glob for ``*.parquet`` never sees a leftover
    of a killed write); ``keep_suffix`` keeps the suffix last, for writers that pick the format from it
    (xgboost, matplotlib, imageio)::

        with atomic_path(out / "model.json", keep_suffix=True) as tmp:
            model.save_model(str(tmp))
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    name = f".{path.stem}.tmp-{os.getpid()}{path.suffix}" if keep_suffix else f".{path.name}.tmp-{os.getpid()}"
    tmp = path.with_name(name)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def fingerprint(*parts) -> str:
    """Stable short hash of JSON-able parts (params sections, route records, cache keys)."""
    blob = json.dumps(parts, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
