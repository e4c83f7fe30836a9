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
      md5: da92aa7ce6cb47bd0bb7cd6c95655498
      size: 17894
    - path: pipelines/world/params.py
      hash: md5
      md5: 6e05df5edadf2fdde7fed215802d5a13
      size: 7090
    - path: pipelines/world/route.py
      hash: md5
      md5: 7f00d4d29017f24be9ea442405ac5f20
      size: 9588
    - path: pipelines/world/route_start.py
      hash: md5
      md5: 835551e868b408187e2da6148f6272e2
      size: 11723
    - path: pipelines/world/routes_gen.py
      hash: md5
      md5: f393d13b965775d98fc028f73610ee41
      size: 12042
    - path: pipelines/world/town.py
      hash: md5
      md5: 8fc4a775dd4ee9c04dc8cdfd2426f5cf
      size: 17774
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
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
  collect:
    cmd: python -m flows.collect
    deps:
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/collect.py
      hash: md5
      md5: 9aea6a635221444be4d9e73fb086a0e2
      size: 5962
    - path: flows/collect_route.py
      hash: md5
      md5: ffede63fc2bdf5c13cf50d110c435233
      size: 1981
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: pipelines/collect
      hash: md5
      md5: fb5d1cd8585ca622f498b13924681f65.dir
      size: 27300
      nfiles: 5
    - path: pipelines/expert
      hash: md5
      md5: 80e0e459ed8b49c6aa3686e24cb3db6f.dir
      size: 72122
      nfiles: 10
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          log_hz: 1.0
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
          followers_see_intrusion: true
    outs:
    - path: data/logs/step1
      hash: md5
      md5: 523d550bb03e1903f257a5c8a3cb79eb.dir
      size: 19810265
      nfiles: 401
  observe:
    cmd: python -m flows.observe
    deps:
    - path: data/logs/step1
      hash: md5
      md5: 523d550bb03e1903f257a5c8a3cb79eb.dir
      size: 19810265
      nfiles: 401
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/observe.py
      hash: md5
      md5: eb48678d3757be48deb3aaaf37e4fcd8
      size: 4048
    - path: pipelines/collect/schema.py
      hash: md5
      md5: c38368a9b4df511d078390977d289cdf
      size: 10289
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
      md5: ffd041b4e66ac1467465eb6791a06afc.dir
      size: 1831165
      nfiles: 81
  student:
    cmd: python -m flows.student
    deps:
    - path: data/observations/step1
      hash: md5
      md5: ffd041b4e66ac1467465eb6791a06afc.dir
      size: 1831165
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
      md5: ffdf6458e29274bcaca5a2c72505e2d0
      size: 151488
    - path: data/student/fidelity.json
      hash: md5
      md5: 3deea3dca90606d41ece94978ab6514f
      size: 1607
    - path: data/student/student.json
      hash: md5
      md5: c69bd6970bf600beba01a4a607faecd2
      size: 4004726
  counterfactuals:
    cmd: python -m flows.counterfactuals
    deps:
    - path: data/observations/step1
      hash: md5
      md5: ffd041b4e66ac1467465eb6791a06afc.dir
      size: 1831165
      nfiles: 81
    - path: data/student/student.json
      hash: md5
      md5: c69bd6970bf600beba01a4a607faecd2
      size: 4004726
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/collect.py
      hash: md5
      md5: 9aea6a635221444be4d9e73fb086a0e2
      size: 5962
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/counterfactual_route.py
      hash: md5
      md5: 0706278ae06dca23d58022c4742b7a75
      size: 3255
    - path: flows/counterfactuals.py
      hash: md5
      md5: 3dab3005d37b60e8acce69ce5445168b
      size: 10699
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
      md5: fb5d1cd8585ca622f498b13924681f65.dir
      size: 27300
      nfiles: 5
    - path: pipelines/counterfactual
      hash: md5
      md5: 686b8c088b144cb87625e2212e176809.dir
      size: 134292
      nfiles: 13
    - path: pipelines/expert
      hash: md5
      md5: 80e0e459ed8b49c6aa3686e24cb3db6f.dir
      size: 72122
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
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          log_hz: 1.0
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
          followers_see_intrusion: true
    outs:
    - path: data/cf_report/figures
      hash: md5
      md5: 58d9d52342a798741474859c18aed660.dir
      size: 129330
      nfiles: 5
    - path: data/cf_report/quality.json
      hash: md5
      md5: 60e1caecd529e323c436f1ac680fecec
      size: 9544
    - path: data/counterfactuals
      hash: md5
      md5: f6556cc39aca8a0c4bb2ec3b8a38e4a3.dir
      size: 9917650
      nfiles: 960
    - path: data/logs/step2
      hash: md5
      md5: 3de19dc0bef3f42b8743a4b9d8231492.dir
      size: 18398475
      nfiles: 400
  render_pretrain:
    cmd: python -m flows.render --sources step1
    deps:
    - path: data/logs/step1
      hash: md5
      md5: 523d550bb03e1903f257a5c8a3cb79eb.dir
      size: 19810265
      nfiles: 401
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/render.py
      hash: md5
      md5: 9852ed5f1c4496cade5f2358747d71c2
      size: 7615
    - path: flows/render_shard.py
      hash: md5
      md5: 23c48966c6719dce7532325dc2bc0ef5
      size: 6891
    - path: pipelines/collect/schema.py
      hash: md5
      md5: c38368a9b4df511d078390977d289cdf
      size: 10289
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/sensors/step1
      hash: md5
      md5: 71d78b3ca5e5b50e79316859a4b793ad.dir
      size: 157156213
      nfiles: 162
  render_finetune:
    cmd: python -m flows.render --sources step2 cf random
    deps:
    - path: data/counterfactuals
      hash: md5
      md5: f6556cc39aca8a0c4bb2ec3b8a38e4a3.dir
      size: 9917650
      nfiles: 960
    - path: data/logs/step2
      hash: md5
      md5: 3de19dc0bef3f42b8743a4b9d8231492.dir
      size: 18398475
      nfiles: 400
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/render.py
      hash: md5
      md5: 9852ed5f1c4496cade5f2358747d71c2
      size: 7615
    - path: flows/render_shard.py
      hash: md5
      md5: 23c48966c6719dce7532325dc2bc0ef5
      size: 6891
    - path: pipelines/collect/schema.py
      hash: md5
      md5: c38368a9b4df511d078390977d289cdf
      size: 10289
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
  evaluate:
    cmd: python -m flows.evaluate
    deps:
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/expert
      hash: md5
      md5: 80e0e459ed8b49c6aa3686e24cb3db6f.dir
      size: 72122
      nfiles: 10
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          replay_max_frames: 25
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
          followers_see_intrusion: true
    outs:
    - path: data/eval
      hash: md5
      md5: 1a7879243ac5365886aa00c2fb4a0d48.dir
      size: 207696147
      nfiles: 388
  pretrain:
    cmd: python -m flows.train pretrain
    deps:
    - path: data/sensors/step1
      hash: md5
      md5: 71d78b3ca5e5b50e79316859a4b793ad.dir
      size: 157156213
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/pretrained/history.csv
      hash: md5
      md5: 1fa51c7b5b8a4bb845aa865981ddcc68
      size: 5527
    - path: data/learner/pretrained/last.pt
      hash: md5
      md5: e59c02cd8f576750e5ff93af7713284a
      size: 6442115
    - path: data/learner/pretrained/metrics.json
      hash: md5
      md5: 658c2812f5d0daaae798ee0ab434a87e
      size: 692
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
  evaluate_learner@pretrained:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/pretrained/model.pt --out data/eval_learner/pretrained
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/pretrained
      hash: md5
      md5: cdca6475451084e6ef9f22dbe8f8eb30.dir
      size: 7521634
      nfiles: 75
  finetune_originals@0:
    cmd: python -m flows.train finetune --arm finetuned --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.budget: 8000
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s0/history.csv
      hash: md5
      md5: 81baac26272bb85024441c56f80b4617
      size: 2293
    - path: data/learner/finetuned_s0/last.pt
      hash: md5
      md5: 61e27a5d05d3e09c43cb96e1d9dfb78f
      size: 4836688
    - path: data/learner/finetuned_s0/metrics.json
      hash: md5
      md5: a316cf6b0b0658ebe551cb3e14059f0b
      size: 1210
    - path: data/learner/finetuned_s0/model.pt
      hash: md5
      md5: 7344c6fa77011e47a9b600e3e4c0c3aa
      size: 1609099
  finetune_originals@1:
    cmd: python -m flows.train finetune --arm finetuned --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.budget: 8000
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/finetuned_s1/history.csv
      hash: md5
      md5: 191f3497a4575574bdba51905c4841bd
      size: 2289
    - path: data/learner/finetuned_s1/last.pt
      hash: md5
      md5: 2e1f24f004583ff7095c1fd7e5b78b4d
      size: 4836688
    - path: data/learner/finetuned_s1/metrics.json
      hash: md5
      md5: 24e38d6ee3215364d19d4efacbfafaeb
      size: 1208
    - path: data/learner/finetuned_s1/model.pt
      hash: md5
      md5: 3bff1c9c925e6602af7d138eaf6f14ad
      size: 1609099
  finetune@cfdriver-0:
    cmd: python -m flows.train finetune --arm cfdriver --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.budget: 8000
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s0/history.csv
      hash: md5
      md5: c6b00c68a2368be4bae66183866b9adb
      size: 2289
    - path: data/learner/cfdriver_s0/last.pt
      hash: md5
      md5: 481028384577a28cfd19f2bca1182a34
      size: 4836816
    - path: data/learner/cfdriver_s0/metrics.json
      hash: md5
      md5: c4bd8102be6b9837b14380f93ad79c2a
      size: 1302
    - path: data/learner/cfdriver_s0/model.pt
      hash: md5
      md5: 65a67bc6071b3501aeb1d748705506b6
      size: 1609227
  finetune@cfdriver-1:
    cmd: python -m flows.train finetune --arm cfdriver --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.budget: 8000
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_s1/history.csv
      hash: md5
      md5: 2ec4e578e3c9ee35e04891c08a039f53
      size: 2286
    - path: data/learner/cfdriver_s1/last.pt
      hash: md5
      md5: 57316746f7eb640f7c0077b8ca23a5fa
      size: 4836816
    - path: data/learner/cfdriver_s1/metrics.json
      hash: md5
      md5: ba118e90fd7ccf6ab9c194f9c0b33ca0
      size: 1299
    - path: data/learner/cfdriver_s1/model.pt
      hash: md5
      md5: 8084c6e360248972c9b886ee850820f1
      size: 1609227
  finetune@cfdriver_matched-0:
    cmd: python -m flows.train finetune --arm cfdriver_matched --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.budget: 8000
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_matched_s0/history.csv
      hash: md5
      md5: b1e10e33d4a4e451823f9a9d4844439a
      size: 2280
    - path: data/learner/cfdriver_matched_s0/last.pt
      hash: md5
      md5: 704a40b1cda3eb25bce712a2d95743cc
      size: 4836816
    - path: data/learner/cfdriver_matched_s0/metrics.json
      hash: md5
      md5: c7272758a414fa6fe07fba0dfccd67f9
      size: 1306
    - path: data/learner/cfdriver_matched_s0/model.pt
      hash: md5
      md5: 34d4a35f4f680c64b1d793a12cf68e3a
      size: 1609227
  finetune@cfdriver_matched-1:
    cmd: python -m flows.train finetune --arm cfdriver_matched --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.budget: 8000
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/cfdriver_matched_s1/history.csv
      hash: md5
      md5: 5002b03eeb7fbb965791c738ace35fb7
      size: 2290
    - path: data/learner/cfdriver_matched_s1/last.pt
      hash: md5
      md5: f1dfc6acbe593d51dd586ddd155b96b9
      size: 4836816
    - path: data/learner/cfdriver_matched_s1/metrics.json
      hash: md5
      md5: 23fe4f00f76d97c88b4ae245deb77cc6
      size: 1307
    - path: data/learner/cfdriver_matched_s1/model.pt
      hash: md5
      md5: 9513bc2861bb64f7e36156b51c71c1ce
      size: 1609227
  finetune@random-0:
    cmd: python -m flows.train finetune --arm random --seed 0
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.budget: 8000
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s0/history.csv
      hash: md5
      md5: 477a94318c5756e4d4dbbe0f34fb7bea
      size: 2284
    - path: data/learner/random_s0/last.pt
      hash: md5
      md5: 4ebde127681fea9c9f0fd6223845fc10
      size: 4836816
    - path: data/learner/random_s0/metrics.json
      hash: md5
      md5: 4df8a4565ff5bc5fdc67c9f4eb32e173
      size: 1299
    - path: data/learner/random_s0/model.pt
      hash: md5
      md5: 6a1867d5a8f761592deef3e977fceb65
      size: 1609227
  finetune@random-1:
    cmd: python -m flows.train finetune --arm random --seed 1
    deps:
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: 652ff3cb2888a2f4f594510850db3e15
      size: 1613515
    - path: data/sensors/cf
      hash: md5
      md5: 42e694de9c755f28950c9dee4cf1fa03.dir
      size: 9016429
      nfiles: 162
    - path: data/sensors/random
      hash: md5
      md5: 5b0f987ef89bebb22f9277120c8f838a.dir
      size: 10062130
      nfiles: 162
    - path: data/sensors/step2
      hash: md5
      md5: 900c25669a345d1cd2187a0586a55333.dir
      size: 135836972
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/train.py
      hash: md5
      md5: ae4e5ec9d286849c6c94db3ac29d4c4d
      size: 17651
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    params:
      params.yaml:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.budget: 8000
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.steps: 500
        finetune.warmup_steps: 50
        learner:
          size: cpu
          target_conditioning: token
          inputs:
            cameras:
            - front
            - focus
            lidar: true
            speed: false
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
            device: auto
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
          pose_shift:
            share: 0.3
            sources:
            - step1
            min_lateral_m: 0.3
            max_lateral_m: 1.5
            max_yaw_deg: 12.0
            clearance_m: 0.3
            max_outside_share: 0.5
            tries: 4
            seed: 0
          task_runner:
            kind: process
            max_workers: 2
            retries: 1
    outs:
    - path: data/learner/random_s1/history.csv
      hash: md5
      md5: c5ba63cd776100ad5dd58a3f33665f08
      size: 2283
    - path: data/learner/random_s1/last.pt
      hash: md5
      md5: d0a722c3c964a75b06cef2d9d7470e5a
      size: 4836816
    - path: data/learner/random_s1/metrics.json
      hash: md5
      md5: 897e57039125096865c7ff35946c3e78
      size: 1301
    - path: data/learner/random_s1/model.pt
      hash: md5
      md5: 4f773270d3564ef65e13bb1ff9f13f8a
      size: 1609227
  evaluate_finetuned@finetuned-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s0/model.pt --out data/eval_learner/finetuned_s0
    deps:
    - path: data/learner/finetuned_s0/model.pt
      hash: md5
      md5: 7344c6fa77011e47a9b600e3e4c0c3aa
      size: 1609099
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/finetuned_s0
      hash: md5
      md5: 11d9b30e3b9dee05dc100165466c4e62.dir
      size: 4190083
      nfiles: 76
  evaluate_finetuned@finetuned-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/finetuned_s1/model.pt --out data/eval_learner/finetuned_s1
    deps:
    - path: data/learner/finetuned_s1/model.pt
      hash: md5
      md5: 3bff1c9c925e6602af7d138eaf6f14ad
      size: 1609099
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/finetuned_s1
      hash: md5
      md5: 8e7565cff08c25c1ddde595e6e71728f.dir
      size: 7216954
      nfiles: 77
  evaluate_finetuned@cfdriver-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s0/model.pt --out data/eval_learner/cfdriver_s0
    deps:
    - path: data/learner/cfdriver_s0/model.pt
      hash: md5
      md5: 65a67bc6071b3501aeb1d748705506b6
      size: 1609227
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/cfdriver_s0
      hash: md5
      md5: 35ad4253b671a4e783e01d57c53d943a.dir
      size: 5275916
      nfiles: 74
  evaluate_finetuned@cfdriver-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_s1/model.pt --out data/eval_learner/cfdriver_s1
    deps:
    - path: data/learner/cfdriver_s1/model.pt
      hash: md5
      md5: 8084c6e360248972c9b886ee850820f1
      size: 1609227
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/cfdriver_s1
      hash: md5
      md5: c0ac08bab5611d9c1a6e686b4f98fd33.dir
      size: 4951034
      nfiles: 75
  evaluate_finetuned@cfdriver_matched-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_matched_s0/model.pt --out 
      data/eval_learner/cfdriver_matched_s0
    deps:
    - path: data/learner/cfdriver_matched_s0/model.pt
      hash: md5
      md5: 34d4a35f4f680c64b1d793a12cf68e3a
      size: 1609227
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/cfdriver_matched_s0
      hash: md5
      md5: 471cf8591de509c388ef5c0415f31972.dir
      size: 4454983
      nfiles: 74
  evaluate_finetuned@cfdriver_matched-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/cfdriver_matched_s1/model.pt --out 
      data/eval_learner/cfdriver_matched_s1
    deps:
    - path: data/learner/cfdriver_matched_s1/model.pt
      hash: md5
      md5: 9513bc2861bb64f7e36156b51c71c1ce
      size: 1609227
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/cfdriver_matched_s1
      hash: md5
      md5: 6a732816074eaad7b12d17239c60f8a6.dir
      size: 4981524
      nfiles: 75
  evaluate_finetuned@random-0:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s0/model.pt --out data/eval_learner/random_s0
    deps:
    - path: data/learner/random_s0/model.pt
      hash: md5
      md5: 6a1867d5a8f761592deef3e977fceb65
      size: 1609227
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/random_s0
      hash: md5
      md5: 978b541ccb1a492ca0d541557f6fa0a4.dir
      size: 5576871
      nfiles: 74
  evaluate_finetuned@random-1:
    cmd: python -m flows.evaluate --agents learner --checkpoint 
      data/learner/random_s1/model.pt --out data/eval_learner/random_s1
    deps:
    - path: data/learner/random_s1/model.pt
      hash: md5
      md5: 4f773270d3564ef65e13bb1ff9f13f8a
      size: 1609227
    - path: data/towns
      hash: md5
      md5: 04d920af648f7de17045587f6c904e99.dir
      size: 6730654
      nfiles: 31
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/evaluate.py
      hash: md5
      md5: acae1eb34800ada0db18683f0561aa11
      size: 15152
    - path: flows/evaluate_route.py
      hash: md5
      md5: 223e1ae4e7e2ae78d9fac7411e0bc360
      size: 5024
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/learner
      hash: md5
      md5: 28b3d0daf2e36cfa8cde6cac12d30f31.dir
      size: 154588
      nfiles: 15
    - path: pipelines/sensors
      hash: md5
      md5: 0f1b3108d9ade962c15c1ad27ce36853.dir
      size: 108052
      nfiles: 14
    - path: pipelines/world
      hash: md5
      md5: 16af95b8cc92b951cd02d2220df81764.dir
      size: 196126
      nfiles: 20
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
          learner_control_hz:
          learner_perceive_every: 3
          constant_speed_mps: 8.0
          seed: 5
          replay: true
          learner_replay: false
          replay_fps: 5.0
          replay_max_frames: 400
          trace_every_steps: 1
          device: cpu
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
          followers_see_intrusion: true
    outs:
    - path: data/eval_learner/random_s1
      hash: md5
      md5: a6a38f7b26a2d523ecf3ee48e58d56da.dir
      size: 5979740
      nfiles: 75
  report:
    cmd: python -m flows.report
    deps:
    - path: data/cf_report/quality.json
      hash: md5
      md5: 60e1caecd529e323c436f1ac680fecec
      size: 9544
    - path: data/eval
      hash: md5
      md5: 1a7879243ac5365886aa00c2fb4a0d48.dir
      size: 207696147
      nfiles: 388
    - path: data/eval_learner
      hash: md5
      md5: dd48b7de73c87e517118e0651d3d84fa.dir
      size: 50148739
      nfiles: 675
    - path: data/learner
      hash: md5
      md5: e3b507483840eb6b5921231b2d958dfb.dir
      size: 59658207
      nfiles: 36
    - path: flows/common.py
      hash: md5
      md5: 772d917f4d7441baf245fa6b9df83fd3
      size: 14002
    - path: flows/report.py
      hash: md5
      md5: 9c121d3ac67f4559a172251d82d9e063
      size: 16114
    - path: pipelines/leaderboard
      hash: md5
      md5: d7cb989cae4483e7c8b40b05c144c744.dir
      size: 148645
      nfiles: 13
    - path: pipelines/report
      hash: md5
      md5: 5c08e77f2c49cc95f9aefe092399ff6a.dir
      size: 76908
      nfiles: 9
    params:
      params.yaml:
        evaluate.town:
        finetune.arms:
        - finetuned
        - cfdriver
        - cfdriver_matched
        - random
        finetune.cf_share: 0.122
        finetune.lr: 0.0001
        finetune.seeds:
        - 0
        - 1
        finetune.steps: 500
        learner.train.batch_size: 32
        profile: default
        profiles.smoke.finetune:
          steps: 8
          warmup_steps: 2
        profiles.smoke.learner:
          train:
            epochs: 2
            warmup_steps: 5
            batch_size: 16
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
          target_difference: 11.0
          comparisons:
          - - cfdriver
            - finetuned
          - - cfdriver
            - random
          - - cfdriver
            - cfdriver_matched
          - - cfdriver_matched
            - finetuned
          - - finetuned
            - pretrained
        towns.test: Town05
    outs:
    - path: data/report/comparisons.json
      hash: md5
      md5: f54dc187cce0eb73c71bc1e6c8d2b020
      size: 21269
    - path: data/report/comparisons.md
      hash: md5
      md5: e14e29f21b8852840992463c2871c75d
      size: 4024
    - path: data/report/data_sizes.json
      hash: md5
      md5: 07f5c3a1c7d8fb336c65ec97e7ea5c60
      size: 9474
    - path: data/report/ds_by_policy.csv
      hash: md5
      md5: 48de0373548cc3d4c0f72078469da91a
      size: 1667
    - path: data/report/figures
      hash: md5
      md5: 4eab211da2ec6f8dd92a938bfaf8b10a.dir
      size: 58117
      nfiles: 2
    - path: data/report/infractions_by_policy.csv
      hash: md5
      md5: c75bceeb174327324d7a02236891c8dd
      size: 5676
    - path: data/report/metrics.json
      hash: md5
      md5: 6aaa6d847b642c8579383c02ac24be5c
      size: 6574
    - path: data/report/policies.csv
      hash: md5
      md5: 89638ae5146fb13c055a9d652974c161
      size: 21835
    - path: data/report/results.md
      hash: md5
      md5: 73e1a6617d0f89372464e4d01ca8536c
      size: 21426
    - path: data/report/table1.md
      hash: md5
      md5: 82f39ec34038b0d49a3bec9ecb7cccd2
      size: 3677
    - path: data/report/table2.md
      hash: md5
      md5: bdd6e7eedb7192fba38da17f9b6921e0
      size: 4251
    - path: data/report/what_it_hits.md
      hash: md5
      md5: 8666d6c76ca6bd257e2b9a48ff40b551
      size: 1971
