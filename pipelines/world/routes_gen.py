"""Seeded route sets of a town: long (>= 1.5 km), short (300-600 m) and tiny (< 150 m) routes.

Routes are edge sequences on car edges, never with a U-turn (an edge followed by its
reverse), every one planned with :func:`pipelines.world.network.plan_route` and its kind
checked on the planned length (centre line through lanes and junctions), and deduplicated.
A candidate that needs a lane change shorter than ``min_lane_change_m`` is dropped: on an
edge a few metres long (an OSM weave where two streams cross) no careful driver can change
lanes, and the recipe towns' changes are all 25 m.

Every kept route can start and end (:mod:`pipelines.world.route_start`): its first and last edges are at
least ``min_end_edge_m`` long, its first edge is no start hazard (a fringe edge, or an edge where the
scenario inserts vehicles: the ``hazards`` given), and, when ``net_path`` is given, SUMO itself departs a
car on it as the session departs the ego (:class:`~pipelines.world.route_start.DepartureCheck`). A
candidate that fails is dropped like one out of its band, so a route set that passed before is unchanged.

* tiny: one junction and its two edges where the pair is short enough, else a single edge
  (in the grid towns every street is ~90 m, so two edges plus a junction exceed 150 m);
* short and long: shortest paths (own Dijkstra on the car-connection graph, no U-turns)
  through seeded random waypoints, cut at the first edge where the length passes a target
  drawn uniformly over the kind's range (rejected when that edge overshoots the range).
  Long routes avoid re-using an edge; only when a town is too small for that (the Mini
  towns) does a long route repeat edges after half its attempts have failed. The planner
  handles repeated edges (lanes are chosen per position, and ``RoutePlan.project`` takes an
  ``s_hint``), but such a route passes the same place twice.
"""

from __future__ import annotations

import contextlib
import heapq
import logging
import random
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from pipelines.world.network import CAR_CLASS, car_lanes, is_car_edge, plan_route
from pipelines.world.params import RouteGenParams
from pipelines.world.route import Route, RouteError

log = logging.getLogger(__name__)


@dataclass
class CarGraph:
    """The car-drivable edges of a network and how they connect (for drawing routes)."""

    edges: list[str]  # sorted car edge ids
    length: dict[str, float]  # length of the edge's first car lane
    succ: dict[str, list[tuple[str, float]]]  # edge -> [(next edge, internal length through the junction)]


def car_graph(net) -> CarGraph:
    """Build the :class:`CarGraph` of a network."""
    edges = sorted(e.getID() for e in net.getEdges() if is_car_edge(e))
    length, succ = {}, {}
    for eid in edges:
        e = net.getEdge(eid)
        length[eid] = car_lanes(e)[0].getLength()
        nxt = {}
        for to_edge, conns in e.getOutgoing().items():
            if not is_car_edge(to_edge):
                continue
            # a U-turn: the next edge runs back between the same two nodes
            if to_edge.getToNode() is e.getFromNode() and to_edge.getFromNode() is e.getToNode():
                continue
            car_conns = [c for c in conns if c.getFromLane().allows(CAR_CLASS) and c.getToLane().allows(CAR_CLASS)]
            if not car_conns:
                continue
            via = car_conns[0].getViaLaneID()
            nxt[to_edge.getID()] = net.getLane(via).getLength() if via else 0.0
        succ[eid] = sorted(nxt.items())
    return CarGraph(edges, length, succ)


def _shortest(graph: CarGraph, src: str, dst: str, banned: set[str]) -> list[str] | None:
    """Edges from ``src`` to ``dst`` (both included), cost = edge + junction length, avoiding ``banned``."""
    dist = {src: 0.0}
    prev: dict[str, str] = {}
    heap = [(0.0, src)]
    while heap:
        d, u = heapq.heappop(heap)
        if u == dst:
            path = [u]
            while path[-1] != src:
                path.append(prev[path[-1]])
            return path[::-1]
        if d > dist.get(u, float("inf")):
            continue
        for v, via in graph.succ[u]:
            if v in banned and v != dst:
                continue
            nd = d + via + graph.length[v]
            if nd < dist.get(v, float("inf")):
                dist[v] = nd
                prev[v] = u
                heapq.heappush(heap, (nd, v))
    return None


def shortest_car_path(graph: CarGraph, src: str, dst: str) -> list[str] | None:
    """Edges of the shortest path a car may drive from ``src`` to ``dst`` (both included), no U-turns."""
    if src not in graph.succ or dst not in graph.succ:
        return None
    return _shortest(graph, src, dst, set())


def _estimate(graph: CarGraph, edges: list[str]) -> list[float]:
    """Cumulative estimated length after each edge (lane lengths + junction-internal lengths)."""
    out, total = [], 0.0
    for i, e in enumerate(edges):
        if i:
            total += dict(graph.succ[edges[i - 1]])[e]
        total += graph.length[e]
        out.append(total)
    return out


def _walk(graph: CarGraph, rng: random.Random, lo: float, allow_reuse: bool) -> list[str] | None:
    """Shortest paths through random waypoints until the estimated length reaches ``lo``."""
    walk = [rng.choice(graph.edges)]
    total = graph.length[walk[0]]
    for _ in range(60):
        if total >= lo:
            return walk
        banned = set() if allow_reuse else set(walk)
        for _try in range(8):
            target = rng.choice(graph.edges)
            if target in walk and not allow_reuse:
                continue
            leg = _shortest(graph, walk[-1], target, banned)
            if leg and len(leg) > 1:
                break
        else:
            return None
        for e in leg[1:]:
            total += dict(graph.succ[walk[-1]])[e] + graph.length[e]
            walk.append(e)
    return walk if total >= lo else None


