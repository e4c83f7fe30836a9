"""Route sets to evaluate: a town's routes.json, or a SUMO route / trip file for a network of the user's own.

User routes go into the towns' route sets by the towns' own length bands
(:class:`~pipelines.world.params.RouteGenParams`: long 1.5-2.5 km, short 300-600 m, tiny
20-150 m, on the planned centre line); a route in none of them is left out with a warning
naming it. A ``<trip>`` is routed for cars only: on the car graph the towns' routes are drawn
from (car edges and car connections, never a walking area or a crossing), through its ``via``
edges in order.
"""

from __future__ import annotations

import logging
import xml.etree.ElementTree as ET

from pipelines.world.network import is_car_edge, plan_route
from pipelines.world.params import RouteGenParams
from pipelines.world.route import ROUTE_KINDS, Route, RouteError, RoutePlan

log = logging.getLogger(__name__)

DEMAND_TAGS = ("flow", "person", "personFlow")  # a file with these is a traffic demand, not a set of ego routes


def kind_of_length(length_m: float, params: RouteGenParams = RouteGenParams()) -> str | None:
    """The route set whose band (the towns' ``RouteGenParams`` ranges, ``lo <= length < hi``) holds the length."""
    from pipelines.world.routes_gen import in_range, kind_range

    for kind in ROUTE_KINDS:
        if in_range(length_m, *kind_range(kind, params)):
            return kind
    return None


def route_trip(graph, src: str, dst: str, via: tuple[str, ...] = ()) -> list[str] | None:
    """Edges of the shortest car path from ``src`` through ``via`` to ``dst`` (None when there is none)."""
    from pipelines.world.routes_gen import shortest_car_path

    path = [src]
    for target in (*via, dst):
        leg = shortest_car_path(graph, path[-1], target)
        if leg is None:
            return None
        path += leg[1:]
    return path


def parse_sumo_routes(xml_text: str, net, town: str, source: str = "route file",
                      params: RouteGenParams = RouteGenParams()) -> list[Route]:
    """Ego routes from a SUMO route file: every ``<route edges=...>`` (top level or inside a vehicle) and every
    ``<trip from= to=>`` (routed for cars). Edges are checked against the network; each route is planned and put
    in the set of its planned length's band. A file holding flows or persons is a demand, refused here (drive
    among it with ``--scenario``)."""
    from pipelines.world.routes_gen import car_graph

    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as e:
        raise RouteError(f"{source} is not valid XML: {e}") from e
    demand = {t: sum(1 for _ in root.iter(t)) for t in DEMAND_TAGS}
    if any(demand.values()):
        found = ", ".join(f"{n} <{t}>" for t, n in demand.items() if n)
        raise RouteError(f"{source} is a traffic demand ({found}), not a set of ego routes: to drive among its traffic, "
                         f"give a .sumocfg that loads it as --scenario (with ego routes in --routes, or none to generate them)")
    graph = None
    routes: list[Route] = []
    skipped: list[str] = []
    n = 0
    for el in root.iter():
        if el.tag == "route" and el.get("edges"):
            edges = tuple(el.get("edges").split())
            rid = el.get("id") or f"route_{n}"
        elif el.tag == "trip" and el.get("from") and el.get("to"):
            rid = el.get("id") or f"trip_{n}"
            via = tuple(el.get("via", "").split())
            for e in (el.get("from"), el.get("to"), *via):
                if not net.hasEdge(e):
                    raise RouteError(f"{source}: trip {rid!r} names edge {e!r}, which is not in the network")
                if not is_car_edge(net.getEdge(e)):
                    raise RouteError(f"{source}: trip {rid!r} names edge {e!r}, which cars may not drive")
            graph = graph or car_graph(net)
            path = route_trip(graph, el.get("from"), el.get("to"), via)
            if not path:
                raise RouteError(f"{source}: trip {rid!r} has no car path from {el.get('from')!r} to {el.get('to')!r}"
                                 + (f" via {' '.join(via)}" if via else ""))
            edges = tuple(path)
        else:
            continue
        n += 1
        for e in edges:
            if not net.hasEdge(e):
                raise RouteError(f"{source}: route {rid!r} names edge {e!r}, which is not in the network")
            if not is_car_edge(net.getEdge(e)):
                raise RouteError(f"{source}: route {rid!r} uses edge {e!r}, which cars may not drive")
        probe = Route(f"{town}_{rid}", town, "long", edges, 0.0, (0.0, 0.0), (0.0, 0.0))
        plan = plan_route(net, probe)
        kind = kind_of_length(plan.length, params)
        if kind is None:
            skipped.append(f"{rid} ({plan.length:.0f} m)")
            continue
        p0, p1 = plan.points[0], plan.points[-1]
        routes.append(Route(probe.id, town, kind, edges, round(float(plan.length), 1),
                            (round(float(p0[0]), 2), round(float(p0[1]), 2)), (round(float(p1[0]), 2), round(float(p1[1]), 2))))
    bands = ", ".join(f"{k} {lo:g}-{hi:g} m" for k in ROUTE_KINDS for lo, hi in [_band(k, params)])
    if skipped:
        log.warning("%s: %d route(s) in none of the route sets' bands (%s) left out: %s", source, len(skipped), bands,
                    ", ".join(skipped))
    if not routes:
        if n:
            raise RouteError(f"{source}: none of its {n} route(s) is in a route set's band ({bands}): {', '.join(skipped)}")
        raise RouteError(f"{source} holds no <route edges=...> or <trip from= to=>")
    return routes


def _band(kind: str, params: RouteGenParams) -> tuple[float, float]:
    from pipelines.world.routes_gen import kind_range

    return kind_range(kind, params)


def plan_all(net, routes: list[Route]) -> list[RoutePlan]:
    """Plan every route before any runs: the first route that does not fit the network is a clear error."""
    return [plan_route(net, r) for r in routes]
