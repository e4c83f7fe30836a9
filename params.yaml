# Every tunable number of the pipeline, one section per stage (schema: pipelines/params.py).
# `profile` picks an overlay from `profiles` below: `dvc exp run -S profile=smoke` runs the tiny one.
profile: default

world:
  step_length: 0.1        # s per simulation step (10 Hz control)
  warmup_s: 60.0          # traffic warm-up before the ego enters
  seed: 42
  ego_length: 4.6
  ego_width: 1.9
  state_radius_m: 150.0   # actors farther from the ego are not in the WorldState
  followers_see_intrusion: true   # SUMO cars behind the ego in a lane its body reaches into brake for it (pipelines/world/intrusion.py)

towns:
  train: [Town01, Town02, Town03, Town04]
  test: Town05
  seed: 7
  demand:
    cars_per_hour: 3000
    motorcycles_per_hour: 300
    bicycles_per_hour: 300
    pedestrians_per_hour: 800
    parked_cars_per_km: 12
    duration_s: 3600
  routes:
    long: 4
    short: 8
    tiny: 8
  test_routes:            # the held-out town's: the experiment's sample; the report gives each set's power for 11 DS and the routes it needs
    long: 4
    short: 12
    tiny: 8
  poles_per_km: 8.0

expert:                   # pipelines/expert/params.py documents every field
  cruise_speed: 8.0
  junction_speed: 5.5
  max_lateral_accel: 2.0

collect:
  log_hz: 2.0             # the paper's data rate
  route_kinds: [long, short, tiny]
  max_routes_per_town: null
  noise:                  # DART: noise on the executed control, the expert's clean action logged as the label (pipelines/collect/noise.py)
    route_share: 1.0      # share of routes driven with noise; 0 = off (the ablation: dvc exp run -S collect.noise.route_share=0)
                          # on: bench/results/recovery.json, same frames and minutes, |lateral| p99 0.34 -> 0.88 m, no collision or off-lane in 24 km
    steer_std: 0.2        # OU steering noise, steer units (1 = 0.6 rad)
    pedal_std: 0.0        # OU noise on throttle - brake
    tau_s: 1.0            # its correlation time
    burst_s: 3.0          # bursts of noise this long ...
    gap_s: 3.0            # ... a mean of this apart
    min_speed: 2.0        # gates: no noise below this speed,
    junction_margin_m: 8.0   # near junctions and lane changes,
    hazard_margin_m: 20.0    # near a hazard the expert binds to,
    actor_clearance_m: 1.5   # beside an actor or a pole,
    max_lateral_m: 1.0       # or once this far off the route centre
    max_heading_deg: 15.0    # or this far off its heading
    seed: 0
  task_runner:
    kind: process         # process | thread | dask
    max_workers: 2
    dask_address: null    # e.g. tcp://127.0.0.1:8786 with kind: dask
    retries: 1

observe:                  # the filtered observation o (pipelines/observe/params.py, schema.py)
  n_slots: 4              # the paper's 4 nearest actors
  sensor_range: 50.0
  junction_horizon: 50.0
  route_end_horizon: 50.0  # cap of route_left (distance to the route end: the expert stops there)
  curvature_horizon: 20.0
  stop_served_dist: 8.0
  stop_served_speed: 0.1
  default_speed_limit: 13.89

student:                  # XGBoost pi^T (pipelines/student/params.py)
  n_estimators: 300
  max_depth: 6
  learning_rate: 0.1
  subsample: 0.9
  colsample_bytree: 0.9
  min_child_weight: 1.0
  balance_classes: true
  val_route_fraction: 0.2 # routes held out per town to measure fidelity on unseen routes
  seed: 0
  n_jobs: 1
  min_accuracy: 0.95      # floors reported in fidelity.json (meets_floor)
  min_macro_f1: 0.90

counterfactual:           # DiCE search + realisation in SUMO (pipelines/counterfactual/params.py)
  method: random          # random | genetic | kdtree
  total_cfs: 8             # kept per query: the sparsest that pass projection, checks and the student
  dice_total_cfs: 16       # DiCE candidates per query
  target_of: {GO: [STOP], SLOW: [STOP, GO], STOP: [GO, SLOW]}  # in order: the next when none passes (GO -> SLOW moved the expert 1 in 5)
  time_budget_s: 5.0      # per query; over budget = recorded as timeout, never hangs
  isolation: process
  sample_size: 150         # measured: 0.39 s per query vs 0.65 s at 300, as many passing CFs (80 queries)
  max_barren_rounds: 6     # give a target up after 6 rounds with no sample of it (DiCE: every round, ~11 here)
  posthoc_sparsity: none   # none | binary | linear
  genetic_maxiterations: 100
  background_rows: 4000
  anchor_every_s: 2.0     # s between DiCE anchors along a step-2 route (1.0: 12,316 anchors, ~2x the stage's time)
  project: true           # snap moved actors onto lanes/sidewalks of their direction before the re-check
  snap_max_dist: 8.0
  min_target_proba: {GO: 0.6, SLOW: 0.85, STOP: 0.9}  # measured: below these the expert followed about 1 time in 2
  realise_mode: fork      # fork | reload
  max_realisation_error: 2.0
  random_control: true    # per valid CF a random edit of the same kind at its anchor (the control arm; pipelines/counterfactual/control.py)
  random_control_seed: 0
  random_control_attempts: 200
  task_runner: {kind: process, max_workers: 2, dask_address: null, retries: 1}   # step-2 routes fan out like collect's

