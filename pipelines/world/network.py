"""The road network of a town (read with sumolib) and route planning on it."""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from pipelines.world.route import FeederLane, LaneChange, LaneSpan, Merge, PlannedControl, Route, RouteError, RoutePlan
from pipelines.world.state import ControlKind, wrap_angle

CAR_CLASS = "passenger"
ROUTE_START_OFFSET_M = 3.0
# A merge's feeder lanes go back this far (along the lanes) from the merge point; the expert's
# ``merge_lookbehind_m`` looks no further than this.
MERGE_FEEDER_LOOKBACK_M = 100.0
# At a merge the route arrives through (not a lane change), only approaches within this of the
# route's own are feeders: traffic turning in from a crossing road is crossing traffic.
MERGE_APPROACH_DEG = 60.0
_MAJOR_LINKS = "MO"  # link states with priority (major; signal off)
_YIELDING_LINKS = "mswo"  # link states that yield to a major link (minor, stop, all-way stop, off and minor)


class NetworkError(ValueError):
    """A missing or unreadable network file."""


def read_net(path: Path):
    """Read a SUMO network with internal lanes and pedestrian connections."""
    import sumolib

    path = Path(path)
    if not path.exists():
        raise NetworkError(f"network file {path} does not exist")
    check_not_a_config(path)
    try:
        return sumolib.net.readNet(str(path), withInternal=True, withPedestrianConnections=True)
    except Exception as e:  # sumolib raises xml.sax errors, ValueError, ...
        raise NetworkError(f"network file {path} is corrupt: {type(e).__name__}: {e}") from e


def check_not_a_config(path: Path) -> None:
    """A SUMO configuration (.sumocfg) given where a network is expected is a NetworkError saying what to do."""
    path = Path(path)
    head = b""
    if path.is_file() and not path.name.endswith(".gz"):
        with open(path, "rb") as f:
            head = f.read(4096)
    if path.suffix == ".sumocfg" or b"<sumoConfiguration" in head or (b"<configuration" in head and b"<net-file" in head):
        raise NetworkError(f"{path} is a SUMO configuration (.sumocfg), not a network: give it as --scenario {path} "
                           "(evaluate.scenario_path) to drive in it with its own traffic")


@lru_cache(maxsize=8)
def cached_net(path: str):
    """``read_net`` of a path, read once per process."""
    return read_net(Path(path))


def car_lanes(edge) -> list:
    """The lanes of an edge that cars may use."""
    return [ln for ln in edge.getLanes() if ln.allows(CAR_CLASS)]


def is_car_edge(edge) -> bool:
    """Whether an edge is a normal (not internal) edge with a car lane."""
    return edge.getFunction() == "" and bool(car_lanes(edge))


def grade_separated_edges(net) -> dict[str, frozenset[str]]:
    """Normal edges whose lanes cross without a junction, each with the edges it crosses so: a bridge or a tunnel.

    SUMO joins roads that meet at grade in a junction; two edges whose lanes cross outside every junction
    area and that share no node are on different levels (an OSM import has them where a motorway passes
    over a road), and SUMO's vehicles on them never interact. The network has no heights, so this is how
    the world tells a car on the bridge above from one on the ego's road.
    """
    import shapely
    from shapely.geometry import LineString, Polygon

    edges = [e for e in net.getEdges() if e.getFunction() == ""]
    lines, owner = [], []
    for e in edges:
        for ln in e.getLanes():
            if len(ln.getShape()) > 1:
                lines.append(LineString(ln.getShape()))
                owner.append(e)
    if not lines:
        return {}
    areas = [Polygon(n.getShape()) for n in net.getNodes() if len(n.getShape()) >= 3]
    junction_area = shapely.unary_union([a.buffer(0.5) if a.is_valid else a.buffer(0) for a in areas]) if areas else None
    tree = shapely.STRtree(lines)
    left, right = tree.query(lines, predicate="crosses")
    out: dict[str, set[str]] = {}
    for i, j in zip(left.tolist(), right.tolist()):
        a, b = owner[i], owner[j]
        if i >= j or a is b or {a.getFromNode(), a.getToNode()} & {b.getFromNode(), b.getToNode()}:
            continue
        where = lines[i].intersection(lines[j])
        if junction_area is not None and junction_area.covers(where):
            continue
        out.setdefault(a.getID(), set()).add(b.getID())
        out.setdefault(b.getID(), set()).add(a.getID())
    return {k: frozenset(v) for k, v in sorted(out.items())}


