"""Every public function and class of ``pipelines/`` says in a docstring what it is for."""

from __future__ import annotations

import ast
from pathlib import Path

PIPELINES = Path(__file__).resolve().parents[1] / "pipelines"


def test_every_public_function_and_class_has_a_docstring():
    missing = []
    for f in sorted(PIPELINES.rglob("*.py")):
        for node in ast.parse(f.read_text()).body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and not node.name.startswith("_") \
                    and not (ast.get_docstring(node) or "").strip():
                missing.append(f"{f.relative_to(PIPELINES.parent)}:{node.lineno} {node.name}")
    assert not missing, f"{len(missing)} without a docstring: " + ", ".join(missing)
