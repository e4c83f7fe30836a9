"""Where a route can start and end: the rules every generated route passes, and the reason a user's route fails them.

A route is refused (``start_refusal`` says why, in one line naming the route) when

* its first or its last edge is shorter than ``RouteGenParams.min_end_edge_m``: the ego spawns a few metres
  into its first lane (``network.ROUTE_START_OFFSET_M`` plus half its length), and OSM networks are full of
  stubs of 0.33 m at lane-count changes and junction splits where SUMO refuses to depart a car
  (``Invalid departLane definition``: the lane the plan starts on is not a lane of the stub);
* its first edge is a start hazard (:func:`start_hazards`): a fringe edge (no edge leads into it: a scenario's
  traffic enters the network there) or an edge where the scenario's own vehicles, flows or trips depart
  (``scenario.departure_edges``): SUMO inserts them there, into or onto the ego standing at its start;
* it does not plan on the network (a ``RouteError`` of ``plan_route``).

These are pure checks on the network. :class:`DepartureCheck` then asks SUMO itself: it adds a test vehicle
on the route the way the session adds the ego (``World.start``: ``depart="now"``, the plan's start lane,
speed 0), steps once and requires the vehicle on the route's first edge. Generated routes pass both before
they are kept (``routes_gen.generate_routes``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from pipelines.world.network import CAR_CLASS, is_car_edge
from pipelines.world.params import RouteGenParams
from pipelines.world.route import Route, RouteError

# where the session spawns the ego on its plan (World.start): its first point is this far along the plan
SPAWN_S = 0.5


def fringe_edges(net) -> frozenset[str]:
    """Car edges no other edge leads into (by a connection a car may take): where traffic enters the network."""
    out = set()
    for e in net.getEdges():
        if not is_car_edge(e):
            continue
        feeds = [c for conns in e.getIncoming().values() for c in conns
                 if c.getFromLane().allows(CAR_CLASS) and c.getToLane().allows(CAR_CLASS)]
        if not feeds:
            out.add(e.getID())
    return frozenset(out)


def start_hazards(net, departures: Mapping[str, str] | None = None) -> dict[str, str]:
    """Edges a route must not start on, each with the reason in words: the fringe edges of the network and the
    edges where the scenario inserts vehicles (``departures``: edge -> what departs there)."""
    out = {e: "a fringe edge (no edge leads into it: traffic enters the network there)" for e in sorted(fringe_edges(net))}
    for e, what in sorted((departures or {}).items()):
        out.setdefault(e, f"an edge where the scenario inserts vehicles ({what})")
    return out


def end_edge_problem(net, edges: tuple[str, ...], params: RouteGenParams) -> str | None:
    """Why the first or last edge of ``edges`` is too short for the ego (None when both are long enough)."""
    from pipelines.world.network import car_lanes

    for which, eid in (("first", edges[0]), ("last", edges[-1])):
        if not net.hasEdge(eid) or not is_car_edge(net.getEdge(eid)):
            continue  # plan_route names it
        length = car_lanes(net.getEdge(eid))[0].getLength()
        if length < params.min_end_edge_m:
            return (f"its {which} edge {eid!r} is {length:.2f} m long, shorter than the {params.min_end_edge_m:g} m "
                    "the ego needs to start or stop on")
    return None


def start_refusal(net, route: Route, params: RouteGenParams = RouteGenParams(),
                  hazards: Mapping[str, str] | None = None) -> str | None:
    """The reason ``route`` cannot start, in one line naming it, or None when it can.

    Pure: the network, the route, the route-generation params and the start hazards (:func:`start_hazards`:
    edge -> reason; None means the network's fringe edges only). SUMO's own departure check is
    :class:`DepartureCheck`.
    """
    from pipelines.world.network import plan_route

    if not route.edges:
        return f"route {route.id}: it has no edges"
    try:
        plan_route(net, route)
    except RouteError as e:
        msg = str(e)
        return msg if msg.startswith(f"route {route.id}") else f"route {route.id}: {msg}"
    problem = end_edge_problem(net, route.edges, params)
    if problem:
        return f"route {route.id} cannot start: {problem}"
    hazards = start_hazards(net) if hazards is None else hazards
    if route.edges[0] in hazards:
        return f"route {route.id} cannot start: its first edge {route.edges[0]!r} is {hazards[route.edges[0]]}"
    return None


def refusals(net, routes, params: RouteGenParams = RouteGenParams(),
             hazards: Mapping[str, str] | None = None) -> dict[str, str]:
    """``start_refusal`` of every route that cannot start: route id -> its one-line reason (empty: all can)."""
    out = {}
    for r in routes:
        why = start_refusal(net, r, params, hazards)
        if why is not None:
            out[r.id] = why
    return out


def traci_connect(sumo_cmd: list[str]):
    """SUMO started on ``sumo_cmd`` in its own process and a TraCI connection to it (so it runs beside a libsumo
    ``World`` in this process); close the connection to end it."""
    import contextlib
    import io
    import subprocess

    import traci
    from sumolib.miscutils import getFreeSocketPort

    port = getFreeSocketPort()
    proc = subprocess.Popen([*sumo_cmd, "--remote-port", str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    # traci.start waits 1 s between connection attempts; SUMO reads a network in a fraction of that
    with contextlib.redirect_stdout(io.StringIO()):  # its "Retrying in ..." lines
        return traci.connect(port, numRetries=1200, proc=proc, waitBetweenRetries=0.05)


def standing_traffic_edges(sumo_cmd: list[str], warmup_s: float, window_s: float, span_m: float,
                           sample_s: float = 1.0, standing_mps: float = 0.5, min_share: float = 0.05) -> dict[str, str]:
    """Edges where the traffic of a town stands on the ego's start, each with the reason in words: SUMO run on
    ``sumo_cmd`` (the town's own command line, as ``World.start`` runs it) through the warm-up, then sampled every
    ``sample_s`` for ``window_s`` (as long as ``World.start`` waits for a clear start); an edge is one where in at
    least ``min_share`` of the samples a vehicle stood (below ``standing_mps``) with its rear within the first
    ``span_m`` of a lane (where the ego spawns). The ramp scenario's off-ramp queue stood on the starts of 8 of its 24
    generated routes (in 16-71 % of the samples), and ``World.start`` refused them; its motorway had one car standing
    there for one sample, which the start's own wait rides out."""
    conn = traci_connect(sumo_cmd)
    try:
        step = float(conn.simulation.getDeltaT())
        for _ in range(int(round(warmup_s / step))):
            conn.simulationStep()
        every = max(1, int(round(sample_s / step)))
        samples = max(1, int(round(window_s / sample_s)))
        held: dict[str, int] = {}
        example: dict[str, str] = {}
        for _ in range(samples):
            here = set()
            for vid in conn.vehicle.getIDList():
                edge = conn.vehicle.getRoadID(vid)
                if (not edge or edge.startswith(":") or conn.vehicle.getSpeed(vid) >= standing_mps
                        or conn.vehicle.getLanePosition(vid) - conn.vehicle.getLength(vid) > span_m):
                    continue
                here.add(edge)
                example.setdefault(edge, vid)
            for edge in here:
                held[edge] = held.get(edge, 0) + 1
            for _ in range(every):
                conn.simulationStep()
        return {e: (f"an edge where the town's traffic stands on the ego's start (first {example[e]}; in "
                    f"{100 * k / samples:.0f} % of the {window_s:.0f} s after the warm-up)")
                for e, k in sorted(held.items()) if k >= min_share * samples}
    finally:
        conn.close()


class DepartureCheck:
    """SUMO's own verdict on where a route departs: one SUMO process per network (no traffic), a test vehicle
    added on each route as ``World.start`` adds the ego, one step, and the vehicle must be on the route's first
    edge. Runs SUMO through TraCI (its own process), so it works beside a libsumo ``World`` in this process.

    Use as a context manager; :meth:`refusal` returns SUMO's reason in one line, or None. Its cost, measured on
    the shipped game scenarios: 0.06 s (cross) to 0.8 s (DRT, 740 car edges) to start SUMO on the network,
    then 0.5-0.9 ms a route.
    """

    def __init__(self, net_path: Path, ego_length: float = 4.6, ego_width: float = 1.9):
        self.net_path = Path(net_path)
        self.ego_length, self.ego_width = ego_length, ego_width
        self._conn = None
        self._n = 0
        self.checked = 0

    def __enter__(self) -> DepartureCheck:
        from pipelines.world.maps import sumo_binary
        from pipelines.world.session import EGO_TYPE

        self._conn = traci_connect([sumo_binary("sumo"), "-n", str(self.net_path), "--no-step-log", "true",
                                    "--no-warnings", "true", "--duration-log.disable", "true", "--step-length", "0.1",
                                    "--collision.action", "none", "--xml-validation", "never",
                                    "--xml-validation.net", "never"])
        self._conn.vehicletype.copy("DEFAULT_VEHTYPE", EGO_TYPE)
        self._conn.vehicletype.setVehicleClass(EGO_TYPE, CAR_CLASS)
        self._conn.vehicletype.setLength(EGO_TYPE, self.ego_length)
        self._conn.vehicletype.setWidth(EGO_TYPE, self.ego_width)
        self._conn.vehicletype.setMinGap(EGO_TYPE, 0.5)
        return self

    def __exit__(self, *exc) -> None:
        if self._conn is not None:
            try:
                self._conn.close()
            finally:
                self._conn = None

    def refusal(self, edges: tuple[str, ...], depart_lane: int) -> str | None:
        """Why SUMO does not put a car departing on lane ``depart_lane`` of ``edges[0]`` (at rest, now) on
        that edge within one step; None when it does."""
        import traci

        from pipelines.world.session import EGO_TYPE

        c = self._conn
        self._n += 1
        self.checked += 1
        vid, rid = f"probe{self._n}", f"probe_route{self._n}"
        try:
            c.route.add(rid, list(edges))
            c.vehicle.add(vid, rid, typeID=EGO_TYPE, depart="now", departLane=str(depart_lane), departSpeed="0")
        except traci.TraCIException as e:
            return f"SUMO refuses to depart a car on it: {' '.join(str(e).replace(repr(vid), 'the ego').split())}"
        c.simulationStep()
        try:
            if vid not in c.vehicle.getIDList():
                return (f"SUMO did not insert a car on lane {depart_lane} of its first edge {edges[0]!r} "
                        "(an empty network, one step)")
            road = c.vehicle.getRoadID(vid)
            if road != edges[0]:
                return f"SUMO put the departing car on {road!r}, not on its first edge {edges[0]!r}"
            return None
        finally:
            if vid in c.vehicle.getIDList() or vid in c.simulation.getPendingVehicles():
                c.vehicle.remove(vid)
            c.simulationStep()


def spawn_lane_index(plan) -> int:
    """The lane index the session departs the ego on (``World.start``: the plan's span at its spawn point)."""
    return plan.span_at(SPAWN_S).lane_index

