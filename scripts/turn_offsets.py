"""How far off the route's lane centre a policy drives through junctions, by turn, from evaluated traces.

    python scripts/turn_offsets.py data/eval/Town05/expert data/eval_learner/pretrained/Town05/learner
    python scripts/turn_offsets.py DIR ... --json docs/results/turn_offsets.json
    python scripts/turn_offsets.py DIR --ends   # also where each route that ended standing stood

Each DIR is an evaluation's ``<out>/<town>/<agent>`` (its route sets' ``routes/<id>/trace.parquet``). Every junction
a route passes (the junction entry and exit points of the learner's own route targets,
``pipelines.sensors.targets.route_keypoints``, with their command) is scored by the signed lateral offset (left +)
of the driven positions from the plan's centre line: the median inside the junction and 2-12 m past its exit. A
policy that cuts a right turn drives inside it (negative) and leaves it near the kerb, where the poles stand.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
TURNS = {1: "left", 2: "right", 3: "straight"}


def junction_offsets(plan, keypoints, xs, ys) -> list[tuple[str, float | None, float | None]]:
    """(turn, median offset inside the junction, median offset 2-12 m past its exit) of every junction on the plan
    the trace passed; None where it has fewer than 3 positions there."""
    import numpy as np

    s_hint, ss, lats = None, [], []
    for x, y in zip(xs, ys):
        s_hint, lat = plan.project(float(x), float(y), s_hint=s_hint)
        ss.append(s_hint)
        lats.append(lat)
    ss, lats = np.asarray(ss), np.asarray(lats)
    marks = [i for i, c in enumerate(keypoints.command) if int(c) in TURNS]  # entry and exit of each junction, in pairs
    out = []
    for entry, exit_ in zip(marks[0::2], marks[1::2]):
        s0, s1 = keypoints.s[entry], keypoints.s[exit_]
        inside, after = (ss > s0) & (ss < s1), (ss > s1 + 2.0) & (ss < s1 + 12.0)
        if not inside.any() and not after.any():
            continue  # the trace ended before it
        med = [float(np.median(lats[m])) if m.sum() >= 3 else None for m in (inside, after)]
        out.append((TURNS[int(keypoints.command[entry])], *med))
    return out


def summary(offsets: list[tuple[str, float | None, float | None]]) -> dict:
    """Per turn: junctions, the median / 10th / 90th percentile of the inside offsets, the median after the exit and
    the share of exits more than 1 m off."""
    import numpy as np

    out = {}
    for turn in TURNS.values():
        inside = np.array([o[1] for o in offsets if o[0] == turn and o[1] is not None])
        after = np.array([o[2] for o in offsets if o[0] == turn and o[2] is not None])
        if not len(inside) and not len(after):
            continue
        q = (lambda a, p: round(float(np.percentile(a, p)), 2) if len(a) else None)
        out[turn] = {"junctions": int(max(len(inside), len(after))), "inside_median_m": q(inside, 50),
                     "inside_p10_m": q(inside, 10), "inside_p90_m": q(inside, 90), "after_exit_median_m": q(after, 50),
                     "after_exit_over_1m": round(float(np.mean(np.abs(after) > 1.0)), 2) if len(after) else None}
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", help="evaluation directories <out>/<town>/<agent>")
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")), help="holds towns/<town>/")
    ap.add_argument("--params", default=str(REPO / "params.yaml"))
    ap.add_argument("--json", help="also write the summaries here")
    ap.add_argument("--ends", action="store_true", help="also print, for every route that ended blocked or timed out, "
                    "its end position's offset from the plan's centre line and the controller's rule then")
    args = ap.parse_args(argv)

    import polars as pl

    from pipelines.params import load_params
    from pipelines.sensors.targets import route_keypoints
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.town import TownFiles

    targets = load_params(args.params).sensors.targets
    doc = {}
    for d in map(Path, args.dirs):
        town = TownFiles(Path(args.data) / "towns" / d.parent.name)
        if not town.routes.exists():
            raise SystemExit(f"turn_offsets: no town {d.parent.name!r} under {args.data}/towns (--data)")
        net, routes = read_net(town.net), {r.id: r for r in read_routes(town.routes)}

        def plan_of(route_id: str):
            if route_id not in routes:
                raise SystemExit(f"turn_offsets: {d} holds route {route_id!r}, which {town.routes} does not have "
                                 "(evaluated on other routes or another data directory: --data)")
            return plan_route(net, routes[route_id])

        offsets = []
        for trace in sorted(d.glob("*/routes/*/trace.parquet")):
            plan = plan_of(trace.parent.name)
            t = pl.read_parquet(trace, columns=["x", "y"])
            offsets += junction_offsets(plan, route_keypoints(plan, targets), t["x"].to_numpy(), t["y"].to_numpy())
        doc[str(d)] = summary(offsets)
        print(d)
        m = (lambda v: "   -  " if v is None else f"{v:+.2f}")
        for turn, r in doc[str(d)].items():
            over = "-" if r["after_exit_over_1m"] is None else f"{100 * r['after_exit_over_1m']:.0f} %"
            print(f"  {turn:8s} {r['junctions']:3d} junctions  inside: median {m(r['inside_median_m'])} m "
                  f"[p10 {m(r['inside_p10_m'])}, p90 {m(r['inside_p90_m'])}]  past the exit: median "
                  f"{m(r['after_exit_median_m'])} m, {over} over 1 m")
        if args.ends:
            for results in sorted(d.glob("*/results.json")):
                for rec in json.loads(results.read_text())["_checkpoint"]["records"]:
                    cause = rec["meta"].get("end_cause") or {}
                    if cause.get("end") not in ("vehicle_blocked", "route_timeout"):
                        continue
                    plan = plan_of(rec["route_id"])
                    s, lat = plan.project(cause["x"], cause["y"])
                    span = plan.span_at(s)
                    print(f"  {rec['route_id']}: {cause['end']} under {(cause.get('agent_last') or {}).get('reason')!r}, "
                          f"{lat:+.2f} m from the centre line of {span.lane}" + (" (a junction)" if span.junction else ""))
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
