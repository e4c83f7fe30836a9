"""libsumo's Arrow ABI warning is settled once (pipelines/world/sumo_import.py): dropped, for the reasons checked here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

PROBE = """
import sys
import pyarrow, pyarrow.parquet  # pyarrow first: its libarrow is already there when libsumo loads its own
from pipelines.world.sumo_import import libsumo
ls = libsumo()
libs = sorted({l.split()[-1].rsplit('/', 1)[-1] for l in open('/proc/self/maps') if 'libarrow' in l})
print('ARROW', ls.simulation.getParameter('', 'buildConfig.ARROW_SO_VERSION'), pyarrow.__version__, ' '.join(libs))
print('GLOBAL', bool(sys.getdlopenflags() & 256))
"""


def test_libsumo_imports_quietly_beside_its_own_arrow():
    r = subprocess.run([sys.executable, "-c", PROBE], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "pyarrow is installed with version" not in r.stdout + r.stderr
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("ARROW"))
    _, sumo_abi, pyarrow_version, *libs = line.split()
    # libsumo's own Arrow is a separate, renamed library loaded beside pyarrow's, whatever the versions are
    own = [lib for lib in libs if lib.startswith("libarrow-") and lib.endswith(f".so.{sumo_abi}.1.0")]
    major, minor = (int(v) for v in pyarrow_version.split(".")[:2])
    assert own and f"libarrow.so.{major}{minor:02d}" in libs, libs
    assert "GLOBAL False" in r.stdout  # extension modules are opened RTLD_LOCAL: neither binds to the other's symbols
