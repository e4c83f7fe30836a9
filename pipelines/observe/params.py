"""Parameters of the filtered observation (section ``observe`` of params.yaml)."""

from __future__ import annotations

from pydantic import Field

from pipelines.base import Strict


class ObserveParams(Strict):
    """Section ``observe``: slots, ranges and horizons of the filtered observation."""

    n_slots: int = Field(4, ge=1, le=16, description="actor slots: the paper's 4 nearest actors")
    sensor_range: float = Field(50.0, gt=0, description="actors and stop lines farther than this (m) are not observed")
    junction_horizon: float = Field(50.0, gt=0, description="cap of junction_dist, m")
    route_end_horizon: float = Field(50.0, gt=0, description="cap of route_left, m")
    curvature_horizon: float = Field(20.0, gt=0, description="route length over which curvature_ahead sums heading change, m")
    stop_served_dist: float = Field(8.0, gt=0, description="a stop at most this far before a stop-sign line serves it, m")
    stop_served_speed: float = Field(0.1, ge=0, description="speed under which the ego counts as stopped, m/s")
    default_speed_limit: float = Field(13.89, gt=0, description="speed limit when no route plan is given, m/s")
