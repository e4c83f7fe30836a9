"""Shared fixtures: a real tiny town (Mini01) built once per test session from its recipe."""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

import pytest

os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
REPO = Path(__file__).resolve().parents[1]


@lru_cache(maxsize=1)
def recipe_maps() -> Path:
    """Every recipe's map built once per test process (a fresh clone has no data/inputs)."""
    import atexit
    import shutil
    import tempfile

    from pipelines.world.maps import build_map
    from pipelines.world.recipes import TOWN_RECIPES

    root = Path(tempfile.mkdtemp(prefix="cfd-maps-"))
    atexit.register(shutil.rmtree, root, ignore_errors=True)  # one per test process; not left in /tmp
    for name in ("Mini01", "Mini02", "Mini03", "Town02"):
        build_map(TOWN_RECIPES[name], root / f"{name}.net.xml")
    return root


@pytest.fixture(scope="session")
def smoke_params():
    from pipelines.params import load_params

    return load_params(REPO / "params.yaml", profile="smoke")


@pytest.fixture(scope="session")
def mini_town(tmp_path_factory, smoke_params):
    """data/towns/Mini01 equivalent in a temporary directory: (TownFiles, StaticMap, net)."""
    from pipelines.world.network import read_net
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles, build_town

    root = tmp_path_factory.mktemp("towns")
    build_town("Mini01", recipe_maps() / "Mini01.net.xml", smoke_params.towns, root / "Mini01")
    files = TownFiles(root / "Mini01")
    net = read_net(files.net)
    return files, load_static_map("Mini01", files.net, files.layout, net=net), net


def build_net(d: Path, name: str, nodes_xml: str, edges_xml: str) -> Path:
    """A network built by netconvert from plain node and edge XML: ``d/<name>.net.xml``."""
    from pipelines.world.maps import run_tool, sumo_binary

    (d / f"{name}.nod.xml").write_text(nodes_xml)
    (d / f"{name}.edg.xml").write_text(edges_xml)
    out = d / f"{name}.net.xml"
    run_tool([sumo_binary("netconvert"), "-n", str(d / f"{name}.nod.xml"), "-e", str(d / f"{name}.edg.xml"),
              "--no-turnarounds", "--no-warnings", "-o", str(out)], "netconvert")
    return out
