"""Params of the collect stage: driving the expert along the training routes and logging it."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from pipelines.base import Strict, TaskRunnerParams


class CollectParams(Strict):
    """Section ``collect``: the logging rate, which routes are driven and how they fan out."""

    log_hz: float = Field(2.0, gt=0, description="logging rate of the raw expert log")
    route_kinds: list[Literal["long", "short", "tiny"]] = ["long", "short", "tiny"]
    max_routes_per_town: int | None = Field(None, ge=1)
    task_runner: TaskRunnerParams = TaskRunnerParams()
