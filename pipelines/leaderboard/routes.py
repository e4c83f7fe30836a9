"""Route sets to evaluate: a town's routes.json, or a SUMO route file for a network of the user's own."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from pipelines.world.network import is_car_edge, plan_route
from pipelines.world.route import Route, RouteError, RoutePlan


def kind_of_length(length_m: float) -> str:
    """Route set of a user route by its length (the leaderboard's sets: long, short, tiny)."""
    return "long" if length_m >= 1000.0 else "short" if length_m >= 150.0 else "tiny"


def parse_sumo_routes(xml_text: str, net, town: str, source: str = "route file") -> list[Route]:
    """Routes from a SUMO route file: every ``<route edges=...>`` (top level or inside a vehicle) and every
    ``<trip from= to=>`` (routed on the network's shortest path). Edges are checked against the network."""
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as e:
        raise RouteError(f"{source} is not valid XML: {e}") from e
    routes: list[Route] = []
    n = 0
    for el in root.iter():
        if el.tag == "route" and el.get("edges"):
            edges = tuple(el.get("edges").split())
            rid = el.get("id") or f"route_{n}"
        elif el.tag == "trip" and el.get("from") and el.get("to"):
            for e in (el.get("from"), el.get("to")):
                if not net.hasEdge(e):
                    raise RouteError(f"{source}: trip {el.get('id')!r} names edge {e!r}, which is not in the network")
            path, _cost = net.getShortestPath(net.getEdge(el.get("from")), net.getEdge(el.get("to")))
            if not path:
                raise RouteError(f"{source}: trip {el.get('id')!r} has no path from {el.get('from')!r} to {el.get('to')!r}")
            edges = tuple(e.getID() for e in path)
            rid = el.get("id") or f"trip_{n}"
        else:
            continue
        for e in edges:
            if not net.hasEdge(e):
                raise RouteError(f"{source}: route {rid!r} names edge {e!r}, which is not in the network")
            if not is_car_edge(net.getEdge(e)):
                raise RouteError(f"{source}: route {rid!r} uses edge {e!r}, which cars may not drive")
        length = sum(net.getEdge(e).getLength() for e in edges)
        first = net.getEdge(edges[0]).getShape()[0]
        last = net.getEdge(edges[-1]).getShape()[-1]
        routes.append(Route(f"{town}_{rid}", town, kind_of_length(length), edges, float(length),
                            (float(first[0]), float(first[1])), (float(last[0]), float(last[1]))))
        n += 1
    if not routes:
        raise RouteError(f"{source} holds no <route edges=...> or <trip from= to=>")
    return routes


def plan_all(net, routes: list[Route]) -> list[RoutePlan]:
    """Plan every route before any runs: the first route that does not fit the network is a clear error."""
    return [plan_route(net, r) for r in routes]
