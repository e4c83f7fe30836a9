"""Leaderboard 1.0 scoring: route records, the global record, per-km rates, the results JSON layout.

Per route (``StatisticsManager.compute_route_statistics``): ``score_route`` = RC in
percent (100 when the goal was reached), ``score_penalty`` = IS, the product of one
multiplier per infraction (pedestrian 0.50, vehicle 0.60, layout 0.65, red light
0.70, stop sign 0.80) and ``1 - pct/100`` for the outside-route-lanes share,
``score_composed`` = DS = RC * IS.

Globally: the means over routes (and the sample standard deviations, as leaderboard
2.0 writes them); per-km rates pooled over routes as leaderboard 2.0 does
(``sum(count) / sum(RC/100 * km)``, docs/design.md, section 'Leaderboard rules'), and next to them, labelled,
the leaderboard 1.0 code's figure (``sum(count / max(RC * km, 0.001))`` with RC in
percent: a factor of 100 off).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from pipelines.files import atomic_path
from pipelines.leaderboard.outcome import (
    END_AGENT_ERROR, END_BLOCKED, END_ROUTE_DEVIATION, END_SIMULATION_ERROR, END_TIMEOUT, INFRACTION_KEYS, RouteOutcome,
)

PENALTY = {
    "collisions_pedestrian": 0.50,
    "collisions_vehicle": 0.60,
    "collisions_layout": 0.65,
    "red_light": 0.70,
    "stop_infraction": 0.80,
}

# leaderboard 1.0 labels of the ``values`` array, in its order
LABELS = ["Avg. driving score", "Avg. route completion", "Avg. infraction penalty", "Collisions with pedestrians",
          "Collisions with vehicles", "Collisions with layout", "Red lights infractions", "Stop sign infractions",
          "Off-road infractions", "Route deviations", "Route timeouts", "Agent blocked"]

_FAILURE = {
    END_TIMEOUT: "Agent timed out",
    END_ROUTE_DEVIATION: "Agent deviated from the route",
    END_BLOCKED: "Agent got blocked",
    END_AGENT_ERROR: "Agent crashed",
    END_SIMULATION_ERROR: "Simulation crashed",
}

SCORE_KEYS = ("score_route", "score_penalty", "score_composed")


def infraction_penalty(outcome: RouteOutcome) -> float:
    """IS of one route: multipliers compose by product, one factor per infraction event."""
    penalty = 1.0
    for inf in outcome.infractions:
        if inf.kind in PENALTY:
            penalty *= PENALTY[inf.kind]
        elif inf.kind == "outside_route_lanes":
            penalty *= 1.0 - inf.value / 100.0
    return penalty


def route_record(outcome: RouteOutcome, index: int) -> dict:
    """The leaderboard 1.0 RouteRecord of one route, as a dict."""
    infractions = {k: [] for k in INFRACTION_KEYS}
    for inf in outcome.infractions:
        infractions[inf.kind].append(inf.message)
    score_route = 100.0 if outcome.target_reached else float(outcome.route_completion)
    score_penalty = infraction_penalty(outcome)
    if outcome.target_reached and outcome.end not in (END_AGENT_ERROR, END_SIMULATION_ERROR):
        status = "Completed"
    else:
        failure = _FAILURE.get(outcome.end, "")
        status = "Failed" + (f" - {failure}" if failure else "")
    meta = {
        "duration_system": outcome.duration_system,
        "duration_game": outcome.duration_game,
        "route_length": outcome.length_m,
        "town": outcome.town,
        "kind": outcome.kind,
        "end": outcome.end,
        "outside_lanes_pct": outcome.outside_lanes_pct,
        **outcome.meta,
    }
    if outcome.failure_reason:
        meta["failure_reason"] = outcome.failure_reason
    causes = outcome.collision_causes()
    if causes:  # why each collision happened (pipelines.leaderboard.explain); the infraction messages stay 1.0's
        meta["collisions"] = causes
    if outcome.explanation:  # how a route that did not complete ended
        meta["end_cause"] = outcome.explanation
    return {
        "route_id": outcome.route_id,
        "index": index,
        "status": status,
        "infractions": infractions,
        "scores": {"score_route": score_route, "score_penalty": score_penalty,
                   "score_composed": max(score_route * score_penalty, 0.0)},
        "meta": meta,
    }


def km_driven(records: list[dict]) -> float:
    """sum(RC/100 * route km): the distance the per-km rates divide by (leaderboard 2.0)."""
    return float(sum(r["scores"]["score_route"] / 100.0 * r["meta"]["route_length"] / 1000.0 for r in records))


def per_km_pooled(records: list[dict]) -> dict[str, float]:
    """Total count of each infraction over all routes / total km driven (floored at 1 m, as 2.0 does)."""
    km = max(km_driven(records), 0.001)
    return {k: sum(len(r["infractions"][k]) for r in records) / km for k in INFRACTION_KEYS}


def per_km_lb1_formula(records: list[dict]) -> dict[str, float]:
    """The leaderboard 1.0 code's rates: sum over routes of count / max(RC[%] * km, 0.001). Labelled, not the headline."""
    out = {k: 0.0 for k in INFRACTION_KEYS}
    for r in records:
        km = max(r["scores"]["score_route"] * r["meta"]["route_length"] / 1000.0, 0.001)
        for k in INFRACTION_KEYS:
            out[k] += len(r["infractions"][k]) / km
    return out


