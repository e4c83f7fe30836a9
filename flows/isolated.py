"""Entry point of an isolated worker: ``python -m flows.isolated CALL.pkl RESULT.pkl``.

Runs one module-level function with pickled arguments in a fresh interpreter and pickles
``(True, result)`` or ``(False, error text)`` back. A plain subprocess (not multiprocessing)
so that it also works from daemonic processes such as Dask workers.
"""

from __future__ import annotations

import importlib
import pickle
import sys
import traceback


def main(call_path: str, result_path: str) -> int:
    with open(call_path, "rb") as f:
        module, qualname, args, kwargs = pickle.load(f)
    try:
        fn = importlib.import_module(module)
        for part in qualname.split("."):
            fn = getattr(fn, part)
        outcome = (True, fn(*args, **kwargs))
        code = 0
    except BaseException as e:  # noqa: BLE001 - reported to the parent as text (SWIG exceptions do not pickle)
        outcome = (False, f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=8)}")
        code = 1
    from pipelines.files import atomic_path

    with atomic_path(result_path) as tmp, open(tmp, "wb") as f:
        pickle.dump(outcome, f)
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
