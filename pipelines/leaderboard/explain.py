"""Why a route went wrong, in fields and in words: each collision's cause, each early end's cause.

Read-only: nothing here changes a score, an infraction or how a route ends; the runner
(:mod:`pipelines.leaderboard.runner`) calls it at a collision and when the route is over,
and the fields land in ``Infraction.cause`` and ``RouteOutcome.explanation``.

* :func:`collision_cause` (any policy): the partner (car, truck/bus, two-wheeler,
  pedestrian, parked car, pole, building), the geometry (rear-end, hit from behind,
  side, head-on, sideswipe; which side of the ego touched; in a junction or not; the
  route turning or straight there), the speeds, and, from the agent's debug records of
  the last ``DEBUG_WINDOW_S`` (:meth:`pipelines.leaderboard.agents.Agent.debug_record`),
  what the policy said: for the learner whether its object map had the partner near its
  true place, whether its waypoints ran through it and which controller rule set the
  speed; for the expert its binding hazard.
* :func:`end_cause`: a route that ended blocked, timed out, deviated or crashed: where
  and how, for a standing ego the chain of SUMO vehicles ahead of it
  (:func:`sumo_queue`: ``vehicle.getLeader``) and what its head waits for (a red light and
  its program, a junction whose exit is full, a pedestrian, a stop), whether SUMO deems
  the queue jammed (the head's waiting time against ``--time-to-teleport``, teleports so
  far), and the agent's own last decision.
* :func:`crash_message`: a simulation's or agent's error as one line, without the traceback.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Sequence

import numpy as np

from pipelines.leaderboard.outcome import (
    END_AGENT_ERROR, END_BLOCKED, END_COMPLETED, END_ROUTE_DEVIATION, END_SIMULATION_ERROR, END_TIMEOUT, Infraction,
)
from pipelines.world.state import ActorKind, WorldState, wrap_angle

DEBUG_WINDOW_S = 2.0  # the agent's decisions kept before a collision
TRUCK_BUS_LENGTH_M = 7.0  # a vehicle this long or longer is a truck or bus (the world state has no vehicle class)
PREDICTED_RADIUS_M = 2.5  # a predicted object this close to the partner's true centre "saw" it
TURN_DEG = 30.0  # the route's heading change over +-TURN_WINDOW_M that makes it a turn
TURN_WINDOW_M = 10.0
QUEUE_MAX_VEHICLES = 30
QUEUE_LOOKAHEAD_M = 150.0
QUEUE_GAP_M = 20.0  # a leader farther than this from the one behind it is not in the queue
LEADER_OVERLAP_M = 1.0  # a leader's rear may overlap the front behind it by this much (a contact), no more
ASK_SUMO = object()  # _chain's default: the first leader from SUMO's getLeader
RED_LIGHT_NEAR_M = 30.0  # a red light this close ahead of the head of a queue is what it waits for
LANE_END_NEAR_M = 15.0
PEDESTRIAN_NEAR_M = 12.0
QUEUE_WORDS_STANDING_S = 5.0  # a route that timed out says what is ahead in words only if the ego stood this long

_WRAPPERS = ("WorkerFailed: ", "WorkerDied: ", "RuntimeError: ", "RetriesExhausted: ")  # flows.common's, around the error
PARTNERS = ("car", "truck_bus", "two_wheeler", "pedestrian", "parked_car", "pole", "building")
GEOMETRIES = ("rear_end", "hit_from_behind", "side", "head_on", "sideswipe", "front", "rear")


def _r(v, nd=2):
    return None if v is None or not math.isfinite(float(v)) else round(float(v), nd)


def json_scalar(v):
    """A debug value as JSON: ints and strings kept, floats rounded, anything else as None."""
    if isinstance(v, (bool, str)) or v is None:
        return v
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return _r(v, 3)
    return None


# --------------------------------------------------------------------------- collisions
def partner_kind(state: WorldState, actor_id: str) -> tuple[str, int | None]:
    """(partner kind, index in ``state.actors`` or None) of a collision's ``Infraction.actor``."""
    if actor_id.startswith("pole_"):
        return "pole", None
    if actor_id.startswith("building_"):
        return "building", None
    a = state.actors
    try:
        i = a.index(actor_id)
    except ValueError:
        return "unknown", None
    kind = int(a.kind[i])
    if a.parked[i]:
        return "parked_car", i
    if kind == ActorKind.PEDESTRIAN:
        return "pedestrian", i
    if kind in (ActorKind.MOTORCYCLE, ActorKind.BICYCLE):
        return "two_wheeler", i
    return ("truck_bus" if float(a.length[i]) >= TRUCK_BUS_LENGTH_M else "car"), i


