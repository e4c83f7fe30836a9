"""The scenario suite's table: per scenario and route set the leaderboard row of a policy, and every route that
did not complete or had an infraction, with what the results say of it (its end; the causes the runner records:
``meta.end_cause`` and ``meta.collisions``, :mod:`pipelines.leaderboard.explain`).

Reads what ``flows.evaluate --scenario`` wrote (``<eval root>/<town>/leaderboard.json`` and each route set's
``results.json``); writes nothing itself (``flows.scenarios`` does).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

COLS = ("DS", "RC", "IS", "km_driven", "routes", "vehicles_mean", "vehicles_max", "persons_mean", "persons_max",
        "per_km_collisions_pedestrian", "per_km_collisions_vehicle", "per_km_collisions_layout", "per_km_red_light",
        "per_km_stop_infraction", "per_km_outside_route_lanes", "per_km_route_dev", "per_km_route_timeout",
        "per_km_vehicle_blocked")
HELD_RED_S = 120.0  # a red held this long is a game's held signal: no real cycle keeps a queue that long


def scenario_block(rec: dict) -> str | None:
    """Why a route that ended blocked or timed out was stopped by the scenario itself, in words; None when the
    policy's own (or the route did not end so). Read from the runner's ``meta.end_cause.queue``
    (:func:`pipelines.leaderboard.explain.sumo_queue`): a queue whose head waits at a red held longer than
    ``HELD_RED_S``, a queue SUMO deems jammed, a junction whose exit the queue's own traffic fills, a
    vehicle of the scenario stopped on schedule in the ego's lane; and the same of the vehicle the agent stood for
    where SUMO's chain from the ego misses it (``hazard_vehicle``), unless that vehicle waits for the ego; and a
    route the session could not start because the scenario's vehicles covered its start (``World.start``)."""
    cause = rec.get("meta", {}).get("end_cause") or {}
    refused = re.search(r"its start stayed (covered|in the way) for (\d+) s (?:by|of) (\w+) '([^']+)'",
                        cause.get("message", ""))
    if cause.get("end") == "simulation_error" and refused:  # World.start refused it: the scenario's traffic was there
        how = "covered" if refused.group(1) == "covered" else "ran through"
        return f"the scenario's traffic {how} the route's start for {refused.group(2)} s ({refused.group(4)})"
    q = cause.get("queue")
    if cause.get("end") not in ("vehicle_blocked", "route_timeout") or not q:
        return None
    ahead = q.get("vehicles_ahead", 0)
    head = q["chain"][-1] if q.get("chain") and q["chain"][-1].get("id") == q.get("head") else {}
    queued = "a vehicle of the scenario stands on its schedule ahead of the ego"
    if ahead:
        why = (_held_by_scenario("the queue's head", q.get("head_waits_for", {}), float(head.get("waiting_s") or 0.0),
                                 queued)
               or _held_by_scenario("the ego", q.get("ego_waits_for", {}), 0.0, queued))
    else:  # the ego heads the queue: only a held red is the scenario's
        why = _held_by_scenario("the ego", q.get("head_waits_for", {}), 0.0, red_only=True)
    if why:
        return why
    if ahead and q.get("jam", {}).get("jammed"):
        return f"a queue of {ahead} vehicle(s) ahead that SUMO deems jammed (the scenario's own grid-lock)"
    h = q.get("hazard_vehicle")
    if h and not h.get("waits_on_ego"):
        who = f"the vehicle it stood for ({h.get('id')})"
        why = _held_by_scenario(who, h.get("head_waits_for", {}), float(h.get("head_waiting_s") or 0.0),
                                f"{who} stands on its schedule")
        if why:
            return why
        if h.get("jammed"):
            return f"{who} stands in a queue SUMO deems jammed (the scenario's own grid-lock)"
    return None


def _held_by_scenario(who: str, waits: dict, head_waiting_s: float, on_schedule: str = "",
                      red_only: bool = False) -> str | None:
    """Why ``who`` waits for the scenario itself, from what it waits for (``explain._waits_for``): a red held longer
    than ``HELD_RED_S`` (by its next switch, or by how long the queue's head has waited at it), a junction whose exit
    the scenario's traffic fills, a scheduled stop (said as ``on_schedule``); None otherwise (``red_only``: the red
    rule alone)."""
    what = waits.get("what")
    if what == "red_light":
        held = max(float(waits.get("next_switch_s") or 0.0), head_waiting_s)
        if held > HELD_RED_S:
            return f"{who} waits at red light {waits.get('tls')} held {held:.0f} s by the scenario"
    elif red_only:
        return None
    elif what == "junction_exit_full":
        return f"{who} waits at a junction whose exit {waits.get('exit_edge')} the scenario's traffic fills"
    elif what == "scheduled_stop":
        return on_schedule
    return None