def _resample(points: np.ndarray, step: float = 1.0) -> np.ndarray:
    d = np.sqrt((np.diff(points, axis=0) ** 2).sum(1))
    keep = np.concatenate([[True], d > 1e-6])
    points = points[keep]
    d = d[d > 1e-6]
    s = np.concatenate([[0.0], np.cumsum(d)])
    if s[-1] == 0:
        return points[:1]
    n = max(int(math.ceil(s[-1] / step)), 1)
    ss = np.linspace(0.0, s[-1], n + 1)
    return np.stack([np.interp(ss, s, points[:, 0]), np.interp(ss, s, points[:, 1])], axis=1)


def _internal_chain(net, conn) -> list:
    """The junction-internal lanes a connection drives through, in order."""
    lanes = []
    via = conn.getViaLaneID()
    while via:
        lane = net.getLane(via)
        lanes.append(lane)
        nxt = lane.getOutgoing()
        via = nxt[0].getViaLaneID() if nxt else ""
        if not nxt:
            break
        if not via and nxt[0].getToLane().getID().startswith(":"):
            via = nxt[0].getToLane().getID()
    return lanes


def _control_for(conn) -> tuple[ControlKind, str] | None:
    node = conn.getJunction()
    if conn.getTLSID():
        return ControlKind.SIGNAL, node.getID()
    ntype = node.getType()
    if ntype in ("allway_stop", "priority_stop") and conn.getState() in ("s", "="):
        return ControlKind.STOP, node.getID()
    if conn.getState() == "m" or ntype == "right_before_left":
        return ControlKind.YIELD, node.getID()
    return None


def choose_lanes(net, edges: tuple[str, ...]) -> list:
    """Pick one car lane per edge so that each lane connects to the next, from the goal backwards.

    Where no lane of an edge connects to the lane chosen on the next edge, the
    lane with a connection to the next edge is taken and the plan blends laterally
    (a lane change) along that edge.
    """
    chosen = [None] * len(edges)
    last = car_lanes(net.getEdge(edges[-1]))
    chosen[-1] = last[0]
    for i in range(len(edges) - 2, -1, -1):
        e = net.getEdge(edges[i])
        nxt = net.getEdge(edges[i + 1])
        conns = [c for c in e.getOutgoing().get(nxt, []) if c.getFromLane().allows(CAR_CLASS) and c.getToLane().allows(CAR_CLASS)]
        if not conns:
            raise RouteError(f"route has no car connection from edge {edges[i]!r} to {edges[i + 1]!r}")
        exact = [c for c in conns if c.getToLane() is chosen[i + 1]]
        chosen[i] = (exact or conns)[0].getFromLane()
    return chosen


def route_connection(from_lane, next_edge, next_lane):
    """The connection a car takes from ``from_lane`` into ``next_edge``: the one to ``next_lane`` (the lane chosen
    there) if it exists, else the first into a car lane; None if none. A car lane may also connect to a bicycle lane
    of the next edge (fkk_in: the first connection of a right turn led onto the bicycle lane, and the planned path
    ran along it, into the parked cars at its side)."""
    conns = [c for c in from_lane.getOutgoing() if c.getTo() is next_edge and c.getToLane().allows(CAR_CLASS)]
    exact = [c for c in conns if c.getToLane() is next_lane]
    return (exact or conns or [None])[0]


def _length(shape: np.ndarray) -> float:
    return float(np.sqrt((np.diff(shape, axis=0) ** 2).sum(1)).sum()) if len(shape) > 1 else 0.0


def _end_heading(lane) -> float:
    (x0, y0), (x1, y1) = lane.getShape()[-2:]
    return math.atan2(y1 - y0, x1 - x0)


def _feeder_lanes(net, conns: list, exclude: set[str]) -> tuple[FeederLane, ...]:
    """The lanes within ``MERGE_FEEDER_LOOKBACK_M`` of the merge point that ``conns`` (into the joined lane) end at.

    Each connection's internal lanes, its from-lane, and back along every car lane that leads into
    that one, without entering a lane of ``exclude`` (the route's own).
    """
    best: dict[str, tuple[float, np.ndarray]] = {}

    def keep(lane, d: float) -> np.ndarray | None:
        if lane.getID() in exclude or d >= MERGE_FEEDER_LOOKBACK_M or (lane.getID() in best and best[lane.getID()][0] <= d):
            return None
        shape = np.array(lane.getShape(), dtype=np.float64)
        best[lane.getID()] = (d, shape)
        return shape

    stack = [(c, 0.0) for c in conns]
    while stack:
        c, d = stack.pop()  # d: from the end of c (its to-lane's start) to the merge point
        for ilane in reversed(_internal_chain(net, c)):
            shape = keep(ilane, d)
            d += _length(shape if shape is not None else np.array(ilane.getShape(), dtype=np.float64))
        f = c.getFromLane()
        shape = keep(f, d) if f.allows(CAR_CLASS) else None
        if shape is None:
            continue
        d_start = d + _length(shape)
        if d_start < MERGE_FEEDER_LOOKBACK_M:
            stack += [(c2, d_start) for c2 in f.getIncomingConnections() if not c2.getFromLane().getID().startswith(":")]
    return tuple(FeederLane(lid, shape, d) for lid, (d, shape) in sorted(best.items()))


