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
      md5: 674b23fbf110c5b0a1e7d37839154f81
      size: 9431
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
      md5: 3d2f215925e0e565f3d8bb413f8e1145
      size: 5750
    - path: pipelines/world/route.py
      hash: md5
      md5: 9c243aedad7196e2cb5665198eb9f741
      size: 9448
    - path: pipelines/world/routes_gen.py
      hash: md5
      md5: c51de1cfb18d6d52e076a99af162e2c5
      size: 9642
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
      md5: c058a5824ef817368fd9c73e6719359f.dir
      size: 158620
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
      md5: baa976cee7e8c676cdb2b746dff907d4.dir
      size: 19110671
      nfiles: 401
  render_pretrain:
    cmd: python -m flows.render --sources step1
    deps:
    - path: data/logs/step1
      hash: md5
      md5: baa976cee7e8c676cdb2b746dff907d4.dir
      size: 19110671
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
      md5: c058a5824ef817368fd9c73e6719359f.dir
      size: 158620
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
      md5: 17ff5d476930bb63719d0d6a0ed02504.dir
      size: 141000140
      nfiles: 162
  pretrain:
    cmd: python -m flows.train pretrain
    deps:
    - path: data/sensors/step1
      hash: md5
      md5: 17ff5d476930bb63719d0d6a0ed02504.dir
      size: 141000140
      nfiles: 162
    - path: flows/common.py
      hash: md5
      md5: d842461e2610991c7fa98d40c28e9b2b
      size: 11651
    - path: flows/train.py
      hash: md5
      md5: bf1e626e522aaaa14807861df2d53d81
      size: 13940
    - path: pipelines/learner
      hash: md5
      md5: 0ccc8c3396c8f00aeb2f04c651cbe9ef.dir
      size: 87900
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
      md5: f0178e0ba156af6d239930c0f4936f5b
      size: 4883
    - path: data/learner/pretrained/last.pt
      hash: md5
      md5: 022cd50e244aa3cf0775f81a0f98912e
      size: 4293016
    - path: data/learner/pretrained/metrics.json
      hash: md5
      md5: 5b64b2241a546dbb405087521c69ccd0
      size: 595
    - path: data/learner/pretrained/model.pt
      hash: md5
      md5: c77d028661e2d96468ad4828ee89d930
      size: 1430603
