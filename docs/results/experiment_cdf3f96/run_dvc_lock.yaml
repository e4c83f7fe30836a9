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
      md5: 92e7a41598ca4727abd53f9903cff498
      size: 15499
    - path: pipelines/world/params.py
      hash: md5
      md5: 59e23c39ec7fbe76f19928b343d239c5
      size: 5450
    - path: pipelines/world/route.py
      hash: md5
      md5: 9c243aedad7196e2cb5665198eb9f741
      size: 9448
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
      md5: 88c36c0457bfcfeb06a12c646f4aec99.dir
      size: 12747
      nfiles: 4
    - path: pipelines/expert
      hash: md5
      md5: b43f77079225b67bd3250b77dd7cb10a.dir
      size: 71518
      nfiles: 10
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: e3a4f0c011fce7a7de8e045efedc0b15.dir
      size: 19110974
      nfiles: 401
  observe:
    cmd: python -m flows.observe
    deps:
    - path: data/logs/step1
      hash: md5
      md5: e3a4f0c011fce7a7de8e045efedc0b15.dir
      size: 19110974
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
      md5: 65098d2da66a8313f0adebeefa01350b.dir
      size: 1781929
      nfiles: 81
  student:
    cmd: python -m flows.student
    deps:
    - path: data/observations/step1
      hash: md5
      md5: 65098d2da66a8313f0adebeefa01350b.dir
      size: 1781929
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
      md5: 40e6ef008c13339bf98505c62d11531d
      size: 151341
    - path: data/student/fidelity.json
      hash: md5
      md5: 9f5db146f7117c888a1a8e77d686220b
      size: 1607
    - path: data/student/student.json
      hash: md5
      md5: f68763fc108b976a987b8caafdd27980
      size: 3932974
  counterfactuals:
    cmd: python -m flows.counterfactuals
    deps:
    - path: data/observations/step1
      hash: md5
      md5: 65098d2da66a8313f0adebeefa01350b.dir
      size: 1781929
      nfiles: 81
    - path: data/student/student.json
      hash: md5
      md5: f68763fc108b976a987b8caafdd27980
      size: 3932974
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
      md5: 88c36c0457bfcfeb06a12c646f4aec99.dir
      size: 12747
      nfiles: 4
    - path: pipelines/counterfactual
      hash: md5
      md5: 98a2c779525611d462363ec7f6fcd21c.dir
      size: 129127
      nfiles: 12
    - path: pipelines/expert
      hash: md5
      md5: b43f77079225b67bd3250b77dd7cb10a.dir
      size: 71518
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
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 22618a51a0fad4858d0e899ab55a0bc8.dir
      size: 129088
      nfiles: 5
    - path: data/cf_report/quality.json
      hash: md5
      md5: d0f71de2fa240083aa63c8bea8d92584
      size: 8947
    - path: data/counterfactuals
      hash: md5
      md5: db07d9ff851ed19f3dac1fdb505cd054.dir
      size: 9337921
      nfiles: 960
    - path: data/logs/step2
      hash: md5
      md5: 81dbe03e5a411c16b2c7f9ebd1ced699.dir
      size: 18032957
      nfiles: 400
  render_pretrain:
    cmd: python -m flows.render --sources step1
    deps:
    - path: data/logs/step1
      hash: md5
      md5: e3a4f0c011fce7a7de8e045efedc0b15.dir
      size: 19110974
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
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: eb6050ecf6fd45ddf582347fa475d210.dir
      size: 141000160
      nfiles: 162
  render_finetune:
    cmd: python -m flows.render --sources step2 cf random
    deps:
    - path: data/counterfactuals
      hash: md5
      md5: db07d9ff851ed19f3dac1fdb505cd054.dir
      size: 9337921
      nfiles: 960
    - path: data/logs/step2
      hash: md5
      md5: 81dbe03e5a411c16b2c7f9ebd1ced699.dir
      size: 18032957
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
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/expert
      hash: md5
      md5: b43f77079225b67bd3250b77dd7cb10a.dir
      size: 71518
      nfiles: 10
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 62c7f29cc0b9a81b088ff5b4bbbe065a.dir
      size: 207412013
      nfiles: 383
  pretrain:
    cmd: python -m flows.train pretrain
    deps:
    - path: data/sensors/step1
      hash: md5
      md5: eb6050ecf6fd45ddf582347fa475d210.dir
      size: 141000160
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: a1592d37f9e8e6733c924d3c7f3cab34
      size: 4889
    - path: data/learner/pretrained/last.pt
      hash: md5
      md5: 0f5397f161cc0827b5121fd7027f4151
      size: 4293016
    - path: data/learner/pretrained/metrics.json
      hash: md5
      md5: b667bd8872c034faca59b573c0a8b038
      size: 600
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
  evaluate_learner@pretrained:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/pretrained/model.pt --out data/eval_learner/pretrained
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: a09cbb3a1050d707747a08ca5b399ba1.dir
      size: 1203866
      nfiles: 53
  finetune@finetuned-0:
    cmd: python -m flows.train finetune --arm finetuned --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 502e31f2d5353b9b3b9da9dd767ca5df
      size: 2017
    - path: data/learner/finetuned_s0/last.pt
      hash: md5
      md5: 3a2c3ed817a4db988c36cec8123c0c58
      size: 4283032
    - path: data/learner/finetuned_s0/metrics.json
      hash: md5
      md5: e3b1d70a4bf213167bde4b409f5dd491
      size: 807
    - path: data/learner/finetuned_s0/model.pt
      hash: md5
      md5: 87f1902a7909711ad53275147a26992e
      size: 1426571
  finetune@finetuned-1:
    cmd: python -m flows.train finetune --arm finetuned --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: c215d57b6c095bacf8b8f921f4be2a7b
      size: 2026
    - path: data/learner/finetuned_s1/last.pt
      hash: md5
      md5: 1b01d6d81782f3703c863f466c686d72
      size: 4283032
    - path: data/learner/finetuned_s1/metrics.json
      hash: md5
      md5: a376ee7fa8479cf4708614a1f73f3817
      size: 805
    - path: data/learner/finetuned_s1/model.pt
      hash: md5
      md5: 5ce786168b216b7f7e1b938245902f31
      size: 1426571
  finetune@finetuned-2:
    cmd: python -m flows.train finetune --arm finetuned --seed 2
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 81c3fe7469569cff842676c70622cd98
      size: 2023
    - path: data/learner/finetuned_s2/last.pt
      hash: md5
      md5: 1ef94429a84ec6b4d60a8d68c6429a2e
      size: 4283032
    - path: data/learner/finetuned_s2/metrics.json
      hash: md5
      md5: 610b48c609e0a6ee28e975d668cf8d8e
      size: 804
    - path: data/learner/finetuned_s2/model.pt
      hash: md5
      md5: 00c2430eb8bd14a46ca6bb77ef4127a2
      size: 1426571
  finetune@finetuned-3:
    cmd: python -m flows.train finetune --arm finetuned --seed 3
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 4d79fdc1c6c2a178ccc4a929042af4fc
      size: 2024
    - path: data/learner/finetuned_s3/last.pt
      hash: md5
      md5: cd363adeef5b72d320f2686a1a50cefa
      size: 4283032
    - path: data/learner/finetuned_s3/metrics.json
      hash: md5
      md5: f2b92296edb50a0a67417d87ccaeccd6
      size: 806
    - path: data/learner/finetuned_s3/model.pt
      hash: md5
      md5: 14c014c13b3d3902c65a4539369ea2f4
      size: 1426571
  finetune@finetuned-4:
    cmd: python -m flows.train finetune --arm finetuned --seed 4
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 8f122e71141e60b63b5ca0d5c54373d2
      size: 2013
    - path: data/learner/finetuned_s4/last.pt
      hash: md5
      md5: 7b08c540c556270fca3331f47b48b676
      size: 4283032
    - path: data/learner/finetuned_s4/metrics.json
      hash: md5
      md5: b829622e6663e4eebcc2d6faf4c22245
      size: 801
    - path: data/learner/finetuned_s4/model.pt
      hash: md5
      md5: 988bf8ecd117b24cc38f3191a9871c86
      size: 1426571
  finetune@cfdriver-0:
    cmd: python -m flows.train finetune --arm cfdriver --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 309a7c7df0ef878fdcf7d7842949cfa1
      size: 2015
    - path: data/learner/cfdriver_s0/last.pt
      hash: md5
      md5: a92afd8ad745c359a5fb0777cd925655
      size: 4283096
    - path: data/learner/cfdriver_s0/metrics.json
      hash: md5
      md5: 78c9eb73b1d94c065e2e4ed3757b91c0
      size: 819
    - path: data/learner/cfdriver_s0/model.pt
      hash: md5
      md5: 71c30357975f311f26a23d164c2ad844
      size: 1426571
  finetune@cfdriver-1:
    cmd: python -m flows.train finetune --arm cfdriver --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 8be1eff268be0d72949ecc2734e9f798
      size: 2022
    - path: data/learner/cfdriver_s1/last.pt
      hash: md5
      md5: bdc1069958a65b8fe1493384e5aeb3ef
      size: 4283096
    - path: data/learner/cfdriver_s1/metrics.json
      hash: md5
      md5: 0f82ef9199ef6d5071d810ef92174387
      size: 819
    - path: data/learner/cfdriver_s1/model.pt
      hash: md5
      md5: ad105cf675caf975b3ed0a07e391e1d7
      size: 1426571
  finetune@cfdriver-2:
    cmd: python -m flows.train finetune --arm cfdriver --seed 2
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: dc061f7816b36fd8ed87ccbdf2c0d7fe
      size: 2023
    - path: data/learner/cfdriver_s2/last.pt
      hash: md5
      md5: 357bdca9f0e54134266d286c10e65601
      size: 4283096
    - path: data/learner/cfdriver_s2/metrics.json
      hash: md5
      md5: 98c45c0755fa5f3b68df2c43d1e22159
      size: 817
    - path: data/learner/cfdriver_s2/model.pt
      hash: md5
      md5: f72b3903cdd65e763c701b1e875d05a1
      size: 1426571
  finetune@cfdriver-3:
    cmd: python -m flows.train finetune --arm cfdriver --seed 3
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 7f1a104b90480769540e0220da247edd
      size: 2013
    - path: data/learner/cfdriver_s3/last.pt
      hash: md5
      md5: 0a2d777f8758b115191d21c76ba8daed
      size: 4283096
    - path: data/learner/cfdriver_s3/metrics.json
      hash: md5
      md5: 11a6e5cccbb2981d02fbb8481f4d14b7
      size: 817
    - path: data/learner/cfdriver_s3/model.pt
      hash: md5
      md5: d3280a9aebcac85db31319485ed16500
      size: 1426571
  finetune@cfdriver-4:
    cmd: python -m flows.train finetune --arm cfdriver --seed 4
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 8f106bca4c7bf4b32ace7db05a781fdf
      size: 2009
    - path: data/learner/cfdriver_s4/last.pt
      hash: md5
      md5: 538404bb9c3443fb3a09aa67615ed86e
      size: 4283096
    - path: data/learner/cfdriver_s4/metrics.json
      hash: md5
      md5: 94ca1bbdba1e60c70513d014b0b71f76
      size: 817
    - path: data/learner/cfdriver_s4/model.pt
      hash: md5
      md5: 4b99c70464f672a15500b17326edca77
      size: 1426571
  finetune@random-0:
    cmd: python -m flows.train finetune --arm random --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: cd9bfce9ebf3bf67aec537b4c74d07d9
      size: 2018
    - path: data/learner/random_s0/last.pt
      hash: md5
      md5: 7c98bd289b20fd7fc75b8cdb01898e37
      size: 4283096
    - path: data/learner/random_s0/metrics.json
      hash: md5
      md5: cc1de31181e4094d85e2c12d09874753
      size: 818
    - path: data/learner/random_s0/model.pt
      hash: md5
      md5: bb9dd1f8af8b589b0c563cc6b51f78be
      size: 1426571
  finetune@random-1:
    cmd: python -m flows.train finetune --arm random --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: e07b2bf0847e68ee154184ffbcf2d0c3
      size: 2024
    - path: data/learner/random_s1/last.pt
      hash: md5
      md5: af0d0806068df695bf5149e64789a94d
      size: 4283096
    - path: data/learner/random_s1/metrics.json
      hash: md5
      md5: 05305bf17d7cb75892d0e0770069d86b
      size: 819
    - path: data/learner/random_s1/model.pt
      hash: md5
      md5: feacb6f76a9d8ebd12c109d8f56e14aa
      size: 1426571
  finetune@random-2:
    cmd: python -m flows.train finetune --arm random --seed 2
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: b0e1e7a7489a05d80c7a2e3bdd06bfb2
      size: 2012
    - path: data/learner/random_s2/last.pt
      hash: md5
      md5: dfb6f1c3adafcc79e96938b839fb7bd6
      size: 4283096
    - path: data/learner/random_s2/metrics.json
      hash: md5
      md5: 6599568f9582cd6e0b9507817e4e1244
      size: 820
    - path: data/learner/random_s2/model.pt
      hash: md5
      md5: a75c16abb8b882942d1f5aaa73ceec36
      size: 1426571
  finetune@random-3:
    cmd: python -m flows.train finetune --arm random --seed 3
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 343aa10b1214d7713d992b95471f3aa3
      size: 2011
    - path: data/learner/random_s3/last.pt
      hash: md5
      md5: 4e04483e2b8bf7e1ac4c1dfbe69a5d67
      size: 4283096
    - path: data/learner/random_s3/metrics.json
      hash: md5
      md5: ed550aac3f06aa9b069f06171088381d
      size: 819
    - path: data/learner/random_s3/model.pt
      hash: md5
      md5: a563736121e0c15b718ec8dd9fa1e211
      size: 1426571
  finetune@random-4:
    cmd: python -m flows.train finetune --arm random --seed 4
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 307ecbb7c6871a1a30c592980bdb4611
      size: 1430603
    - path: data/sensors/cf
      hash: md5
      md5: 7b870b31d49107072c625eebd4530952.dir
      size: 8913564
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 65b3c952d946c2e7f435ffe31bd129a6.dir
      size: 10117874
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: d691fc12e9006b276c197ebd9f0db7c9.dir
      size: 135200485
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: 2c5fb2bb840448bd1abb2def4dbff9d9
      size: 13784
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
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
      md5: 37920c706db843f47f368fb252672b8e
      size: 2017
    - path: data/learner/random_s4/last.pt
      hash: md5
      md5: 12533f0d9657bbb986ea23695f9b3fdc
      size: 4283096
    - path: data/learner/random_s4/metrics.json
      hash: md5
      md5: dd77abae9f16c8ee872c3bd57c65761b
      size: 820
    - path: data/learner/random_s4/model.pt
      hash: md5
      md5: 732f6e7245893e8e8904d5f997c71bcb
      size: 1426571
  evaluate_finetuned@finetuned-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s0/model.pt --out data/eval_learner/finetuned_s0
    deps:
    - path: data/learner/finetuned_s0/model.pt
      hash: md5
      md5: 87f1902a7909711ad53275147a26992e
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: a3217c17bcc5be8e5d443693b1e5db22.dir
      size: 1284671
      nfiles: 53
  evaluate_finetuned@finetuned-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s1/model.pt --out data/eval_learner/finetuned_s1
    deps:
    - path: data/learner/finetuned_s1/model.pt
      hash: md5
      md5: 5ce786168b216b7f7e1b938245902f31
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 9fb616dcc8c9e2132c012a2667660d55.dir
      size: 1286019
      nfiles: 53
  evaluate_finetuned@finetuned-2:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s2/model.pt --out data/eval_learner/finetuned_s2
    deps:
    - path: data/learner/finetuned_s2/model.pt
      hash: md5
      md5: 00c2430eb8bd14a46ca6bb77ef4127a2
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 28acc5c3b672d843e67eeb0670f1c3d2.dir
      size: 1549338
      nfiles: 53
  evaluate_finetuned@finetuned-3:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s3/model.pt --out data/eval_learner/finetuned_s3
    deps:
    - path: data/learner/finetuned_s3/model.pt
      hash: md5
      md5: 14c014c13b3d3902c65a4539369ea2f4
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 93e3e8154c7a858152b8568e3517d62d.dir
      size: 1326116
      nfiles: 53
  evaluate_finetuned@finetuned-4:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s4/model.pt --out data/eval_learner/finetuned_s4
    deps:
    - path: data/learner/finetuned_s4/model.pt
      hash: md5
      md5: 988bf8ecd117b24cc38f3191a9871c86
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: c062cdabd7c3c2271b58fec111e70a2f.dir
      size: 1316852
      nfiles: 53
  evaluate_finetuned@cfdriver-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s0/model.pt --out data/eval_learner/cfdriver_s0
    deps:
    - path: data/learner/cfdriver_s0/model.pt
      hash: md5
      md5: 71c30357975f311f26a23d164c2ad844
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 97def0536ac82cd5fda3ff3b890ee50c.dir
      size: 1401429
      nfiles: 53
  evaluate_finetuned@cfdriver-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s1/model.pt --out data/eval_learner/cfdriver_s1
    deps:
    - path: data/learner/cfdriver_s1/model.pt
      hash: md5
      md5: ad105cf675caf975b3ed0a07e391e1d7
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 6ec739344f4859438eda0544319b2031.dir
      size: 1423847
      nfiles: 53
  evaluate_finetuned@cfdriver-2:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s2/model.pt --out data/eval_learner/cfdriver_s2
    deps:
    - path: data/learner/cfdriver_s2/model.pt
      hash: md5
      md5: f72b3903cdd65e763c701b1e875d05a1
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: a9e701aafd48a0a9bba157985dbec901.dir
      size: 1261489
      nfiles: 53
  evaluate_finetuned@cfdriver-3:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s3/model.pt --out data/eval_learner/cfdriver_s3
    deps:
    - path: data/learner/cfdriver_s3/model.pt
      hash: md5
      md5: d3280a9aebcac85db31319485ed16500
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: ed9796e6e8af3787938d4d5936133077.dir
      size: 1236984
      nfiles: 53
  evaluate_finetuned@cfdriver-4:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s4/model.pt --out data/eval_learner/cfdriver_s4
    deps:
    - path: data/learner/cfdriver_s4/model.pt
      hash: md5
      md5: 4b99c70464f672a15500b17326edca77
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 1849c921d7628352b097c0fc37ac6592.dir
      size: 1379490
      nfiles: 53
  evaluate_finetuned@random-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s0/model.pt --out data/eval_learner/random_s0
    deps:
    - path: data/learner/random_s0/model.pt
      hash: md5
      md5: bb9dd1f8af8b589b0c563cc6b51f78be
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 000c03a5913147ad2a55a3cdfb20be5b.dir
      size: 1110520
      nfiles: 53
  evaluate_finetuned@random-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s1/model.pt --out data/eval_learner/random_s1
    deps:
    - path: data/learner/random_s1/model.pt
      hash: md5
      md5: feacb6f76a9d8ebd12c109d8f56e14aa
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 6b1009d92dc0b3139f2da1ce77d3c728.dir
      size: 1516323
      nfiles: 53
  evaluate_finetuned@random-2:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s2/model.pt --out data/eval_learner/random_s2
    deps:
    - path: data/learner/random_s2/model.pt
      hash: md5
      md5: a75c16abb8b882942d1f5aaa73ceec36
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: 686e72cdb5d30b3a5c13097179f21a7c.dir
      size: 1316890
      nfiles: 53
  evaluate_finetuned@random-3:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s3/model.pt --out data/eval_learner/random_s3
    deps:
    - path: data/learner/random_s3/model.pt
      hash: md5
      md5: a563736121e0c15b718ec8dd9fa1e211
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: f1b6e0c38c38d3203bf94ed0d7ba39ae.dir
      size: 1259928
      nfiles: 53
  evaluate_finetuned@random-4:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s4/model.pt --out data/eval_learner/random_s4
    deps:
    - path: data/learner/random_s4/model.pt
      hash: md5
      md5: 732f6e7245893e8e8904d5f997c71bcb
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
      md5: c051225974526e3907abe0de32a472d2
      size: 26816
    - path: pipelines/leaderboard
      hash: md5
      md5: 603c5f0f2322cab200348c3eb6365671.dir
      size: 84810
      nfiles: 9
    - path: pipelines/learner
      hash: md5
      md5: baa25042d84ba3c74f7341ef5aeb7113.dir
      size: 86126
      nfiles: 12
    - path: pipelines/sensors
      hash: md5
      md5: 503f6830e8c2f3fc3c19109f4ad5c4e6.dir
      size: 96370
      nfiles: 12
    - path: pipelines/world
      hash: md5
      md5: 432ce4b1915d4520e0da27ef078308b2.dir
      size: 152629
      nfiles: 18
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
      md5: c422a70daccc969168ad429036294079.dir
      size: 1353679
      nfiles: 53
  report:
    cmd: python -m flows.report
    deps:
    - path: data/cf_report/quality.json
      hash: md5
      md5: d0f71de2fa240083aa63c8bea8d92584
      size: 8947
    - path: data/eval
      hash: md5
      md5: 62c7f29cc0b9a81b088ff5b4bbbe065a.dir
      size: 207412013
      nfiles: 383
    - path: data/eval_learner
      hash: md5
      md5: f98ddd49baa2dbb1891103945aec20f0.dir
      size: 21227441
      nfiles: 848
    - path: data/learner
      hash: md5
      md5: cb883023d188612c45d2a9f331e3e71a.dir
      size: 91416268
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
      md5: 0f0f51e2da6267bef56aaba0d6a3c8c5
      size: 10850
    - path: pipelines/report
      hash: md5
      md5: 2e5b155e15a2792805b122bf6b74e654.dir
      size: 37209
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
      md5: 4ee8bfc73e3f07971095021c6cbc952c
      size: 4034
    - path: data/report/comparisons.md
      hash: md5
      md5: ae0cd0b1fead2387e44d3db3d8b9caea
      size: 1738
    - path: data/report/data_sizes.json
      hash: md5
      md5: 5b6f9095e25e236c37a27f92b3ea2e3b
      size: 6461
    - path: data/report/ds_by_policy.csv
      hash: md5
      md5: 668a0dca6366214c934b09e42551302d
      size: 1005
    - path: data/report/figures
      hash: md5
      md5: d4c4cb4c1a93effc1d94e1cfcd68ea50.dir
      size: 52401
      nfiles: 2
    - path: data/report/infractions_by_policy.csv
      hash: md5
      md5: f6366a702b313b70752a4e4fe63815a2
      size: 4557
    - path: data/report/metrics.json
      hash: md5
      md5: 4c7846743053f2f727f66b55d06b278e
      size: 760
    - path: data/report/policies.csv
      hash: md5
      md5: 83a3479d42d878203f3df4d2afc861a6
      size: 22446
    - path: data/report/table1.md
      hash: md5
      md5: aef03a58bca5d413d23e210caddd5ba3
      size: 3571
    - path: data/report/table2.md
      hash: md5
      md5: 0d7b7c4a28585376a0cc1348e210673f
      size: 2770