def global_record(records: list[dict], total_routes: int | None = None) -> dict:
    """Means (and sample std) of the scores over routes, per-km rates, failed routes listed in meta.exceptions."""
    n = total_routes if total_routes is not None else len(records)
    if n <= 0:
        raise ValueError("no routes to score")
    scores = {k: sum(r["scores"][k] for r in records) / n for k in SCORE_KEYS}
    # one route: the string "NaN", as leaderboard 1.0 writes it (a spread of one route is undefined, not 0)
    std = {k: (float(np.std([r["scores"][k] for r in records], ddof=1)) if len(records) > 1 else "NaN") for k in SCORE_KEYS}
    meta = {
        "total_routes": n,
        "km_driven": km_driven(records),
        "total_length_km": sum(r["meta"]["route_length"] for r in records) / 1000.0,
        "per_km_formula": "pooled: sum(count) / sum(RC/100 * route_km) (leaderboard 2.0)",
        "infractions_per_km_lb1_formula": per_km_lb1_formula(records),
        "infraction_counts": {k: sum(len(r["infractions"][k]) for r in records) for k in INFRACTION_KEYS},
    }
    status = "Completed"
    exceptions = [(r["route_id"], r["index"], r["status"]) for r in records if r["status"] != "Completed"]
    if exceptions:
        status = "Failed"
        meta["exceptions"] = exceptions
    return {"route_id": -1, "index": -1, "status": status, "infractions": per_km_pooled(records),
            "scores": scores, "scores_std_dev": std, "meta": meta}


def results_document(records: list[dict], total_routes: int, sensors: list[str] | None = None,
                     agent: str = "", town: str = "", route_set: str = "") -> dict:
    """The leaderboard 1.0 results file (``_checkpoint`` with ``global_record``, ``records``, ``progress``)."""
    doc = {
        "sensors": sensors or [],
        "values": [],
        "labels": [],
        "entry_status": "",
        "eligible": "",
        "_checkpoint": {"progress": [len(records), total_routes], "records": records, "global_record": {}},
        "cfd": {"agent": agent, "town": town, "route_set": route_set},
    }
    if not records:
        doc["entry_status"] = "Started"
        return doc
    g = global_record(records, total_routes)
    doc["_checkpoint"]["global_record"] = g
    inf = g["infractions"]
    doc["values"] = [f"{v:.3f}" for v in (g["scores"]["score_composed"], g["scores"]["score_route"], g["scores"]["score_penalty"],
                                          *(inf[k] for k in ("collisions_pedestrian", "collisions_vehicle", "collisions_layout",
                                                             "red_light", "stop_infraction", "outside_route_lanes",
                                                             "route_dev", "route_timeout", "vehicle_blocked")))]
    doc["labels"] = list(LABELS)
    if len(records) != total_routes:
        doc["entry_status"], doc["eligible"] = "Finished with missing data", False
    else:
        doc["entry_status"] = "Finished with agent errors" if any("Agent" in r["status"] for r in records) else "Finished"
        doc["eligible"] = True
    return doc


def summary_row(doc: dict) -> dict[str, float]:
    """Flat figures of a results document: DS/RC/IS means and std, per-km rates (the MLflow metrics)."""
    g = doc["_checkpoint"]["global_record"]
    row = {"DS": g["scores"]["score_composed"], "RC": g["scores"]["score_route"], "IS": g["scores"]["score_penalty"],
           "DS_std": float(g["scores_std_dev"]["score_composed"]), "RC_std": float(g["scores_std_dev"]["score_route"]),
           "IS_std": float(g["scores_std_dev"]["score_penalty"]), "km_driven": g["meta"]["km_driven"],
           "routes": float(len(doc["_checkpoint"]["records"]))}
    for k, v in g["infractions"].items():
        row[f"per_km_{k}"] = float(v)
    for k, v in g["meta"]["infractions_per_km_lb1_formula"].items():
        row[f"lb1_formula_per_km_{k}"] = float(v)
    return row


