"""The privileged rule-based expert pi* (see :mod:`pipelines.expert.expert`)."""

from pipelines.expert.expert import ActionClass, Expert, ExpertAction, ExpertMemory, Hazard
from pipelines.expert.params import ExpertParams

__all__ = ["ActionClass", "Expert", "ExpertAction", "ExpertMemory", "ExpertParams", "Hazard"]