def _cut(graph: CarGraph, walk: list[str], lo: float, hi: float) -> list[str] | None:
    """The shortest prefix whose estimated length is at least ``lo``, if it stays under ``hi``."""
    for i, c in enumerate(_estimate(graph, walk)):
        if c >= lo:
            return walk[:i + 1] if c < hi else None
    return None


def _make_route(net, town: str, kind: str, index: int, edges: list[str], min_lane_change_m: float = 0.0):
    """Plan ``edges`` and return (the Route record, its plan); raises RouteError when it does not plan, or needs a
    lane change shorter than ``min_lane_change_m``."""
    probe = Route(f"{town}_{kind}_{index:03d}", town, kind, tuple(edges), 0.0, (0.0, 0.0), (0.0, 0.0))
    plan = plan_route(net, probe)
    for c in plan.lane_changes:
        if c.s1 - c.s0 < min_lane_change_m:
            raise RouteError(f"route needs a lane change of {c.s1 - c.s0:.1f} m ({c.from_lane} -> {c.to_lane}), "
                             f"shorter than {min_lane_change_m:g} m")
    p0, p1 = plan.points[0], plan.points[-1]
    return Route(probe.id, town, kind, tuple(edges), round(plan.length, 1), (round(float(p0[0]), 2), round(float(p0[1]), 2)),
                 (round(float(p1[0]), 2), round(float(p1[1]), 2))), plan


def kind_range(kind: str, params: RouteGenParams) -> tuple[float, float]:
    """The length band ``(lo, hi)`` of a route kind."""
    return {"long": params.long_range_m, "short": params.short_range_m, "tiny": params.tiny_range_m}[kind]


def in_range(length: float, lo: float, hi: float) -> bool:
    """Whether a length falls in the band ``[lo, hi)``."""
    return lo <= length < hi


def _tiny_candidates(graph: CarGraph, rng: random.Random, hi: float) -> list[list[str]]:
    """Edge pairs through one junction that fit under ``hi`` first, then single edges; each group shuffled."""
    pairs = [[a, b] for a in graph.edges for b, via in graph.succ[a] if graph.length[a] + via + graph.length[b] < hi]
    singles = [[a] for a in graph.edges]
    rng.shuffle(pairs)
    rng.shuffle(singles)
    return pairs + singles


def generate_routes(net, town: str, counts: dict[str, int], seed: int, params: RouteGenParams = RouteGenParams(),
                    hazards: Mapping[str, str] | None = None, net_path: Path | None = None,
                    drops: Counter | None = None) -> tuple[list[Route], dict[str, int]]:
    """Seeded route set: ``counts`` maps kind -> number wanted. Returns (routes, shortfall per kind).

    ``hazards`` are the edges no route may start on (``route_start.start_hazards``; None: the network's fringe
    edges). With ``net_path`` (the network's file) SUMO checks each route's departure before it is kept.
    ``drops``, when given, counts the candidates each start/end rule dropped (``end_edge``, ``start_hazard``,
    ``sumo_departure``).
    """
    from pipelines.world.route_start import DepartureCheck, end_edge_problem, spawn_lane_index, start_hazards

    graph = car_graph(net)
    hazards = start_hazards(net) if hazards is None else hazards
    drops = Counter() if drops is None else drops
    routes: list[Route] = []
    shortfall: dict[str, int] = {}
    seen: set[tuple[str, ...]] = set()
    with contextlib.ExitStack() as stack:
        check = stack.enter_context(DepartureCheck(net_path)) if net_path is not None else None
        for kind in ("long", "short", "tiny"):
            want = int(counts.get(kind, 0))
            rng = random.Random(f"{seed}/{town}/{kind}")
            lo, hi = kind_range(kind, params)
            got: list[Route] = []
            if kind == "tiny":
                candidates = iter(_tiny_candidates(graph, rng, hi))
            attempts = 0
            while len(got) < want and attempts < params.attempts_per_route * max(want, 1):
                attempts += 1
                if kind == "tiny":
                    edges = next(candidates, None)
                    if edges is None:
                        break
                else:
                    allow_reuse = kind == "long" and attempts > params.attempts_per_route * want // 2
                    # a length drawn over the kind's range, so the set spreads over it (5 m margin for the estimate)
                    target = rng.uniform(lo + 5.0, hi - 5.0)
                    walk = _walk(graph, rng, target, allow_reuse)
                    edges = _cut(graph, walk, target, hi - 5.0) if walk else None
                    if edges is None:
                        continue
                key = tuple(edges)
                if key in seen:
                    continue
                # the start and end rules (no draw of the rng depends on them: a set that passes is unchanged)
                if end_edge_problem(net, key, params):
                    drops["end_edge"] += 1
                    continue
                if key[0] in hazards:
                    drops["start_hazard"] += 1
                    continue
                try:
                    route, plan = _make_route(net, town, kind, len(got), edges, params.min_lane_change_m)
                except RouteError as e:
                    log.debug("skipping candidate %s: %s", key, e)
                    continue
                if not in_range(route.length_m, lo, hi):
                    continue
                if check is not None:
                    refused = check.refusal(key, spawn_lane_index(plan))
                    if refused:
                        drops["sumo_departure"] += 1
                        log.debug("skipping candidate %s: %s", key, refused)
                        continue
                seen.add(key)
                got.append(route)
            if len(got) < want:
                shortfall[kind] = want - len(got)
                log.warning("%s: only %d of %d %s routes could be made", town, len(got), want, kind)
            routes += got
    if drops:
        log.info("%s: candidates dropped by the start/end rules: %s", town, dict(drops))
    return routes, shortfall
