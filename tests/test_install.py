"""The install is CPU-only (scripts/setup.sh, pyproject.toml): xgboost-cpu provides ``xgboost``, dice-ml is
installed without its declared ``xgboost``, and no CUDA (nvidia-*) wheel is in the environment."""

from __future__ import annotations

import importlib.metadata as md


def _dists() -> set[str]:
    return {(d.metadata["Name"] or "").lower().replace("_", "-") for d in md.distributions()}


def test_no_cuda_wheel_is_installed():
    cuda = sorted(d for d in _dists() if d.startswith("nvidia-"))
    assert not cuda, f"CUDA wheels in a CPU-only install: {cuda} (a venv from before xgboost-cpu: run scripts/setup.sh)"


def test_xgboost_is_the_cpu_distribution_and_dice_ml_imports():
    dists = _dists()
    assert "xgboost-cpu" in dists and "xgboost" not in dists, "run scripts/setup.sh"
    import dice_ml
    import xgboost

    assert xgboost.__version__ == md.version("xgboost-cpu")
    assert md.version("dice-ml").startswith("0.12") and hasattr(dice_ml, "Dice")
