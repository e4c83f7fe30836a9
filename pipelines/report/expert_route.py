"""Plot of one expert route from its raw log: speed and target speed over time, with the hazards that slowed or stopped it."""

from __future__ import annotations

from pathlib import Path

import polars as pl

HAZARD_COLOURS = {
    "red_light": "#d62728", "yellow_light": "#ffbf00", "stop_sign": "#8c1d1d", "yield": "#9467bd",
    "vehicle": "#1f77b4", "pedestrian": "#2ca02c", "two_wheeler": "#17becf", "junction_blocked": "#e377c2",
    "turn": "#bcbd22", "junction": "#c5b0d5", "speed_limit": "#7f7f7f", "route_end": "#000000",
}
ACTION_NAMES = {0: "GO", 1: "SLOW", 2: "STOP"}


def plot_expert_route(frames: pl.DataFrame, png: Path, title: str | None = None) -> Path:
    """``frames``: the frames table of one route shard (pipelines.collect.schema.FRAMES_SCHEMA)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = frames.sort("frame")
    t = f["time"].to_numpy()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(13, 5.2), sharex=True, gridspec_kw={"height_ratios": [4, 1]})
    hazards = f["hazard"].to_list()
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.5
    seen = set()
    for i, h in enumerate(hazards):  # shade each frame by the hazard that bound the expert's target speed
        if h in HAZARD_COLOURS:
            ax.axvspan(t[i] - dt / 2, t[i] + dt / 2, color=HAZARD_COLOURS[h], alpha=0.25, lw=0,
                       label=h.replace("_", " ") if h not in seen else None)
            seen.add(h)
    ax.plot(t, f["ego_speed"].to_numpy(), color="k", lw=1.6, label="speed")
    ax.plot(t, f["target_speed"].to_numpy(), color="tab:orange", lw=1.0, ls="--", label="target speed")
    ax.set_ylabel("m/s")
    ax.set_ylim(bottom=-0.3)
    ax.legend(loc="upper left", fontsize=8, frameon=False, bbox_to_anchor=(1.005, 1.0))
    ax.set_title(title or f"{f['route_id'][0]}: the expert's speed and the hazard that bound its target speed")
    ax2.step(t, f["action_class"].to_numpy(), where="mid", color="tab:blue")
    ax2.set_yticks(list(ACTION_NAMES), list(ACTION_NAMES.values()))
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("action")
    fig.tight_layout()
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
