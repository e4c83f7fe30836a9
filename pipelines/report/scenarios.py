"""The scenario suite's table: per scenario and route set the leaderboard row of a policy, and every route that
did not complete or had an infraction, with what the results say of it (its end; the causes the runner records:
``meta.end_cause`` and ``meta.collisions``, :mod:`pipelines.leaderboard.explain`).

Reads what ``flows.evaluate --scenario`` wrote (``<eval root>/<town>/leaderboard.json`` and each route set's
``results.json``); writes nothing itself (``flows.scenarios`` does).
"""

from __future__ import annotations

import json
from pathlib import Path

COLS = ("DS", "RC", "IS", "km_driven", "routes", "vehicles_mean", "vehicles_max", "persons_mean", "persons_max",
        "per_km_collisions_pedestrian", "per_km_collisions_vehicle", "per_km_collisions_layout", "per_km_red_light",
        "per_km_stop_infraction", "per_km_outside_route_lanes", "per_km_route_dev", "per_km_route_timeout",
        "per_km_vehicle_blocked")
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
        rows.append({"scenario": town, "traffic": board.get("scenario", {}).get("traffic", "?"), "agent": agent,
                     "route_set": r["route_set"], **{c: r.get(c) for c in COLS}})
        doc = json.loads((Path(eval_root) / town / agent / r["route_set"] / "results.json").read_text())
        for rec in doc["_checkpoint"]["records"]:
            hits = _collision_causes(rec)
            for kind, msgs in rec["infractions"].items():
                why = iter(hits.get(kind, []))
                for m in msgs:
                    events.append({"scenario": town, "route_set": r["route_set"], "route_id": rec["route_id"],
                                   "kind": kind, "message": m, "cause": next(why, "")})
            if rec["status"] != "Completed":
                events.append({"scenario": town, "route_set": r["route_set"], "route_id": rec["route_id"],
                               "kind": "status", "message": rec["status"], "cause": _cause(rec)})
    return rows, events


def suite_markdown(rows: list[dict], events: list[dict], left_out: dict[str, str], wall_s: dict[str, float]) -> str:
    """The suite as Markdown: one row per scenario and route set, then every event, then what was left out and why."""
    lines = ["| scenario | set | routes | DS | RC | IS | km | vehicles (mean) | wall s |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['scenario']} | {r['route_set']} | {int(r['routes'] or 0)} | {r['DS']:.2f} | {r['RC']:.2f} | "
                     f"{r['IS']:.3f} | {r['km_driven']:.2f} | {(r['vehicles_mean'] or 0):.1f} | "
                     f"{wall_s.get(r['scenario'], float('nan')):.0f} |")
    if events:
        lines += ["", "| scenario | route | what | message | cause |", "|---|---|---|---|---|"]
        lines += [f"| {e['scenario']} | {e['route_id']} | {e['kind']} | {e['message'][:160]} | {e['cause'][:200]} |"
                  for e in events]
    if left_out:
        lines += ["", "Left out (no car traffic to drive among):", ""]
        lines += [f"- `{cfg}`: {why}" for cfg, why in sorted(left_out.items())]
    return "\n".join(lines) + "\n"
