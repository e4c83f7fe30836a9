"""Build a town's road network from its recipe: netgenerate, then the junction-control plan.

Pure in the sense that matters: the same recipe gives the same bytes (SUMO's
generated-on header, which holds a timestamp and the output path, is normalised).
"""

from __future__ import annotations

import random
import re
import subprocess
import tempfile
from pathlib import Path

from pipelines.files import atomic_path
from pipelines.world.recipes import TownRecipe

_HEADER = re.compile(r"<!-- generated on .*?-->\s*", re.S)


def sumo_binary(name: str) -> str:
    """Path of a SUMO command-line tool shipped by the eclipse-sumo wheel."""
    import sumo

    path = Path(sumo.SUMO_HOME) / "bin" / name
    if not path.exists():
        raise FileNotFoundError(f"SUMO tool {name} not found at {path}: is eclipse-sumo installed?")
    return str(path)


def sumo_tool(name: str) -> str:
    """The path of one of SUMO's tool scripts (e.g. ``randomTrips.py``)."""
    import sumo

    path = Path(sumo.SUMO_HOME) / "tools" / name
    if not path.exists():
        raise FileNotFoundError(f"SUMO tool script {name} not found at {path}")
    return str(path)


def normalise_sumo_header(text: str) -> str:
    """Drop the 'generated on <time> by ... options' comment so identical runs give identical files."""
    return _HEADER.sub("", text, count=1)


def run_tool(args: list[str], what: str) -> None:
    """Run a SUMO binary or tool; a non-zero exit raises with the end of its stderr."""
    proc = subprocess.run(args, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{what} failed ({Path(args[0]).name} exit {proc.returncode}): {proc.stderr.strip()[-800:]}")


def junction_plan(net, recipe: TownRecipe) -> dict[str, str]:
    """Seeded choice of a control type for every junction where >= 3 car roads meet."""
    from pipelines.world.network import is_car_edge

    rng = random.Random(recipe.seed)
    plan = {}
    for node in sorted(net.getNodes(), key=lambda n: n.getID()):
        incoming = [e for e in node.getIncoming() if is_car_edge(e)]
        outgoing = [e for e in node.getOutgoing() if is_car_edge(e)]
        roads = {e.getFromNode().getID() for e in incoming} | {e.getToNode().getID() for e in outgoing}
        if len(roads) < 3:
            continue
        u = rng.random()
        if u < recipe.signal_share:
            plan[node.getID()] = "traffic_light"
        elif u < recipe.signal_share + recipe.stop_share:
            plan[node.getID()] = "allway_stop" if rng.random() < 0.5 else "priority_stop"
        else:
            plan[node.getID()] = "priority"
    return plan


def build_map(recipe: TownRecipe, out_path: Path) -> Path:
    """Generate ``out_path`` (a .net.xml) from the recipe, atomically."""
    from pipelines.world.network import read_net

    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw.net.xml"
        run_tool([sumo_binary("netgenerate"), *recipe.netgenerate, "--seed", str(recipe.seed), "--no-warnings",
                  "-o", str(raw)], f"netgenerate for {recipe.name}")
        plan = junction_plan(read_net(raw), recipe)
        patch = Path(tmp) / "controls.nod.xml"
        nodes = read_net(raw).getNodes()
        coords = {n.getID(): n.getCoord() for n in nodes}
        patch.write_text("<nodes>\n" + "".join(
            f'  <node id="{jid}" x="{coords[jid][0]:.2f}" y="{coords[jid][1]:.2f}" type="{kind}"/>\n'
            for jid, kind in sorted(plan.items())) + "</nodes>\n")
        final = Path(tmp) / "town.net.xml"
        run_tool([sumo_binary("netconvert"), "-s", str(raw), "--node-files", str(patch), "--crossings.guess",
                  "--walkingareas", "--tls.default-type", "static", "--junctions.corner-detail", "5",
                  "--no-turnarounds.except-deadend", "--no-warnings", "-o", str(final)], f"netconvert for {recipe.name}")
        text = normalise_sumo_header(final.read_text())
        with atomic_path(out_path) as tmp_out:
            tmp_out.write_text(text)
    return out_path
