"""Build the towns of the active profile: layout, traffic demand and route sets on each map.

    python -m flows.towns

Reads the maps in ``data/inputs/maps`` (tracked by ``data.dvc``) and writes
``data/towns/<Town>/`` (see :mod:`pipelines.world.town`), one town per task.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from flows.common import DATA, load, write_json

MAP_ROOT = DATA / "inputs" / "maps"
TOWN_ROOT = DATA / "towns"


def towns(profile: str | None = None) -> dict:
    from prefect import flow, task

    from pipelines.world.town import build_town

    params = load(profile)
    names = [*params.towns.train, params.towns.test]
    for name in names:
        if not (MAP_ROOT / f"{name}.net.xml").exists():
            raise FileNotFoundError(f"map {MAP_ROOT / (name + '.net.xml')} is missing: run `cfd inputs` first")

    @task(name="build-town", retries=1)
    def build_one(name: str) -> dict:
        summary = build_town(name, MAP_ROOT / f"{name}.net.xml", params.towns, TOWN_ROOT / name)
        return summary if isinstance(summary, dict) else summary.to_json()

    @flow(name="towns")
    def towns_flow() -> dict:
        futures = {n: build_one.submit(n) for n in names}
        return {n: f.result() for n, f in futures.items()}

    result = towns_flow()
    write_json(TOWN_ROOT / "towns.json", {"train": params.towns.train, "test": params.towns.test, "towns": result})
    return result


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile")
    args = ap.parse_args(argv)
    result = towns(args.profile)
    for name, s in result.items():
        print(name, {k: v for k, v in s.items() if not isinstance(v, (dict, list))})


if __name__ == "__main__":
    main()
