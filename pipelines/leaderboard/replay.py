"""Replays of evaluated routes: a bird's-eye GIF per route and a one-page summary per agent.

The GIF follows the ego over the static map (lanes, buildings, poles), draws the
traffic and the route's signals from the trace, and marks every infraction where
and when it happened (a labelled cross that stays for the rest of the replay).
A route with a collision also gets a still picture (:func:`collision_figure`): the
seconds before each contact with what the agent predicted drawn over the truth.
"""

from __future__ import annotations

import textwrap

import numpy as np

from pipelines.files import atomic_path
from pipelines.world.geometry import box_corners

KIND_COLOURS = {0: "#3465a4", 1: "#75507b", 2: "#4e9a06", 3: "#ce5c00"}  # vehicle, motorcycle, bicycle, pedestrian
SIGNAL_COLOURS = {"r": "#cc0000", "u": "#cc0000", "y": "#edd400", "Y": "#edd400", "G": "#4e9a06", "g": "#8ae234",
                  "s": "#cc0000", "m": "#fcaf3e", "o": "#888a85", "O": "#888a85"}
INFRACTION_SHORT = {"collisions_pedestrian": "ped", "collisions_vehicle": "veh", "collisions_layout": "layout",
                    "red_light": "red", "stop_infraction": "stop", "outside_route_lanes": "off-lane",
                    "route_dev": "dev", "route_timeout": "timeout", "vehicle_blocked": "blocked"}



def draw_static_map(ax, static_map, plan, lane_width: float, pole_size: float) -> None:
    """The town under a replay: lanes, walkways, buildings, poles and the route's centre line (dashed)."""
    from matplotlib.collections import LineCollection, PolyCollection

    lanes = [ln.shape for ln in static_map.lanes if ln.kind in ("road", "internal")]
    ax.add_collection(LineCollection(lanes, colors="#d3d7cf", linewidths=lane_width, zorder=0))
    walks = [ln.shape for ln in static_map.lanes if ln.kind in ("sidewalk", "crossing")]
    if walks:
        ax.add_collection(LineCollection(walks, colors="#eeeeec", linewidths=2, zorder=0))
    if static_map.buildings:
        ax.add_collection(PolyCollection(static_map.buildings, facecolors="#babdb6", edgecolors="#888a85", zorder=1))
    if len(static_map.poles):
        ax.scatter(static_map.poles[:, 0], static_map.poles[:, 1], s=pole_size, c="#2e3436", zorder=2)
    ax.plot(plan.points[:, 0], plan.points[:, 1], color="#729fcf", lw=1.0, ls="--", zorder=2)

def _mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def replay_frames(trace, fps: float, step_length: float, max_frames: int) -> np.ndarray:
    """Steps to draw: ``fps`` frames per simulated second, at most ``max_frames``, always those with an infraction."""
    steps = trace["step"].to_numpy()
    every = max(int(round(1.0 / (fps * step_length))), 1)
    keep = steps[(steps % every) == 0]
    if len(keep) > max_frames:
        keep = keep[np.linspace(0, len(keep) - 1, max_frames).round().astype(int)]
    marked = steps[trace["infractions"].to_numpy() != ""]
    return np.unique(np.concatenate([keep, marked, steps[-1:]]))


def render_replay(tables: dict, static_map, plan, infractions: list, title: str, fps: float = 5.0,
                  step_length: float = 0.1, max_frames: int = 400, view_m: float = 70.0) -> list[np.ndarray]:
    """RGB frames (H, W, 3) of a route's replay from its trace tables (``Trace.tables()``)."""
    plt = _mpl()
    from matplotlib.collections import PolyCollection

    trace, actors, signals = tables["trace"], tables["trace_actors"], tables["trace_signals"]
    frames_steps = replay_frames(trace, fps, step_length, max_frames)
    by_step_actors = actors.partition_by("step", as_dict=True) if actors.height else {}
    by_step_signals = signals.partition_by("step", as_dict=True) if signals.height else {}
    tr = {k: trace[k].to_numpy() for k in ("step", "time", "x", "y", "yaw", "speed", "length", "width")}
    row_of = {int(s): i for i, s in enumerate(tr["step"])}

    fig, ax = plt.subplots(figsize=(5, 5), dpi=72)
    fig.subplots_adjust(0.02, 0.02, 0.98, 0.92)
    draw_static_map(ax, static_map, plan, lane_width=5, pole_size=4)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    dyn = PolyCollection([], zorder=4)
    ax.add_collection(dyn)
    ego_poly = PolyCollection([], facecolors="#ef2929", edgecolors="#a40000", zorder=5)
    ax.add_collection(ego_poly)
    sig = ax.scatter([], [], s=30, zorder=6, edgecolors="k", linewidths=0.5)
    marks = []
    frames = []
    inf_sorted = sorted(infractions, key=lambda i: i.step)
    shown = 0
    for step in frames_steps:
        i = row_of.get(int(step))
        if i is None:
            continue
        x, y = tr["x"][i], tr["y"][i]
        ego_poly.set_verts([box_corners(x, y, tr["yaw"][i], tr["length"][i], tr["width"][i])])
        a = by_step_actors.get((int(step),))
        if a is not None and a.height:
            polys = box_corners(a["x"].to_numpy(), a["y"].to_numpy(), a["yaw"].to_numpy(),
                                a["length"].to_numpy(), a["width"].to_numpy())
            kinds = a["kind"].to_numpy()
            parked = a["parked"].to_numpy()
            dyn.set_verts(list(polys))
            dyn.set_facecolors(["#555753" if p else KIND_COLOURS.get(int(k), "#3465a4") for k, p in zip(kinds, parked)])
        else:
            dyn.set_verts([])
        sg = by_step_signals.get((int(step),))
        if sg is not None and sg.height:
            sig.set_offsets(np.stack([sg["x"].to_numpy(), sg["y"].to_numpy()], 1))
            sig.set_facecolors([SIGNAL_COLOURS.get(s, "#888a85") for s in sg["state"].to_list()])
        else:
            sig.set_offsets(np.zeros((0, 2)))
        while shown < len(inf_sorted) and inf_sorted[shown].step <= step:
            e = inf_sorted[shown]
            marks.append(ax.plot(e.x, e.y, marker="X", ms=11, color="#a40000", mec="w", zorder=7)[0])
            marks.append(ax.annotate(INFRACTION_SHORT.get(e.kind, e.kind), (e.x, e.y), xytext=(6, 6),
                                     textcoords="offset points", fontsize=8, color="#a40000", weight="bold", zorder=8))
            shown += 1
        h = view_m / 2
        ax.set_xlim(x - h, x + h)
        ax.set_ylim(y - h, y + h)
        ax.set_title(f"{title}\nt={tr['time'][i]:.1f}s  v={tr['speed'][i]:.1f} m/s  infractions={shown}", fontsize=8)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    return frames


