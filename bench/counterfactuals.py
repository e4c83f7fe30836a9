"""Benchmark: valid realised CFs per second, our DiCE path vs a plain per-query loop with dice-ml defaults.

    python bench/counterfactuals.py [--town Town01] [--route Town01_short_000] [--anchors N]

One run, the same queries: the expert drives a route (step-2 seed); at each anchor
frame (the anchor rule of pipelines.counterfactual.drive) the query goes to

* **ours**: :class:`CFSearcher` (DiCE in a reused worker process under the time budget,
  the realisable student: projection and canonical form, with the frame's reserve
  actors, inside DiCE's loop; numpy blocks on one XGBoost thread, ``sample_size`` and
  ``max_barren_rounds`` from params, post-hoc sparsity off, the ordered target rule);
* **plain**: ``Dice.generate_counterfactuals`` called inline for that one query with
  dice-ml's defaults (method random, sample_size 1000, linear post-hoc sparsity 0.1,
  precision inferred from the data) on the XGBoost model loaded as a user would
  (XGBoost's default thread pool), for the target class ours ended with, and the same
  ``features_to_vary`` / ``permitted_range`` (so both answer the same question);
* **plain_1thread**: the same plain loop on our one-thread model, so the DiCE side of
  the difference shows alone;
* **ours_uncapped**: ours without ``max_barren_rounds`` (every DiCE round of a target
  that draws nothing), so the cap's share of the speed-up shows alone.

Every CF any path returns goes through the same constraint check and, when it
passes, is realised in SUMO (forked detour) and relabelled by the expert. Printed and
saved to bench/results/counterfactuals.json: per path, queries, CFs returned, valid
realised CFs, validity (valid / returned and valid / passing), search seconds (total
and median per query), realisation seconds, valid realised CFs per second of search
and per second of search + realisation. Reads step-1 artefacts under CFD_DATA (default
data/): the student, the observations and the towns.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.host import save  # noqa: E402


def main(argv=None) -> dict:
    import numpy as np
    import pandas as pd

    from flows.common import DATA, load
    from flows.counterfactuals import STEP2_SEED_OFFSET, dice_inputs
    from flows.collect import route_seed
    from pipelines.counterfactual.drive import is_anchor
    from pipelines.counterfactual.project import Projector
    from pipelines.counterfactual.realise import AnchorFrame, realise_at_anchor
    from pipelines.counterfactual.dice_engine import DiceEngine
    from pipelines.counterfactual.search import CFSearcher, QueryResult, make_query
    from pipelines.expert import Expert
    from pipelines.observe.observe import StopMemory, observe
    from pipelines.observe.schema import feature_names
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import read_routes
    from pipelines.world.session import World
    from pipelines.world.town import TownFiles

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--town", default="Town01")
    ap.add_argument("--route", default=None, help="route id (default: the town's first short route)")
    ap.add_argument("--anchors", type=int, default=None,
                    help="stop after this many anchors (default: every anchor of the route; with anchors 1 s apart "
                         "the first 40 cover only the route's start, mostly GO frames)")
    ap.add_argument("--profile")
    args = ap.parse_args(argv)

    params = load(args.profile)
    obs, cf = params.observe, params.counterfactual
    names = feature_names(obs.n_slots)
    student, background, scale = dice_inputs(params, obs, cf)
    files = TownFiles(DATA / "towns" / args.town)
    routes = read_routes(files.routes)
    route = next(r for r in routes if r.id == args.route) if args.route else next(r for r in routes if r.kind == "short")
    plan = plan_route(read_net(files.net), route)
    expert = Expert(params.expert)

    from xgboost import XGBClassifier

    from flows.student import STUDENT_ROOT

    user_model = XGBClassifier()  # the student as a user loads it: XGBoost's default thread pool
    user_model.load_model(str(STUDENT_ROOT / "student.json"))
    # dice-ml as it comes, on the user's model ("plain") and on our one-thread model ("plain_1thread": DiCE settings alone)
    plain_engines = {"plain": DiceEngine(user_model, background, "random", {"total_CFs": cf.total_cfs}, fast=False),
                     "plain_1thread": DiceEngine(student, background, "random", {"total_CFs": cf.total_cfs}, fast=False)}
    # the plain loop's CFs get the same constraint check (frozen features, ranges, student in the target class),
    # without our projection or our confidence floor
    uncapped = cf.model_copy(update={"max_barren_rounds": None})
    plain_checker = CFSearcher(student, background, cf.model_copy(update={"min_target_proba": {}, "project": False}), obs)

    stats = {k: {"queries": 0, "returned": 0, "passing": 0, "valid": 0, "realised": 0, "search_s": [], "realise_s": 0.0,
                 "status": {}} for k in ("ours", "ours_uncapped", *plain_engines)}
    dt = params.world.step_length
    every = max(int(round(1.0 / (params.collect.log_hz * dt))), 1)
    t_wall = time.perf_counter()
    with World(files, params.world, seed=route_seed(params.world.seed + STEP2_SEED_OFFSET, route.id)) as world:
        projector = Projector.of_map(world.static_map, cf, obs)  # the cap does not touch projection: one for both
        with CFSearcher(student, background, cf, obs, projector=projector) as ours, \
                CFSearcher(student, background, uncapped, obs, projector=projector) as ours_uncapped:
            ours.warm_up()
            ours_uncapped.warm_up()
            state, memory, stop_memory = world.start(plan), None, StopMemory(obs)
            last_anchor, n_anchor = -1e9, 0
            while (args.anchors is None or n_anchor < args.anchors) and state.ego.route_s < plan.length - 2.0 and state.time < 0.8 * plan.length + 5:
                action, new_memory = expert.act(state, plan, memory)
                served = stop_memory.update(state)
                if state.step % every == 0:
                    o = observe(state, plan, obs, served)
                    row = o.features.astype(np.float64)
                    sc = int(student.predict(pd.DataFrame(row[None, :], columns=list(names)))[0])
                    if is_anchor(row, sc, state.time, last_anchor, cf, obs.n_slots):
                        last_anchor, n_anchor = state.time, n_anchor + 1
                        q = make_query(f"{route.id}:{state.step}", o.features, o.slot_ids, student, cf, obs)
                        # ours
                        r_ours = ours.search(q, state)
                        results = [("ours", r_ours), ("ours_uncapped", ours_uncapped.search(q, state))]
                        q = r_ours.query  # ours may have moved on to the rule's next target class
                        for key, engine in plain_engines.items():  # plain loop: one generate_counterfactuals call, defaults
                            t0 = time.perf_counter()
                            try:
                                # seeded like ours (dice-ml's default is unseeded: plain's valid count then moved
                                # between 53 and 81 of 108 queries from run to run)
                                rows = engine.run(q.row, q.target_class, q.spec.features_to_vary, q.spec.permitted_range,
                                                  seed=cf.seed + n_anchor)
                                cands = [plain_checker.verify(q, r) for r in rows]
                                results.append((key, QueryResult(q, "found" if cands else "none_found",
                                                                 time.perf_counter() - t0, "", cands)))
                            except Exception as e:
                                results.append((key, QueryResult(q, "error", time.perf_counter() - t0, str(e))))
                        for key, res in results:
                            st = stats[key]
                            st["queries"] += 1
                            st["status"][res.status] = st["status"].get(res.status, 0) + 1
                            st["search_s"].append(res.elapsed_s)
                            st["returned"] += len(res.candidates)
                            passing = res.valid
                            st["passing"] += len(passing)
                            t1 = time.perf_counter()
                            rq = res.query  # the target class this path ended with (ours_uncapped may differ from ours)
                            anchor = AnchorFrame(world, plan, expert, memory, state, action.control, served, obs)
                            reals = realise_at_anchor(anchor, [(rq.row, c.raw, rq.slot_ids, rq.target_class) for c in passing],
                                                      id_prefix=f"b{key}{n_anchor}", mode="fork") if passing else []
                            st["realise_s"] += time.perf_counter() - t1
                            st["realised"] += sum(r.status == "realised" for r in reals)
                            st["valid"] += sum(r.valid for r in reals)
                memory = new_memory
                world.advance(action.control)
                state = world.state()
            restarts = ours.restarts
    out = {"town": args.town, "route": route.id, "anchors": n_anchor, "method": cf.method, "sample_size": cf.sample_size,
           "total_cfs": cf.total_cfs, "max_barren_rounds": cf.max_barren_rounds, "ours_restarts": restarts, "wall_s": time.perf_counter() - t_wall,
           "load_average": os.getloadavg()}
    for key, st in stats.items():
        search = float(np.sum(st["search_s"]))
        out[key] = {
            "queries": st["queries"], "status": st["status"], "cfs_returned": st["returned"], "cfs_passing": st["passing"],
            "cfs_realised": st["realised"], "valid_realised": st["valid"],
            "validity_of_returned": st["valid"] / max(st["returned"], 1),
            "validity_of_passing": st["valid"] / max(st["passing"], 1),
            "search_s_total": search, "search_s_median_per_query": float(np.median(st["search_s"])) if st["search_s"] else None,
            "realise_s_total": st["realise_s"],
            "valid_per_search_s": st["valid"] / max(search, 1e-9),
            "valid_per_s_search_and_realise": st["valid"] / max(search + st["realise_s"], 1e-9),
        }
    for key in (*plain_engines, "ours_uncapped"):
        sfx = "" if key == "plain" else "_vs_" + key
        out["speedup_valid_per_search_s" + sfx] = out["ours"]["valid_per_search_s"] / max(out[key]["valid_per_search_s"], 1e-9)
        out["speedup_valid_per_s_end_to_end" + sfx] = (out["ours"]["valid_per_s_search_and_realise"]
                                                       / max(out[key]["valid_per_s_search_and_realise"], 1e-9))
    res_dir = REPO / "bench" / "results"
    res_dir.mkdir(parents=True, exist_ok=True)

    save(res_dir / "counterfactuals.json", out)
    for key in stats:
        s = out[key]
        print(f"{key:13s}: {s['queries']} queries, {s['cfs_returned']} CFs returned, {s['valid_realised']} valid realised "
              f"(validity {s['validity_of_returned']:.2f} of returned, {s['validity_of_passing']:.2f} of passing); "
              f"search {s['search_s_total']:.1f} s (median {s['search_s_median_per_query']:.3f} s/query), "
              f"realise {s['realise_s_total']:.1f} s; {s['valid_per_search_s']:.2f} valid/s of search, "
              f"{s['valid_per_s_search_and_realise']:.2f} valid/s end to end")
    print(f"speed-up vs plain: {out['speedup_valid_per_search_s']:.1f}x valid CFs per search second, "
          f"{out['speedup_valid_per_s_end_to_end']:.1f}x end to end; vs plain_1thread: "
          f"{out['speedup_valid_per_search_s_vs_plain_1thread']:.1f}x / "
          f"{out['speedup_valid_per_s_end_to_end_vs_plain_1thread']:.1f}x; vs ours_uncapped: "
          f"{out['speedup_valid_per_search_s_vs_ours_uncapped']:.2f}x / {out['speedup_valid_per_s_end_to_end_vs_ours_uncapped']:.2f}x "
          f"(load average {out['load_average'][0]:.1f})")
    return out


if __name__ == "__main__":
    main()
