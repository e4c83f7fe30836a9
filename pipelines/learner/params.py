"""Params of the learner (``learner`` section of params.yaml): model size, inputs, objective, training, controller.

The ``cpu`` size is the default, chosen with ``bench/train.py`` on a 2-core machine
without a GPU; ``paper`` is InterFuser's transformer (width 256, 6 + 6 layers) for
users with a GPU. Both read the density map from a conv head on the LiDAR BEV (pipelines/learner/model.py). Both are trained from scratch.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pipelines.base import Device, Strict


class ModelSize(Strict):
    """Widths and depths of the InterFuser-style transformer."""

    width: int = Field(64, ge=8, description="token width d_model")
    heads: int = Field(4, ge=1)
    ffn: int = Field(128, ge=8, description="feed-forward width of every transformer layer")
    encoder_layers: int = Field(2, ge=1)
    decoder_layers: int = Field(1, ge=1)
    stem_channels: tuple[int, ...] = Field((16, 32, 64, 64), description=(
        "conv stem channels; each stage halves the resolution (4 stages: 48 tokens from the 128x96 front camera, about "
        "InterFuser's 49 per view; 3 stages gave 4x as many, and attention over them dominated the step)"))
    map_channels: int = Field(24, ge=8, description=(
        "width of the conv density-map head on the LiDAR BEV at the map's 1 m cells (2x as wide at 2 m cells)"))
    map_margin: int = Field(2, ge=0, description="cells of BEV context read around the map on each side")
    gru_hidden: int = Field(64, ge=8)
    dropout: float = Field(0.0, ge=0, lt=1)
    map_context: Literal["encoder", "views"] = Field("encoder", description=(
        "what the density-map head reads besides the LiDAR BEV: 'encoder', the mean of the encoder's tokens, which "
        "mix in the measurements (the ego's speed: standing at a crossing, that map saw a pedestrian who was not "
        "there, and the same frame fed 6 m/s lost it); 'views', the mean of the views' global tokens before the "
        "encoder, so the map is what the sensors show. A checkpoint without this field was trained with 'encoder'"))

    target_conditioning: Literal["gru_init", "token"] = Field("gru_init", description=(
        "where the route's target point enters: 'gru_init', InterFuser's, as the waypoint GRU's initial state; "
        "'token', as one more encoder token beside the measurements, the GRU starting from zeros, so the route reaches "
        "the waypoints only through attention over what the sensors show (against the target-point shortcut of CARLA "
        "learners). Same data, two trainings each (docs/results/learner_ablation.md rows 18, 18b, 19, 19b): Town05 short "
        "DS 59.22 -> 84.28, long 14.08 -> 46.10, the turns cut about as much (docs/results/turn_offsets.json); "
        "params.yaml sets 'token'. A checkpoint without this field was trained with 'gru_init'"))

    @model_validator(mode="after")
    def _check(self):
        if self.width % self.heads:
            raise ValueError(f"width {self.width} is not divisible by heads {self.heads}")
        return self


SIZES: dict[str, ModelSize] = {
    "cpu": ModelSize(map_context="views"),
    "paper": ModelSize(width=256, heads=8, ffn=2048, encoder_layers=6, decoder_layers=6, stem_channels=(32, 64, 128, 256),
                       map_channels=64, gru_hidden=64, dropout=0.1, map_context="views"),
}


class InputsParams(Strict):
    """Which rendered sensors the learner reads (they must be in the rendered dataset)."""

    cameras: list[str] = Field(["front", "focus"], min_length=1, description="camera names of the sensors section")
    lidar: bool = True
    n_commands: int = Field(6, ge=1, description="one-hot width of the high-level command (RoadOption 1..6)")
    speed_scale: float = Field(10.0, gt=0, description="the speed input is speed / speed_scale")
    speed: bool = Field(False, description=(
        "the ego's speed among the measurements (InterFuser's). Fed its own standstill, a learner learns that a car "
        "standing stays standing (the inertia problem of behaviour cloning, Codevilla et al. 2019): without it, the "
        "waypoints and the light come from what the views show. Two trainings each on Town05 "
        "(docs/results/learner_ablation.md rows 10, 10b, 13, 13b): RC higher without it in all four (set, seed) pairs, "
        "short DS 52.62 -> 72.24 and long 15.05 -> 24.62 in the mean; a checkpoint saved without the field read it"))


class LossParams(Strict):
    """The paper's L = 0.4 L_pt + 0.4 L_map + 1.0 L_tf."""

    waypoints: float = Field(0.4, ge=0)
    density_map: float = Field(0.4, ge=0)
    traffic: float = Field(1.0, ge=0)
    map_focal_gamma: float = Field(2.0, ge=0, description="focusing exponent of the map's quality focal loss (0: BCE)")


