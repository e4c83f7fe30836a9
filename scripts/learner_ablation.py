"""The pre-trained learner's ablation table: each step of its recipe on the same Town05 routes, what it bought.

    python scripts/learner_ablation.py          # docs/results/learner_ablation.json -> docs/results/learner_ablation.md

Each row of the manifest (``docs/results/learner_ablation.json``) names a committed evaluation: its leaderboard
(the rows ``flows.evaluate`` wrote, long and short) and, where committed, each set's ``results.json`` (for how
its routes ended). The table gives per route set DS, RC, collisions per km (pedestrian + vehicle + layout),
off-lane and route deviations per km, and how many routes ended blocked or timed out; rows that share a
``recipe`` (one recipe trained with other seeds) are also summarised as one, mean and range over their trainings;
every figure is read from those files.
"""

from __future__ import annotations

import argparse
import json
import re
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MANIFEST = REPO / "docs" / "results" / "learner_ablation.json"
SETS = ("long", "short")
COLLISIONS = ("per_km_collisions_pedestrian", "per_km_collisions_vehicle", "per_km_collisions_layout")


def ends(results: Path) -> Counter:
    """How the routes of one set ended (``meta.end``), and the controller's binding rule when they stood."""
    out: Counter = Counter()
    for rec in json.loads(results.read_text())["_checkpoint"]["records"]:
        end = rec.get("meta", {}).get("end") or "completed"
        rule = ((rec.get("meta", {}).get("end_cause") or {}).get("agent_last") or {}).get("reason")
        out[f"{end} ({rule})" if rule and end != "completed" else end] += 1
    return out


def table(manifest: dict, root: Path) -> str:
    """The Markdown table of the manifest's rows."""
    head = ["| step | what changed | set | DS | RC | collisions / km | off-lane / km | route dev / km | routes ended |",
            "|---|---|---|---:|---:|---:|---:|---:|---|"]
    lines = []
    for row in manifest["rows"]:
        board = json.loads((root / row["leaderboard"]).read_text())
        by_set = {r["route_set"]: r for r in board["rows"] if r["agent"] == "learner"}
        for kind in SETS:
            r = by_set.get(kind)
            if r is None:
                continue
            results = row.get("results", {}).get(kind)
            how = ", ".join(f"{n} {e}" for e, n in ends(root / results).most_common()) if results else "-"
            lines.append(f"| {row['step']} | {row['changed']} | {kind} ({int(r['routes'])}) | {r['DS']:.2f} | {r['RC']:.2f} | "
                         f"{sum(r[c] for c in COLLISIONS):.2f} | {r['per_km_outside_route_lanes']:.2f} | "
                         f"{r['per_km_route_dev']:.2f} | {how} |")
    return "\n".join(head + lines) + "\n"


def recipes(manifest: dict, root: Path) -> str:
    """Recipes trained more than once (rows sharing a ``recipe``): per route set the mean DS and RC over their
    trainings, with the range; empty when no recipe has two trainings."""
    groups: dict[str, list[dict]] = {}
    for row in manifest["rows"]:
        if row.get("recipe"):
            groups.setdefault(row["recipe"], []).append(row)
    groups = {k: v for k, v in groups.items() if len(v) > 1}
    if not groups:
        return ""
    lines = ["| recipe | trainings (steps) | set | DS mean [min, max] over trainings | RC mean [min, max] | collisions / km, mean over trainings |",
             "|---|---|---|---|---|---:|"]
    for name, rows in groups.items():
        boards = [{r["route_set"]: r for r in json.loads((root / row["leaderboard"]).read_text())["rows"]
                   if r["agent"] == "learner"} for row in rows]
        for kind in SETS:
            got = [b[kind] for b in boards if kind in b]
            if len(got) < 2:
                continue
            ds, rc = [r["DS"] for r in got], [r["RC"] for r in got]
            col = sum(sum(r[c] for c in COLLISIONS) for r in got) / len(got)
            lines.append(f"| {name} | {len(got)} ({', '.join(row['step'] for row in rows)}) | {kind} | "
                         f"{sum(ds) / len(ds):.2f} [{min(ds):.2f}, {max(ds):.2f}] | "
                         f"{sum(rc) / len(rc):.2f} [{min(rc):.2f}, {max(rc):.2f}] | {col:.2f} |")
    return "\n".join(lines) + "\n"


def what_it_hits(manifest: dict, root: Path) -> str:
    """Each step's collisions by partner and geometry (long and short together), the report's own table."""
    import sys

    sys.path.insert(0, str(REPO))
    from pipelines.report.tables import collision_rows, collisions_markdown

    records = {f"step {row['step']}": [rec for kind in SETS if kind in row.get("results", {})
                                       for rec in json.loads((root / row["results"][kind]).read_text())["_checkpoint"]["records"]]
               for row in manifest["rows"] if row.get("results")}
    return re.sub(r"^## ", "### ", collisions_markdown(collision_rows(records)), flags=re.M)  # under this page's heading


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", default=str(MANIFEST))
    ap.add_argument("--out", default=str(MANIFEST.with_suffix(".md")))
    args = ap.parse_args(argv)
    manifest = json.loads(Path(args.manifest).read_text())
    over = recipes(manifest, REPO)
    text = (f"# {manifest['title']}\n\n{manifest['note']}\n\n" + table(manifest, REPO) +
            "\n`routes ended`: each route's end, with the controller's binding rule at the end when it stood "
            "(`meta.end_cause.agent_last.reason`). Written by `python scripts/learner_ablation.py` from the files the "
            "manifest names.\n\n" + (f"## Recipes over their trainings\n\nRows of one recipe trained with other seeds "
                                     f"(the manifest's `recipe`), as one:\n\n{over}\n" if over else "") +
            "## What each step hits\n\nLong and short routes together, from each collision's cause "
            "(`meta.collisions`); 'Map had it': the object map had the partner within 2.5 m of its place in the 2 s "
            "before.\n\n" + what_it_hits(manifest, REPO))
    Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
