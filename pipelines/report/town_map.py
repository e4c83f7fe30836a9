"""Bird's-eye picture of a town: roads, sidewalks, crossings, junction control, layout, routes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipelines.files import atomic_path
from pipelines.world.static_map import StaticMap

JUNCTION_COLOURS = {"signal": "#d62728", "stop": "#ff7f0e", "priority": "#8c8c8c", "other": "#b0b0b0"}
ROUTE_COLOURS = {"long": "#1f77b4", "short": "#2ca02c", "tiny": "#9467bd"}


def junction_control(node_type: str) -> str:
    """The control of a junction for the map's legend (signal, stop, priority, other) from its SUMO type."""
    if node_type.startswith("traffic_light"):
        return "signal"
    if node_type in ("allway_stop", "priority_stop"):
        return "stop"
    if node_type in ("priority", "right_before_left", "left_before_right", "zipper"):
        return "priority"
    return "other"


def draw_town_map(static_map: StaticMap, junctions: dict[str, tuple[str, float, float]], plans: list, out_path: Path,
                  title: str = "", dpi: int = 110) -> Path:
    """Write a PNG: lanes, sidewalks, crossings, buildings, poles, parked cars, the junctions in
    ``junctions`` (id -> (SUMO node type, x, y)) coloured by control, and each route plan in
    ``plans`` (RoutePlan) with start (o) and goal (*) markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch, Polygon
    from shapely.geometry import LineString

    xmin, ymin, xmax, ymax = static_map.bounds
    span = max(xmax - xmin, ymax - ymin, 1.0)
    size = 11.0
    fig, ax = plt.subplots(figsize=(size, size * (ymax - ymin + 60) / (xmax - xmin + 60) + 0.6))
    ax.set_facecolor("#eef0e6")

    def lane_patches(kinds):
        out = []
        for ln in static_map.lanes:
            if ln.kind not in kinds or len(ln.shape) < 2:
                continue
            if ln.kind == "walkingarea" and len(ln.shape) >= 3:
                out.append(Polygon(ln.shape, closed=True))
                continue
            g = LineString(ln.shape).buffer(ln.width / 2.0, cap_style="flat")
            if not g.is_empty and g.geom_type == "Polygon":
                out.append(Polygon(np.asarray(g.exterior.coords), closed=True))
        return out

    ax.add_collection(PatchCollection(lane_patches(("sidewalk", "walkingarea")), facecolor="#c9c3b8", edgecolor="none", zorder=1))
    ax.add_collection(PatchCollection([Polygon(p, closed=True) for p in static_map.junctions.values()],
                                      facecolor="#4a4a4a", edgecolor="none", zorder=2))
    ax.add_collection(PatchCollection(lane_patches(("road", "internal")), facecolor="#4a4a4a", edgecolor="none", zorder=2))
    # lane centre lines (thin) show lane count and direction of the roads
    for ln in static_map.lanes:
        if ln.kind == "road":
            ax.plot(ln.shape[:, 0], ln.shape[:, 1], color="#9a9a9a", lw=0.3, zorder=3)
    crossings = lane_patches(("crossing",))
    ax.add_collection(PatchCollection(crossings, facecolor="white", edgecolor="#333333", linewidth=0.3, hatch="||||",
                                      zorder=3, alpha=0.9))
    for jid, (node_type, jx, jy) in sorted(junctions.items()):
        kind = junction_control(node_type)
        ax.add_patch(Circle((jx, jy), radius=max(span / 250, 2.5), facecolor=JUNCTION_COLOURS[kind], edgecolor="black",
                            linewidth=0.4, zorder=6))
    ax.add_collection(PatchCollection([Polygon(b, closed=True) for b in static_map.buildings], facecolor="#a89f91",
                                      edgecolor="#6b645a", linewidth=0.3, zorder=2))
    if len(static_map.parked):
        from pipelines.world.layout import _box

        ax.add_collection(PatchCollection([Polygon(_box(r[:2], r[2], r[3], r[4]), closed=True) for r in static_map.parked],
                                          facecolor="#3b5bdb", edgecolor="none", zorder=4))
    if len(static_map.poles):
        ax.scatter(static_map.poles[:, 0], static_map.poles[:, 1], s=2.5, color="black", zorder=5, linewidths=0)
    handles = [Patch(color=JUNCTION_COLOURS[k], label=f"junction: {k}") for k in ("signal", "stop", "priority")]
    handles += [Patch(color="#a89f91", label="building"), Patch(color="#3b5bdb", label="parked car"),
                Line2D([], [], marker="o", ls="", color="black", markersize=2, label="pole"),
                Patch(facecolor="white", edgecolor="#333333", hatch="||||", label="crossing"),
                Patch(color="#c9c3b8", label="sidewalk")]
    for plan in plans:
        kind = plan.route.kind
        col = ROUTE_COLOURS.get(kind, "magenta")
        ax.plot(plan.points[:, 0], plan.points[:, 1], color=col, lw=2.2, alpha=0.85, zorder=7, solid_capstyle="round")
        ax.plot(*plan.points[0], marker="o", ms=8, color=col, mec="black", zorder=8)
        ax.plot(*plan.points[-1], marker="*", ms=13, color=col, mec="black", zorder=8)
        handles.append(Line2D([], [], color=col, lw=2.2, label=f"{kind} route {plan.length:.0f} m (o start, * goal)"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    ax.set_xlim(xmin - 30, xmax + 30)
    ax.set_ylim(ymin - 30, ymax + 30)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or static_map.town)
    out_path = Path(out_path)
    with atomic_path(out_path, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return out_path


def controlled_junctions(net) -> dict[str, tuple[str, float, float]]:
    """Junctions where at least three car roads meet: id -> (SUMO node type, x, y)."""
    from pipelines.world.network import is_car_edge

    out = {}
    for node in net.getNodes():
        roads = ({e.getFromNode().getID() for e in node.getIncoming() if is_car_edge(e)}
                 | {e.getToNode().getID() for e in node.getOutgoing() if is_car_edge(e)})
        if len(roads) >= 3:
            x, y = node.getCoord()[:2]
            out[node.getID()] = (node.getType(), float(x), float(y))
    return out


def render_town_picture(town_dir: Path, out_path: Path, route_ids: dict[str, str] | None = None) -> Path:
    """Picture of a built town directory with one route of each kind (the first, or ``route_ids[kind]``)."""
    from pipelines.world.network import plan_route, read_net
    from pipelines.world.route import ROUTE_KINDS, read_routes
    from pipelines.world.static_map import load_static_map
    from pipelines.world.town import TownFiles, read_summary

    files = TownFiles(Path(town_dir))
    files.validate(check_hashes=False)
    net = read_net(files.net)
    summary = read_summary(files)
    town = summary["town"]
    static_map = load_static_map(town, files.net, files.layout, net=net)
    routes = read_routes(files.routes)
    plans = []
    for kind in ROUTE_KINDS:
        pick = [r for r in routes if r.kind == kind and (not route_ids or route_ids.get(kind) in (None, r.id))]
        if pick:
            plans.append(plan_route(net, pick[0]))
    j = summary["junctions"]
    lay = summary["layout"]
    title = (f"{town}: {summary['road_km']:.1f} km of road; junctions: {j.get('signal', 0)} signal, "
             f"{j.get('allway_stop', 0)} all-way stop, {j.get('priority_stop', 0)} priority stop, {j.get('priority', 0)} priority; "
             f"{lay['buildings']} buildings, {lay['poles']} poles, {lay['parked_cars']} parked cars")
    return draw_town_map(static_map, controlled_junctions(net), plans, out_path, title=title)