def routes_table(records: list[dict], agent: str):
    """One row per route (polars DataFrame): scores, counts per infraction, length, status, durations."""
    import polars as pl

    rows = []
    for r in records:
        m = r["meta"]
        rows.append({
            "agent": agent, "route_id": str(r["route_id"]), "town": m.get("town", ""), "kind": m.get("kind", ""),
            "status": r["status"], "end": m.get("end", ""), "failure_reason": m.get("failure_reason", ""),
            "end_cause": m.get("end_cause", {}).get("summary", ""),
            "DS": float(r["scores"]["score_composed"]), "RC": float(r["scores"]["score_route"]),
            "IS": float(r["scores"]["score_penalty"]), "route_length_m": float(m["route_length"]),
            "km_driven": float(r["scores"]["score_route"] / 100.0 * m["route_length"] / 1000.0),
            "outside_lanes_pct": float(m.get("outside_lanes_pct", 0.0)),
            "duration_game_s": float(m.get("duration_game", 0.0)), "duration_system_s": float(m.get("duration_system", 0.0)),
            **{f"n_{k}": len(r["infractions"][k]) for k in INFRACTION_KEYS},
        })
    return pl.DataFrame(rows, schema=ROUTES_TABLE_SCHEMA)


def _routes_schema():
    import polars as pl

    cols = {"agent": pl.String, "route_id": pl.String, "town": pl.String, "kind": pl.String, "status": pl.String,
            "end": pl.String, "failure_reason": pl.String, "end_cause": pl.String, "DS": pl.Float64, "RC": pl.Float64, "IS": pl.Float64,
            "route_length_m": pl.Float64, "km_driven": pl.Float64, "outside_lanes_pct": pl.Float64,
            "duration_game_s": pl.Float64, "duration_system_s": pl.Float64}
    cols.update({f"n_{k}": pl.Int64 for k in INFRACTION_KEYS})
    return cols


ROUTES_TABLE_SCHEMA = _routes_schema()


def write_json_atomic(path: Path, doc: dict) -> None:
    """Write a results document atomically (numpy scalars as plain numbers)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(doc, indent=2, default=_json_default))


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    raise TypeError(f"cannot write {type(o).__name__} to JSON")


# --------------------------------------------------------------------------- a route set's records, the leaderboard rows
def crashed_outcome(route, reason: str) -> RouteOutcome:
    """The outcome of a route whose simulation failed every attempt: "Failed - Simulation crashed", no score.

    ``failure_reason`` is the error in one line (:func:`pipelines.leaderboard.explain.crash_message`); the
    explanation keeps the first attempt's full text (its traceback) as ``detail``."""
    from pipelines.leaderboard.explain import crash_message, end_cause

    explanation = end_cause(END_SIMULATION_ERROR, None, rc=0.0, failure=reason)
    explanation["detail"] = str(reason)[:4000]
    return RouteOutcome(route.id, route.town, route.kind, float(route.length_m), [], 0.0, False, END_SIMULATION_ERROR, 0.0,
                        failure_reason=crash_message(reason), explanation=explanation)


def set_records(outcomes: list[dict]) -> list[dict]:
    """The route records of one route set, in its order, from the routes' outcomes (``RouteOutcome.to_json``)."""
    return [route_record(RouteOutcome.from_json(o), i) for i, o in enumerate(outcomes)]


def population_row(records: list[dict]) -> dict:
    """Mean and max over the routes of the town's vehicles and persons during each run (sampled every second)."""
    pops = [r["meta"]["population"] for r in records if "population" in r["meta"]]
    if not pops:
        return {}
    return {f"{k}_{stat}": float(max(p[k][stat] for p in pops) if stat == "max" else sum(p[k][stat] for p in pops) / len(pops))
            for k in ("vehicles", "persons") for stat in ("mean", "max")}


def leaderboard_row(doc: dict, records: list[dict], extra: dict | None = None) -> dict:
    """One leaderboard row: the agent, town and route set of a results document, its figures and populations."""
    cfd = doc["cfd"]
    return {"agent": cfd["agent"], "town": cfd["town"], "route_set": cfd["route_set"], **summary_row(doc),
            **population_row(records), **(extra or {})}


PER_KM_NOTE = "pooled over routes: sum(count) / sum(RC/100 * km) (leaderboard 2.0); lb1_formula_* is the 1.0 code's"


def leaderboard(town: str, rows: list[dict], previous: list[dict] | None = None, scenario: dict | None = None) -> dict:
    """The town's leaderboard: ``rows``, after the ``previous`` rows of agents / route sets they do not replace."""
    done = {(r["agent"], r["route_set"]) for r in rows}
    kept = [r for r in previous or [] if (r["agent"], r["route_set"]) not in done]
    return {"town": town, "rows": kept + rows, "per_km": PER_KM_NOTE, **({"scenario": scenario} if scenario else {})}
