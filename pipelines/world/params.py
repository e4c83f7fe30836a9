"""Params of the world layer: the simulation (``WorldParams``) and the town build (``TownsParams``).

``TownsParams`` holds the towns, their traffic demand and route sets, and the static layout
(``LayoutParams``) and route generation (``RouteGenParams``) of ``build_town``. Every default is
the production value. ``pipelines.params.Params`` composes these with the other layers' params.
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from pipelines.base import Strict
from pipelines.world.recipes import TOWN_RECIPES


class LayoutParams(Strict):
    """The static layout's geometry: building sizes and setbacks, parked-car rows, poles."""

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
    """Length bands of the long, short and tiny route sets and how hard to search for them."""

    long_range_m: tuple[float, float] = Field((1500.0, 2500.0), description="long routes: leaderboard-like, >= 1.5 km")
    short_range_m: tuple[float, float] = (300.0, 600.0)
    tiny_range_m: tuple[float, float] = Field((20.0, 150.0), description="tiny: under 150 m")
    attempts_per_route: int = Field(400, ge=1, description="candidate draws per requested route before giving up")
    min_lane_change_m: float = Field(10.0, ge=0, description="a generated route never needs a lane change shorter than "
                                     "this (an edge too short to change lanes on, as an OSM weave of 8 m where two "
                                     "streams cross: A10KW)")
    min_end_edge_m: float = Field(12.0, ge=0, description="a generated route starts and ends on edges at least this "
                                  "long (its first car lane): the ego spawns 3.5 m into its first lane and is 4.6 m "
                                  "long, and SUMO refuses to depart a car on an OSM stub of 0.33 m (a lane-count "
                                  "change, a junction split)")

    @model_validator(mode="after")
    def _bands(self):
        for name in ("long_range_m", "short_range_m", "tiny_range_m"):
            lo, hi = getattr(self, name)
            if not 0 <= lo < hi:
                raise ValueError(f"{name}: range {lo}..{hi} must satisfy 0 <= low < high")
        if self.min_end_edge_m >= self.tiny_range_m[1]:
            raise ValueError(f"min_end_edge_m ({self.min_end_edge_m:g}) must be shorter than the tiny routes' upper "
                             f"bound ({self.tiny_range_m[1]:g} m): a tiny route starts and ends on such edges")
        return self


class WorldParams(Strict):
    """Section ``world``: the simulation step, warm-up, seed, the ego's size and the state radius."""

    step_length: float = Field(0.1, gt=0, le=0.5, description="simulation step, s")
    warmup_s: float = Field(60.0, ge=0, description="traffic warm-up before the ego enters, s")
    seed: int = 42
    ego_length: float = Field(4.6, gt=0)
    ego_width: float = Field(1.9, gt=0)
    state_radius_m: float = Field(150.0, gt=0, description="actors farther from the ego are left out of the WorldState "
                                  "(the LiDAR sees 85 m, the expert plans 45 m ahead)")
    followers_see_intrusion: bool = Field(True, description="SUMO's vehicles behind the ego on a lane its body reaches "
                                          "into brake for it as for a leader (SUMO sees the ego only on the lane of its "
                                          "centre; pipelines/world/intrusion.py)")


class DemandParams(Strict):
    """The traffic of a town: insertion rates per hour by class and parked cars per km."""

    cars_per_hour: float = Field(ge=0, description="car insertions per hour over the whole town")
    motorcycles_per_hour: float = Field(ge=0)
    bicycles_per_hour: float = Field(ge=0)
    pedestrians_per_hour: float = Field(ge=0)
    parked_cars_per_km: float = Field(ge=0, description="parked cars per km of kerb")
    duration_s: float = Field(3600.0, gt=0, description="length of the generated demand")


class RouteSetParams(Strict):
    """How many routes of each kind a town gets."""

    long: int = Field(ge=0)
    short: int = Field(ge=0)
    tiny: int = Field(ge=0)


class TownsParams(Strict):
    """Section ``towns``: the training and held-out towns, their demand, route sets, layout and route generation."""

    train: list[str]
    test: str
    seed: int = 7
    demand: DemandParams
    routes: RouteSetParams
    test_routes: RouteSetParams | None = Field(
        None, description="route counts of the held-out town and of scenarios, the experiment's sample (null = routes)")
    buildings: bool = True
    poles_per_km: float = Field(8.0, ge=0)
    layout: LayoutParams = LayoutParams()
    route_gen: RouteGenParams = RouteGenParams()

    def route_counts(self, town: str) -> dict[str, int]:
        """Routes of each kind that ``town`` gets: ``test_routes`` for the held-out town (if set), else ``routes``."""
        sets = self.test_routes if town == self.test and self.test_routes is not None else self.routes
        return sets.model_dump()

    @field_validator("train")
    @classmethod
    def _known_train(cls, v):
        for t in v:
            if t not in TOWN_RECIPES:
                raise ValueError(f"town {t!r} does not exist (known: {', '.join(TOWN_RECIPES)})")
        if not v:
            raise ValueError("at least one training town is needed")
        return v

    @field_validator("test")
    @classmethod
    def _known_test(cls, v):
        if v not in TOWN_RECIPES:
            raise ValueError(f"town {v!r} does not exist (known: {', '.join(TOWN_RECIPES)})")
        return v

    @model_validator(mode="after")
    def _held_out(self):
        if self.test in self.train:
            raise ValueError(f"test town {self.test!r} is also a training town: it must be held out")
        return self