def _merges(net, requests: list, exclude: set[str]) -> list[Merge]:
    """The route's :class:`Merge` records (unscaled route positions) from the joined lanes found while planning.

    ``requests`` holds ``(s, joined lane, junction, entry_s, lane_change, the route's connection into the
    joined lane or None, the route's lane before it or None)``.
    """
    out = []
    for s, joined, junction, entry_s, lane_change, own, before in requests:
        conns = [c for c in joined.getIncomingConnections()
                 if not c.getFromLane().getID().startswith(":") and c.getFromLane().getID() not in exclude
                 and c.getFromLane().allows(CAR_CLASS)]
        if not lane_change:
            # the route arrives on the joined lane through the junction: approaches of a merge only, whose link does
            # not yield to the route's (SUMO's traffic yields there); a signal orders its own links
            heading = _end_heading(before)
            conns = [c for c in conns
                     if abs(wrap_angle(_end_heading(c.getFromLane()) - heading)) <= math.radians(MERGE_APPROACH_DEG)
                     and not (own.getState() in _MAJOR_LINKS and c.getState() in _YIELDING_LINKS)
                     and not (own.getTLSID() and c.getTLSID() == own.getTLSID())]
        feeders = _feeder_lanes(net, conns, exclude) if conns else ()
        if feeders:
            out.append(Merge(s, joined.getID(), junction, entry_s, lane_change, feeders))
    return out