COLLISION_OFFSETS_S = (-2.0, -1.0, 0.0)  # the moments a collision picture shows, relative to the contact


def _nearest_record(records: list, t: float):
    """The state of ``records`` closest to time ``t`` and the agent's debug record decided closest to it (None when
    the agent kept none, or none within half a second)."""
    state = min(records, key=lambda sr: abs(sr[0].time - t))[0]
    said = [sr for sr in records if sr[1] is not None]
    near = min(said, key=lambda sr: abs(sr[0].time - state.time)) if said else None
    return state, (near[1] if near is not None and abs(near[0].time - state.time) <= 0.5 else None)


def collision_figure(collisions: list, static_map, plan, title: str, view_m: float = 36.0):
    """One row per collision (``Trace.collisions``: the infraction and its last ``(state, debug record)`` pairs), one
    panel per :data:`COLLISION_OFFSETS_S`: the truth (the traffic, the partner outlined in red, the ego) and, over it,
    what the agent said at that moment: the learner's predicted objects (orange, dashed) and waypoints (magenta), the
    expert's binding hazard; the panel's title says the controller's rule and speeds. A person sees what it missed."""
    plt = _mpl()
    from matplotlib.collections import PolyCollection

    from pipelines.leaderboard.explain import collision_words

    rows = len(collisions)
    fig, axes = plt.subplots(rows, len(COLLISION_OFFSETS_S), figsize=(3.6 * len(COLLISION_OFFSETS_S), 3.9 * rows + 0.4),
                             dpi=80, squeeze=False)
    for r, (inf, records) in enumerate(collisions):
        partner = inf.actor
        for c, off in enumerate(COLLISION_OFFSETS_S):
            ax = axes[r, c]
            state, rec = _nearest_record(records, inf.time + off)
            ego = state.ego
            draw_static_map(ax, static_map, plan, lane_width=6, pole_size=6)
            a = state.actors
            if len(a):
                polys = box_corners(a.x, a.y, a.yaw, a.length, a.width)
                colours = ["#555753" if p else KIND_COLOURS.get(int(k), "#3465a4") for k, p in zip(a.kind, a.parked)]
                edges = ["#cc0000" if i == partner else "none" for i in a.ids]
                ax.add_collection(PolyCollection(list(polys), facecolors=colours, edgecolors=edges, linewidths=2.0, zorder=4))
            if partner.startswith("building_"):
                ax.add_collection(PolyCollection([static_map.buildings[int(partner[9:])]], facecolors="none",
                                                 edgecolors="#cc0000", linewidths=2.0, zorder=4))
            elif partner.startswith("pole_"):
                k = int(partner[5:])
                ax.scatter([static_map.poles[k, 0]], [static_map.poles[k, 1]], s=60, facecolors="none", edgecolors="#cc0000",
                           linewidths=2.0, zorder=4)
            ax.add_collection(PolyCollection([box_corners(ego.x, ego.y, ego.yaw, ego.length, ego.width)],
                                             facecolors="#ef2929", edgecolors="#a40000", zorder=5))
            said = ""
            if rec is not None:
                objs = rec.get("objects")
                if objs is not None and len(objs):
                    ox, oy = ego.to_world(np.asarray(objs.x), np.asarray(objs.y))
                    opoly = box_corners(ox, oy, np.asarray(objs.yaw) + ego.yaw, np.maximum(np.asarray(objs.length), 0.5),
                                        np.maximum(np.asarray(objs.width), 0.5))
                    ax.add_collection(PolyCollection(list(opoly), facecolors="none", edgecolors="#f57900", linewidths=1.5,
                                                     linestyles="--", zorder=6))
                if "waypoints" in rec:
                    wp = np.asarray(rec["waypoints"], np.float64).reshape(-1, 2)
                    wx, wy = ego.to_world(wp[:, 0], wp[:, 1])
                    ax.plot(np.r_[ego.x, wx], np.r_[ego.y, wy], "-o", color="#ad7fa8", ms=2.5, lw=1.2, zorder=7)
                if "reason" in rec:
                    said = f"\n{rec['reason']}: want {rec.get('desired_speed', 0.0):.1f} (wp {rec.get('waypoint_speed', 0.0):.1f}) " \
                           f"m/s, {rec.get('n_objects', 0)} obj"
                elif "hazard" in rec:
                    said = f"\nhazard {rec['hazard']} {rec.get('hazard_actor', '')}"
            h = view_m / 2
            ax.set_xlim(ego.x - h, ego.x + h)
            ax.set_ylim(ego.y - h, ego.y + h)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"t{state.time - inf.time:+.1f} s  v={ego.speed:.1f} m/s{said}", fontsize=8)
        if inf.cause:
            axes[r, 0].set_ylabel("\n".join(textwrap.wrap(collision_words(inf.cause), 55)[:4]), fontsize=7)
    fig.suptitle(f"{title}\ntruth: boxes (partner in red)  predicted: objects orange dashed, waypoints magenta", fontsize=9)
    fig.tight_layout()
    return fig