sensors:                  # pipelines/sensors/params.py documents every field
  cameras:                # at the learner's resolution; the focus view (narrow, pitched up) shows the far-side signal head
    - {name: front, width: 128, height: 96, fov_deg: 100.0, x: 1.3, y: 0.0, z: 2.3, yaw_deg: 0.0, pitch_deg: 0.0, max_distance: 150.0, semantic: false}
    - {name: focus, width: 64, height: 64, fov_deg: 30.0, x: 1.3, y: 0.0, z: 2.3, yaw_deg: 0.0, pitch_deg: 4.0, max_distance: 80.0, semantic: false}
  side_cameras: false     # InterFuser's left/right cameras (yaw +-60)
  camera_backend: auto    # auto | gl | numba (CPU fallback without libEGL)
  lidar: {channels: 32, upper_fov_deg: 10.0, lower_fov_deg: -30.0, range_m: 85.0, rotation_hz: 10.0, points_per_second: 327680, x: 1.3, z: 2.5, bev_cell_m: 0.5, keep_points: false}  # BEV 64x64
  targets: {light_distance_m: 30.0, stop_sign_distance_m: 20.0, target_spacing_m: 50.0, target_reached_m: 7.5}
  shard_batch_rows: 4     # rows per Arrow record batch: a shuffled read decompresses one batch
  compression: lz4        # 12 MB per 1,000 frames on real shards (none: 275 MB, zero-copy memory-mapped)
  sources: [step1, step2, cf]
  cf_valid_only: true     # render only CFs whose expert relabel matches their target class and not the null edit's
  pose_shift: {share: 0.3, sources: [step1], min_lateral_m: 0.3, max_lateral_m: 1.5, max_yaw_deg: 12.0, clearance_m: 0.3, max_outside_share: 0.5, tries: 4, seed: 0}  # recovery views (pipelines/sensors/pose_shift.py), 0 = off; Town05 short DS 59.81 -> 76.78 (docs/results/learner_ablation.md row 9)
  task_runner: {kind: process, max_workers: 2, retries: 1}

learner:                  # the InterFuser-style learner (pipelines/learner/params.py documents every field)
  size: cpu               # cpu (default, sized by bench/train.py) | paper (InterFuser's sizes, for a GPU)
  target_conditioning: token   # the target point as an encoder token, not the waypoint GRU's start (gru_init): two trainings, Town05 short DS 59.22 -> 84.28, long 14.08 -> 46.10 (docs/results/learner_ablation.md rows 18, 19)
  inputs: {cameras: [front, focus], lidar: true, speed: false}   # speed: false, the measurements without the ego's speed (docs/results/learner_ablation.md rows 13, 13b)
  loss: {waypoints: 0.4, density_map: 0.4, traffic: 1.0}   # the paper's L = 0.4 L_pt + 0.4 L_map + 1.0 L_tf
  train:
    batch_size: 32
    epochs: 6
    lr: 0.0005
    warmup_steps: 200
    grad_clip: 5.0
    val_route_fraction: 0.15
    threads: 1             # bit-exact; under load 2 threads fell to 1/10 of their speed here (OpenMP spinning)
    device: auto           # auto (a CUDA GPU when torch sees one, else the CPU) | cpu | cuda | cuda:N; bit-exact on the CPU only
    seed: 0
  controller: {}          # InterFuser's safety controller: the defaults of ControllerParams (pipelines/learner/params.py)