class TrainParams(Strict):
    """How the learner trains: batch size, epochs, optimiser, schedule and validation."""

    batch_size: int = Field(32, ge=1)
    epochs: int = Field(6, ge=1)
    lr: float = Field(5e-4, gt=0)
    weight_decay: float = Field(0.05, ge=0)
    warmup_steps: int = Field(200, ge=0)
    min_lr_ratio: float = Field(0.05, ge=0, le=1, description="the cosine schedule ends at lr * min_lr_ratio")
    grad_clip: float = Field(5.0, gt=0)
    val_route_fraction: float = Field(0.15, ge=0, lt=1, description="routes held out per town for validation")
    threads: int = Field(2, ge=1, description="torch threads (1 for bit-exact determinism)")
    device: Device = Field("auto", description=(
        "auto (CUDA when torch sees a GPU, else the CPU) | cpu | cuda | cuda:N; under torchrun each rank takes GPU "
        "LOCAL_RANK (auto or cuda). Bit-exact on the CPU only"))
    seed: int = 0
    max_steps: int | None = Field(None, ge=1, description="cap on optimiser steps (the fine-tunes' equal budget)")
    ema_decay: float = Field(0.0, ge=0, lt=1, description=(
        "validate, keep and save an exponential moving average of the weights, updated after every step with decay "
        "min(ema_decay, (1 + step) / (10 + step)) (0 = off: the weights of the last step). The validation waypoint "
        "error of one run swung 1.00 -> 1.20 -> 1.00 m from epoch to epoch, and two seeds of one recipe drove 32 "
        "short DS apart (docs/results/learner_ablation.md rows 10, 10b). At 0.999 it smoothed the validation curve but drove "
        "worse over two trainings (rows 15, 15b against 14, 14b: short DS 76.52 -> 66.57, long 29.56 -> 17.86)"))


