"""Entry point of an isolated worker: ``python -m flows.isolated CALL.pkl RESULT.pkl``, or a reused one:
``python -m flows.isolated --serve READ_FD WRITE_FD``.

The first runs one module-level function with pickled arguments in a fresh interpreter and pickles
``(True, result)`` or ``(False, error text)`` back. A plain subprocess (not multiprocessing)
so that it also works from daemonic processes such as Dask workers.

The second (``flows.common.ReusedWorker``) runs such calls one after another, each a pickled frame read from
``READ_FD`` and answered by a frame on ``WRITE_FD`` (not stdout: SUMO prints there), so that a stage with many short
routes pays its imports once per worker, not once per route. It ends at end of input, or after a call that raised
(which may leave a world open): the next call then runs in a fresh interpreter.
"""

from __future__ import annotations

import importlib
import os
import pickle
import struct
import sys
import traceback

_LENGTH = struct.Struct("<Q")


def run_call(module: str, qualname: str, args: tuple, kwargs: dict) -> tuple[bool, object]:
    """``(True, module.qualname(*args, **kwargs))``, or ``(False, its error's text)``."""
    try:
        fn = importlib.import_module(module)
        for part in qualname.split("."):
            fn = getattr(fn, part)
        return True, fn(*args, **kwargs)
    except BaseException as e:  # noqa: BLE001 - reported to the parent as text (SWIG exceptions do not pickle)
        return False, f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=8)}"


def write_frame(f, obj) -> None:
    data = pickle.dumps(obj)
    f.write(_LENGTH.pack(len(data)) + data)
    f.flush()


def read_frame(f):
    """The next pickled object on ``f``; None at end of input (the other side closed or died)."""
    head = f.read(_LENGTH.size)
    if len(head) < _LENGTH.size:
        return None
    (n,) = _LENGTH.unpack(head)
    data = f.read(n)
    return pickle.loads(data) if len(data) == n else None


def main(call_path: str, result_path: str) -> int:
    with open(call_path, "rb") as f:
        outcome = run_call(*pickle.load(f))
    from pipelines.files import atomic_path

    with atomic_path(result_path) as tmp, open(tmp, "wb") as f:
        pickle.dump(outcome, f)
    return 0 if outcome[0] else 1


def serve(read_fd: int, write_fd: int) -> int:
    with os.fdopen(read_fd, "rb") as calls, os.fdopen(write_fd, "wb") as results:
        while (call := read_frame(calls)) is not None:
            outcome = run_call(*call)
            write_frame(results, outcome)
            if not outcome[0]:
                return 1
    return 0


if __name__ == "__main__":
    if sys.argv[1] == "--serve":
        sys.exit(serve(int(sys.argv[2]), int(sys.argv[3])))
    sys.exit(main(sys.argv[1], sys.argv[2]))
