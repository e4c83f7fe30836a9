"""Parameters of the XGBoost student (section ``student`` of params.yaml)."""

from __future__ import annotations

from pydantic import Field

from pipelines.base import Strict


class StudentParams(Strict):
    """Section ``student``: the XGBoost hyper-parameters, class balance, validation split and fidelity floors."""

    n_estimators: int = Field(300, ge=1)
    max_depth: int = Field(6, ge=1, le=16)
    learning_rate: float = Field(0.1, gt=0, le=1)
    subsample: float = Field(0.9, gt=0, le=1)
    colsample_bytree: float = Field(0.9, gt=0, le=1)
    min_child_weight: float = Field(1.0, ge=0)
    balance_classes: bool = Field(True, description="weight samples by inverse class frequency (macro-F1 matters)")
    val_route_fraction: float = Field(0.2, gt=0, lt=1, description="share of each training town's routes held out")
    seed: int = 0
    n_jobs: int = Field(1, ge=1, description="threads; the machine gives about one core")
    min_accuracy: float = Field(0.95, ge=0, le=1, description="fidelity floor on unseen routes")
    min_macro_f1: float = Field(0.90, ge=0, le=1)
