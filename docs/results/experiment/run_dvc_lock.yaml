schema: '2.0'
stages:
  towns:
    cmd: python -m flows.towns
    deps:
    - path: data/inputs
      hash: md5
      md5: c491670521d0eecec792b55e9963baa7.dir
      size: 2445818
      nfiles: 8
    - path: flows/towns.py
      hash: md5
      md5: a27cbc939f7f3fc9b0f641521efa6954
      size: 2088
    - path: pipelines/world/demand.py
      hash: md5
      md5: 00bb4752080dbdca7dbd8a57d849f316
      size: 7067
    - path: pipelines/world/layout.py
      hash: md5
      md5: 9002b6df8fbc12c8fa4eafe8c6e5003c
      size: 13120
    - path: pipelines/world/network.py
      hash: md5
      md5: 86d3734742f5776b07b7628dbe143618
      size: 10471
    - path: pipelines/world/params.py
      hash: md5
      md5: 59e23c39ec7fbe76f19928b343d239c5
      size: 5450
    - path: pipelines/world/route.py
      hash: md5
      md5: f451bb42ae18658bb956d65957fec359
      size: 7727
    - path: pipelines/world/routes_gen.py
      hash: md5
      md5: 217156f12a7523676266d3d770353193
      size: 9029
    - path: pipelines/world/town.py
      hash: md5
      md5: 0bfe0c8ecfd693adc954eeb1d2a82b0c
      size: 16463
    params:
      params.yaml:
        profile: default
        profiles.smoke.towns:
          train:
          - Mini01
          - Mini02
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
        towns:
          train:
          - Town01
          - Town02
          - Town03
          - Town04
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
          test_routes:
            long: 4
            short: 12
            tiny: 8
          poles_per_km: 8.0
    outs:
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
  collect:
    cmd: python -m flows.collect
    deps:
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/collect.py
      hash: md5
      md5: ffaf0fc52731d68bdbc6d5743432c36e
      size: 6644
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: pipelines/collect
      hash: md5
      md5: 0ff143d701978695d4d44b036ab7cfba.dir
      size: 12550
      nfiles: 4
    - path: pipelines/expert
      hash: md5
      md5: 00245d41b67a344bcccd3c7c4c9fc3f6.dir
      size: 60515
      nfiles: 10
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        collect:
          log_hz: 2.0
          route_kinds:
          - long
          - short
          - tiny
          max_routes_per_town:
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
        expert:
          cruise_speed: 8.0
          junction_speed: 5.5
          max_lateral_accel: 2.0
        profile: default
        profiles.smoke.collect:
          max_routes_per_town: 3
        profiles.smoke.expert: {}
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/logs/step1
      hash: md5
      md5: 32d5d0b6d5395f01c414369102543caa.dir
      size: 19110894
      nfiles: 401
  observe:
    cmd: python -m flows.observe
    deps:
    - path: data/logs/step1
      hash: md5
      md5: 32d5d0b6d5395f01c414369102543caa.dir
      size: 19110894
      nfiles: 401
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/observe.py
      hash: md5
      md5: eb48678d3757be48deb3aaaf37e4fcd8
      size: 4048
    - path: pipelines/collect/schema.py
      hash: md5
      md5: f4e081fa2007dedbd335335a39ffaf2a
      size: 8641
    - path: pipelines/observe
      hash: md5
      md5: a8fc364a40a32f04096969f1d2420556.dir
      size: 23257
      nfiles: 6
    params:
      params.yaml:
        observe:
          n_slots: 4
          sensor_range: 50.0
          junction_horizon: 50.0
          route_end_horizon: 50.0
          curvature_horizon: 20.0
          stop_served_dist: 8.0
          stop_served_speed: 0.1
          default_speed_limit: 13.89
        profile: default
        profiles.smoke.observe: {}
        profiles.smoke.towns:
          train:
          - Mini01
          - Mini02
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
        towns:
          train:
          - Town01
          - Town02
          - Town03
          - Town04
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
          test_routes:
            long: 4
            short: 12
            tiny: 8
          poles_per_km: 8.0
    outs:
    - path: data/observations/step1
      hash: md5
      md5: f7c963022d8d17d294e13b4aa5fc3678.dir
      size: 1781950
      nfiles: 81
  student:
    cmd: python -m flows.student
    deps:
    - path: data/observations/step1
      hash: md5
      md5: f7c963022d8d17d294e13b4aa5fc3678.dir
      size: 1781950
      nfiles: 81
    - path: flows/student.py
      hash: md5
      md5: 829489b63e7eb1a1395d3bd5ebc1f669
      size: 4395
    - path: pipelines/observe/schema.py
      hash: md5
      md5: 65cdd6e6badf841cf62193bdbc939496
      size: 7237
    - path: pipelines/student
      hash: md5
      md5: b58c4707e46ca2c6b8774be253b570b9.dir
      size: 8603
      nfiles: 3
    params:
      params.yaml:
        observe:
          n_slots: 4
          sensor_range: 50.0
          junction_horizon: 50.0
          route_end_horizon: 50.0
          curvature_horizon: 20.0
          stop_served_dist: 8.0
          stop_served_speed: 0.1
          default_speed_limit: 13.89
        profile: default
        profiles.smoke.observe: {}
        profiles.smoke.student:
          n_estimators: 100
        profiles.smoke.towns:
          train:
          - Mini01
          - Mini02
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
        student:
          n_estimators: 300
          max_depth: 6
          learning_rate: 0.1
          subsample: 0.9
          colsample_bytree: 0.9
          min_child_weight: 1.0
          balance_classes: true
          val_route_fraction: 0.2
          seed: 0
          n_jobs: 1
          min_accuracy: 0.95
          min_macro_f1: 0.9
        towns:
          train:
          - Town01
          - Town02
          - Town03
          - Town04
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
          test_routes:
            long: 4
            short: 12
            tiny: 8
          poles_per_km: 8.0
    outs:
    - path: data/student/confusion.csv
      hash: md5
      md5: e58dbb7c76c7deb8d559c41bc043ede2
      size: 151329
    - path: data/student/fidelity.json
      hash: md5
      md5: 1a54c3653b990c95ce63ed1cd09ae0f4
      size: 1608
    - path: data/student/student.json
      hash: md5
      md5: f000d3945bb1bd2923ba49a47499a8cd
      size: 3936694
  counterfactuals:
    cmd: python -m flows.counterfactuals
    deps:
    - path: data/observations/step1
      hash: md5
      md5: f7c963022d8d17d294e13b4aa5fc3678.dir
      size: 1781950
      nfiles: 81
    - path: data/student/student.json
      hash: md5
      md5: f000d3945bb1bd2923ba49a47499a8cd
      size: 3936694
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/collect.py
      hash: md5
      md5: ffaf0fc52731d68bdbc6d5743432c36e
      size: 6644
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/counterfactuals.py
      hash: md5
      md5: ecc5c39a9719c55aca1286e7969fd07e
      size: 13318
    - path: flows/observe.py
      hash: md5
      md5: eb48678d3757be48deb3aaaf37e4fcd8
      size: 4048
    - path: flows/student.py
      hash: md5
      md5: 829489b63e7eb1a1395d3bd5ebc1f669
      size: 4395
    - path: pipelines/collect
      hash: md5
      md5: 0ff143d701978695d4d44b036ab7cfba.dir
      size: 12550
      nfiles: 4
    - path: pipelines/counterfactual
      hash: md5
      md5: 692bf765939e685979402a4c586b7e48.dir
      size: 129093
      nfiles: 12
    - path: pipelines/expert
      hash: md5
      md5: 00245d41b67a344bcccd3c7c4c9fc3f6.dir
      size: 60515
      nfiles: 10
    - path: pipelines/observe
      hash: md5
      md5: a8fc364a40a32f04096969f1d2420556.dir
      size: 23257
      nfiles: 6
    - path: pipelines/student
      hash: md5
      md5: b58c4707e46ca2c6b8774be253b570b9.dir
      size: 8603
      nfiles: 3
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        collect:
          log_hz: 2.0
          route_kinds:
          - long
          - short
          - tiny
          max_routes_per_town:
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
        counterfactual:
          method: random
          total_cfs: 8
          dice_total_cfs: 16
          target_of:
            GO:
            - STOP
            SLOW:
            - STOP
            - GO
            STOP:
            - GO
            - SLOW
          time_budget_s: 5.0
          isolation: process
          sample_size: 150
          max_barren_rounds: 6
          posthoc_sparsity: none
          genetic_maxiterations: 100
          background_rows: 4000
          anchor_every_s: 2.0
          project: true
          snap_max_dist: 8.0
          min_target_proba:
            GO: 0.6
            SLOW: 0.85
            STOP: 0.9
          realise_mode: fork
          max_realisation_error: 2.0
          random_control: true
          random_control_seed: 0
          random_control_attempts: 200
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
        expert:
          cruise_speed: 8.0
          junction_speed: 5.5
          max_lateral_accel: 2.0
        observe:
          n_slots: 4
          sensor_range: 50.0
          junction_horizon: 50.0
          route_end_horizon: 50.0
          curvature_horizon: 20.0
          stop_served_dist: 8.0
          stop_served_speed: 0.1
          default_speed_limit: 13.89
        profile: default
        profiles.smoke.collect:
          max_routes_per_town: 3
        profiles.smoke.counterfactual:
          total_cfs: 2
          background_rows: 1000
          anchor_every_s: 4.0
        profiles.smoke.expert: {}
        profiles.smoke.observe: {}
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/cf_report/figures
      hash: md5
      md5: 2327b8a4ba7d654ec5b8ee351d310b72.dir
      size: 131365
      nfiles: 5
    - path: data/cf_report/quality.json
      hash: md5
      md5: c72543148107f7404630fec959c2edb1
      size: 8945
    - path: data/counterfactuals
      hash: md5
      md5: 867f35fbd4bd6c4f57e2750ada42bf2a.dir
      size: 9267444
      nfiles: 960
    - path: data/logs/step2
      hash: md5
      md5: 79d24082ef928841bffd4a2c5c0aa62a.dir
      size: 18031646
      nfiles: 400
  render_pretrain:
    cmd: python -m flows.render --sources step1
    deps:
    - path: data/logs/step1
      hash: md5
      md5: 32d5d0b6d5395f01c414369102543caa.dir
      size: 19110894
      nfiles: 401
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/render.py
      hash: md5
      md5: ee8084c0cece89e7fdae24caea3cbe28
      size: 13366
    - path: pipelines/collect/schema.py
      hash: md5
      md5: f4e081fa2007dedbd335335a39ffaf2a
      size: 8641
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        profile: default
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/sensors/step1
      hash: md5
      md5: e391103b840f4e5bc1dc0257a7827db5.dir
      size: 140999622
      nfiles: 162
  render_finetune:
    cmd: python -m flows.render --sources step2 cf random
    deps:
    - path: data/counterfactuals
      hash: md5
      md5: 867f35fbd4bd6c4f57e2750ada42bf2a.dir
      size: 9267444
      nfiles: 960
    - path: data/logs/step2
      hash: md5
      md5: 79d24082ef928841bffd4a2c5c0aa62a.dir
      size: 18031646
      nfiles: 400
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/render.py
      hash: md5
      md5: ee8084c0cece89e7fdae24caea3cbe28
      size: 13366
    - path: pipelines/collect/schema.py
      hash: md5
      md5: f4e081fa2007dedbd335335a39ffaf2a
      size: 8641
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        profile: default
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
  evaluate:
    cmd: python -m flows.evaluate
    deps:
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/expert
      hash: md5
      md5: 00245d41b67a344bcccd3c7c4c9fc3f6.dir
      size: 60515
      nfiles: 10
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        expert:
          cruise_speed: 8.0
          junction_speed: 5.5
          max_lateral_accel: 2.0
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.expert: {}
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval
      hash: md5
      md5: bdccaf50891b41761e85604e8b4c7172.dir
      size: 207192385
      nfiles: 383
  pretrain:
    cmd: python -m flows.train pretrain
    deps:
    - path: data/sensors/step1
      hash: md5
      md5: e391103b840f4e5bc1dc0257a7827db5.dir
      size: 140999622
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/pretrained/history.csv
      hash: md5
      md5: 54a0cef5374a65f61bb71e04534d53e7
      size: 4900
    - path: data/learner/pretrained/last.pt
      hash: md5
      md5: f6da9d0c017a2dd77114927b476687c0
      size: 4293016
    - path: data/learner/pretrained/metrics.json
      hash: md5
      md5: 222e34ab68a254e2350fba18c33ee650
      size: 600
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
  evaluate_learner@pretrained:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/pretrained/model.pt --out data/eval_learner/pretrained
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/pretrained
      hash: md5
      md5: 8bdfbc90f996b8d244557e2194f4c691.dir
      size: 1668638
      nfiles: 53
  finetune@finetuned-0:
    cmd: python -m flows.train finetune --arm finetuned --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s0/history.csv
      hash: md5
      md5: 6470b461ef3d74d0cf32d3288090fe97
      size: 2023
    - path: data/learner/finetuned_s0/last.pt
      hash: md5
      md5: 496e7625fbd41e9cb3a6d2a4e51797c1
      size: 4283032
    - path: data/learner/finetuned_s0/metrics.json
      hash: md5
      md5: 9f46708d9db891a2ea0f570859936b4c
      size: 805
    - path: data/learner/finetuned_s0/model.pt
      hash: md5
      md5: 841786aff8d0c17439d458410e9cc5d3
      size: 1426571
  finetune@finetuned-1:
    cmd: python -m flows.train finetune --arm finetuned --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s1/history.csv
      hash: md5
      md5: 5f88585d4f6693e4a25106596721375a
      size: 2027
    - path: data/learner/finetuned_s1/last.pt
      hash: md5
      md5: 4a8ade5ef591bca5ee9efb441f902796
      size: 4283032
    - path: data/learner/finetuned_s1/metrics.json
      hash: md5
      md5: 81718972c386e21dde7a29c3552a1f7d
      size: 805
    - path: data/learner/finetuned_s1/model.pt
      hash: md5
      md5: 0933dec6cc3ef1f6924ee035f726dd2c
      size: 1426571
  finetune@finetuned-2:
    cmd: python -m flows.train finetune --arm finetuned --seed 2
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s2/history.csv
      hash: md5
      md5: 63ff4d35b77795cb2d1438550a0bbe27
      size: 2023
    - path: data/learner/finetuned_s2/last.pt
      hash: md5
      md5: c5028d2a9de937232af6e5df8d4a6d94
      size: 4283032
    - path: data/learner/finetuned_s2/metrics.json
      hash: md5
      md5: b564934cc9d38923c9825a27060179c5
      size: 804
    - path: data/learner/finetuned_s2/model.pt
      hash: md5
      md5: 3b16a0b0be3749ba32d1acf52a330dac
      size: 1426571
  finetune@cfdriver-0:
    cmd: python -m flows.train finetune --arm cfdriver --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s0/history.csv
      hash: md5
      md5: 202fad73fe2cc24bb019172cc010ff6c
      size: 2023
    - path: data/learner/cfdriver_s0/last.pt
      hash: md5
      md5: c50ef8e419e8d7700098e8255994d1ed
      size: 4283096
    - path: data/learner/cfdriver_s0/metrics.json
      hash: md5
      md5: 3d25482e2b67b137d9e8f5489dae1ca3
      size: 817
    - path: data/learner/cfdriver_s0/model.pt
      hash: md5
      md5: 11e9d9b18e7841289a68033d1e85f73b
      size: 1426571
  finetune@cfdriver-1:
    cmd: python -m flows.train finetune --arm cfdriver --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s1/history.csv
      hash: md5
      md5: 3472cbbed24da0a2be17ede0fe204205
      size: 2006
    - path: data/learner/cfdriver_s1/last.pt
      hash: md5
      md5: 37291c53178ece0490ad9d2b9310cc64
      size: 4283096
    - path: data/learner/cfdriver_s1/metrics.json
      hash: md5
      md5: 51405a0cf8153e90ab6ece3084488ba3
      size: 800
    - path: data/learner/cfdriver_s1/model.pt
      hash: md5
      md5: 7cbb684cc36b9ea96e53f7d8260bf847
      size: 1426571
  finetune@cfdriver-2:
    cmd: python -m flows.train finetune --arm cfdriver --seed 2
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s2/history.csv
      hash: md5
      md5: 9d96b6c84ab05e86a3d6d9e20d8522bc
      size: 2016
    - path: data/learner/cfdriver_s2/last.pt
      hash: md5
      md5: 2f7cc87c2b618906ab11236eea369511
      size: 4283096
    - path: data/learner/cfdriver_s2/metrics.json
      hash: md5
      md5: 8591476fdecac32475b764571ff0aa19
      size: 816
    - path: data/learner/cfdriver_s2/model.pt
      hash: md5
      md5: ca2db286c8c6ec9a930b477addb085b9
      size: 1426571
  finetune@random-0:
    cmd: python -m flows.train finetune --arm random --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s0/history.csv
      hash: md5
      md5: f042f17d3d76370a4ba381db6b73aab1
      size: 2019
    - path: data/learner/random_s0/last.pt
      hash: md5
      md5: 7db0f628c2a1bf7ccdba2d6bb691b25f
      size: 4283096
    - path: data/learner/random_s0/metrics.json
      hash: md5
      md5: 737b3e622b78054003af48465e10a7f8
      size: 818
    - path: data/learner/random_s0/model.pt
      hash: md5
      md5: f2bcfbc0a55f95ffe5de83d8695dc559
      size: 1426571
  finetune@random-1:
    cmd: python -m flows.train finetune --arm random --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s1/history.csv
      hash: md5
      md5: a3b9c7436e08e884ef819da946560a4d
      size: 2013
    - path: data/learner/random_s1/last.pt
      hash: md5
      md5: 0d72e1fb0948a25602f95af7b17b6d31
      size: 4283096
    - path: data/learner/random_s1/metrics.json
      hash: md5
      md5: 4c61ee471b83057fce72a4ab4e389b55
      size: 820
    - path: data/learner/random_s1/model.pt
      hash: md5
      md5: 8c5c9e326e4ca93b4d50963380e1ac62
      size: 1426571
  finetune@random-2:
    cmd: python -m flows.train finetune --arm random --seed 2
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s2/history.csv
      hash: md5
      md5: d367300d3570ed3e4b5e446e429b7762
      size: 2020
    - path: data/learner/random_s2/last.pt
      hash: md5
      md5: 28156ab89a07db68d9ed646faead7efa
      size: 4283096
    - path: data/learner/random_s2/metrics.json
      hash: md5
      md5: b2034e82fcf999380c5e4c2613aa0097
      size: 817
    - path: data/learner/random_s2/model.pt
      hash: md5
      md5: 8707105aa3aace580f7752dede0e5c8f
      size: 1426571
  evaluate_finetuned@finetuned-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s0/model.pt --out data/eval_learner/finetuned_s0
    deps:
    - path: data/learner/finetuned_s0/model.pt
      hash: md5
      md5: 841786aff8d0c17439d458410e9cc5d3
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/finetuned_s0
      hash: md5
      md5: 47cb27278f1b635b8df277598b7a35e1.dir
      size: 1450345
      nfiles: 53
  evaluate_finetuned@finetuned-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s1/model.pt --out data/eval_learner/finetuned_s1
    deps:
    - path: data/learner/finetuned_s1/model.pt
      hash: md5
      md5: 0933dec6cc3ef1f6924ee035f726dd2c
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/finetuned_s1
      hash: md5
      md5: f9450497c7037e9eca90224c2e2e92cf.dir
      size: 1644887
      nfiles: 53
  evaluate_finetuned@finetuned-2:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s2/model.pt --out data/eval_learner/finetuned_s2
    deps:
    - path: data/learner/finetuned_s2/model.pt
      hash: md5
      md5: 3b16a0b0be3749ba32d1acf52a330dac
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/finetuned_s2
      hash: md5
      md5: aa5a3a90f0417372631539985754ffbf.dir
      size: 1304665
      nfiles: 53
  evaluate_finetuned@cfdriver-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s0/model.pt --out data/eval_learner/cfdriver_s0
    deps:
    - path: data/learner/cfdriver_s0/model.pt
      hash: md5
      md5: 11e9d9b18e7841289a68033d1e85f73b
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/cfdriver_s0
      hash: md5
      md5: e997e84569e1bac6bbe5bb0b8b228f16.dir
      size: 1360714
      nfiles: 53
  evaluate_finetuned@cfdriver-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s1/model.pt --out data/eval_learner/cfdriver_s1
    deps:
    - path: data/learner/cfdriver_s1/model.pt
      hash: md5
      md5: 7cbb684cc36b9ea96e53f7d8260bf847
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/cfdriver_s1
      hash: md5
      md5: aff6fc18fd172b992da4793f9795e95a.dir
      size: 1153471
      nfiles: 53
  evaluate_finetuned@cfdriver-2:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s2/model.pt --out data/eval_learner/cfdriver_s2
    deps:
    - path: data/learner/cfdriver_s2/model.pt
      hash: md5
      md5: ca2db286c8c6ec9a930b477addb085b9
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/cfdriver_s2
      hash: md5
      md5: d34430283ff7a995859280850fb3c546.dir
      size: 1058286
      nfiles: 53
  evaluate_finetuned@random-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s0/model.pt --out data/eval_learner/random_s0
    deps:
    - path: data/learner/random_s0/model.pt
      hash: md5
      md5: f2bcfbc0a55f95ffe5de83d8695dc559
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/random_s0
      hash: md5
      md5: 5247e19bba8f9f56890d31f4ef245467.dir
      size: 1422658
      nfiles: 53
  evaluate_finetuned@random-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s1/model.pt --out data/eval_learner/random_s1
    deps:
    - path: data/learner/random_s1/model.pt
      hash: md5
      md5: 8c5c9e326e4ca93b4d50963380e1ac62
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/random_s1
      hash: md5
      md5: c3faf27ae4e13d2cc6023f36ea59d156.dir
      size: 1367026
      nfiles: 53
  evaluate_finetuned@random-2:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s2/model.pt --out data/eval_learner/random_s2
    deps:
    - path: data/learner/random_s2/model.pt
      hash: md5
      md5: 8707105aa3aace580f7752dede0e5c8f
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/random_s2
      hash: md5
      md5: f44aec044860ffb6b5cd0d028aa041f2.dir
      size: 1672719
      nfiles: 53
  report:
    cmd: python -m flows.report
    deps:
    - path: data/cf_report/quality.json
      hash: md5
      md5: c72543148107f7404630fec959c2edb1
      size: 8945
    - path: data/eval
      hash: md5
      md5: bdccaf50891b41761e85604e8b4c7172.dir
      size: 207192385
      nfiles: 383
    - path: data/eval_learner
      hash: md5
      md5: 24659e0197037b4a9250413b5015c848.dir
      size: 22225689
      nfiles: 848
    - path: data/learner
      hash: md5
      md5: 65e218771e0b4c850d55ed422ea34429.dir
      size: 91416243
      nfiles: 64
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/report.py
      hash: md5
      md5: eebf2bd1374232cff5a126c510079a31
      size: 13624
    - path: pipelines/leaderboard/scoring.py
      hash: md5
      md5: ef5123e286953f519d57fc98f8baf613
      size: 10925
    - path: pipelines/report
      hash: md5
      md5: e9c3bb365d4307faedefa2323464ab0d.dir
      size: 37038
      nfiles: 7
    params:
      params.yaml:
        evaluate.town:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.seeds:
        - 0
        - 1
        - 2
        - 3
        - 4
        profile: default
        profiles.smoke.report:
          n_boot: 500
        profiles.smoke.towns:
          train:
          - Mini01
          - Mini02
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
        report:
          level: 0.95
          power: 0.8
          n_boot: 2000
          seed: 0
          comparisons:
          - - cfdriver
            - finetuned
          - - cfdriver
            - random
        towns.test: Town05
    outs:
    - path: data/report/comparisons.json
      hash: md5
      md5: e127eed1e8d73909f4e7866eacc7f9e1
      size: 4056
    - path: data/report/comparisons.md
      hash: md5
      md5: 93be798bc3d9d086ae9a4ee5997f64bd
      size: 1750
    - path: data/report/data_sizes.json
      hash: md5
      md5: a9a277e84a001fd3bfffb21b80923be0
      size: 6473
    - path: data/report/ds_by_policy.csv
      hash: md5
      md5: 10b87cc1905cebb55384a77cb6def04b
      size: 1005
    - path: data/report/figures
      hash: md5
      md5: cd717cd6bec09e5058ed0ad49bfc776f.dir
      size: 50584
      nfiles: 2
    - path: data/report/infractions_by_policy.csv
      hash: md5
      md5: 20b909a1b3febefa06612926193ae593
      size: 4645
    - path: data/report/metrics.json
      hash: md5
      md5: f3adf1291768abdd6063c7e7c18c5527
      size: 765
    - path: data/report/policies.csv
      hash: md5
      md5: b4b61141d3598730cf275e19e08150c9
      size: 22596
    - path: data/report/table1.md
      hash: md5
      md5: 1932311993f10be75894f0fd8e8a6bf0
      size: 3569
    - path: data/report/table2.md
      hash: md5
      md5: d4648c92253ff61dfc1f1f48cc271734
      size: 2770
  finetune@finetuned-3:
    cmd: python -m flows.train finetune --arm finetuned --seed 3
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s3/history.csv
      hash: md5
      md5: cb31ea91a5f5c456cbe8cad04adad103
      size: 2016
    - path: data/learner/finetuned_s3/last.pt
      hash: md5
      md5: f86f21065f2f02bb33f347685e11f84d
      size: 4283032
    - path: data/learner/finetuned_s3/metrics.json
      hash: md5
      md5: 8913b771d1b821b1bbd2e10edb17224b
      size: 802
    - path: data/learner/finetuned_s3/model.pt
      hash: md5
      md5: 158f224d318cac380a4f3f1991e9c2a1
      size: 1426571
  finetune@finetuned-4:
    cmd: python -m flows.train finetune --arm finetuned --seed 4
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s4/history.csv
      hash: md5
      md5: 551efbf4eb7d5df632efa562204448a8
      size: 2027
    - path: data/learner/finetuned_s4/last.pt
      hash: md5
      md5: a31e380f57c0bf104fbc7516a8b2ff78
      size: 4283032
    - path: data/learner/finetuned_s4/metrics.json
      hash: md5
      md5: c05595bc16b656037f2bd3412f0fa929
      size: 803
    - path: data/learner/finetuned_s4/model.pt
      hash: md5
      md5: 0878af4cb0eef1a572ea36434d736025
      size: 1426571
  finetune@cfdriver-3:
    cmd: python -m flows.train finetune --arm cfdriver --seed 3
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s3/history.csv
      hash: md5
      md5: d97344aec6cee12ba92882d33328ec9b
      size: 2015
    - path: data/learner/cfdriver_s3/last.pt
      hash: md5
      md5: 45cf8a7dd646b2e68e9b25d1280a83b9
      size: 4283096
    - path: data/learner/cfdriver_s3/metrics.json
      hash: md5
      md5: f2356b296fa95e66542c219bd74e0807
      size: 818
    - path: data/learner/cfdriver_s3/model.pt
      hash: md5
      md5: c7668dc33c164d4aaf1d28ea44641216
      size: 1426571
  finetune@cfdriver-4:
    cmd: python -m flows.train finetune --arm cfdriver --seed 4
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s4/history.csv
      hash: md5
      md5: da2c49171f9482f42d7728cdf9964471
      size: 2003
    - path: data/learner/cfdriver_s4/last.pt
      hash: md5
      md5: a1b033f59d5c56f991be0b542439f2e2
      size: 4283096
    - path: data/learner/cfdriver_s4/metrics.json
      hash: md5
      md5: 6268f4d067f0929a96f0da197e67a2dd
      size: 818
    - path: data/learner/cfdriver_s4/model.pt
      hash: md5
      md5: e272b8eb62e434d9c281e702f0463e06
      size: 1426571
  finetune@random-3:
    cmd: python -m flows.train finetune --arm random --seed 3
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s3/history.csv
      hash: md5
      md5: 0537ff0daad3409038e35568771f9035
      size: 2016
    - path: data/learner/random_s3/last.pt
      hash: md5
      md5: 7fce3d3b640a895b9d0a5b587d7f0f0f
      size: 4283096
    - path: data/learner/random_s3/metrics.json
      hash: md5
      md5: 31e2eaaccdf23ff835c8fcb15dab5330
      size: 819
    - path: data/learner/random_s3/model.pt
      hash: md5
      md5: 36ad262863938b1f2f592c8f496cd680
      size: 1426571
  finetune@random-4:
    cmd: python -m flows.train finetune --arm random --seed 4
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: dc99c8dc5c69b0e3d46dee05fdbd182b
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 643d9cf59a84d5321ae9e477387679df.dir
      size: 8485158
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: c062d660af1a17348cae747ce4b42805.dir
      size: 9575345
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: c9702f32a24823e67512040eec154995.dir
      size: 135197841
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: f495a24f8b41fa2dc5fb3c16f46e98a8
      size: 13649
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - random
        finetune.budget: 8000
        finetune.cf_share:
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          inputs:
            cameras:
            - front
            - focus
            lidar: true
          loss:
            waypoints: 0.4
            density_map: 0.4
            traffic: 1.0
          train:
            batch_size: 32
            epochs: 6
            lr: 0.0005
            warmup_steps: 200
            grad_clip: 5.0
            val_route_fraction: 0.15
            threads: 1
            seed: 0
          controller: {}
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
        profiles.smoke.sensors:
          cameras:
          - name: front
            width: 64
            height: 48
          - name: focus
            width: 32
            height: 32
            fov_deg: 30.0
            pitch_deg: 4.0
            max_distance: 80.0
          lidar:
            channels: 16
            points_per_second: 81920
            bev_cell_m: 1.0
        sensors:
          cameras:
          - name: front
            width: 128
            height: 96
            fov_deg: 100.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 0.0
            max_distance: 150.0
            semantic: false
          - name: focus
            width: 64
            height: 64
            fov_deg: 30.0
            x: 1.3
            y: 0.0
            z: 2.3
            yaw_deg: 0.0
            pitch_deg: 4.0
            max_distance: 80.0
            semantic: false
          side_cameras: false
          camera_backend: auto
          lidar:
            channels: 32
            upper_fov_deg: 10.0
            lower_fov_deg: -30.0
            range_m: 85.0
            rotation_hz: 10.0
            points_per_second: 327680
            x: 1.3
            z: 2.5
            bev_cell_m: 0.5
            keep_points: false
          targets:
            light_distance_m: 30.0
            stop_sign_distance_m: 20.0
            target_spacing_m: 50.0
            target_reached_m: 7.5
          shard_batch_rows: 4
          compression: lz4
          sources:
          - step1
          - step2
          - cf
          cf_valid_only: true
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s4/history.csv
      hash: md5
      md5: 9d357312732cfdd5950479747c8290f3
      size: 2013
    - path: data/learner/random_s4/last.pt
      hash: md5
      md5: 4c3a564f252a1c9903cd4ef9b3ecdbe7
      size: 4283096
    - path: data/learner/random_s4/metrics.json
      hash: md5
      md5: 35b47bf22e2a0e8a6beace92f8530887
      size: 817
    - path: data/learner/random_s4/model.pt
      hash: md5
      md5: e2e3b3361e9c4e5bd8f8ed804a7b1870
      size: 1426571
  evaluate_finetuned@finetuned-3:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s3/model.pt --out data/eval_learner/finetuned_s3
    deps:
    - path: data/learner/finetuned_s3/model.pt
      hash: md5
      md5: 158f224d318cac380a4f3f1991e9c2a1
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/finetuned_s3
      hash: md5
      md5: 6587aef251f8c3a68f4c93e7798b6eb2.dir
      size: 1335184
      nfiles: 53
  evaluate_finetuned@finetuned-4:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s4/model.pt --out data/eval_learner/finetuned_s4
    deps:
    - path: data/learner/finetuned_s4/model.pt
      hash: md5
      md5: 0878af4cb0eef1a572ea36434d736025
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/finetuned_s4
      hash: md5
      md5: e31544957c2715760163c9cf61bae6d8.dir
      size: 1517887
      nfiles: 53
  evaluate_finetuned@cfdriver-3:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s3/model.pt --out data/eval_learner/cfdriver_s3
    deps:
    - path: data/learner/cfdriver_s3/model.pt
      hash: md5
      md5: c7668dc33c164d4aaf1d28ea44641216
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/cfdriver_s3
      hash: md5
      md5: ea65abb29d6564b490b46d666e1f3af5.dir
      size: 1205076
      nfiles: 53
  evaluate_finetuned@cfdriver-4:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s4/model.pt --out data/eval_learner/cfdriver_s4
    deps:
    - path: data/learner/cfdriver_s4/model.pt
      hash: md5
      md5: e272b8eb62e434d9c281e702f0463e06
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/cfdriver_s4
      hash: md5
      md5: 686fcae8af8a9b69f11569f6bc09e56d.dir
      size: 1559434
      nfiles: 53
  evaluate_finetuned@random-3:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s3/model.pt --out data/eval_learner/random_s3
    deps:
    - path: data/learner/random_s3/model.pt
      hash: md5
      md5: 36ad262863938b1f2f592c8f496cd680
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/random_s3
      hash: md5
      md5: 96c633cadc52ba40d25c298e0f93392d.dir
      size: 1180204
      nfiles: 53
  evaluate_finetuned@random-4:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s4/model.pt --out data/eval_learner/random_s4
    deps:
    - path: data/learner/random_s4/model.pt
      hash: md5
      md5: e2e3b3361e9c4e5bd8f8ed804a7b1870
      size: 1426571
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/evaluate.py
      hash: md5
      md5: f1f1dea102ee47376c5495bbff0a15fa
      size: 27012
    - path: pipelines/leaderboard
      hash: md5
      md5: a09ec5ffc7884989912155708c995b7c.dir
      size: 85282
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: 8bd3b4557cab2436f8f6730522004ff2.dir
      size: 85585
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 096470c912111b37f66e81b4ba3ceac6.dir
      size: 142681
      nfiles: 17
    params:
      params.yaml:
        evaluate:
          town:
          net_path:
          routes_path:
          scenario_path:
          scenario_traffic: scenario
          route_kinds:
          - long
          - short
          - tiny
          learner_route_kinds:
          - short
          max_routes_per_kind:
          agents:
          - expert
          - constant_speed
          - standstill
          control_hz: 10.0
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          task_runner:
            kind: process
            max_workers: 2
            dask_address:
            retries: 1
          criteria: {}
        learner.controller: {}
        profile: default
        profiles.smoke.evaluate:
          route_kinds:
          - tiny
          learner_route_kinds:
          - tiny
          max_routes_per_kind: 2
          replay_max_frames: 100
        profiles.smoke.world:
          warmup_s: 20.0
        world:
          step_length: 0.1
          warmup_s: 60.0
          seed: 42
          ego_length: 4.6
          ego_width: 1.9
          state_radius_m: 150.0
    outs:
    - path: data/eval_learner/random_s4
      hash: md5
      md5: b4545c9a8897a1a70ebac102a5def01e.dir
      size: 1324495
      nfiles: 53
