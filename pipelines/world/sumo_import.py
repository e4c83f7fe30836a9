"""libsumo, imported once without its Arrow ABI warning (and why that warning cannot matter here).

On import libsumo compares the installed pyarrow's version with the Arrow it was built against and
prints, in every process that imports it (every route worker), "pyarrow is installed with version
26.0.1 which might be incompatible with libsumo which is compiled against libarrow2300". It cannot
matter in this project:

* the wheel brings its own Arrow: ``_libsumo.so`` links ``libsumo.libs/libarrow-<hash>.so.2300``
  (renamed by auditwheel), a separate library from pyarrow's ``libarrow.so.2600``; both are loaded
  side by side (``/proc/self/maps`` shows each), and Python opens extension modules with
  ``RTLD_LOCAL`` (``sys.getdlopenflags()`` has no ``RTLD_GLOBAL``), so neither binds to the other's symbols;
* SUMO uses Arrow only to write its own output files in Parquet, and our worlds ask SUMO for no
  output file (every value is read through libsumo's getters as Python numbers and strings);
* no Arrow object ever crosses between libsumo and pyarrow.

So the two lines are dropped here, once, and anything else the import prints is passed on.
"""

from __future__ import annotations

import contextlib
import io
import sys

_ARROW_WARNING = ("Warning! pyarrow is installed with version", " Try to uninstall pyarrow or install a matching pyarrow")


def libsumo():
    """The ``libsumo`` module (imported on first use, without its Arrow ABI warning)."""
    if "libsumo" in sys.modules:
        return sys.modules["libsumo"]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        import libsumo as module
    rest = [line for line in printed.getvalue().splitlines() if not line.startswith(_ARROW_WARNING)]
    if rest:
        print("\n".join(rest))
    return module
