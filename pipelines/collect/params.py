"""Params of the collect stage: driving the expert along the training routes and logging it."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pipelines.base import Strict, TaskRunnerParams


class NoiseParams(Strict):
    """Sub-section ``collect.noise``: DART-style noise on the executed control (pipelines/collect/noise.py).

    The logged label is always the expert's clean decision; the noise only moves the ego off
    its line so the labels show how to get back. ``route_share: 0`` turns it off.
    """

    route_share: float = Field(0.0, ge=0, le=1, description="share of routes driven with noise (drawn per route from "
                               "its seed); 0: every drive is clean")
    steer_std: float = Field(0.2, ge=0, le=1, description="stationary std of the steering noise, in steer units "
                             "(1 = the full 0.6 rad wheel angle)")
    pedal_std: float = Field(0.0, ge=0, le=1, description="stationary std of the noise on throttle - brake (0: none)")
    tau_s: float = Field(1.0, gt=0, description="correlation time of the Ornstein-Uhlenbeck noise, s")
    burst_s: float = Field(3.0, gt=0, description="duration of one noise burst, s")
    gap_s: float = Field(3.0, gt=0, description="mean time between bursts (exponential), s")
    min_speed: float = Field(2.0, ge=0, description="no noise below this ego speed, m/s")
    junction_margin_m: float = Field(8.0, ge=0, description="no noise inside junctions and lane changes, nor this "
                                     "far before or after them")
    hazard_margin_m: float = Field(20.0, ge=0, description="no noise while the expert's binding hazard (an actor, "
                                   "signal, stop line, lane-change wait, route end) is nearer")
    actor_clearance_m: float = Field(1.5, ge=0, description="no noise while an actor or a pole beside or 2 s ahead "
                                     "of the ego has a smaller lateral gap to it")
    max_lateral_m: float = Field(1.0, gt=0, description="a burst ends when the ego is farther from the route centre")
    max_heading_deg: float = Field(15.0, gt=0, le=90, description="a burst ends at a larger heading error")
    seed: int = Field(0, ge=0, description="mixed with each route's seed: another draw of the same noise law")

    @model_validator(mode="after")
    def _some_noise(self):
        if self.route_share > 0 and self.steer_std == 0 and self.pedal_std == 0:
            raise ValueError("route_share > 0 with steer_std and pedal_std both 0 injects nothing")
        return self


class CollectParams(Strict):
    """Section ``collect``: the logging rate, which routes are driven and how they fan out."""

    log_hz: float = Field(2.0, gt=0, description="logging rate of the raw expert log")
    route_kinds: list[Literal["long", "short", "tiny"]] = ["long", "short", "tiny"]
    max_routes_per_town: int | None = Field(None, ge=1)
    noise: NoiseParams = NoiseParams()
    task_runner: TaskRunnerParams = TaskRunnerParams()