def _contact_side(ex: float, ey: float, half_length: float, half_width: float) -> str:
    """The side of the ego's box facing a point of the ego frame (x forward, y left)."""
    if abs(ex) / max(half_length, 1e-6) >= abs(ey) / max(half_width, 1e-6):
        return "front" if ex >= 0 else "rear"
    return "left" if ey > 0 else "right"


def _nearest_on_polygon(poly: np.ndarray, x: float, y: float) -> tuple[float, float]:
    p = np.asarray(poly, np.float64)
    a, b = p, np.roll(p, -1, axis=0)
    ab = b - a
    t = np.clip(((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / np.maximum((ab ** 2).sum(1), 1e-12), 0.0, 1.0)
    q = a + t[:, None] * ab
    k = int(np.argmin((q[:, 0] - x) ** 2 + (q[:, 1] - y) ** 2))
    return float(q[k, 0]), float(q[k, 1])


def contact_point(state: WorldState, actor_id: str, static_map) -> tuple[float, float] | None:
    """The partner's point the ego touched, in world coordinates: an actor's or pole's centre, a building's nearest point."""
    if actor_id.startswith("pole_"):
        k = int(actor_id[5:])
        return float(static_map.poles[k, 0]), float(static_map.poles[k, 1])
    if actor_id.startswith("building_"):
        return _nearest_on_polygon(static_map.buildings[int(actor_id[9:])], state.ego.x, state.ego.y)
    try:
        i = state.actors.index(actor_id)
    except ValueError:
        return None
    return float(state.actors.x[i]), float(state.actors.y[i])


def geometry(contact: str, partner: str, rel_heading_deg: float | None) -> str:
    """Rear-end / hit from behind / side / head-on / sideswipe for a moving partner; the ego's side touched otherwise."""
    if partner in ("pole", "building", "pedestrian") or rel_heading_deg is None:
        return "front" if contact == "front" else "rear" if contact == "rear" else "side"
    d = abs(rel_heading_deg)
    if d <= 45.0:  # the same way
        return {"front": "rear_end", "rear": "hit_from_behind"}.get(contact, "sideswipe")
    if d >= 135.0:  # opposite ways
        return "head_on" if contact == "front" else "sideswipe"
    return "side"  # crossing: the ego's front into its side, or its front into the ego's side


def route_turn(plan, s: float) -> str:
    """``left``, ``right`` or ``straight``: the route's heading change from ``s - 10 m`` to ``s + 10 m``."""
    _, _, h0 = plan.point_at(max(s - TURN_WINDOW_M, 0.0))
    _, _, h1 = plan.point_at(s + TURN_WINDOW_M)
    d = math.degrees(wrap_angle(h1 - h0))
    return "left" if d > TURN_DEG else "right" if d < -TURN_DEG else "straight"


def collision_cause(state: WorldState, infraction: Infraction, plan, static_map, locator=None, route_s: float = 0.0,
                    debug: Sequence[tuple[WorldState, dict]] = ()) -> dict:
    """The cause of one collision infraction (module docstring), from the state at contact and the agent's last records."""
    ego = state.ego
    partner, i = partner_kind(state, infraction.actor)
    cause: dict = {"partner": partner, "partner_id": infraction.actor}
    point = contact_point(state, infraction.actor, static_map)
    rel = None
    if i is not None:
        a = state.actors
        rel = math.degrees(wrap_angle(float(a.yaw[i]) - ego.yaw))
        cause.update(partner_speed=_r(a.speed[i]), partner_length=_r(a.length[i]), partner_lane=a.lane[i],
                     relative_heading_deg=_r(rel, 1))
    contact = "front"
    if point is not None:
        ex, ey = ego.to_ego(point[0], point[1])
        contact = _contact_side(float(ex), float(ey), ego.length / 2, ego.width / 2)
        cause["partner_at_ego"] = [_r(ex), _r(ey)]  # the partner's contact point, ego frame (x forward, y left)
    hit = locator.nearest(ego.x, ego.y) if locator is not None else None
    in_junction = bool(hit.in_junction) if hit is not None else plan.span_at(route_s).lane.startswith(":")
    cause.update(geometry=geometry(contact, partner, rel), contact=contact, in_junction=in_junction,
                 route_turn=route_turn(plan, route_s), ego_speed=_r(ego.speed), ego_yaw_rate_deg_s=_r(math.degrees(ego.yaw_rate), 1),
                 ego_lane=hit.lane if hit is not None else "", route_s=_r(route_s, 1))
    said = decisions_before(debug, infraction.actor, state.time)
    if said:
        cause["agent"] = said
    return cause


# --------------------------------------------------------------------------- what the agent said before
def decisions_before(debug: Sequence[tuple[WorldState, dict]], partner_id: str, t: float) -> dict:
    """What the agent's debug records of the last :data:`DEBUG_WINDOW_S` before ``t`` say about the partner."""
    recs = [(s, d) for s, d in debug if t - s.time <= DEBUG_WINDOW_S + 1e-6]
    if not recs:
        return {}
    if "objects" in recs[-1][1] or "waypoints" in recs[-1][1]:
        return learner_said(recs, partner_id)
    if "hazard" in recs[-1][1]:
        return expert_said(recs, partner_id)
    return {"window_s": DEBUG_WINDOW_S, "records": len(recs)}


def _partner_xy(state: WorldState, partner_id: str) -> tuple[float, float] | None:
    try:
        i = state.actors.index(partner_id)
    except ValueError:
        return None
    ex, ey = state.ego.to_ego(state.actors.x[i], state.actors.y[i])
    return float(ex), float(ey)


def learner_said(recs: Sequence[tuple[WorldState, dict]], partner_id: str) -> dict:
    """Learner: was the partner in its object map near its true place, did its waypoints run through it, which rule
    set the speed (the controller's ``reason``), and did that rule cap the speed below what the waypoints asked."""
    nearest, through = [], []
    for state, d in recs:
        true = _partner_xy(state, partner_id)
        if true is None:
            continue
        objs = d.get("objects")
        if objs is not None and len(objs):
            nearest.append(float(np.min(np.hypot(np.asarray(objs.x) - true[0], np.asarray(objs.y) - true[1]))))
        else:
            nearest.append(math.inf)
        wp = np.asarray(d.get("waypoints", np.zeros((0, 2))), np.float64).reshape(-1, 2)
        through.append(bool(len(wp)) and float(np.min(np.hypot(wp[:, 0] - true[0], wp[:, 1] - true[1]))) <= PREDICTED_RADIUS_M)
    reasons = Counter(d.get("reason", "") for _, d in recs)
    last = recs[-1][1]
    capped = [d for _, d in recs if d.get("reason") in ("object", "red_light", "stop_sign")]
    out = {
        "window_s": DEBUG_WINDOW_S, "records": len(recs),
        # None: the partner is not an actor of the map (a pole, a building) or was never near enough to be in the state
        "partner_predicted": (min(nearest) <= PREDICTED_RADIUS_M) if nearest else None,
        "partner_predicted_share": _r(np.mean([n <= PREDICTED_RADIUS_M for n in nearest]), 3) if nearest else None,
        "nearest_object_m": {"min": _r(min(nearest)) if nearest else None, "last": _r(nearest[-1]) if nearest else None},
        "waypoints_through_partner": any(through),
        "reasons": dict(reasons.most_common()),
        "speed_capped": bool(capped), "capped_by": capped[-1]["reason"] if capped else "",
        "last": {k: json_scalar(last[k]) for k in ("reason", "desired_speed", "waypoint_speed", "conflict_distance", "n_objects",
                                               "red_light_prob") if k in last},
    }
    return out


def expert_said(recs: Sequence[tuple[WorldState, dict]], partner_id: str) -> dict:
    """Expert: its binding hazard at the last decision, and whether the partner was ever its binding actor."""
    last = recs[-1][1]
    return {"window_s": DEBUG_WINDOW_S, "records": len(recs), "hazard": last["hazard"], "hazard_actor": last["hazard_actor"],
            "hazard_distance": _r(last.get("hazard_distance")), "target_speed": _r(last.get("target_speed")),
            "partner_was_hazard": any(d.get("hazard_actor") == partner_id for _, d in recs)}


def collision_words(c: dict) -> str:
    """One line of a collision cause."""
    where = "in a junction" if c.get("in_junction") else "on a road"
    partner = f"a {c['partner'].replace('_', ' ')} ({c['partner_id']})"
    what = f"{partner} at the ego's {c['contact']}" if c["geometry"] in ("front", "side", "rear") \
        else f"{c['geometry'].replace('_', '-')} with {partner}"
    s = f"{what} {where}, route {c['route_turn']}, ego at {c['ego_speed']} m/s"
    a = c.get("agent", {})
    if "partner_predicted" in a:
        if a["partner_predicted"] is not None:
            s += f"; map {'had' if a['partner_predicted'] else 'missed'} it"
        s += f"; speed set by {a.get('last', {}).get('reason', '?')}"
    elif "hazard" in a:
        s += f"; expert's hazard {a['hazard']} {a['hazard_actor']}".rstrip()
    return s


def decision_summary(record: dict | None) -> dict | None:
    """The plain, JSON-able scalars of an agent's last debug record (its rule or hazard, its speeds)."""
    if not record:
        return None
    return {k: json_scalar(v) for k, v in record.items()
            if v is None or isinstance(v, (bool, str, int, float, np.floating, np.integer))}


# --------------------------------------------------------------------------- the queue ahead (SUMO)
def _leader(ls, vid: str, dist: float):
    lead = ls.vehicle.getLeader(vid, dist)
    if not lead or not lead[0]:
        return None
    return lead[0], float(lead[1])


def _waits_for(ls, head: str, route_signal: tuple | None = None) -> dict:
    """What the head of a queue (or the ego itself) waits for, as SUMO sees it; the ego's own light is its route's
    next signal (``route_signal``: tls id, link index, distance from its front, state) when given, for SUMO's
    next light follows the route SUMO holds for the ego, which the ego's free placement can cut short
    (``grid6_short_010``: the expert stood 180 s at a held red that ``getNextTLS`` did not return)."""
    now = ls.simulation.getTime()
    for tls, link, dist, st in [route_signal] if route_signal else ls.vehicle.getNextTLS(head)[:1]:
        if dist <= RED_LIGHT_NEAR_M and st in "rRuyY":
            return {"what": "red_light", "tls": tls, "link": int(link), "state": st, "distance_m": _r(dist, 1),
                    "program": ls.trafficlight.getProgram(tls), "phase": int(ls.trafficlight.getPhase(tls)),
                    "signal_state": ls.trafficlight.getRedYellowGreenState(tls),
                    "next_switch_s": _r(ls.trafficlight.getNextSwitch(tls) - now, 1),
                    **({"seen_from": "route"} if route_signal else {})}
    if ls.vehicle.getStopState(head) & 1:
        return {"what": "scheduled_stop"}
    hx, hy = ls.vehicle.getPosition(head)
    yaw = math.radians(90.0 - ls.vehicle.getAngle(head))
    for pid in ls.person.getIDList():
        px, py = ls.person.getPosition(pid)
        fwd = math.cos(yaw) * (px - hx) + math.sin(yaw) * (py - hy)
        side = -math.sin(yaw) * (px - hx) + math.cos(yaw) * (py - hy)
        if 0.0 <= fwd <= PEDESTRIAN_NEAR_M and abs(side) <= 4.0:
            return {"what": "pedestrian", "person": pid, "distance_m": _r(fwd, 1)}
    lane = ls.vehicle.getLaneID(head)
    to_end = ls.lane.getLength(lane) - ls.vehicle.getLanePosition(head) if lane else math.inf
    route, k = ls.vehicle.getRoute(head), ls.vehicle.getRouteIndex(head)
    if to_end <= LANE_END_NEAR_M and 0 <= k < len(route) - 1:
        nxt = route[k + 1]
        halting = int(ls.edge.getLastStepHaltingNumber(nxt))
        if halting:
            return {"what": "junction_exit_full", "exit_edge": nxt, "exit_halting": halting,
                    "exit_occupancy": _r(ls.edge.getLastStepOccupancy(nxt), 3),  # SUMO's last-step occupancy
                    "distance_to_junction_m": _r(to_end, 1)}
        return {"what": "junction", "distance_to_junction_m": _r(to_end, 1), "exit_edge": nxt}
    return {"what": "nothing_found"}


def _chain(ls, start: str, seen: set[str], first=ASK_SUMO) -> tuple[list[dict], str | None]:
    """The leaders from ``start`` on, each within ``QUEUE_GAP_M`` of the one behind, up to ``QUEUE_LOOKAHEAD_M``; and
    the vehicle of ``seen`` the chain ran into, if any (``seen`` grows by the chain). ``first``: ``start``'s own
    leader, (id, gap) or None, when known better than SUMO's ``getLeader`` (the ego's: :func:`sumo_queue`)."""
    chain, vid, ahead = [], start, 0.0
    while len(chain) < QUEUE_MAX_VEHICLES and ahead <= QUEUE_LOOKAHEAD_M:
        lead = first if vid == start and first is not ASK_SUMO else _leader(ls, vid, QUEUE_GAP_M)
        if lead is None or not -LEADER_OVERLAP_M <= lead[1] <= QUEUE_GAP_M:  # a "leader" behind it is none
            break
        if lead[0] in seen:
            return chain, lead[0]
        lid, gap = lead
        seen.add(lid)
        ahead += max(gap, 0.0) + ls.vehicle.getLength(lid)
        chain.append({"id": lid, "gap_m": _r(gap, 1), "speed": _r(ls.vehicle.getSpeed(lid)),
                      "waiting_s": _r(ls.vehicle.getWaitingTime(lid), 1), "lane": ls.vehicle.getLaneID(lid),
                      "vclass": ls.vehicle.getVehicleClass(lid)})
        vid = lid
    return chain, None


def _short(chain: list[dict]) -> list[dict]:
    return chain[:5] + chain[-1:] if len(chain) > 6 else chain


def _hazard_vehicle(ls, vid: str, ego_id: str, ttt: float | None) -> dict:
    """The vehicle the agent stood for, where SUMO's leader chain from the ego does not have it (another lane, a
    junction): its state, the chain ahead of it and what that chain's head waits for (``head_waiting_s``: the longer
    of its and the head's waiting); ``waits_on_ego`` when its chain runs back into the ego (the two wait for each
    other)."""
    ex, ey = ls.vehicle.getPosition(ego_id)
    hx, hy = ls.vehicle.getPosition(vid)
    chain, met = _chain(ls, vid, {vid, ego_id})
    head = chain[-1]["id"] if chain else vid
    head_wait = max(float(ls.vehicle.getWaitingTime(head)), float(ls.vehicle.getWaitingTime(vid)))
    return {"id": vid, "lane": ls.vehicle.getLaneID(vid), "vclass": ls.vehicle.getVehicleClass(vid),
            "speed": _r(ls.vehicle.getSpeed(vid)), "waiting_s": _r(ls.vehicle.getWaitingTime(vid), 1),
            "distance_m": _r(math.hypot(hx - ex, hy - ey), 1), "vehicles_ahead": len(chain), "chain": _short(chain),
            "head": head, "head_waits_for": _waits_for(ls, head), "head_waiting_s": _r(head_wait, 1),
            "waits_on_ego": met == ego_id, "jammed": ttt is not None and ttt > 0 and head_wait >= ttt}


def sumo_queue(ego_id: str = "ego", hazard_id: str = "", route_signal: tuple | None = None,
               ego_leader=ASK_SUMO) -> dict:
    """The queue ahead of the ego: the chain of leaders (``vehicle.getLeader`` from the ego, then from each leader, each
    within ``QUEUE_GAP_M`` of the one behind, up to ``QUEUE_LOOKAHEAD_M``), what its head (the ego when none)
    waits for and whether SUMO deems it jammed: the head's waiting time reaches ``--time-to-teleport`` (SUMO's
    grid-lock rule) or vehicles were teleported so far. ``hazard_id``, the vehicle the agent last stood for (the
    expert's binding hazard), when it is a SUMO vehicle outside that chain: its own state and queue
    (``hazard_vehicle``). ``route_signal``: the ego's next signal on its route (:func:`_waits_for`); ``ego_leader``:
    the ego's leader, (id, gap) or None, from its route (``runner.route_leader``): SUMO's ``getLeader`` for the
    freely placed ego returned a car 214 m behind it and missed one standing 23 m ahead on its lane. Needs the
    running libsumo session."""
    from pipelines.world.sumo_import import libsumo

    ls = libsumo()
    chain, _ = _chain(ls, ego_id, {ego_id}, ego_leader)
    head = chain[-1]["id"] if chain else ego_id
    try:
        ttt = float(ls.simulation.getOption("time-to-teleport"))
    except Exception:  # noqa: BLE001 - an older SUMO without getOption
        ttt = None
    teleports = None
    try:
        teleports = int(float(ls.simulation.getParameter("", "stats.teleports.total")))
    except Exception:  # noqa: BLE001
        pass
    head_wait = float(ls.vehicle.getWaitingTime(head)) if chain else None
    jammed = bool(chain) and ttt is not None and ttt > 0 and head_wait is not None and head_wait >= ttt
    out = {"vehicles_ahead": len(chain), "chain": _short(chain),
           "head": head if chain else "", "head_waits_for": _waits_for(ls, head, None if chain else route_signal),
           **({"ego_waits_for": _waits_for(ls, ego_id, route_signal)} if chain else {}),  # its own light, behind the queue
           "jam": {"head_waiting_s": _r(head_wait, 1), "time_to_teleport_s": ttt, "teleports_so_far": teleports,
                   "jammed": jammed or bool(teleports)}}
    if hazard_id and hazard_id != ego_id and all(c["id"] != hazard_id for c in chain) \
            and hazard_id in ls.vehicle.getIDList():
        out["hazard_vehicle"] = _hazard_vehicle(ls, hazard_id, ego_id, ttt)
    return out


def _waits_words(w: dict) -> str:
    """What a queue's head waits for (:func:`_waits_for`), in words."""
    if w["what"] == "red_light":
        return f"red light {w['tls']} (link {w['link']}, program {w['program']!r}, phase {w['phase']})"
    if w["what"] == "junction_exit_full":
        return f"a junction whose exit {w['exit_edge']} is full ({w['exit_halting']} halting)"
    if w["what"] == "pedestrian":
        return f"pedestrian {w['person']}"
    if w["what"] == "nothing_found":
        return "nothing SUMO shows (no light, stop, pedestrian or full exit)"
    return w["what"].replace("_", " ")


def hazard_vehicle_words(h: dict) -> str:
    """The vehicle the agent stood for (``sumo_queue``'s ``hazard_vehicle``), in words."""
    line = f"the vehicle it stood for, {h['id']} ({h['lane']}, {h['speed']} m/s, waiting {h['waiting_s']} s, " \
           f"{h['distance_m']} m away)"
    if h["waits_on_ego"]:
        return line + ", waits in turn for the ego"
    if h["vehicles_ahead"]:
        line += f", stands {h['vehicles_ahead']} vehicle(s) behind {h['head']}, which waits for"
    else:
        line += ", waits for"
    return line + f" {_waits_words(h['head_waits_for'])}" + ("; SUMO deems that queue jammed" if h["jammed"] else "")


def queue_words(q: dict) -> str:
    """One line of a queue: its length, its head and what it waits for (and the vehicle the agent stood for)."""
    w = q["head_waits_for"]
    what = _waits_words(w)
    hazard = f"; {hazard_vehicle_words(q['hazard_vehicle'])}" if q.get("hazard_vehicle") else ""
    if w["what"] == "nothing_found" and not q["vehicles_ahead"]:
        return "nothing in the ego's way that SUMO shows (no queue, light, stop, pedestrian or full exit)" + \
            (hazard or ": the agent stood of its own accord")
    own = q.get("ego_waits_for", {})
    if own.get("what") == "red_light":
        own_words = f"the ego waits at red light {own['tls']} (link {own['link']}, program {own['program']!r}); beyond it "
    elif own.get("what") == "junction_exit_full":
        own_words = f"the ego waits at a junction whose exit {own['exit_edge']} is full; "
    else:
        own_words = ""
    head = q["chain"][-1] if q["chain"] and q["chain"][-1]["id"] == q["head"] else {}
    state = f" ({head['speed']} m/s, waiting {head['waiting_s']} s)" if head else ""
    who = f"{own_words}{q['vehicles_ahead']} vehicle(s) ahead in a queue, its head {q['head']}{state} waiting for {what}" \
        if q["vehicles_ahead"] else f"no queue ahead; the ego faces {what}"
    return who + ("; SUMO deems it jammed" if q["jam"]["jammed"] else "") + hazard


# --------------------------------------------------------------------------- early ends
def crash_message(text: str) -> str:
    """An error's text as one line: each attempt's first line, the wrappers the worker and the retries add
    (``WorkerFailed: RuntimeError: ...``) and the traceback dropped, repeated attempts said once."""
    text = str(text)
    m = re.match(r"(simulation failed \d+ time\(s\): )", text)
    prefix = m.group(1) if m else ""
    parts = []
    for attempt in text[len(prefix):].split(" | "):
        lines = [ln.strip() for ln in attempt.splitlines() if ln.strip()]
        if not lines:
            continue
        line = lines[0]
        stripped = True
        while stripped:
            stripped = False
            for wrapper in _WRAPPERS:
                if line.startswith(wrapper) and len(line) > len(wrapper):
                    line, stripped = line[len(wrapper):], True
        if line not in parts:
            parts.append(line)
    return prefix + " | ".join(parts)


def end_cause(end: str, state: WorldState | None, *, rc: float, route_s: float = 0.0, failure: str = "",
              standing_s: float | None = None, queue: dict | None = None, last_decision: dict | None = None,
              held: dict[str, float] | None = None, out_of_route_m: float | None = None,
              collisions: Sequence[dict] = ()) -> dict:
    """The fields and words of how a route that did not complete ended (empty for a completed route)."""
    if end in (END_COMPLETED, ""):
        return {}
    out: dict = {"end": end, "route_completion": _r(rc)}
    if state is not None:
        out.update(time=_r(state.time, 1), x=_r(state.ego.x), y=_r(state.ego.y), ego_speed=_r(state.ego.speed),
                   route_s=_r(route_s, 1))
    if standing_s is not None:
        out["standing_s"] = _r(standing_s, 1)
    if last_decision:
        out["agent_last"] = last_decision
    if held and standing_s is not None:  # what held the agent through its last standstill, most first
        out["agent_while_standing_s"] = {k: _r(v, 1) for k, v in sorted(held.items(), key=lambda kv: -kv[1])}
    if queue is not None:
        out["queue"] = queue
    if collisions:
        out["collisions_before"] = len(collisions)
    words = {END_BLOCKED: "blocked", END_TIMEOUT: "timed out", END_ROUTE_DEVIATION: "left the route",
             END_AGENT_ERROR: "the agent crashed", END_SIMULATION_ERROR: "the simulation crashed"}.get(end, end)
    line = f"{words} at {out['route_completion']} % of the route"
    if end in (END_AGENT_ERROR, END_SIMULATION_ERROR):
        out["message"] = crash_message(failure)
        line += f": {out['message']}"
    if end == END_ROUTE_DEVIATION and out_of_route_m is not None:
        out["out_of_route_m"] = _r(out_of_route_m, 1)
    if standing_s is not None and end in (END_BLOCKED, END_TIMEOUT) and standing_s > 1.0:
        line += f", standing {out['standing_s']} s"
    standing = standing_s is not None and standing_s >= QUEUE_WORDS_STANDING_S
    if queue is not None and "error" not in queue and (end == END_BLOCKED or end == END_TIMEOUT and standing):
        line += f"; {queue_words(queue)}"
    if last_decision and "hazard" in last_decision:
        line += f"; the expert's binding hazard {last_decision['hazard']} {last_decision.get('hazard_actor', '')}".rstrip()
    elif last_decision and "reason" in last_decision:
        line += f"; the controller's rule {last_decision['reason']}"
    if out.get("agent_while_standing_s"):
        line += " (while standing: " + ", ".join(f"{k} {v} s" for k, v in list(out["agent_while_standing_s"].items())[:3]) + ")"
    if collisions:
        line += f"; after {len(collisions)} collision(s), the last: {collision_words(collisions[-1])}"
    out["summary"] = line
    return out
