"""The scenario suite (flows.scenarios): its table from what flows.evaluate writes, and its input errors."""

from __future__ import annotations

import json

import pytest


def _eval_dir(root, town: str) -> None:
    """What flows.evaluate writes for one agent and route set: the leaderboard and the set's results."""
    row = {"agent": "expert", "route_set": "tiny", "DS": 50.0, "RC": 50.0, "IS": 1.0, "km_driven": 0.4, "routes": 2,
           "vehicles_mean": 12.0}
    (root / town / "expert" / "tiny").mkdir(parents=True)
    (root / town / "leaderboard.json").write_text(json.dumps({"town": town, "rows": [row],
                                                              "scenario": {"traffic": "scenario"}}))
    records = [{"route_id": f"{town}_tiny_000", "status": "Completed", "infractions": {"red_light": []},
                "scores": {"score_composed": 100.0}, "meta": {"duration_system": 8.2}},
               {"route_id": f"{town}_tiny_001", "status": "Failed - Agent got blocked", "scores": {"score_composed": 0.0},
                "infractions": {"vehicle_blocked": ["Agent got blocked at (1, 2)"]},
                "meta": {"duration_system": 4.1,
                         "end_cause": {"end": "vehicle_blocked", "summary": "queue of 3 behind a red light of tls J1"}}}]
    (root / town / "expert" / "tiny" / "results.json").write_text(json.dumps({"_checkpoint": {"records": records}}))


def test_rows_events_and_markdown_from_the_evaluations(tmp_path):
    from pipelines.report.scenarios import rows_of, suite_markdown

    _eval_dir(tmp_path, "cross")
    rows, events = rows_of(tmp_path, "cross", "expert")
    assert [(r["scenario"], r["route_set"], r["DS"]) for r in rows] == [("cross", "tiny", 50.0)]
    assert [(e["route_id"], e["kind"]) for e in events] == [("cross_tiny_001", "vehicle_blocked"), ("cross_tiny_001", "status")]
    assert events[1]["cause"] == "queue of 3 behind a red light of tls J1"  # the early end carries its cause
    md = suite_markdown(rows, events, {"rail.sumocfg": "its network has no edge a car may drive"})
    assert "| cross | tiny | 2 | 50.00 | 50.00 | 1.000 | 0.40 | 12.0 | 0 | 50.00 | 12 |" in md
    assert "queue of 3 behind a red light" in md and "`rail.sumocfg`: its network has no edge" in md


def test_the_events_take_their_causes_from_the_runners_fields(tmp_path):
    from pipelines.report.scenarios import rows_of

    _eval_dir(tmp_path, "cross")
    doc = tmp_path / "cross" / "expert" / "tiny" / "results.json"
    d = json.loads(doc.read_text())
    rec = d["_checkpoint"]["records"][1]
    rec["infractions"]["collisions_vehicle"] = ["Agent collided against object with type=vehicle.car and id=c1"]
    rec["meta"] = {"end_cause": {"end": "vehicle_blocked", "summary": "blocked at 50 % of the route; red light J1"},
                   "collisions": [{"kind": "collisions_vehicle", "partner": "car", "partner_id": "c1", "geometry": "rear_end",
                                   "contact": "front", "in_junction": True, "route_turn": "left", "ego_speed": 4.0}]}
    doc.write_text(json.dumps(d))
    _, events = rows_of(tmp_path, "cross", "expert")
    by_kind = {e["kind"]: e["cause"] for e in events}
    assert by_kind["status"] == "blocked at 50 % of the route; red light J1"
    assert by_kind["collisions_vehicle"].startswith("rear-end with a car (c1) in a junction, route left")


def test_an_unknown_scenario_name_is_a_clear_error():
    from flows.scenarios import scenarios_flow

    with pytest.raises(ValueError, match="no shipped scenario named \\['nowhere'\\]"):
        scenarios_flow.fn(only=["nowhere"])


def _blocked(queue: dict, end: str = "vehicle_blocked") -> dict:
    return {"route_id": "r", "status": "Failed - Agent got blocked", "scores": {"score_composed": 10.0},
            "infractions": {}, "meta": {"end_cause": {"end": end, "queue": queue}}}


