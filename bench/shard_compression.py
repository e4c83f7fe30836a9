"""Arrow IPC buffer compression of a REAL rendered shard: size on disk, write time, loader speed and memory.

    .venv/bin/python bench/shard_compression.py --shard data/sensors/step2/Town01/Town01_short_000.arrow

The shard is rewritten batch by batch (same record batches) with ``none`` / ``lz4`` / ``zstd``;
each copy is then read by :class:`pipelines.learner.dataset.SensorDataset` in a fresh process
(the shard's own 32-row batches, and re-chunked to 4-row batches for the compressed codecs;
one pass in shuffled order, as a training loader reads, with the page cache warm from one
sequential pass before), measuring items/s and the process's memory: ``RssAnon`` (private
memory: decompressed batches live here) and ``RssFile`` (mapped file pages: reclaimable page
cache, shared between loader workers). Writes bench/results/shard_compression.json.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def rewrite(src: Path, dst: Path, compression: str, batch_rows: int | None = None) -> float:
    import pyarrow as pa

    reader = pa.ipc.open_file(pa.memory_map(str(src), "r"))
    opts = pa.ipc.IpcWriteOptions(compression=None if compression == "none" else compression)
    batches = [reader.get_batch(b) for b in range(reader.num_record_batches)]
    if batch_rows:
        batches = pa.Table.from_batches(batches, reader.schema).to_batches(max_chunksize=batch_rows)
    t0 = time.perf_counter()
    with pa.OSFile(str(dst), "wb") as sink, pa.ipc.new_file(sink, reader.schema, options=opts) as w:
        for b in batches:
            w.write_batch(b)
    return time.perf_counter() - t0


def _mem() -> dict:
    out = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        k, _, v = line.partition(":")
        if k in ("VmRSS", "RssAnon", "RssFile", "VmHWM"):
            out[k] = int(v.split()[0]) / 1024  # MB
    return out


def load_worker(path: str, seed: int = 0) -> dict:
    """In a fresh process: one warm sequential pass, then one timed shuffled pass over every item."""
    import numpy as np

    from pipelines.learner.dataset import SensorDataset

    base = _mem()
    ds = SensorDataset([Path(path)])
    for i in range(len(ds)):  # warm the page cache (and the decompression code paths)
        ds[i]
    ds = SensorDataset([Path(path)])
    order = np.random.default_rng(seed).permutation(len(ds))
    peak_anon = 0.0
    t0 = time.perf_counter()
    for k, i in enumerate(order):
        item = ds[int(i)]
        if k % 16 == 0:
            peak_anon = max(peak_anon, _mem()["RssAnon"] - base["RssAnon"])
    shuffled = time.perf_counter() - t0
    t0 = time.perf_counter()
    for i in range(len(ds)):
        ds[i]
    sequential = time.perf_counter() - t0
    end = _mem()
    return {"items": len(ds), "shuffled_items_per_s": len(ds) / shuffled, "sequential_items_per_s": len(ds) / sequential,
            "peak_anon_mb_over_baseline": peak_anon, "rss_file_mb_end": end["RssFile"],
            "rss_anon_mb_end_over_baseline": end["RssAnon"] - base["RssAnon"], "item_keys": len(item)}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shard", required=True, help="a real shard written by the render flow")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(REPO / "bench" / "results" / "shard_compression.json"))
    args = ap.parse_args(argv)
    import statistics

    import pyarrow as pa

    src = Path(args.shard)
    rows = pa.ipc.open_file(pa.memory_map(str(src), "r")).num_rows if hasattr(pa.ipc.RecordBatchFileReader, "num_rows") else None
    res = {"shard": str(src), "results": {}}
    with tempfile.TemporaryDirectory(prefix="cfd-shardcmp-") as tmp:
        for comp, batch_rows in (("none", None), ("lz4", None), ("zstd", None), ("lz4", 4), ("zstd", 4)):
            name = comp if batch_rows is None else f"{comp}_batch{batch_rows}"
            dst = Path(tmp) / f"{name}.arrow"
            writes = [rewrite(src, dst, comp, batch_rows) for _ in range(args.repeats)]
            loads = []
            for r in range(args.repeats):
                code = f"import json,sys; sys.path.insert(0,{str(REPO)!r}); from bench.shard_compression import load_worker; " \
                       f"print(json.dumps(load_worker({str(dst)!r}, {r})))"
                out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                     env={**os.environ, "OMP_NUM_THREADS": "1"})
                loads.append(json.loads(out.stdout.strip().splitlines()[-1]))
            n = loads[0]["items"]
            size = dst.stat().st_size
            med = {k: statistics.median(l[k] for l in loads) for k in loads[0] if k not in ("items", "item_keys")}
            res["results"][name] = {"bytes": size, "mb_per_1000_frames": size / 1e6 / n * 1000, "frames": n,
                                    "write_s_median": statistics.median(writes),
                                    "write_mb_per_s": size / 1e6 / statistics.median(writes) if comp == "none" else
                                    (src.stat().st_size / 1e6) / statistics.median(writes),
                                    **med}
            r_ = res["results"][name]
            print(f"{name:12s}: {r_['mb_per_1000_frames']:6.1f} MB/1000 frames, ratio {src.stat().st_size / size:4.2f}x, "
                  f"write {r_['write_s_median']:.2f} s, load shuffled {r_['shuffled_items_per_s']:7.1f} items/s, "
                  f"sequential {r_['sequential_items_per_s']:7.1f} items/s, private memory peak "
                  f"{r_['peak_anon_mb_over_baseline']:.1f} MB, mapped file pages {r_['rss_file_mb_end']:.0f} MB")
    res["rows"] = rows
    from bench.host import save

    save(args.out, res)


if __name__ == "__main__":
    main()