class ControllerParams(Strict):
    """InterFuser's safety controller: every constant of pipelines/learner/controller.py."""

    lateral: Literal["pid", "pure_pursuit"] = Field("pure_pursuit", description=(
        "pid: InterFuser's turn PID on the aim angle / 90 degrees, its gains tuned on CARLA's cars (a wheel's "
        "default max_steer_angle there is 70 degrees; ours turns 0.6 rad at full steer, "
        "pipelines/world/kinematics.py): on ours the radius it drives follows its integral, wide of a tight turn, "
        "inside a wide one (tests/test_learner_agent.py); pure_pursuit: the wheel angle that puts the rear axle on a "
        "circle through the aim point, for the ego's own wheelbase and steering range (the expert's steering law). "
        "On Town05, same "
        "checkpoint and routes (docs/results/learner_ablation.md, rows 6 and 7): short DS 57.48 -> 57.05, RC 75.85 -> "
        "81.11, off-lane 1.60 -> 0.42 per km; long DS 11.70 -> 10.94, off-lane 1.41 -> 0"))
    turn_kp: float = 1.25
    turn_ki: float = 0.75
    turn_kd: float = 0.3
    turn_window: int = Field(20, ge=1)
    steer_min_aim_m: float = Field(1.0, ge=0, description=(
        "m; an aim point closer than this steers straight (the turn PID is fed 0; InterFuser: below 0.01 m/s). A "
        "standing learner's waypoints bunch round its centre, some behind it, and their aim angle turned the wheel "
        "to full lock while it waited at a stop sign: it set off turning and left the road (Town05_short_004)"))
    speed_kp: float = 5.0
    speed_ki: float = 0.5
    speed_kd: float = 1.0
    speed_window: int = Field(20, ge=1)
    max_speed: float = Field(8.0, gt=0, description=(
        "m/s; the expert's cruise speed. InterFuser caps at 5 m/s; kept at 8 while the map sees: from 8 m/s it stops in "
        "10.7 m at comfort_decel + stop_margin_m 3 m, inside the map's 18 m, and bench/map_decoding.py's recall_x12_18m "
        "says how often an actor that far is seen in one frame (the controller re-reads the map at 10 Hz). "
        "Lower it if the closed loop still rear-ends at that recall"))
    max_throttle: float = Field(0.75, gt=0, le=1)
    brake_speed: float = Field(0.4, ge=0, description="below this desired speed the controller brakes")
    brake_ratio: float = Field(1.1, ge=1, description="brake when speed > desired * brake_ratio")
    clip_delta: float = Field(0.35, gt=0, description="max speed error fed to the speed PID")
    waypoint_dt: float = Field(0.5, gt=0, description="s between predicted waypoints")
    object_threshold: float = Field(0.9, ge=0, le=1, description=(
        "every map cell with prob above this holds an object (InterFuser: 0.9); bench/map_decoding.py measures it"))
    peak_threshold: float = Field(0.4, ge=0, le=1, description=(
        "and every 3x3 local maximum above this (InterFuser: 0.4). bench/results/map_decoding.json, held-out routes, "
        "actors ahead: the conv BEV head after 1500 steps, precision 0.82, recall 0.89, 0.025 phantoms per frame in the "
        "lane; the query-decoder map it replaced, at 1546 steps, 0.07 / 0.26 / 0.72 (map_decoding_queries_before.json)"))
    horizon_s: float = Field(3.0, gt=0, description="objects and the ego's path rolled forward this far")
    rollout_dt: float = Field(0.25, gt=0, description="s between rollout samples (0.5 missed fast crossing objects)")
    safety_margin_m: float = Field(0.3, ge=0, description=(
        "lateral clearance between the ego's path and an object (a car parallel in the next 3.2 m lane must not count). "
        "InterFuser enlarges the ego's box by 1.2 m (0.6 a side; its 2.5 m ahead: stop_margin_m), but our parked cars "
        "stand 0.8 m clear of a centred ego and the map's position noise put them in its path: at 0.3, same "
        "checkpoint and routes, Town05 short DS 57.05 -> 59.81, 7 of 12 routes completed instead of 5 "
        "(docs/results/learner_ablation.md row 8)"))
    squeeze_speed: float = Field(2.0, ge=0, description=(
        "m/s; an object inside the safety_margin_m band but clear of the ego's own box caps the speed no lower than "
        "this (0: it stops as for a touch). Town05_short_007 stood 180 s on every training beside a parked car whose "
        "side was 0.22 m clear of its box, the map placing it within 0.1 m (docs/results/learner_ablation.md row 14)"))
    squeeze_standing_cars_only: bool = Field(False, description=(
        "squeeze past only an object predicted slower than squeeze_max_object_speed and at least "
        "squeeze_min_object_length long (a standing car); a walker, two-wheeler or moving car inside the band keeps the "
        "full margin. Row 20's checkpoints hit a bike, a pedestrian and a car at the 2 m/s cap; with it on (rows 21, "
        "21b, docs/results/learner_ablation.md) those went, but two long routes ended blocked and pedestrians walked "
        "into the standing car instead: long RC 84.91 -> 65.88, DS 43.29 -> 39.11, short 83.76 -> 83.36. Off"))
    squeeze_max_object_speed: float = Field(0.5, ge=0, description="m/s; see squeeze_standing_cars_only")
    squeeze_min_object_length: float = Field(3.0, ge=0, description="m; see squeeze_standing_cars_only")
    stop_margin_m: float = Field(3.0, ge=0, description="stop this far short of a conflict (at least InterFuser's 2.5 m)")
    comfort_decel: float = Field(3.0, gt=0, description="m/s^2 used to turn a conflict distance into a speed")
    light_threshold: float = Field(0.5, ge=0, le=1, description="red-light probability above which it stops")
    stop_sign_threshold: float = Field(0.6, ge=0, le=1)
    stop_sign_hold_s: float = Field(2.0, ge=0, description="standstill at a stop sign before it may go")
    unblock_after_s: float = Field(20.0, gt=0, description="standing this long with nothing predicted to stop for, "
                                   "it creeps forward (InterFuser's deadlock breaker)")
    unblock_for_s: float = Field(1.5, gt=0, description="length of the forced creep")
    creep_speed: float = Field(2.0, gt=0, description="m/s desired during the forced creep")
    force_forward_after_s: float = Field(0.0, ge=0, description=(
        "s; InterFuser's own deadlock breaker, which overrides every rule but a stop sign: standing this long (time "
        "below standstill_speed, counted down 10x as fast while moving), the controller drives force_forward_for_s at "
        "force_forward_throttle whatever the map, light or waypoints say (InterFuser: 1200 steps of 0.05 s, 60 s; "
        "0 = off). The unblock rule above fires only with nothing predicted to stop for"))
    force_forward_for_s: float = Field(0.6, gt=0, description="s of the forced drive (InterFuser: 12 steps, 0.6 s)")
    force_forward_throttle: float = Field(0.8, gt=0, le=1, description="throttle of the forced drive (InterFuser: 0.8)")
    stop_sign_release_m: float = Field(8.0, ge=0, description=(
        "m; after serving a stop sign, ignore stop signs until the ego has driven this far (past the junction)"))
    stop_sign_depart_speed: float = Field(0.0, ge=0, description=(
        "m/s; while driving off a served stop sign (stop_sign_release_m), the desired speed is at least this unless an "
        "object or a red light binds (0 = off): at the stop line the learner's waypoints average the expert's standing "
        "and departing frames and ask for ~0.03 m/s (Town05_long_002 stood 165 s so, docs/results/learner_ablation.md "
        "row 7). At 2 m/s on row 10's checkpoint it drove worse (row 12: short DS 68.86 -> 66.69, long 23.69 -> "
        "17.82), so it is off"))
    red_light_max_wait_s: float = Field(100.0, ge=0, description=(
        "s; stood this long for a predicted red light, the controller takes the red as misread: it ignores the light "
        "until the ego has driven red_light_release_m, at creep_speed at least while nothing else binds (0 = off). "
        "The longest red of a signal in Town05's programs lasts 85 s; standing 180 s ends a route blocked. On rows 14 "
        "and 14b's checkpoints (docs/results/learner_ablation.md rows 17, 17b) three routes that had stood 125-180 s "
        "under a predicted red complete; over the two, short DS 76.52 -> 80.51, long RC 54.99 -> 63.39, long DS "
        "29.56 -> 29.23"))
    red_light_release_m: float = Field(20.0, ge=0, description="m driven, after a red taken as misread, before the "
                                       "light binds again (across the junction)")
    standstill_speed: float = Field(0.1, gt=0, description="m/s below which the ego stands still (a full stop)")
    ego_half_width: float = Field(0.95, gt=0, description="m; the ego's half width in the conflict check")
    ego_half_length: float = Field(2.3, gt=0, description="m; the ego's half length in the conflict check")
    parallel_snap_deg: float = Field(45.0, ge=0, le=90, description=(
        "an object's yaw within this of the ego's heading (or its reverse) is taken as parallel (traffic moves along "
        "lanes): the map's box orientation is off by 17 degrees (median) for matched cars, by over 30 for 31 % of "
        "them. On 600 held-out frames the conflict check on the predicted map stops the car where the true map "
        "would not in 10.3 % of frames read as predicted, 4.7 % at 45 degrees, and misses 10 and 9 of the 14 "
        "true conflicts (bench/results/map_decoding_circular_yaw.json, conflicts)"))
    merge_radius_m: float = Field(1.0, ge=0, description="map cells whose object centres are this close are one object")
    track_objects: bool = Field(False, description=(
        "track the decoded objects from frame to frame in the world (GNSS + compass) and roll a tracked one forward "
        "at its track's speed, not the map's (InterFuser tracks its detections; pipelines/learner/tracking.py)"))
    track_match_m: float = Field(1.5, gt=0, description="an object within this of where a track would be now extends it")
    track_window_s: float = Field(1.0, gt=0, description="a track's speed is its motion over this long")
    track_min_age_s: float = Field(0.5, ge=0, description="a track younger than this keeps the map's speed")
    track_still_mps: float = Field(0.5, ge=0, description="a tracked speed below this is taken as standing (map jitter)")
    track_forget_s: float = Field(0.5, gt=0, description="a track unseen this long is dropped")
    min_heading_step_m: float = Field(0.2, ge=0, description="a path step shorter than this keeps the previous heading")


