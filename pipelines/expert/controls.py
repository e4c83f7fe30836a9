"""Constraint producers for the route's traffic controls: signals, stop signs, and the permissive links to yield at.

``WorldState.controls`` lists the stop lines ahead on the route with their live state:
red (``r``, ``u``) and yellow (``y``, ``Y``) signals, stop signs (``ControlKind.STOP`` or a
signal showing ``s``), yield links (``ControlKind.YIELD`` or a lowercase / minor state
``g``, ``m``, ``o``, ``=``, ``w``); ``G`` and ``O`` have priority and ask for nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

from pipelines.expert.corridor import EgoOnRoute, Junction
from pipelines.expert.decision import Constraint, Hazard
from pipelines.expert.params import ExpertParams
from pipelines.world.state import RED_LIGHT_TAIL_SHARE, ControlKind, TrafficControl

PERMISSIVE_STATES = ("g", "m", "o", "=", "w")


def is_stop_sign(c: TrafficControl) -> bool:
    """A stop sign, or a signal in its stop-sign state ``s``."""
    return c.kind == ControlKind.STOP or (c.kind == ControlKind.SIGNAL and c.state == "s")


def served_stop_line(controls: Sequence[TrafficControl], ego: EgoOnRoute, served_s: float, p: ExpertParams) -> float:
    """The stop-sign latch: the farthest stop line at which the ego is now making its full stop, else ``served_s``.

    A full stop is a speed under ``stop_sign_speed`` with the front within ``stop_zone_m`` of the line.
    """
    for c in controls:
        if is_stop_sign(c) and ego.speed < p.stop_sign_speed and -0.5 <= c.s - ego.front_s <= p.stop_zone_m:
            served_s = max(served_s, float(c.s))
    return served_s


def control_constraints(controls: Sequence[TrafficControl], ego: EgoOnRoute, served_s: float, p: ExpertParams
                        ) -> tuple[list[Constraint], float | None]:
    """Stops before red and yellow signals and unserved stop signs, in route order; and the gate.

    * red: stop before the line unless that needs more than ``red_commit_decel``; an ego whose front is over
      the line but whose tail is not (it stood there behind a leader, ``fokr_bs_demo_long_000``) holds where it is
      while that stop needs no more either: the leaderboard charges the red when the tail crosses;
    * yellow: stop only when it needs at most ``yellow_go_decel`` (otherwise go: it cannot stop comfortably);
    * stop sign: stop until the full stop was made (``served_s``), then the line is a yield.

    The gate is the stop line of the nearest permissive link (or served stop sign) ahead, None when there is none.
    """
    v = ego.speed
    constraints: list[Constraint] = []
    gate_s = None
    for c in sorted(controls, key=lambda c: c.s):
        d_line = c.s - ego.front_s
        if d_line < 0.0 and c.kind == ControlKind.SIGNAL and c.state in ("r", "u"):
            d_tail = c.s - (ego.centre_s - RED_LIGHT_TAIL_SHARE * ego.half_length)  # the scorer's tail point to the line
            if d_tail > 0.0 and v * v / (2.0 * d_tail) <= p.red_commit_decel:
                constraints.append(Constraint(ego.front_s, 0.0, Hazard.RED_LIGHT, c.tls_id))
            continue
        if d_line < 0.0 or d_line > p.corridor_length_m:
            continue  # passed (front over the line) or too far
        stop_s = c.s - p.stop_line_margin_m
        d_stop = max(stop_s - ego.front_s, 0.01)
        st = c.state
        if c.kind == ControlKind.SIGNAL and st in ("r", "u"):
            if v * v / (2.0 * max(d_line, 0.01)) <= p.red_commit_decel:
                constraints.append(Constraint(stop_s, 0.0, Hazard.RED_LIGHT, c.tls_id))
        elif c.kind == ControlKind.SIGNAL and st in ("y", "Y"):
            if v * v / (2.0 * d_stop) <= p.yellow_go_decel:
                constraints.append(Constraint(stop_s, 0.0, Hazard.YELLOW_LIGHT, c.tls_id))
        elif is_stop_sign(c):
            if c.s > served_s + 0.5:
                constraints.append(Constraint(stop_s, 0.0, Hazard.STOP_SIGN, c.junction))
            elif gate_s is None:
                gate_s = float(c.s)
        elif c.kind == ControlKind.YIELD or st in PERMISSIVE_STATES:
            if gate_s is None:
                gate_s = float(c.s)
    return constraints, gate_s


def yielding_inside(controls: Sequence[TrafficControl], ego: EgoOnRoute, junction: Junction | None) -> bool:
    """Inside (or at) a junction entered through a permissive link or a stop sign: still yielding to foes."""
    if junction is None or junction.entry_s > ego.front_s + 0.5:
        return False
    return any(c.s <= ego.front_s and c.junction == junction.id
               and (c.kind in (ControlKind.STOP, ControlKind.YIELD) or c.state in (*PERMISSIVE_STATES, "s"))
               for c in controls)
