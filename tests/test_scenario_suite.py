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
    records = [{"route_id": f"{town}_tiny_000", "status": "Completed", "infractions": {"red_light": []}},
               {"route_id": f"{town}_tiny_001", "status": "Failed - Agent got blocked",
                "infractions": {"vehicle_blocked": ["Agent got blocked at (1, 2)"]},
                "meta": {"end_cause": {"end": "vehicle_blocked", "summary": "queue of 3 behind a red light of tls J1"}}}]
    (root / town / "expert" / "tiny" / "results.json").write_text(json.dumps({"_checkpoint": {"records": records}}))


def test_rows_events_and_markdown_from_the_evaluations(tmp_path):
    from pipelines.report.scenarios import rows_of, suite_markdown

    _eval_dir(tmp_path, "cross")
    rows, events = rows_of(tmp_path, "cross", "expert")
    assert [(r["scenario"], r["route_set"], r["DS"]) for r in rows] == [("cross", "tiny", 50.0)]
    assert [(e["route_id"], e["kind"]) for e in events] == [("cross_tiny_001", "vehicle_blocked"), ("cross_tiny_001", "status")]
    assert events[1]["cause"] == "queue of 3 behind a red light of tls J1"  # the early end carries its cause
    md = suite_markdown(rows, events, {"rail.sumocfg": "its network has no edge a car may drive"}, {"cross": 12.3})
    assert "| cross | tiny | 2 | 50.00 | 50.00 | 1.000 | 0.40 | 12.0 | 12 |" in md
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
