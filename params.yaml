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
  poles_per_km: 8.0

expert:                   # pipelines/expert/params.py documents every field
  cruise_speed: 8.0
  junction_speed: 5.5
  max_lateral_accel: 2.0

collect:
  log_hz: 2.0             # the paper's data rate
  route_kinds: [long, short, tiny]
  max_routes_per_town: null
  task_runner:
    kind: process         # process | thread | dask
    max_workers: 2
    dask_address: null    # e.g. tcp://127.0.0.1:8786 with kind: dask
    retries: 1

sensors:                  # pipelines/sensors/params.py documents every field
  cameras:
    - {name: front, width: 320, height: 240, fov_deg: 100.0, x: 1.3, y: 0.0, z: 2.3, yaw_deg: 0.0, pitch_deg: 0.0, max_distance: 150.0, semantic: false}
  side_cameras: false     # InterFuser's left/right cameras (yaw +-60)
  camera_backend: auto    # auto | gl | numba (CPU fallback without libEGL)
  lidar: {channels: 32, upper_fov_deg: 10.0, lower_fov_deg: -30.0, range_m: 85.0, rotation_hz: 10.0, points_per_second: 327680, x: 1.3, z: 2.5, bev_cell_m: 0.25, keep_points: false}
  targets: {light_distance_m: 30.0, stop_sign_distance_m: 20.0, target_spacing_m: 50.0, target_reached_m: 7.5}
  shard_batch_rows: 32
  compression: none       # none keeps shards zero-copy memory-mappable
  sources: [step1]
  task_runner: {kind: process, max_workers: 2, retries: 1}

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
    expert: {}
    collect:
      max_routes_per_town: 3
    sensors:
      cameras: [{name: front, width: 160, height: 120}]
      lidar: {channels: 16, points_per_second: 81920}
