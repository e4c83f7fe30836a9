"""Town recipes: fixed-seed ``netgenerate`` calls plus a junction-control plan.

These are the project's maps (the role CARLA's Town01-05 play): deterministic
inputs, regenerated on a fresh machine and checked against the hash ``data.dvc``
recorded. Changing a recipe changes the data: re-run ``cfd inputs --commit``.

After ``netgenerate``, every junction where at least three car roads meet gets a
control type by a seeded draw (``signal_share`` traffic lights, ``stop_share``
stop signs split between all-way and priority-stop, the rest priority), and
``netconvert`` rebuilds sidewalks and crossings around them.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TownRecipe:
    """How one town is generated: its ``netgenerate`` call, seed and the shares of junction controls."""

    name: str
    topology: str  # grid | spider | rand
    netgenerate: tuple[str, ...]
    seed: int
    signal_share: float = 0.55
    stop_share: float = 0.2
    description: str = ""


_COMMON = ("--sidewalks.guess", "--default.sidewalk-width", "2.0", "--no-turnarounds.except-deadend",
           "--junctions.corner-detail", "5", "--default.speed", "13.89", "--default.junctions.radius", "6")

TOWN_RECIPES: dict[str, TownRecipe] = {r.name: r for r in [
    TownRecipe("Town01", "grid", ("--grid", "--grid.x-number", "6", "--grid.y-number", "5", "--grid.length", "110",
                                  "--default.lanenumber", "1", "--grid.attach-length", "0", *_COMMON), seed=101,
               description="grid, single-lane two-way streets"),
    TownRecipe("Town02", "spider", ("--spider", "--spider.arm-number", "7", "--spider.circle-number", "5",
                                    "--spider.space-radius", "70", "--spider.omit-center", "--default.lanenumber", "1", *_COMMON),
               seed=102, description="spider web, ring roads and radials"),
    TownRecipe("Town03", "rand", ("--rand", "--rand.iterations", "70", "--rand.min-distance", "90",
                                  "--rand.max-distance", "180", "--rand.min-angle", "60", "--rand.random-lanenumber",
                                  "--default.lanenumber", "2", "--rand.connectivity", "0.9", *_COMMON), seed=103,
               description="random planar network, 1- and 2-lane roads"),
    TownRecipe("Town04", "grid", ("--grid", "--grid.x-number", "5", "--grid.y-number", "5", "--grid.length", "140",
                                  "--default.lanenumber", "2", "--grid.attach-length", "0", *_COMMON), seed=104,
               description="grid, two-lane avenues"),
    TownRecipe("Town05", "rand", ("--rand", "--rand.iterations", "80", "--rand.min-distance", "100",
                                  "--rand.max-distance", "200", "--rand.min-angle", "60", "--rand.random-lanenumber",
                                  "--default.lanenumber", "2", "--rand.connectivity", "0.9", *_COMMON), seed=105,
               description="held-out test town: random network, mostly two-lane"),
    # tiny towns for the smoke profile
    TownRecipe("Mini01", "grid", ("--grid", "--grid.x-number", "3", "--grid.y-number", "3", "--grid.length", "100",
                                  "--default.lanenumber", "1", "--grid.attach-length", "0", *_COMMON), seed=201,
               signal_share=0.6, stop_share=0.4, description="smoke: 3x3 grid"),
    TownRecipe("Mini02", "spider", ("--spider", "--spider.arm-number", "5", "--spider.circle-number", "2",
                                    "--spider.space-radius", "70", "--spider.omit-center", "--default.lanenumber", "1", *_COMMON),
               seed=202, signal_share=0.5, stop_share=0.3, description="smoke: small spider"),
    TownRecipe("Mini03", "rand", ("--rand", "--rand.iterations", "25", "--rand.min-distance", "80",
                                  "--rand.max-distance", "150", "--rand.min-angle", "60", "--rand.random-lanenumber",
                                  "--default.lanenumber", "1", "--rand.connectivity", "0.9", *_COMMON), seed=203,
               description="smoke: held-out small random town"),
]}