class LearnerParams(Strict):
    """Section ``learner``: the model size, its inputs, loss weights, training and safety controller."""

    size: Literal["cpu", "paper"] = "cpu"
    target_conditioning: Literal["gru_init", "token"] | None = Field(None, description=(
        "overrides the size's ModelSize.target_conditioning (null: the size's own, 'gru_init')"))
    inputs: InputsParams = InputsParams()
    loss: LossParams = LossParams()
    train: TrainParams = TrainParams()
    controller: ControllerParams = ControllerParams()

    @property
    def model_size(self) -> ModelSize:
        size = SIZES[self.size]
        if self.target_conditioning is not None:
            size = size.model_copy(update={"target_conditioning": self.target_conditioning})
        return size


ARM_NAMES = ("finetuned", "cfdriver", "random", "cfdriver_matched")
PAPER_CF_SHARE = 0.122  # the paper's CF share of its fine-tuning set: 32,711 CFs among 267,447 frames


class FinetuneParams(Strict):
    """The fine-tuning experiment (``finetune`` section): arms at an exactly equal budget, seeds, one schedule for all.

    Every arm starts from the pre-trained checkpoint and takes exactly ``steps`` optimiser steps
    on ``budget`` frames (``pipelines/learner/arms.py``); the rest of the schedule (batch size,
    weight decay, cosine floor, clipping, validation share) is ``learner.train``'s.
    """

    arms: list[Literal[ARM_NAMES]] = Field(
        ["finetuned", "cfdriver", "cfdriver_matched", "random"], min_length=1,
        description="finetuned: originals only; cfdriver: k originals replaced by valid CFs; random: the same k replaced "
                    "by random-edit controls; cfdriver_matched: cfdriver's CFs in place of originals of their classes")
    cf_arms: list[Literal[ARM_NAMES]] = Field(
        ["cfdriver", "cfdriver_matched", "random"],
        description="the arms but finetuned, in the same order: dvc.yaml's finetune matrix expands them (they read the "
                    "CFs and cf_share); finetuned has a stage of its own (finetune_originals) that depends on neither")
    seeds: list[int] = Field([0, 1, 2], min_length=1, description="one fine-tune per arm and seed (dropped originals, order)")
    budget: int | None = Field(None, ge=1, description="frames per arm; None = every training original of step 2 (at most that)")
    cf_share: float | None = Field(PAPER_CF_SHARE, ge=0, le=1, description=(
        "share of the budget replaced by CFs (the paper's 32,711 of 267,447 = 12.2 %); k is capped by the valid CFs "
        "the training routes offer (data_sizes.json: cf_use); None = the data's, n_cf / (n_original + n_cf)"))
    steps: int = Field(2000, ge=1, description="optimiser steps of every fine-tune (the same for every arm)")
    lr: float = Field(1e-4, gt=0, description="peak learning rate of the fine-tune")
    warmup_steps: int = Field(100, ge=0)

    @model_validator(mode="after")
    def _unique(self):
        for name, values in (("arms", self.arms), ("seeds", self.seeds)):
            if len(set(values)) != len(values):
                raise ValueError(f"{name} lists a value twice: {values}")
        if "finetuned" not in self.arms:
            raise ValueError("arms must hold finetuned: the baseline of every comparison (dvc.yaml trains it in "
                             "finetune_originals whatever the list)")
        want = [a for a in self.arms if a != "finetuned"]
        if self.cf_arms != want:
            raise ValueError(f"cf_arms {self.cf_arms} must be the arms but finetuned, {want}: dvc.yaml expands the CF "
                             f"arms' stages from it (dvc exp run -S 'finetune.cf_arms=[{','.join(want)}]')")
        return self
