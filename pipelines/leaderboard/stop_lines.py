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


def lane_zone(points, s, s0: float, s1: float, half_width: float) -> np.ndarray:
    """The polygon covering a polyline (``points`` at arc lengths ``s``) from ``s0`` to ``s1``, ``half_width`` each side."""
    points, s = np.asarray(points, np.float64), np.asarray(s, np.float64)
    s0, s1 = max(s0, float(s[0])), min(s1, float(s[-1]))
    inner = (s > s0) & (s < s1)
    at = np.concatenate([[s0], s[inner], [s1]])
    centre = np.stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])], 1)
    d = np.gradient(centre, axis=0) if len(centre) > 2 else np.repeat(np.diff(centre, axis=0), 2, axis=0)
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None]
    return np.concatenate([centre + half_width * n, (centre - half_width * n)[::-1]])


def arc_lengths(points) -> np.ndarray:
    """Cumulative length along a polyline, 0 at its first point."""
    p = np.asarray(points, np.float64)
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
