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
