"""dvc.yaml is exact for the experiment's knobs: changing one reruns the stages that read it and no other.

A throw-away DVC repository holds this dvc.yaml and params.yaml with a stand-in file for every dependency and
output, all committed (dvc commit); then one param is changed and ``dvc status`` names the stages it invalidates
directly (their downstream stages rerun only if these change their outputs).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import REPO

STAGE = re.compile(r"^([A-Za-z0-9_@.-]+):$", re.M)


def _dvc(cwd: Path, *args: str) -> str:
    return subprocess.run([sys.executable, "-m", "dvc", *args], cwd=cwd, capture_output=True, text=True, check=True,
                          timeout=300).stdout


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    d = tmp_path_factory.mktemp("dvc_exact")
    subprocess.run(["git", "init", "-q"], cwd=d, check=True)
    _dvc(d, "init", "-q")
    for f in ("dvc.yaml", "params.yaml"):
        shutil.copy(REPO / f, d / f)
    script = (
        "import os\nfrom pathlib import Path\nfrom dvc.repo import Repo\n"
        "r = Repo('.')\npaths = set()\n"
        "for st in r.index.stages:\n"
        "    for x in [*st.deps, *st.outs]:\n"
        "        if type(x).__name__ != 'ParamsDependency':\n"
        "            paths.add(os.path.relpath(x.fs_path, os.getcwd()))\n"
        "for p in sorted(paths):\n"
        "    P = Path(p)\n"
        "    if P.suffix:\n"
        "        P.parent.mkdir(parents=True, exist_ok=True); P.write_text(p)\n"
        "    else:\n"
        "        P.mkdir(parents=True, exist_ok=True); (P / 'x').write_text(p)\n")
    subprocess.run([sys.executable, "-c", script], cwd=d, check=True, timeout=300)
    _dvc(d, "commit", "-f", "-q")
    assert not STAGE.findall(_dvc(d, "status")), "the stand-in repository is not up to date after dvc commit"
    return d


def changed_by(repo: Path, pattern: str, replacement: str) -> set[str]:
    """The stages ``dvc status`` names after one line of params.yaml is edited (then put back)."""
    params = repo / "params.yaml"
    text = params.read_text()
    edited = re.sub(pattern, replacement, text, count=1, flags=re.M)
    assert edited != text, pattern
    params.write_text(edited)
    try:
        return set(STAGE.findall(_dvc(repo, "status")))
    finally:
        params.write_text(text)


def test_cf_share_reruns_the_cf_arms_and_the_report_only(repo):
    import yaml

    p = yaml.safe_load((REPO / "params.yaml").read_text())["finetune"]
    got = changed_by(repo, r"^  cf_share: \S+", "  cf_share: 0.05")
    want = {f"finetune@{a}-{s}" for a in p["cf_arms"] for s in p["seeds"]} | {"report"}
    assert got == want  # not finetune_originals@* (the finetuned arm reads no CF), not the evaluations yet


def test_report_level_reruns_the_report_only(repo):
    assert changed_by(repo, r"^  level: 0.95", "  level: 0.9") == {"report"}


def test_the_finetuned_stage_reads_no_cf_data(repo):
    import yaml

    stage = yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"]["finetune_originals"]["do"]
    assert not {"data/sensors/cf", "data/sensors/random"} & set(stage["deps"])
    assert not {"finetune.cf_share", "finetune.arms"} & set(stage["params"])
    assert os.path.exists(repo / "dvc.lock")
