"""Committed bench results name paths as the repository does, never the scratch directory a run used."""

from __future__ import annotations

from bench.host import shown_path

from .conftest import REPO


def test_paths_under_the_data_root_or_the_repository_are_named_from_them(tmp_path, monkeypatch):
    monkeypatch.setenv("CFD_DATA", str(tmp_path / "run" / "data"))
    assert shown_path(tmp_path / "run" / "data" / "learner" / "pretrained" / "model.pt") == "data/learner/pretrained/model.pt"
    assert shown_path(REPO / "pipelines" / "__init__.py") == "pipelines/__init__.py"
    outside = tmp_path / "elsewhere" / "model.pt"
    assert shown_path(outside) == str(outside.resolve())
