"""The layers of the code (pyproject.toml, [tool.importlinter]) hold: an upward import fails here."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).with_name("lint-imports")

pytestmark = pytest.mark.skipif(not LINT.exists(), reason="import-linter is a dev extra: pip install -e '.[dev]'")


def _lint(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(LINT), "--no-cache", "--no-logo", str(root / "pyproject.toml")], cwd=root,
                          capture_output=True, text=True, timeout=120)


def test_the_layers_hold():
    r = _lint(REPO)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 broken" in r.stdout


@pytest.mark.parametrize("module, upward", [
    ("pipelines/world/demand.py", "from pipelines.params import Params"),     # the world reads the top of the params tree
    ("pipelines/expert/expert.py", "from pipelines.collect import schema"),   # two packages of one layer
    ("pipelines/world/geometry.py", "def f():\n    import pipelines.expert"),  # an import inside a function counts
    ("pipelines/leaderboard/agents.py", "import flows.common"),              # the method importing its wiring
])
def test_an_upward_import_fails(tmp_path, module, upward):
    for d in ("pipelines", "flows"):
        shutil.copytree(REPO / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "pyproject.toml", tmp_path)
    with open(tmp_path / module, "a") as f:
        f.write("\n" + upward + "\n")
    r = _lint(tmp_path)
    assert r.returncode != 0 and "BROKEN" in r.stdout.upper(), r.stdout + r.stderr
