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

import yaml
from pydantic import ValidationError, field_validator, model_validator

from pipelines.base import ParamsError, Strict  # noqa: F401 - ParamsError is this module's error too
from pipelines.collect.params import CollectParams
from pipelines.counterfactual.params import CFParams
from pipelines.expert.params import ExpertParams
from pipelines.leaderboard.params import EvaluateParams, control_period_steps
from pipelines.learner.params import FinetuneParams, LearnerParams
from pipelines.observe.params import ObserveParams
from pipelines.report.params import ReportParams
from pipelines.sensors.params import SensorsParams
from pipelines.student.params import StudentParams
from pipelines.world.params import TownsParams, WorldParams

DEFAULT_PARAMS = Path("params.yaml")


class Params(Strict):
    """The whole ``params.yaml``: every layer's section, validated together."""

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
        # dvc.yaml expands its finetune stages from the top-level finetune.arms / cf_arms / seeds of params.yaml: an
        # overlay cannot change what DVC expands, so a profile that set them would train other seeds than DVC tracks
        for name, over in v.items():
            for key in ("arms", "cf_arms", "seeds"):
                if key in ((over or {}).get("finetune") or {}):
                    raise ValueError(f"profile {name!r} sets finetune.{key}: DVC expands the finetune stages from the "
                                     f"top-level finetune.{key}; set that instead (dvc exp run -S 'finetune.{key}=[...]')")
        return v

    @model_validator(mode="after")
    def _control_rates_divide_the_world_step(self):
        # a rate the world's step cannot hold would fail every route of an evaluation, one by one
        for name in ("control_hz", "learner_control_hz"):
            hz = getattr(self.evaluate, name)
            if hz is not None:
                try:
                    control_period_steps(hz, self.world.step_length)
                except ValueError as e:
                    raise ValueError(f"evaluate.{name}: {e}") from None
        return self


def deep_merge(base: dict, over: dict) -> dict:
    """``base`` with ``over`` laid on top, nested mappings merged key by key (a profile overlay)."""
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
