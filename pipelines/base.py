"""The base of every params model: unknown keys are errors, values are immutable."""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class Strict(BaseModel):
    """A params model that refuses unknown keys and is immutable once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class TaskRunnerParams(Strict):
    """How a stage fans its routes out: worker processes, threads or a Dask cluster, and retries."""

    kind: Literal["process", "thread", "dask"] = "process"
    max_workers: int = Field(2, ge=1)
    dask_address: str | None = Field(None, description="tcp://host:port of a Dask scheduler (kind=dask)")
    retries: int = Field(1, ge=0, description="retries of a route whose SUMO process died")