def _cause(rec: dict) -> str:
    """Why a route did not complete: its ``meta.end_cause`` summary (``pipelines.leaderboard.explain``)."""
    return (rec.get("meta", {}).get("end_cause") or {}).get("summary", "")


def _collision_causes(rec: dict) -> dict[str, list[str]]:
    """Each collision kind's causes in words, in the order of its messages (``meta.collisions``)."""
    from pipelines.leaderboard.explain import collision_words

    out: dict[str, list[str]] = {}
    for c in rec.get("meta", {}).get("collisions", []):
        out.setdefault(c["kind"], []).append(collision_words(c))
    return out


def rows_of(eval_root: Path, town: str, agent: str) -> tuple[list[dict], list[dict]]:
    """The leaderboard rows of ``agent`` in ``town`` (a scenario evaluated into ``eval_root``) and its events:
    every infraction and every route that did not complete, one dict each."""
    board = json.loads((Path(eval_root) / town / "leaderboard.json").read_text())
    rows, events = [], []
    for r in board["rows"]:
        if r["agent"] != agent:
            continue
        doc = json.loads((Path(eval_root) / town / agent / r["route_set"] / "results.json").read_text())
        records = doc["_checkpoint"]["records"]
        apart = {rec["route_id"]: scenario_block(rec) for rec in records}
        own = [float(rec["scores"]["score_composed"]) for rec in records if apart[rec["route_id"]] is None]
        rows.append({"scenario": town, "traffic": board.get("scenario", {}).get("traffic", "?"), "agent": agent,
                     "route_set": r["route_set"], **{c: r.get(c) for c in COLS},
                     "routes_scenario_blocked": sum(v is not None for v in apart.values()),
                     "DS_own_routes": sum(own) / len(own) if own else None,
                     # each route's own wall time, summed: true of a suite resumed shard by shard too
                     "route_wall_s": round(sum(float(rec.get("meta", {}).get("duration_system", 0.0)) for rec in records), 1)})
        for rec in records:
            hits = _collision_causes(rec)
            for kind, msgs in rec["infractions"].items():
                why = iter(hits.get(kind, []))
                for m in msgs:
                    events.append({"scenario": town, "route_set": r["route_set"], "route_id": rec["route_id"],
                                   "kind": kind, "message": m, "cause": next(why, ""), "scenario_block": None})
            if rec["status"] != "Completed":
                events.append({"scenario": town, "route_set": r["route_set"], "route_id": rec["route_id"],
                               "kind": "status", "message": rec["status"], "cause": _cause(rec),
                               "scenario_block": apart[rec["route_id"]]})
    return rows, events


def suite_markdown(rows: list[dict], events: list[dict], left_out: dict[str, str]) -> str:
    """The suite as Markdown: one row per scenario and route set (with the routes the scenario itself blocked counted
    apart: :func:`scenario_block`), then every event, then what was left out and why."""
    lines = ["| scenario | set | routes | DS | RC | IS | km | vehicles (mean) | blocked by the scenario | DS of the rest | "
             "route wall s |", "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        rest = r.get("DS_own_routes")
        lines.append(f"| {r['scenario']} | {r['route_set']} | {int(r['routes'] or 0)} | {r['DS']:.2f} | {r['RC']:.2f} | "
                     f"{r['IS']:.3f} | {r['km_driven']:.2f} | {(r['vehicles_mean'] or 0):.1f} | "
                     f"{r.get('routes_scenario_blocked', 0)} | {'-' if rest is None else f'{rest:.2f}'} | "
                     f"{r.get('route_wall_s', float('nan')):.0f} |")
    if events:
        lines += ["", "| scenario | route | what | message | cause | counted apart |", "|---|---|---|---|---|---|"]
        lines += [f"| {e['scenario']} | {e['route_id']} | {e['kind']} | {e['message'][:160]} | {e['cause'][:200]} | "
                  f"{e.get('scenario_block') or ''} |" for e in events]
    if left_out:
        lines += ["", "Left out (no car traffic to drive among):", ""]
        lines += [f"- `{cfg}`: {why}" for cfg, why in sorted(left_out.items())]
    return "\n".join(lines) + "\n"