finetune:                 # the experiment: each arm fine-tuned from the pre-trained learner at an equal budget (FinetuneParams)
  arms: [finetuned, cfdriver, cfdriver_matched, random]   # DVC's finetune stages read these lists here, never from a profile (dvc.yaml)
  cf_arms: [cfdriver, cfdriver_matched, random]           # the arms but finetuned (its own stage depends on no CF and not on cf_share)
  seeds: [0, 1]           # 2 seeds x 4 arms: 9 learner evaluations of long + short routes, sized for the default run's 150 min; the route is the test's unit and results.md says how many routes and seeds 80 % power for 11 DS needs
  budget: 8000            # frames per arm (null = every step-2 original of the training routes); 500 steps of 32 = 2 epochs of it
  cf_share: 0.122         # share of the budget replaced by CFs (random: by random edits): the paper's 12.2 %, capped by the valid CFs (data_sizes.json cf_use); null = the data's share
  steps: 500              # optimiser steps of every arm (pre-training ran at 158 samples/s: ~2 min each)
  lr: 0.0001
  warmup_steps: 50

evaluate:                 # closed loop on the held-out town (pipelines/leaderboard/params.py)
  town: null              # null = towns.test (the held-out town)
  net_path: null          # a SUMO network of your own, with routes_path (routes.json or .rou.xml)
  routes_path: null       # ego routes (routes.json, or a SUMO route / trip file) for net_path or scenario_path
  scenario_path: null     # a SUMO scenario (.sumocfg) with its own traffic; ego routes generated on it unless routes_path
  scenario_traffic: scenario  # scenario | generated (the towns' demand on the scenario's network, to compare)
  route_kinds: [long, short, tiny]
  learner_route_kinds: [long, short]   # the learners' sets, each its own rows and tests (the paper's Tables: long); tiny stays the expert's check
  max_routes_per_kind: null
  agents: [expert, constant_speed, standstill]
  control_hz: 10.0
  learner_control_hz: null   # the learner's own rate (its sensors and model run only then; the control holds between); null = control_hz
  learner_perceive_every: 3   # its sensors and model on every 3rd control step (3.3 Hz); between, its controller decides every step on the last perception moved by odometry: 1.72x the closed loop's speed (bench/results/closed_loop.json), and over two trainings long DS 48.78 -> 64.59, short 84.17 -> 93.32 (docs/results/learner_ablation.md rows 27, 29, 30, 30b)
  constant_speed_mps: 8.0
  seed: 5
  replay: true
  learner_replay: false   # replays took ~40 % of a learner's evaluation; traces are kept (scripts/replay_route.py draws one)
  replay_fps: 5.0
  replay_max_frames: 400
  trace_every_steps: 1
  device: cpu             # where the learner's model runs in closed loop (auto | cpu | cuda | cuda:N, as learner.train.device)
  task_runner: {kind: process, max_workers: 2, dask_address: null, retries: 1}
  criteria: {}            # leaderboard 1.0 constants (CriteriaParams); change only for sensitivity studies

report:                   # data/report: tables, paired comparisons, figures (pipelines/report/params.py)
  level: 0.95
  power: 0.8
  n_boot: 2000
  seed: 0
  target_difference: 11.0  # the paper's gain: each test's power for it and the routes it needs (results.md)
  comparisons: [[cfdriver, finetuned], [cfdriver, random], [cfdriver, cfdriver_matched], [cfdriver_matched, finetuned], [finetuned, pretrained]]   # paired DS tests, a - b, the route as the unit

profiles:
  smoke:
    world:
      warmup_s: 20.0
    towns:
      train: [Mini01, Mini02]
      test: Mini03
      demand:
        cars_per_hour: 900
        motorcycles_per_hour: 90
        bicycles_per_hour: 90
        pedestrians_per_hour: 300
        parked_cars_per_km: 12
        duration_s: 900
      routes:
        long: 0
        short: 1
        tiny: 2
      test_routes:
        long: 0
        short: 1
        tiny: 2
    expert: {}
    collect:
      max_routes_per_town: 3
      log_hz: 1.0           # half the default's frames: the renders were a quarter of the smoke run's time
    observe: {}
    student:
      n_estimators: 100
    counterfactual:
      total_cfs: 2
      background_rows: 1000
      anchor_every_s: 4.0
    sensors:
      cameras: [{name: front, width: 64, height: 48}, {name: focus, width: 32, height: 32, fov_deg: 30.0, pitch_deg: 4.0, max_distance: 80.0}]
      lidar: {channels: 16, points_per_second: 81920, bev_cell_m: 1.0}
    learner:
      train: {epochs: 2, warmup_steps: 5, batch_size: 16}
    finetune: {steps: 8, warmup_steps: 2}   # the seeds: the smoke test sets the top-level finetune.seeds to [0]
    evaluate:
      route_kinds: [tiny]
      learner_route_kinds: [tiny]   # a barely trained smoke learner drives a short route to its timeout (~70 s of CI each)
      max_routes_per_kind: 2
      replay_max_frames: 25   # a replay frame costs ~20 ms (bench/results/farm_bench.json): the smoke run draws 10 replays
    report:
      n_boot: 500
