"""Params of the experiment report (``report`` section of params.yaml)."""

from __future__ import annotations

from pydantic import Field

from pipelines.base import Strict


class ReportParams(Strict):
    """Section ``report``: confidence level, power, bootstrap and the paired comparisons."""

    level: float = Field(0.95, gt=0, lt=1, description="confidence level of every interval and of the detectable difference")
    power: float = Field(0.8, gt=0, lt=1, description="power at which detectable_difference is solved")
    target_difference: float = Field(11.0, gt=0, description="DS gain the experiment should detect (the paper's: "
                                     "CF-Driver 11 DS points above fine-tuned); the report gives each test's power for it and the routes it needs")
    n_boot: int = Field(2000, ge=100, description="bootstrap resamples of the per-km intervals (over routes)")
    seed: int = Field(0, description="seed of the bootstrap")
    comparisons: list[tuple[str, str]] = Field(
        [("cfdriver", "finetuned"), ("cfdriver", "random"), ("cfdriver", "cfdriver_matched"),
         ("cfdriver_matched", "finetuned"), ("finetuned", "pretrained")],
        description="paired tests of DS, (a, b): a - b, the route as the unit (each route's seeds averaged) and over the "
                    "same (route, seed) pairs; a pair whose policy did not run is left out")
