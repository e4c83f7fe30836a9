"""Every signal and stop-sign stop line of a town, so both count in any lane the ego drives, on its route or off it.

Leaderboard 1.0's RunningRedLightTest and RunningStopTest check every traffic
light and stop sign of the world, not only those of the route. A SUMO signal is
per link (one incoming lane to one outgoing lane); a CARLA light is per approach.
A stop line here is the end of a car lane that a signal or a stop sign controls,
with all its links: on the route the criterion knows the link the ego takes (the
plan's); off it the line counts as red only when every link of the lane is red
(the light of that lane is red whichever way the ego goes). A stop sign's zone
(CARLA's trigger volume) lies along the last metres of its own lane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from pipelines.world.network import CAR_CLASS, _control_for, cached_net
from pipelines.world.route import RoutePlan
from pipelines.world.state import ControlKind


@dataclass(frozen=True)
class StopLine:
    """The stop line at the end of one controlled car lane: where it is, which way traffic crosses it, what controls it."""

    lane: str
    x: float
    y: float
    yaw: float  # driving direction at the line
    lane_width: float
    tls_id: str  # "" for a stop sign
    link_indices: tuple[int, ...]
    kind: ControlKind = ControlKind.SIGNAL
    junction: str = ""
    shape: tuple[tuple[float, float], ...] = ()  # the lane's centre line, ending at the line


def town_lines_of(net) -> list[StopLine]:
    """The stop lines of every car lane of ``net`` (a sumolib network) that a signal or a stop sign controls."""
    out = []
    for edge in net.getEdges(withInternal=False):
        for lane in edge.getLanes():
            if not lane.allows(CAR_CLASS):
                continue
            conns = [c for c in lane.getOutgoing() if c.getToLane().allows(CAR_CLASS)]
            for kind in (ControlKind.SIGNAL, ControlKind.STOP):
                mine = [c for c in conns if (_control_for(c) or (None,))[0] == kind]
                if not mine:
                    continue
                shape = tuple((float(x), float(y)) for x, y in lane.getShape())
                (x0, y0), (x1, y1) = shape[-2], shape[-1]
                out.append(StopLine(lane.getID(), x1, y1, math.atan2(y1 - y0, x1 - x0), float(lane.getWidth()),
                                    mine[0].getTLSID(), tuple(sorted({int(c.getTLLinkIndex()) for c in mine})),
                                    kind, mine[0].getJunction().getID(), shape))
                break
    return out


@lru_cache(maxsize=8)
def town_stop_lines(net_path: str) -> tuple[StopLine, ...]:
    """``town_lines_of`` the network file at ``net_path``, read once per process."""
    return tuple(town_lines_of(cached_net(str(Path(net_path)))))


PLAN_LINE_MATCH_M = 0.5  # a town line this close to one of the route plan's is that line


def lines_off_plan(town_lines, kind: ControlKind, plan_xy: np.ndarray) -> list[StopLine]:
    """The town's stop lines of ``kind`` that are not the route plan's own (at ``plan_xy``, (N, 2))."""
    out = []
    for ln in town_lines:
        if ln.kind != kind:
            continue
        if len(plan_xy) and np.hypot(plan_xy[:, 0] - ln.x, plan_xy[:, 1] - ln.y).min() < PLAN_LINE_MATCH_M:
            continue
        out.append(ln)
    return out


def lane_zone(points, s0: float, s1: float, half_width: float) -> np.ndarray:
    """The polygon (M, 2) covering a polyline from arc length ``s0`` to ``s1`` (clipped to it), ``half_width`` each side."""
    from shapely.geometry import LineString
    from shapely.ops import substring

    line = LineString(np.asarray(points, np.float64))
    s0 = line.length + s0 if s0 < 0 else s0  # negative: from the end (-5 with s1 = inf: the last 5 m)
    piece = substring(line, max(s0, 0.0), min(s1, line.length))
    return np.asarray(piece.buffer(half_width, cap_style="flat").exterior.coords)


def signal_lines(plan: RoutePlan, town_lines) -> list[tuple]:
    """The red-light lines a route checks, (key, x, y, yaw, lane width, tls id, link indices) each: the plan's
    own on the link the route takes (key ``route:<i>``), then the town's others with all their links (``lane:<id>``)."""
    route = [(f"route:{i}", c.x, c.y, c.yaw, c.lane_width, c.tls_id, (c.link_index,))
             for i, c in enumerate(plan.controls) if c.kind == ControlKind.SIGNAL]
    on_route = np.array([(x, y) for _, x, y, *_ in route], np.float64).reshape(-1, 2)
    return route + [(f"lane:{ln.lane}", ln.x, ln.y, ln.yaw, ln.lane_width, ln.tls_id, ln.link_indices)
                    for ln in lines_off_plan(town_lines, ControlKind.SIGNAL, on_route)]


def stop_zones(plan: RoutePlan, town_lines, zone_m: float) -> list[tuple[str, float, float, float, np.ndarray]]:
    """The stop-sign zones a route checks, (junction, x, y, yaw, polygon) each: the last ``zone_m`` of the lane
    before each sign, along the route for the plan's own signs, along their own lane for the town's others."""
    zones = [(c.junction, c.x, c.y, c.yaw, lane_zone(plan.points, c.s - zone_m, c.s, 0.5 * c.lane_width))
             for c in plan.controls if c.kind == ControlKind.STOP]
    on_route = np.array([(x, y) for _, x, y, _, _ in zones], np.float64).reshape(-1, 2)
    return zones + [(ln.junction, ln.x, ln.y, ln.yaw, lane_zone(ln.shape, -zone_m, math.inf, 0.5 * ln.lane_width))
                    for ln in lines_off_plan(town_lines, ControlKind.STOP, on_route)]
