"""Build the towns of the active profile: layout, traffic demand and route sets on each map.

    python -m flows.towns

Reads the maps in ``data/inputs/maps`` (tracked by ``data.dvc``) and writes
``data/towns/<Town>/`` (see :mod:`pipelines.world.town`), one town per task.
"""

from __future__ import annotations

import argparse

from prefect import flow, task

from flows.common import DATA, load, raise_if_failed, run_cli, wait_for, write_json

MAP_ROOT = DATA / "inputs" / "maps"
TOWN_ROOT = DATA / "towns"


@task(name="build-town", retries=1)
def build_one(name: str, towns_json: dict) -> dict:
    from pipelines.world.params import TownsParams
    from pipelines.world.town import build_town

    summary = build_town(name, MAP_ROOT / f"{name}.net.xml", TownsParams.model_validate(towns_json), TOWN_ROOT / name)
    return summary if isinstance(summary, dict) else summary.to_json()


@flow(name="towns")
def towns_flow(profile: str | None = None) -> dict:
    """Layout, demand and route sets for the training towns and the held-out town."""
    params = load(profile)
    names = [*params.towns.train, params.towns.test]
    for name in names:
        if not (MAP_ROOT / f"{name}.net.xml").exists():
            raise FileNotFoundError(f"map {MAP_ROOT / (name + '.net.xml')} is missing: run `cfd inputs` first")
    towns_json = params.towns.model_dump(mode="json")
    futures = {n: build_one.submit(n, towns_json) for n in names}
    raise_if_failed(wait_for(futures, len(names), "towns", "town"), "town")
    result = {n: f.result() for n, f in futures.items()}
    write_json(TOWN_ROOT / "towns.json", {"train": params.towns.train, "test": params.towns.test, "towns": result})
    return result


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile")
    args = ap.parse_args(argv)
    result = towns_flow(profile=args.profile)
    for name, s in result.items():
        print(name, {k: v for k, v in s.items() if not isinstance(v, (dict, list))})


if __name__ == "__main__":
    run_cli(main)
