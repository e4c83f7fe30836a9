"""Serve every stage's flow as a Prefect deployment, so a stage can be rerun from the UI.

    prefect server start --host 127.0.0.1 &
    PREFECT_API_URL=http://127.0.0.1:4200/api python -m flows.serve

Runs started from the UI (or ``prefect deployment run collect/collect -p profile=smoke``)
execute in this process with the parameters given there.
"""

from __future__ import annotations

import argparse
import os

from flows.common import load, run_cli, task_runner


def deployments(profile: str | None = None) -> list:
    from flows.collect import collect_flow
    from flows.towns import towns_flow

    params = load(profile)
    collect = collect_flow.with_options(task_runner=task_runner(params.collect.task_runner))
    return [
        towns_flow.to_deployment(name="towns", description="layout, demand and route sets of every town"),
        collect.to_deployment(name="collect", description="step-1 expert logs of the training towns"),
    ]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", help="profile whose task-runner settings the served flows use")
    args = ap.parse_args(argv)
    if not os.environ.get("PREFECT_API_URL"):
        raise SystemExit("flows.serve needs a Prefect server: set PREFECT_API_URL (see README)")
    from prefect import serve

    serve(*deployments(args.profile))


if __name__ == "__main__":
    run_cli(main)