def write_gif(frames: list[np.ndarray], path, fps: float) -> None:
    """Write frames as a looping GIF (atomically)."""
    import imageio.v2 as imageio

    with atomic_path(path, keep_suffix=True) as tmp:  # the temporary name keeps ".gif": imageio picks the format from it
        imageio.mimsave(tmp, frames, duration=1.0 / fps, loop=0)


def summary_figure(docs: dict, agent: str):
    """One page per agent: DS/RC/IS per route set, DS per route, per-km infractions (pooled)."""
    plt = _mpl()
    sets = list(docs)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    fig.suptitle(f"{agent}: closed-loop leaderboard (CARLA leaderboard 1.0 rules)", fontsize=13)
    ax = axes[0, 0]
    w = 0.25
    xs = np.arange(len(sets))
    for j, (key, label) in enumerate((("score_composed", "DS"), ("score_route", "RC"), ("score_penalty", "IS x100"))):
        vals = [docs[s]["_checkpoint"]["global_record"]["scores"][key] * (100 if key == "score_penalty" else 1) for s in sets]
        err = [float(docs[s]["_checkpoint"]["global_record"]["scores_std_dev"][key]) * (100 if key == "score_penalty" else 1)
               for s in sets]  # NaN for a one-route set: no bar
        ax.bar(xs + (j - 1) * w, vals, w, yerr=err, label=label, capsize=3)
    ax.set_xticks(xs, sets)
    ax.set_ylim(0, 110)
    ax.legend(fontsize=8)
    ax.set_title("means over routes (+- std)")
    ax = axes[0, 1]
    for s in sets:
        recs = docs[s]["_checkpoint"]["records"]
        ax.scatter([r["scores"]["score_route"] for r in recs], [r["scores"]["score_composed"] for r in recs], label=s, s=25)
    ax.set_xlabel("RC per route")
    ax.set_ylabel("DS per route")
    ax.set_xlim(-5, 105)
    ax.set_ylim(-5, 105)
    ax.legend(fontsize=8)
    ax.set_title("routes")
    ax = axes[1, 0]
    keys = list(INFRACTION_SHORT)
    for j, s in enumerate(sets):
        inf = docs[s]["_checkpoint"]["global_record"]["infractions"]
        ax.bar(np.arange(len(keys)) + (j - (len(sets) - 1) / 2) * (0.8 / max(len(sets), 1)), [inf[k] for k in keys],
               0.8 / max(len(sets), 1), label=s)
    ax.set_xticks(np.arange(len(keys)), [INFRACTION_SHORT[k] for k in keys], rotation=30, fontsize=8)
    ax.set_ylabel("per km driven (pooled)")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.legend(fontsize=8)
    ax.set_title("infractions per km")
    ax = axes[1, 1]
    ax.axis("off")
    lines = []
    for s in sets:
        g = docs[s]["_checkpoint"]["global_record"]
        sc = g["scores"]
        lines.append(f"{s}: {len(docs[s]['_checkpoint']['records'])} routes, {g['meta']['km_driven']:.2f} km driven")
        lines.append(f"   DS {sc['score_composed']:.2f}  RC {sc['score_route']:.2f}  IS {sc['score_penalty']:.3f}")
        for rid, _, status in g["meta"].get("exceptions", [])[:6]:
            lines.append(f"   {rid}: {status}")
    ax.text(0, 1, "\n".join(lines), va="top", family="monospace", fontsize=8)
    fig.tight_layout()
    return fig
