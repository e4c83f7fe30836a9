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
      md5: 5998f9d3015dcdc930eef3bcb4d79b57
      size: 9480
    - path: pipelines/world/layout.py
      hash: md5
      md5: 9002b6df8fbc12c8fa4eafe8c6e5003c
      size: 13120
    - path: pipelines/world/network.py
      hash: md5
      md5: 1878dd850ec82e635bed3ffc5d0a9438
      size: 17306
    - path: pipelines/world/params.py
      hash: md5
      md5: 540502a5ee5d32ba7186482880ea1559
      size: 6764
    - path: pipelines/world/route.py
      hash: md5
      md5: 9c243aedad7196e2cb5665198eb9f741
      size: 9448
    - path: pipelines/world/route_start.py
      hash: md5
      md5: c7f0d90e9b757e3236d077f5d8bc62fe
      size: 9193
    - path: pipelines/world/routes_gen.py
      hash: md5
      md5: f393d13b965775d98fc028f73610ee41
      size: 12042
    - path: pipelines/world/town.py
      hash: md5
      md5: 9f8df1e9a6b0886f252c6dce2418a6a5
      size: 16857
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
      md5: ec0b15f5d54d1c3bbc741c5864f37384
      size: 7502
    - path: flows/common.py
      hash: md5
      md5: 0cae88c83d8a9c70f83582b3991a8fa8
      size: 14166
    - path: pipelines/collect
      hash: md5
      md5: fb5d1cd8585ca622f498b13924681f65.dir
      size: 27300
      nfiles: 5
    - path: pipelines/expert
      hash: md5
      md5: 02b7269d325c7ad705abfa7f0179a5db.dir
      size: 71580
      nfiles: 10
    - path: pipelines/world
      hash: md5
      md5: d73f39436380fcbd533151373c9eb5d4.dir
      size: 177105
      nfiles: 19
    params:
      params.yaml:
        collect:
          log_hz: 2.0
          route_kinds:
          - long
          - short
          - tiny
          max_routes_per_town:
          noise:
            route_share: 1.0
            steer_std: 0.2
            pedal_std: 0.0
            tau_s: 1.0
            burst_s: 3.0
            gap_s: 3.0
            min_speed: 2.0
            junction_margin_m: 8.0
            hazard_margin_m: 20.0
            actor_clearance_m: 1.5
            max_lateral_m: 1.0
            max_heading_deg: 15.0
            seed: 0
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
      md5: 6b5c705627d76e800ba71afebf7c33dd.dir
      size: 19778084
      nfiles: 401
  render_pretrain:
    cmd: python -m flows.render --sources step1
    deps:
    - path: data/logs/step1
      hash: md5
      md5: 6b5c705627d76e800ba71afebf7c33dd.dir
      size: 19778084
      nfiles: 401
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 0cae88c83d8a9c70f83582b3991a8fa8
      size: 14166
    - path: flows/render.py
      hash: md5
      md5: 9d2c5534f3e647c505995256fc01b03d
      size: 13125
    - path: pipelines/collect/schema.py
      hash: md5
      md5: c38368a9b4df511d078390977d289cdf
      size: 10289
    - path: pipelines/sensors
      hash: md5
      md5: d7b813fa4f752e4a290cac4f94bec666.dir
      size: 97563
      nfiles: 13
    - path: pipelines/world
      hash: md5
      md5: d73f39436380fcbd533151373c9eb5d4.dir
      size: 177105
      nfiles: 19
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
      md5: 05069c5b6eaa48d7c6a4b2a0e75afd26.dir
      size: 143143613
      nfiles: 162
  pretrain:
    cmd: python -m flows.train pretrain
    deps:
    - path: data/sensors/step1
      hash: md5
      md5: 05069c5b6eaa48d7c6a4b2a0e75afd26.dir
      size: 143143613
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 0cae88c83d8a9c70f83582b3991a8fa8
      size: 14166
    - path: flows/train.py
      hash: md5
      md5: 026f81ef24edcc358949d1d30ed3eb2a
      size: 15744
    - path: pipelines/learner
      hash: md5
      md5: 392cc5e50994abe2f8b33ed8111efe97.dir
      size: 108813
      nfiles: 13
    - path: pipelines/sensors
      hash: md5
      md5: d7b813fa4f752e4a290cac4f94bec666.dir
      size: 97563
      nfiles: 13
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
      md5: f5cfdcc9b079e681b7343182cce53784
      size: 5573
    - path: data/learner/pretrained/last.pt
      hash: md5
      md5: 609fa00f838a99e605e3aa34a5625211
      size: 6442883
    - path: data/learner/pretrained/metrics.json
      hash: md5
      md5: 7276cbd738c9cc5aa0e22f0ab18c8102
      size: 691
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 68ebe00f3f8e3a79fcd80adda647010b
      size: 1613643
  evaluate_learner@pretrained:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/pretrained/model.pt --out data/eval_learner/pretrained
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 68ebe00f3f8e3a79fcd80adda647010b
      size: 1613643
    - path: data/towns
      hash: md5
      md5: 558994e2287309fb81e4b22f93e26547.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 0cae88c83d8a9c70f83582b3991a8fa8
      size: 14166
    - path: flows/evaluate.py
      hash: md5
      md5: 7722e2caf1db3d2f6ce85881a6b48a5f
      size: 19499
    - path: pipelines/leaderboard
      hash: md5
      md5: 9bc6389532628a9d24ebd992c3e4f355.dir
      size: 140102
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 392cc5e50994abe2f8b33ed8111efe97.dir
      size: 108813
      nfiles: 13
    - path: pipelines/sensors
      hash: md5
      md5: d7b813fa4f752e4a290cac4f94bec666.dir
      size: 97563
      nfiles: 13
    - path: pipelines/world
      hash: md5
      md5: d73f39436380fcbd533151373c9eb5d4.dir
      size: 177105
      nfiles: 19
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
          - long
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
          replay_max_frames: 25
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
      md5: f3d2aed23448efbf835f3a44ef375f73.dir
      size: 2082801
      nfiles: 71
