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
    """One deployment per DVC stage, each on the task runner its params section names."""
    from flows.collect import collect_flow
    from flows.counterfactuals import counterfactuals_flow
    from flows.evaluate import evaluate_flow
    from flows.observe import observe_flow
    from flows.render import render_flow
    from flows.report import report_flow
    from flows.student import student_flow
    from flows.towns import towns_flow
    from flows.train import train_flow

    params = load(profile)
    runner = task_runner(params.collect.task_runner)
    return [
        towns_flow.to_deployment(name="towns", description="layout, demand and route sets of every town"),
        collect_flow.with_options(task_runner=runner).to_deployment(name="collect", description="step-1 expert logs"),
        observe_flow.to_deployment(name="observe", description="filtered observations of the step-1 logs"),
        student_flow.to_deployment(name="student", description="the XGBoost student and its fidelity"),
        counterfactuals_flow.with_options(task_runner=task_runner(params.counterfactual.task_runner)).to_deployment(
            name="counterfactuals", description="step-2 drive, DiCE CFs realised in SUMO and relabelled"),
        render_flow.with_options(task_runner=task_runner(params.sensors.task_runner)).to_deployment(
            name="render", description="sensors and learner targets of every frame and CF"),
        train_flow.to_deployment(name="train", description="pre-train the learner on step-1 frames, fine-tune "
                                                          "a checkpoint (mode, init, sources, name) or one arm "
                                                          "of the experiment (mode finetune, arm, seed)"),
        evaluate_flow.with_options(task_runner=task_runner(params.evaluate.task_runner)).to_deployment(
            name="evaluate", description="closed-loop leaderboard on the held-out town (agents learner + checkpoint "
                                         "for a trained policy)"),
        report_flow.to_deployment(name="report", description="Tables 1 and 2, the arms' paired comparisons, data "
                                                            "sizes and figures from every evaluation"),
    ]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", help="profile whose task-runner settings the served flows use")
    args = ap.parse_args(argv)
    if not os.environ.get("PREFECT_API_URL"):
        raise SystemExit("flows.serve needs a Prefect server: set PREFECT_API_URL (see docs/running.md)")
    from prefect import serve

    serve(*deployments(args.profile))


if __name__ == "__main__":
    run_cli(main)
