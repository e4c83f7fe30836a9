# The stage DAG. Every cmd runs a Prefect flow; params list exactly the sections each stage reads,
# with their overlay in the smoke profile (profile=smoke), so changing one reruns only what depends on it.
stages:
  towns:
    cmd: python -m flows.towns
    deps:
      - data/inputs            # data.dvc: the maps
      - flows/towns.py
      - pipelines/world/layout.py
      - pipelines/world/demand.py
      - pipelines/world/routes_gen.py
      - pipelines/world/town.py
      - pipelines/world/network.py
      - pipelines/world/route.py
    params:
      - profile
      - towns
      - profiles.smoke.towns
    outs:
      - data/towns

  collect:
    cmd: python -m flows.collect
    deps:
      - data/towns
      - flows/collect.py
      - flows/common.py
      - pipelines/collect
      - pipelines/expert
      - pipelines/world
    params:
      - profile
      - world
      - expert
      - collect
      - profiles.smoke.world
      - profiles.smoke.expert
      - profiles.smoke.collect
    outs:
      - data/logs/step1:
          persist: true        # finished route shards survive a killed run; the flow prunes stale ones

  render:
    cmd: python -m flows.render
    deps:
      - data/logs/step1
      - data/towns
      - flows/render.py
      - flows/common.py
      - pipelines/sensors
      - pipelines/collect/schema.py
      - pipelines/world
    params:
      - profile
      - sensors
      - profiles.smoke.sensors
    outs:
      - data/sensors:
          persist: true        # finished shards survive a killed run; the flow re-renders stale ones
