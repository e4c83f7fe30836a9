"""The project CLI: ``cfd <stage> [options]`` runs one stage's flow (the same as ``python -m flows.<stage>``)."""

from __future__ import annotations

import importlib
import sys

STAGES = {
    "inputs": "flows.inputs",
    "towns": "flows.towns",
    "collect": "flows.collect",
    "serve": "flows.serve",
    "observe": "flows.observe",
    "student": "flows.student",
    "counterfactuals": "flows.counterfactuals",
    "render": "flows.render",
    "train": "flows.train",
    "evaluate": "flows.evaluate",
    "report": "flows.report",
}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    known = STAGES
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in known:
        print("usage: cfd <stage> [options]\nstages: " + ", ".join(known), file=sys.stderr)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    from flows.common import run_cli

    run_cli(importlib.import_module(known[argv[0]]).main, argv[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
