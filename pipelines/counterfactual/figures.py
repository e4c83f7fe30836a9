"""Figures: the original and the edited scene side by side in BEV (paper Fig. 4), and a 2-D slice of the
student's decision regions with the original and the CF points (paper Fig. 1b)."""

from __future__ import annotations

import math

import numpy as np

from pipelines.counterfactual.constraints import canonical_block
from pipelines.observe.params import ObserveParams
from pipelines.observe.schema import feature_names
from pipelines.world.state import ActorKind, WorldState

_KIND_COLOUR = {int(ActorKind.VEHICLE): "tab:blue", int(ActorKind.MOTORCYCLE): "tab:purple",
                int(ActorKind.BICYCLE): "tab:purple", int(ActorKind.PEDESTRIAN): "tab:orange"}
_STATE_COLOUR = {"r": "red", "u": "red", "y": "gold", "Y": "gold", "G": "green", "g": "limegreen"}
CLASS_COLOURS = ("#7fc97f", "#fdc086", "#f0027f")  # GO, SLOW, STOP


def _box(ax, x, y, yaw, length, width, **kw):
    from matplotlib.patches import Polygon

    c, s = math.cos(yaw), math.sin(yaw)
    pts = [(x + c * dx - s * dy, y + s * dx + c * dy) for dx, dy in
           ((length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2), (length / 2, -width / 2))]
    ax.add_patch(Polygon(pts, closed=True, **kw))


