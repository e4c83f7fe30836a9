"""Restore the pipeline's inputs (the maps tracked by ``data.dvc``) on a fresh machine.

    python -m flows.inputs            # regenerate data/inputs from the recipes, check DVC's hash
    python -m flows.inputs --commit   # after changing a recipe: record the new hash in data.dvc

The maps are not stored anywhere: they are rebuilt from fixed-seed recipes
(:mod:`pipelines.world.recipes`) and must hash exactly as ``data.dvc`` recorded.
A user with a DVC remote can ``dvc pull data.dvc`` instead.
"""

from __future__ import annotations

import argparse
import subprocess
import sys

import yaml

from flows.common import run_cli, DATA, REPO

INPUTS = DATA / "inputs"
DVC_FILE = REPO / "data.dvc"


def recorded_md5() -> str | None:
    if not DVC_FILE.exists():
        return None
    return yaml.safe_load(DVC_FILE.read_text())["outs"][0]["md5"]


def regenerate() -> list[str]:
    from tqdm import tqdm

    from pipelines.world.maps import build_map
    from pipelines.world.recipes import TOWN_RECIPES

    names = list(TOWN_RECIPES)
    for name in tqdm(names, desc="maps", unit="town"):
        build_map(TOWN_RECIPES[name], INPUTS / "maps" / f"{name}.net.xml")
    return names


def dvc_commit() -> str:
    """Let DVC hash data/inputs into data.dvc (and its cache), exactly as `dvc add` would."""
    if not DVC_FILE.exists():
        DVC_FILE.write_text("outs:\n- path: data/inputs\n")
    proc = subprocess.run([sys.executable, "-m", "dvc", "commit", "--force", "--quiet", str(DVC_FILE)], cwd=REPO,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"dvc commit data.dvc failed: {proc.stderr.strip()}")
    return recorded_md5()


def restore(commit: bool = False) -> str:
    before = recorded_md5()
    old_text = DVC_FILE.read_text() if DVC_FILE.exists() else None
    regenerate()
    after = dvc_commit()
    if before is not None and after != before and not commit:
        DVC_FILE.write_text(old_text)
        raise SystemExit(f"data.dvc: regenerated inputs hash {after}, but data.dvc records {before}: "
                         "the recipes or the SUMO version differ (run with --commit if the change is intended)")
    return after


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", action="store_true", help="accept a changed hash and record it in data.dvc")
    args = ap.parse_args(argv)
    md5 = restore(args.commit)
    print(f"data/inputs restored, md5 {md5} matches data.dvc")


if __name__ == "__main__":
    run_cli(main)