def plan_route(net, route: Route) -> RoutePlan:
    """Centre line of the route through its lanes and junctions, with its stop lines."""
    for eid in route.edges:
        if not net.hasEdge(eid):
            raise RouteError(f"route {route.id}: edge {eid!r} is not in the network of {route.town}")
        if not is_car_edge(net.getEdge(eid)):
            raise RouteError(f"route {route.id}: edge {eid!r} is not drivable by cars")
    lanes = choose_lanes(net, route.edges)
    pieces: list[np.ndarray] = []
    spans: list[LaneSpan] = []
    controls: list[PlannedControl] = []
    changes: list[LaneChange] = []
    merge_requests: list = []
    s_total = 0.0
    entry_s, junction_id, route_conn = 0.0, "", None  # the junction just passed: its entry, id, the route's link

    def add_piece(shape: np.ndarray, lane, junction: str = "") -> None:
        nonlocal s_total
        shape = _resample(shape)
        if pieces and len(shape) > 1 and np.allclose(pieces[-1][-1], shape[0], atol=1e-3):
            shape = shape[1:]
        if pieces and len(shape):
            s_total += float(np.hypot(*(shape[0] - pieces[-1][-1])))
        seg = np.sqrt((np.diff(shape, axis=0) ** 2).sum(1)).sum() if len(shape) > 1 else 0.0
        pieces.append(shape)
        spans.append(LaneSpan(s_total, s_total + float(seg), lane.getID(), lane.getEdge().getID(), lane.getIndex(),
                              lane.getWidth(), lane.getSpeed(), junction))
        s_total += float(seg)

    for i, eid in enumerate(route.edges):
        lane = lanes[i]
        shape = np.array(lane.getShape(), dtype=np.float64)
        prev_to = None
        if i > 0:
            arrival = route_connection(lanes[i - 1], net.getEdge(eid), lane)
            prev_to = arrival.getToLane() if arrival is not None else None
        if prev_to is not None and prev_to is not lane:
            # lane change along this edge: blend from the arrival lane to the chosen one
            a = _resample(np.array(prev_to.getShape(), dtype=np.float64))
            b = _resample(np.array(lane.getShape(), dtype=np.float64))
            n = min(len(a), len(b))
            # a brisk change (points are ~1 m apart): the ego spends little time between two lanes,
            # where SUMO traffic sees it on one lane only
            # It starts well clear of the junction behind (20 m or a quarter of the edge), where vehicles
            # that turned in behind the ego are still settling into their lanes: a change begun 8 m after
            # the junction was under way before a follower appeared in the target lane (Town05_long_002).
            length = min(25.0, 0.5 * n)
            start = max(min(max(20.0, 0.25 * n), n - length - 15.0), min(8.0, 0.15 * n))
            w = np.clip((np.arange(n) - start) / max(length, 1.0), 0, 1)[:, None]
            shape = (1 - w) * a[:n] + w * b[:n]
            # where the blend runs in arc length (the expert checks the target lane for a gap before it)
            arc = np.concatenate([[0.0], np.cumsum(np.sqrt((np.diff(shape, axis=0) ** 2).sum(1)))])
            k0 = min(int(math.ceil(start)), n - 1)
            k1 = min(int(math.ceil(start + length)), n - 1)
            gap = float(np.hypot(*(shape[0] - pieces[-1][-1]))) if pieces else 0.0
            side = 1 if lane.getIndex() > prev_to.getIndex() else -1
            changes.append(LaneChange(s_total + gap + float(arc[k0]), s_total + gap + float(arc[k1]), prev_to.getID(),
                                      lane.getID(), side, float(np.hypot(*(b[k0] - a[k0]))), lane.getWidth()))
            if float(arc[k0]) < MERGE_FEEDER_LOOKBACK_M:  # traffic joining the target lane at its start
                merge_requests.append((s_total + gap, lane, junction_id, entry_s, True, None, None))
        if prev_to is not None and route_conn is not None:  # traffic joining the lane the route arrives on
            s_edge = s_total + (float(np.hypot(*(shape[0] - pieces[-1][-1]))) if pieces else 0.0)
            merge_requests.append((s_edge, prev_to, junction_id, entry_s, False, route_conn, lanes[i - 1]))
        add_piece(shape, lane)
        if i + 1 < len(route.edges):
            nxt = net.getEdge(route.edges[i + 1])
            conn = route_connection(lane, nxt, lanes[i + 1])
            ctrl = _control_for(conn)
            if ctrl is not None:
                end = np.array(lane.getShape()[-1])
                before = np.array(lane.getShape()[-2])
                yaw = math.atan2(end[1] - before[1], end[0] - before[0])
                controls.append(PlannedControl(ctrl[0], s_total, float(end[0]), float(end[1]), yaw, ctrl[1],
                                               conn.getTLSID(), int(conn.getTLLinkIndex()), lane.getWidth()))
            entry_s, junction_id, route_conn = s_total, conn.getJunction().getID(), conn
            for ilane in _internal_chain(net, conn):
                add_piece(np.array(ilane.getShape(), dtype=np.float64), ilane, conn.getJunction().getID())

    points = np.concatenate(pieces, axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.sqrt((np.diff(points, axis=0) ** 2).sum(1)))])
    # span boundaries were accumulated piecewise; rescale to the exact polyline length
    scale = s[-1] / max(s_total, 1e-9)
    spans = [LaneSpan(sp.s0 * scale, sp.s1 * scale, sp.lane, sp.edge, sp.lane_index, sp.width, sp.speed_limit, sp.junction) for sp in spans]
    controls = [PlannedControl(c.kind, c.s * scale, c.x, c.y, c.yaw, c.junction, c.tls_id, c.link_index, c.lane_width) for c in controls]
    changes = [LaneChange(c.s0 * scale, c.s1 * scale, c.from_lane, c.to_lane, c.side, c.offset, c.to_width) for c in changes]
    route_lanes = {sp.lane for sp in spans} | {c.from_lane for c in changes}
    merges = [Merge(m.s * scale, m.lane, m.junction, m.entry_s * scale, m.lane_change, m.feeders)
              for m in _merges(net, merge_requests, route_lanes)]
    # the route begins a few metres into its first lane, where the ego spawns: SUMO inserts its own
    # traffic at lane starts, and route completion counts from the spawn point (as CARLA's first waypoint)
    k = int(np.searchsorted(s, min(ROUTE_START_OFFSET_M, 0.1 * s[-1])))
    if k > 0:
        off = float(s[k])
        points, s = points[k:], s[k:] - off
        spans = [LaneSpan(max(sp.s0 - off, 0.0), sp.s1 - off, sp.lane, sp.edge, sp.lane_index, sp.width, sp.speed_limit,
                          sp.junction) for sp in spans if sp.s1 > off]
        controls = [PlannedControl(c.kind, c.s - off, c.x, c.y, c.yaw, c.junction, c.tls_id, c.link_index, c.lane_width)
                    for c in controls]
        changes = [LaneChange(c.s0 - off, c.s1 - off, c.from_lane, c.to_lane, c.side, c.offset, c.to_width) for c in changes]
        merges = [Merge(m.s - off, m.lane, m.junction, m.entry_s - off, m.lane_change, m.feeders) for m in merges]
    return RoutePlan(route=route, points=points, s=s, spans=spans, controls=controls, lane_changes=changes,
                     merges=tuple(merges))
