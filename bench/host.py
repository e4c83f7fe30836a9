"""The machine a benchmark ran on, written into every result JSON: the CPU, its vector extensions,
and the SIMD path numpy and torch chose on it (AVX2 or AVX-512; figures differ between them).

No benchmark or default of the project asks for AVX-512, bfloat16 or AMX: every path here is the
libraries' own choice for the CPU they find, and this block says which one ran.
"""

from __future__ import annotations

import json
import os
import platform
import sys
from pathlib import Path

# CPU flags (Linux /proc/cpuinfo names) that change which kernels numpy, torch and numba run
VECTOR_FLAGS = ("avx2", "fma", "avx512f", "avx512_bf16", "avx512_vnni", "amx_tile", "amx_bf16")


def _cpuinfo() -> tuple[str, set[str]]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.processor() or platform.machine(), set()
    model, flags = platform.machine(), set()
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "model name" and model == platform.machine():
            model = value.strip()
        elif key.strip() == "flags" and not flags:
            flags = set(value.split())
    return model, flags


def numpy_simd() -> dict:
    """numpy's SIMD dispatch in this process, as ``numpy.show_runtime()`` reports it (baseline, found, not found)."""
    from numpy._core._multiarray_umath import __cpu_baseline__, __cpu_dispatch__, __cpu_features__

    return {"baseline": list(__cpu_baseline__),
            "found": [f for f in __cpu_dispatch__ if __cpu_features__[f]],
            "not_found": [f for f in __cpu_dispatch__ if not __cpu_features__[f]]}


def host() -> dict:
    """CPU model and vector flags, core count, numpy's SIMD dispatch, and torch's CPU capability
    (only when the benchmark imported torch: importing it here would cost a second)."""
    import numpy

    model, flags = _cpuinfo()
    doc = {"cpu": model, "machine": platform.machine(), "cpus": os.cpu_count(), "python": platform.python_version(),
           "vector_flags": [f for f in VECTOR_FLAGS if f in flags],
           "numpy": {"version": numpy.__version__, "simd_found": numpy_simd()["found"]}}
    torch = sys.modules.get("torch")
    if torch is not None:
        doc["torch"] = {"version": torch.__version__, "cpu_capability": torch.backends.cpu.get_cpu_capability(),
                        "threads": torch.get_num_threads(), "bfloat16_autocast": False}
    return doc


def shown_path(path: str | Path) -> str:
    """A path as a committed result names it: under the data root (``CFD_DATA``, else the repository's ``data``) as
    ``data/...``, under the repository relative to it, else as given; never the scratch directory a run used."""
    path = Path(path).resolve()
    repo = Path(__file__).resolve().parents[1]
    for root, prefix in ((Path(os.environ.get("CFD_DATA", repo / "data")).resolve(), Path("data")), (repo, Path())):
        try:
            return str(prefix / path.relative_to(root))
        except ValueError:
            continue
    return str(path)


def save(path: str | Path, doc: dict) -> Path:
    """``doc`` with its ``host`` block, written atomically to ``path`` (a killed benchmark leaves the old file)."""
    from pipelines.files import atomic_path

    path, machine = Path(path), host()
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps({**doc, "host": machine}, indent=1, default=float) + "\n")
    torch = f", torch {machine['torch']['cpu_capability']}" if "torch" in machine else ""
    print(f"wrote {path} (host: {machine['cpu']}, {'/'.join(machine['vector_flags'])}; numpy SIMD "
          f"{'/'.join(machine['numpy']['simd_found']) or 'baseline'}{torch})")
    return path