def _queue(head_waits: dict, ahead: int = 1, jammed: bool = False, head_waiting_s: float = 30.0, own: dict | None = None):
    chain = [{"id": "v1", "gap_m": 2.5, "speed": 0.0, "waiting_s": head_waiting_s}] if ahead else []
    return {"vehicles_ahead": ahead, "chain": chain, "head": "v1" if ahead else "", "head_waits_for": head_waits,
            **({"ego_waits_for": own} if own else {}), "jam": {"jammed": jammed}}


def test_what_the_scenario_itself_blocked_is_counted_apart_and_nothing_else():
    from pipelines.report.scenarios import HELD_RED_S, scenario_block

    held = {"what": "red_light", "tls": "J1", "next_switch_s": 9746.3}
    assert "red light J1 held 9746 s" in scenario_block(_blocked(_queue(held)))
    assert "red light J1" in scenario_block(_blocked(_queue(held, ahead=0)))  # the ego itself at the game's held red
    cycling = {"what": "red_light", "tls": "J1", "next_switch_s": 12.0}
    assert scenario_block(_blocked(_queue(cycling))) is None  # an ordinary red: the policy should have waited it out
    assert scenario_block(_blocked(_queue(cycling, head_waiting_s=HELD_RED_S + 1))) is not None  # the head stood a held red
    assert "jammed" in scenario_block(_blocked(_queue({"what": "nothing_found"}, jammed=True)))
    assert "exit E7" in scenario_block(_blocked(_queue({"what": "junction_exit_full", "exit_edge": "E7"})))
    assert "schedule" in scenario_block(_blocked(_queue({"what": "scheduled_stop"}), end="route_timeout"))
    # the policy's own: standing with nothing in the way, a pedestrian, a crash, no queue read at all
    assert scenario_block(_blocked(_queue({"what": "nothing_found"}, ahead=0))) is None
    assert scenario_block(_blocked(_queue({"what": "pedestrian", "person": "p0"}))) is None
    assert scenario_block(_blocked(_queue(held), end="crashed")) is None
    assert scenario_block({"route_id": "r", "meta": {"end_cause": {"end": "vehicle_blocked"}}}) is None
    # a route World.start refused because the scenario's queue stood on its start; any other crash is not counted apart
    refused = "simulation failed 2 time(s): SimulationError: route r: its start stayed covered for 120 s by passenger " \
              "'offramp.19' (0.0 m/s on lane gneE4_0); the ego cannot be inserted there"
    crash = {"route_id": "r", "meta": {"end_cause": {"end": "simulation_error", "message": refused}}}
    assert scenario_block(crash) == "the scenario's traffic covered the route's start for 120 s (offramp.19)"
    stream = "route r: its start stayed in the way for 120 s of passenger 'highway1.75' (27.0 m/s on lane gneE3_0, too " \
             "fast to stop for a car standing there); the ego cannot be inserted there"
    crash = {"route_id": "r", "meta": {"end_cause": {"end": "simulation_error", "message": stream}}}
    assert scenario_block(crash) == "the scenario's traffic ran through the route's start for 120 s (highway1.75)"
    other = {"route_id": "r", "meta": {"end_cause": {"end": "simulation_error", "message": "TraCIException: boom"}}}
    assert scenario_block(other) is None


def test_the_table_gives_the_ds_of_the_routes_the_scenario_did_not_block(tmp_path):
    from pipelines.report.scenarios import rows_of, suite_markdown

    _eval_dir(tmp_path, "A10KW")
    doc = tmp_path / "A10KW" / "expert" / "tiny" / "results.json"
    d = json.loads(doc.read_text())
    d["_checkpoint"]["records"][1]["meta"]["end_cause"]["queue"] = _queue({"what": "red_light", "tls": "GS", "next_switch_s": 9000.0})
    doc.write_text(json.dumps(d))
    rows, events = rows_of(tmp_path, "A10KW", "expert")
    assert rows[0]["routes_scenario_blocked"] == 1 and rows[0]["DS_own_routes"] == 100.0
    assert events[-1]["scenario_block"].startswith("the queue's head waits at red light GS")
    assert "| A10KW | tiny | 2 | 50.00 | 50.00 | 1.000 | 0.40 | 12.0 | 1 | 100.00 | 12 |" in suite_markdown(rows, events, {})
