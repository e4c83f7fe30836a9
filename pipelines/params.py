"""``params.yaml``: one typed schema for every stage, validated before any work starts.

The file holds the default profile, one section per stage, and under ``profiles``
overlays that replace parts of those sections (``profiles.smoke`` is the tiny
profile the tests and CI run). The overlay in force is named by the top-level
``profile`` key, so ``dvc exp run -S profile=smoke`` switches profiles without
editing any file, and each DVC stage declares ``profile``, its own sections and
``profiles.<name>.<section>`` as params: changing one section reruns only its stages.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

import yaml
from pydantic import Field, ValidationError, field_validator, model_validator

from pipelines.base import Strict, TaskRunnerParams
from pipelines.counterfactual.params import CFParams
from pipelines.expert.params import ExpertParams
from pipelines.leaderboard.params import EvaluateParams
from pipelines.learner.params import FinetuneParams, LearnerParams
from pipelines.observe.params import ObserveParams
from pipelines.report.params import ReportParams
from pipelines.sensors.params import SensorsParams
from pipelines.student.params import StudentParams
from pipelines.world.params import LayoutParams, RouteGenParams
from pipelines.world.recipes import TOWN_RECIPES

DEFAULT_PARAMS = Path("params.yaml")


class ParamsError(ValueError):
    """A params file that does not validate: the message names the key and the file."""


class WorldParams(Strict):
    step_length: float = Field(0.1, gt=0, le=0.5, description="simulation step, s")
    warmup_s: float = Field(60.0, ge=0, description="traffic warm-up before the ego enters, s")
    seed: int = 42
    ego_length: float = Field(4.6, gt=0)
    ego_width: float = Field(1.9, gt=0)
    state_radius_m: float = Field(150.0, gt=0, description="actors farther from the ego are left out of the WorldState "
                                  "(the LiDAR sees 85 m, the expert plans 45 m ahead)")


class DemandParams(Strict):
    cars_per_hour: float = Field(ge=0, description="car insertions per hour over the whole town")
    motorcycles_per_hour: float = Field(ge=0)
    bicycles_per_hour: float = Field(ge=0)
    pedestrians_per_hour: float = Field(ge=0)
    parked_cars_per_km: float = Field(ge=0, description="parked cars per km of kerb")
    duration_s: float = Field(3600.0, gt=0, description="length of the generated demand")


class RouteSetParams(Strict):
    long: int = Field(ge=0)
    short: int = Field(ge=0)
    tiny: int = Field(ge=0)


class TownsParams(Strict):
    train: list[str]
    test: str
    seed: int = 7
    demand: DemandParams
    routes: RouteSetParams
    buildings: bool = True
    poles_per_km: float = Field(8.0, ge=0)
    layout: LayoutParams = LayoutParams()
    route_gen: RouteGenParams = RouteGenParams()

    @field_validator("train")
    @classmethod
    def _known_train(cls, v):
        for t in v:
            if t not in TOWN_RECIPES:
                raise ValueError(f"town {t!r} does not exist (known: {', '.join(TOWN_RECIPES)})")
        if not v:
            raise ValueError("at least one training town is needed")
        return v

    @field_validator("test")
    @classmethod
    def _known_test(cls, v):
        if v not in TOWN_RECIPES:
            raise ValueError(f"town {v!r} does not exist (known: {', '.join(TOWN_RECIPES)})")
        return v

    @model_validator(mode="after")
    def _held_out(self):
        if self.test in self.train:
            raise ValueError(f"test town {self.test!r} is also a training town: it must be held out")
        return self


class CollectParams(Strict):
    log_hz: float = Field(2.0, gt=0, description="logging rate of the raw expert log")
    route_kinds: list[Literal["long", "short", "tiny"]] = ["long", "short", "tiny"]
    max_routes_per_town: int | None = Field(None, ge=1)
    task_runner: TaskRunnerParams = TaskRunnerParams()


class Params(Strict):
    profile: str = "default"
    world: WorldParams
    towns: TownsParams
    expert: ExpertParams = ExpertParams()
    collect: CollectParams
    observe: ObserveParams = ObserveParams()
    student: StudentParams = StudentParams()
    counterfactual: CFParams = CFParams()
    sensors: SensorsParams = SensorsParams()
    learner: LearnerParams = LearnerParams()
    finetune: FinetuneParams = FinetuneParams()
    evaluate: EvaluateParams = EvaluateParams()
    report: ReportParams = ReportParams()
    profiles: dict[str, dict] = {}

    @field_validator("profiles")
    @classmethod
    def _no_matrix_overlay(cls, v):
        # dvc.yaml expands its finetune matrix from the top-level finetune.arms / finetune.seeds of params.yaml: an
        # overlay cannot change what DVC expands, so a profile that set them would train other seeds than DVC tracks
        for name, over in v.items():
            for key in ("arms", "seeds"):
                if key in ((over or {}).get("finetune") or {}):
                    raise ValueError(f"profile {name!r} sets finetune.{key}: DVC expands the finetune stages from the "
                                     f"top-level finetune.{key}; set that instead (dvc exp run -S 'finetune.{key}=[...]')")
        return v


def deep_merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _describe(e: ValidationError, path: Path) -> str:
    lines = []
    for err in e.errors():
        key = ".".join(str(p) for p in err["loc"]) or "<root>"
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
        lines.append(f"{path}: {key}: {msg}")
    return "; ".join(lines)


def load_params(path: Path | str | None = None, profile: str | None = None) -> Params:
    """Read, overlay the active profile and validate. ``CFD_PARAMS`` may name another file."""
    path = Path(path or os.environ.get("CFD_PARAMS", DEFAULT_PARAMS))
    if not path.exists():
        raise ParamsError(f"{path}: params file does not exist")
    try:
        raw = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise ParamsError(f"{path}: not valid YAML: {e}") from e
    if not isinstance(raw, dict):
        raise ParamsError(f"{path}: top level must be a mapping")
    active = profile or raw.get("profile", "default")
    profiles = raw.get("profiles") or {}
    if active != "default":
        if active not in profiles:
            raise ParamsError(f"{path}: profile: {active!r} is not defined under 'profiles' (defined: {', '.join(profiles) or 'none'})")
        raw = deep_merge(raw, profiles[active])
        raw["profile"] = active
    try:
        return Params.model_validate(raw)
    except ValidationError as e:
        raise ParamsError(_describe(e, path)) from None
