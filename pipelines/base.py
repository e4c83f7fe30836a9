"""The base of every params model: unknown keys are errors, values are immutable."""

import re
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field


class Strict(BaseModel):
    """A params model that refuses unknown keys and is immutable once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class TaskRunnerParams(Strict):
    """How a stage fans its routes out: worker processes, threads or a Dask cluster, and retries."""

    kind: Literal["process", "thread", "dask"] = "process"
    max_workers: int = Field(2, ge=1)
    dask_address: str | None = Field(None, description="tcp://host:port of a Dask scheduler (kind=dask)")
    retries: int = Field(1, ge=0, description="retries of a route whose SUMO process died")


DEVICE_NAME = re.compile(r"auto|cpu|cuda(:\d+)?")


def _device_name(value: str) -> str:
    if not DEVICE_NAME.fullmatch(value):
        raise ValueError(f"device must be auto, cpu, cuda or cuda:N (a GPU's index), not {value!r}")
    return value


# where torch computes: auto (CUDA when torch sees a GPU, else the CPU), cpu, cuda or cuda:N; checked against the
# machine only when used (pipelines/learner/device.py: resolve_device), so params validate on any machine
Device = Annotated[str, AfterValidator(_device_name)]


class ParamsError(ValueError):
    """Params that do not validate or cannot be used here: the message names the key (and the file)."""