def draw_bev(ax, state: WorldState, title: str, radius: float = 35.0, lanes=None, highlight: set[str] | None = None):
    """Ego-centred bird's-eye view in the ego frame (x forward = up)."""
    ego = state.ego
    highlight = highlight or set()
    ax.set_aspect("equal")
    ax.set_xlim(-radius, radius)
    ax.set_ylim(-radius * 0.4, radius * 1.2)
    ax.set_facecolor("#f4f4f4")
    if lanes:
        for ln in lanes:
            ex, ey = ego.to_ego(ln.shape[:, 0], ln.shape[:, 1])
            if np.min(np.hypot(ex, ey)) < radius * 1.5:
                colour = "#cccccc" if ln.kind in ("road", "internal") else "#e3d7c1"
                ax.plot(-ey, ex, color=colour, lw=max(ln.width * 2.2, 1.0), solid_capstyle="butt", zorder=0)
    a = state.actors
    if len(a):
        ex, ey = ego.to_ego(a.x, a.y)
        for i in np.flatnonzero(np.hypot(ex, ey) < radius * 1.3):
            rel = float(a.yaw[i]) - ego.yaw
            hl = a.ids[i] in highlight
            _box(ax, -float(ey[i]), float(ex[i]), rel + math.pi / 2, float(a.length[i]), float(a.width[i]),
                 facecolor=_KIND_COLOUR.get(int(a.kind[i]), "grey") if not a.parked[i] else "#999999",
                 edgecolor="black" if hl else "none", lw=2.0 if hl else 0, zorder=2)
    for c in state.controls:
        cx, cy = ego.to_ego(c.x, c.y)
        rel = c.yaw - ego.yaw + math.pi / 2
        dx, dy = math.cos(rel + math.pi / 2) * c.lane_width / 2, math.sin(rel + math.pi / 2) * c.lane_width / 2
        ax.plot([-cy - dx, -cy + dx], [cx - dy, cx + dy], color=_STATE_COLOUR.get(c.state, "black"), lw=4, zorder=3)
    _box(ax, 0.0, 0.0, math.pi / 2, ego.length, ego.width, facecolor="black", zorder=4)
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def scene_pair(factual: WorldState, edited: WorldState, factual_label: str, edited_label: str, path, lanes=None,
               highlight: set[str] | None = None, suptitle: str = "") -> None:
    """Draw a factual frame and its edited twin side by side (bird's-eye view) into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(8, 4.6))
    draw_bev(axes[0], factual, f"original: expert {factual_label}", lanes=lanes, highlight=highlight)
    draw_bev(axes[1], edited, f"counterfactual: expert {edited_label}", lanes=lanes, highlight=highlight)
    if suptitle:
        fig.suptitle(suptitle, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def decision_slice(model, query: np.ndarray, cfs: np.ndarray, fx: str, fy: str, ranges: dict, obs: ObserveParams,
                   path, class_labels=("GO", "SLOW", "STOP"), n: int = 120) -> None:
    """Student's class over a grid of (fx, fy) with every other feature at the query's value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    names = list(feature_names(obs.n_slots))
    jx, jy = names.index(fx), names.index(fy)
    gx = np.linspace(*ranges[fx], n)
    gy = np.linspace(*ranges[fy], n)
    GX, GY = np.meshgrid(gx, gy)
    X = np.repeat(query[None, :], GX.size, axis=0)
    X[:, jx], X[:, jy] = GX.ravel(), GY.ravel()
    prob = np.asarray(model.get_booster().inplace_predict(canonical_block(X, obs.n_slots, obs).astype(np.float32)))
    Z = prob.argmax(1).reshape(GX.shape)
    fig, ax = plt.subplots(figsize=(5.2, 4.4))
    ax.pcolormesh(GX, GY, Z, cmap=ListedColormap(CLASS_COLOURS), vmin=-0.5, vmax=2.5, shading="auto", alpha=0.8)
    ax.scatter([query[jx]], [query[jy]], marker="o", s=80, c="black", label="original o")
    if len(cfs):
        ax.scatter(cfs[:, jx], cfs[:, jy], marker="*", s=140, c="white", edgecolors="black", label="counterfactuals o'")
        for c in cfs:
            ax.annotate("", (c[jx], c[jy]), (query[jx], query[jy]), arrowprops={"arrowstyle": "->", "lw": 0.8})
    from matplotlib.patches import Patch

    handles = [Patch(color=CLASS_COLOURS[i], label=class_labels[i]) for i in range(3)]
    ax.legend(handles=handles + ax.get_legend_handles_labels()[0], fontsize=7, loc="upper right")
    ax.set_xlabel(fx)
    ax.set_ylabel(fy)
    ax.set_title("student decision regions (other features at the query's values)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- which CFs the figures show (pure: CF samples and queries tables in, picks out) ----------------------
def pick_scene_cfs(samples, queries, n: int):
    """Up to ``n`` valid, realised CFs for BEV pairs: those that changed the expert's decision (its factual
    class, from the queries table, differs from the target) first, one per edit kind first."""
    import polars as pl

    valid = samples.filter(pl.col("valid") & (pl.col("cf_frame") >= 0))
    factual = queries.select("query_key", pl.col("expert_class").alias("factual_expert_class"))
    valid = (valid.join(factual, on="query_key", how="left")
             .with_columns((pl.col("factual_expert_class") != pl.col("target_class")).fill_null(False).alias("flipped"))
             .sort("flipped", descending=True, maintain_order=True))
    picks = valid.unique(subset=["edit_kind"], keep="first", maintain_order=True).head(n)
    if picks.height < n:
        rest = valid.filter(~pl.col("query_key").is_in(picks["query_key"].implode()))
        picks = pl.concat([picks, rest.head(n - picks.height)])
    return picks


def pick_slice(samples, n_slots: int):
    """``(query, cfs, fx, fy)`` for a decision-region slice, or ``None``: the first query with two or more
    passing CFs that change one slot's x/y and nothing else (the slice at the query's other values then
    holds those CFs exactly); failing that, the best such query, then CFs that also turn that slot."""
    import polars as pl

    names = feature_names(n_slots)
    best, best_key = None, None
    for _, grp in samples.filter(pl.col("passes_check")).group_by(["query_key"], maintain_order=True):
        q = np.array([grp[f"q_{n}"][0] for n in names])
        cfs = grp.select([f"cf_{n}" for n in names]).to_numpy()
        changed = np.abs(cfs - q) > 1e-4
        for k in range(n_slots):
            for rank, free in enumerate(((f"s{k}_x", f"s{k}_y"), (f"s{k}_x", f"s{k}_y", f"s{k}_yaw"))):
                sel = ~changed[:, [j for j, n in enumerate(names) if n not in free]].any(axis=1)
                key = (rank, -int(sel.sum()))
                if sel.any() and (best_key is None or key < best_key):
                    best, best_key = (q, cfs[sel], f"s{k}_x", f"s{k}_y"), key
        if best_key is not None and best_key[0] == 0 and best_key[1] <= -2:
            break
    return best
