"""Parameters of the counterfactual search and realisation (section ``counterfactual`` of params.yaml)."""

from __future__ import annotations

from typing import Literal, get_args

from pydantic import Field, field_validator

from pipelines.base import Strict, TaskRunnerParams


ActionName = Literal["GO", "SLOW", "STOP"]  # the student's classes (pipelines.student.model.class_names)


class CFParams(Strict):
    """Section ``counterfactual``: the DiCE search, its target classes and checks, the anchors and the realisation."""

    method: Literal["random", "genetic", "kdtree"] = "random"
    total_cfs: int = Field(4, ge=1, le=32, description="CFs kept per query (after projection, checks and the sparsest-first pick)")
    dice_total_cfs: int = Field(16, ge=1, le=64, description="DiCE total_CFs per query: candidates projected and checked, "
                                "of which the total_cfs sparsest passing ones are kept")
    # target-class rule: the student's class on the query -> the classes its CFs may be searched for, in
    # order: a query is searched for the first; only when DiCE gives no passing CF for it, for the next
    target_of: dict[ActionName, list[ActionName]] = {"GO": ["STOP"], "SLOW": ["STOP", "GO"], "STOP": ["GO", "SLOW"]}
    time_budget_s: float = Field(5.0, gt=0, description="wall time per query; over it the query is 'none found'")
    isolation: Literal["process", "inline"] = Field(
        "process", description="process: DiCE runs in a worker process killed when a query overruns its budget")
    sample_size: int = Field(150, ge=10, description="random method: samples per feature-count round (DiCE default 1000)")
    max_barren_rounds: int | None = Field(None, ge=1, description="random method with projection: give a target up "
                                          "after this many rounds without one sample of it (null: DiCE's every round)")
    posthoc_sparsity: Literal["none", "binary", "linear"] = "none"  # not "off": YAML 1.1 reads a bare off as false, and DVC drops the quotes when it rewrites params.yaml
    posthoc_sparsity_param: float = Field(0.1, ge=0, le=1)
    genetic_maxiterations: int = Field(100, ge=1, description="genetic method iterations (DiCE default 500)")
    background_rows: int = Field(4000, ge=50, description="training rows DiCE gets for feature ranges and MADs")
    seed: int = 0
    # what a world edit can realise, and the plausible ranges (ego frame, metres, m/s)
    allow_insert: bool = Field(True, description="padding slots may become an inserted vehicle/two-wheeler/pedestrian")
    x_behind: float = Field(10.0, ge=0, description="actors may be placed up to this far behind the ego")
    vehicle_lateral: float = Field(8.0, gt=0, description="|y| limit of vehicles and two-wheelers (road width)")
    pedestrian_lateral: float = Field(12.0, gt=0, description="|y| limit of pedestrians; they keep their side (sign of y)")
    vehicle_max_speed: float = Field(15.0, gt=0)
    two_wheeler_max_speed: float = Field(10.0, gt=0)
    pedestrian_max_speed: float = Field(2.5, gt=0)
    # projection of each CF onto what the world can realise (pipelines/counterfactual/project.py)
    project: bool = Field(True, description="snap moved/inserted actors onto lanes/sidewalks before the student re-check")
    snap_max_dist: float = Field(8.0, gt=0, description="m: a CF actor farther than this from any lane it may stand on is dropped")
    snap_max_heading: float = Field(0.785, gt=0, le=3.1416, description="rad: a vehicle snaps only onto lanes within this of its heading")
    min_target_proba: dict[ActionName, float] = Field(
        {"GO": 0.6, "SLOW": 0.85, "STOP": 0.9}, description="per target class (or one number for all): the student's "
        "probability of the target class on the canonical (projected) CF must reach this: borderline flips rarely "
        "move the expert")
    # anchor frames of step-2 collection
    anchor_every_s: float = Field(5.0, gt=0, description="at most one anchor frame per this many seconds of a route")
    anchor_classes: list[ActionName] = Field(["GO", "SLOW", "STOP"], description="student classes an anchor may have")
    anchor_min_actors: int = Field(1, ge=0, description="an anchor frame has at least this many non-padding slots")
    realise_mode: Literal["fork", "reload"] = Field(
        "fork", description="fork: each detour in a forked copy of the process; reload: edit, then loadState back")
    detour_timeout_s: float = Field(30.0, gt=0, description="a detour (edits + 2 steps + relabel) taking longer is killed")
    max_realisation_error: float = Field(2.0, gt=0, description=(
        "m: a CF whose realised actor lies farther than this from its CF position (or whose removal / signal did not "
        "take) is not valid: it is not the CF the student was asked about"))
    # the random-edit control (pipelines/counterfactual/control.py): per valid CF, an edit of the same kind drawn at random
    random_control: bool = Field(True, description="for every valid CF, realise a random edit of the same kind at its anchor")
    random_control_seed: int = Field(0, description="seed of the random edits (with the route's world seed and the CF id)")
    random_control_attempts: int = Field(200, ge=1, description="draws per valid CF until one keeps the search's rules "
                                         "(ranges, projection, no overlaps) and plans to the CF's kinds of edits")
    # fan-out of the step-2 routes (each in its own process, like collect); not part of the shards' fingerprint
    task_runner: TaskRunnerParams = TaskRunnerParams()

    @field_validator("target_of", mode="before")
    @classmethod
    def _targets(cls, v):
        out = {}
        for src, dst in dict(v).items():
            dst = [dst] if isinstance(dst, str) else list(dst)
            if not dst:
                raise ValueError(f"target_of gives {src!r} no target class")
            if src in dst:
                raise ValueError(f"target_of maps {src!r} to itself: a counterfactual must change the class")
            out[src] = dst
        return out

    @field_validator("min_target_proba", mode="before")
    @classmethod
    def _min_proba(cls, v):
        if isinstance(v, (int, float)):
            v = {c: float(v) for c in get_args(ActionName)}
        for c, p in dict(v).items():
            if not 0.0 <= float(p) <= 1.0:
                raise ValueError(f"min_target_proba of {c!r} is {p}: it must be within [0, 1]")
        return v

    def min_proba(self, target_class: str) -> float:
        """The confidence floor of a target class (0 for a class the table does not name)."""
        return float(self.min_target_proba.get(target_class, 0.0))
