"""Params of the town build that ``pipelines.params.TownsParams`` does not hold (yet).

Every default is the production value. ``build_town`` reads ``towns_params.layout``
and ``towns_params.route_gen`` when the schema has them, else these defaults.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from pipelines.base import Strict


class LayoutParams(Strict):
    building_setback_m: float = Field(3.0, ge=0.5, description="gap between a sidewalk's outer edge and a building front")
    building_frontage_m: tuple[float, float] = (10.0, 24.0)
    building_depth_m: tuple[float, float] = (8.0, 18.0)
    building_height_m: tuple[float, float] = (6.0, 24.0)
    building_gap_m: tuple[float, float] = (2.0, 8.0)
    parked_junction_clearance_m: float = Field(15.0, ge=0, description="no parked car this close to a lane end (junction)")
    parked_row_cars: tuple[int, int] = (2, 6)
    parked_gap_m: tuple[float, float] = Field((0.8, 2.5), description="gap between parked cars (room to step out)")
    pole_radius_m: float = Field(0.15, gt=0)
    pole_height_m: float = Field(6.0, gt=0)
    pole_end_clearance_m: float = Field(6.0, ge=0, description="no pole this close to a sidewalk end (crossings)")

    @model_validator(mode="after")
    def _ranges(self):
        for name in ("building_frontage_m", "building_depth_m", "building_height_m", "building_gap_m",
                     "parked_row_cars", "parked_gap_m"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"{name}: range {lo}..{hi} must satisfy 0 <= low <= high")
        return self


class RouteGenParams(Strict):
    long_range_m: tuple[float, float] = Field((1500.0, 2500.0), description="long routes: leaderboard-like, >= 1.5 km")
    short_range_m: tuple[float, float] = (300.0, 600.0)
    tiny_range_m: tuple[float, float] = Field((20.0, 150.0), description="tiny: under 150 m")
    attempts_per_route: int = Field(400, ge=1, description="candidate draws per requested route before giving up")
