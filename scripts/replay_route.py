"""Draw the GIF replay of one evaluated route from its kept trace (no simulation is rerun).

Every evaluation keeps each route's trace (``<out>/<town>/<agent>/<set>/routes/<route id>/``:
ego, actors and signals per step, and the outcome); the learners' evaluations skip the GIFs
(``evaluate.learner_replay``), so this draws one when a route needs looking at:

    python scripts/replay_route.py data/eval_learner/cfdriver_s0/Town05/learner/short/routes/Town05_short_003
    # -> data/eval_learner/cfdriver_s0/Town05/learner/short/replays/Town05_short_003.gif
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("route_dir", help="an evaluated route's directory (.../routes/<route id>)")
    ap.add_argument("--data", default=os.environ.get("CFD_DATA", str(REPO / "data")), help="holds towns/<town>/")
    ap.add_argument("--out", help="GIF path (default: the route set's replays/<route id>.gif)")
    args = ap.parse_args()

    import polars as pl

    from pipelines.leaderboard.outcome import RouteOutcome
    from pipelines.leaderboard.replay import render_replay, write_gif
    from pipelines.params import load_params
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles

    route_dir = Path(args.route_dir)
    meta_path = route_dir / "meta.json"
    if not meta_path.exists():
        sys.exit(f"error: {meta_path} does not exist: give a route directory of an evaluation (.../routes/<route id>)")
    meta = json.loads(meta_path.read_text())
    outcome = RouteOutcome.from_json(meta["outcome"])
    tables = {name: pl.read_parquet(route_dir / f"{name}.parquet") for name in ("trace", "trace_actors", "trace_signals")}
    town = TownFiles(Path(args.data) / "towns" / outcome.town)
    routes = {r.id: r for r in read_routes(town.routes)}
    if outcome.route_id not in routes:
        sys.exit(f"error: route {outcome.route_id} is not in {town.routes}")
    net = read_net(town.net)
    plan = plan_route(net, routes[outcome.route_id])
    static_map = load_static_map(outcome.town, town.net, town.layout, net=net)
    params = load_params()
    ep, step = params.evaluate, params.world.step_length
    frames = render_replay(tables, static_map, plan, outcome.infractions, f"{meta['agent']} | {outcome.route_id}",
                           fps=ep.replay_fps, step_length=step, max_frames=ep.replay_max_frames)
    out = Path(args.out) if args.out else route_dir.parent.parent / "replays" / f"{outcome.route_id}.gif"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_gif(frames, out, ep.replay_fps)
    print(out)


if __name__ == "__main__":
    main()
