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
      - pipelines/world/route_start.py
      - pipelines/world/town.py
      - pipelines/world/network.py
      - pipelines/world/route.py
      - pipelines/world/params.py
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
      - flows/collect_route.py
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

  observe:
    cmd: python -m flows.observe
    deps:
      - data/logs/step1
      - data/towns
      - flows/observe.py
      - pipelines/observe
      - pipelines/collect/schema.py
    params:
      - profile
      - towns
      - observe
      - profiles.smoke.towns
      - profiles.smoke.observe
    outs:
      - data/observations/step1

  student:
    cmd: python -m flows.student
    deps:
      - data/observations/step1
      - flows/student.py
      - pipelines/student
      - pipelines/observe/schema.py
    params:
      - profile
      - towns
      - observe
      - student
      - profiles.smoke.towns
      - profiles.smoke.observe
      - profiles.smoke.student
    outs:
      - data/student/student.json
    metrics:
      - data/student/fidelity.json:
          cache: false
    plots:
      - data/student/confusion.csv:
          cache: false
          template: confusion
          x: student
          y: expert

  counterfactuals:
    cmd: python -m flows.counterfactuals
    deps:
      - data/towns
      - data/student/student.json
      - data/observations/step1
      - flows/counterfactuals.py
      - flows/counterfactual_route.py
      - flows/collect.py       # the route plan and seeds
      - flows/observe.py
      - flows/student.py
      - flows/common.py
      - pipelines/counterfactual
      - pipelines/collect
      - pipelines/observe
      - pipelines/student
      - pipelines/expert
      - pipelines/world
    params:
      - profile
      - world
      - expert
      - collect
      - observe
      - counterfactual
      - profiles.smoke.world
      - profiles.smoke.expert
      - profiles.smoke.collect
      - profiles.smoke.observe
      - profiles.smoke.counterfactual
    outs:
      - data/logs/step2:
          persist: true
      - data/counterfactuals:
          persist: true
      - data/cf_report/figures
    metrics:
      - data/cf_report/quality.json:
          cache: false

  render_pretrain:             # sensors + learner targets of the step-1 frames: the pre-training data
    cmd: python -m flows.render --sources step1
    deps:
      - data/logs/step1
      - data/towns
      - flows/render.py
      - flows/render_shard.py
      - flows/common.py
      - pipelines/sensors
      - pipelines/collect/schema.py
      - pipelines/world
    params:
      - profile
      - sensors
      - profiles.smoke.sensors
    outs:
      - data/sensors/step1:
          persist: true        # finished shards survive a killed run; the flow re-renders stale ones

  render_finetune:             # the step-2 frames, the valid CFs made at their anchors and their random-edit controls
    cmd: python -m flows.render --sources step2 cf random
    deps:
      - data/logs/step2
      - data/counterfactuals
      - data/towns
      - flows/render.py
      - flows/render_shard.py
      - flows/common.py
      - pipelines/sensors
      - pipelines/collect/schema.py
      - pipelines/world
    params:
      - profile
      - sensors
      - profiles.smoke.sensors
    outs:
      - data/sensors/step2:
          persist: true
      - data/sensors/cf:
          persist: true
      - data/sensors/random:
          persist: true

  evaluate:
    cmd: python -m flows.evaluate
    deps:
      - data/towns
      - flows/evaluate.py
      - flows/evaluate_route.py
      - flows/common.py
      - pipelines/leaderboard
      - pipelines/expert
      - pipelines/world
    params:
      - profile
      - world
      - expert
      - evaluate
      - profiles.smoke.world
      - profiles.smoke.expert
      - profiles.smoke.evaluate
    outs:
      - data/eval:
          persist: true        # finished routes survive a killed run (resume)

  pretrain:                    # the InterFuser-style learner from scratch on the step-1 frames
    cmd: python -m flows.train pretrain
    deps:
      - data/sensors/step1
      - flows/train.py
      - flows/common.py
      - pipelines/learner
      - pipelines/sensors
    params:
      - profile
      - sensors
      - learner
      - profiles.smoke.sensors
      - profiles.smoke.learner
    outs:
      - data/learner/pretrained/model.pt
      - data/learner/pretrained/last.pt:
          persist: true        # the last finished epoch: a killed run resumes from it
    metrics:
      - data/learner/pretrained/metrics.json:
          cache: false
    plots:
      - data/learner/pretrained/history.csv:
          cache: false
          x: epoch
          y: val_loss

  evaluate_learner:            # each trained policy in closed loop on the held-out town, seeing only its sensors
    foreach: [pretrained]
    do:
      cmd: python -m flows.evaluate --agents learner --checkpoint data/learner/${item}/model.pt --out data/eval_learner/${item}
      deps:
        - data/towns
        - data/learner/${item}/model.pt
        - flows/evaluate.py
        - flows/evaluate_route.py
        - flows/common.py
        - pipelines/leaderboard
        - pipelines/learner
        - pipelines/sensors
        - pipelines/world
      params:
        - profile
        - world
        - evaluate
        - learner.controller
        - profiles.smoke.world
        - profiles.smoke.evaluate
      outs:
        - data/eval_learner/${item}:
            persist: true      # finished routes survive a killed run (resume)

  # The experiment: one stage per (arm, seed), expanded from the top-level finetune.arms / cf_arms and finetune.seeds
  # of params.yaml. DVC expands a matrix from params.yaml's own keys, never from a profile's overlay, so the lists
  # are not profile settings: pipelines/params.py refuses them under profiles, and a smaller run sets them directly
  # (dvc exp run -S profile=smoke -S 'finetune.seeds=[0]', as the smoke test does). Each (arm, seed) is then its own
  # DVC stage, cached and rerun alone (dvc repro finetune@cfdriver-1); adding a seed adds stages and leaves the
  # finished ones up to date, since no stage depends on the seeds list. The finetuned arm has a stage of its own: its
  # frames are step-2 originals chosen without the CFs (pipelines/learner/arms.py), so it lists neither the CF and
  # random shards nor finetune.cf_share / finetune.arms, and `dvc exp run -S finetune.cf_share=...` leaves it and its
  # evaluations alone. The CF arms list finetune.arms: with the random arm in it, k is capped by the CFs with a control.
  finetune_originals:
    foreach: ${finetune.seeds}
    do:
      cmd: python -m flows.train finetune --arm finetuned --seed ${item}
      deps:
        - data/learner/pretrained/model.pt
        - data/sensors/step2
        - flows/train.py
        - flows/common.py
        - pipelines/learner
        - pipelines/sensors
      params:
        - profile
        - sensors
        - learner
        - finetune.budget
        - finetune.steps
        - finetune.lr
        - finetune.warmup_steps
        - profiles.smoke.sensors
        - profiles.smoke.learner
        - profiles.smoke.finetune
      outs:
        - data/learner/finetuned_s${item}/model.pt
        - data/learner/finetuned_s${item}/last.pt:
            persist: true
      metrics:
        - data/learner/finetuned_s${item}/metrics.json:
            cache: false
      plots:
        - data/learner/finetuned_s${item}/history.csv:
            cache: false
            x: epoch
            y: val_loss

  finetune:
    matrix:
      arm: ${finetune.cf_arms}
      seed: ${finetune.seeds}
    cmd: python -m flows.train finetune --arm ${item.arm} --seed ${item.seed}
    deps:
      - data/learner/pretrained/model.pt
      - data/sensors/step2
      - data/sensors/cf
      - data/sensors/random
      - flows/train.py
      - flows/common.py
      - pipelines/learner
      - pipelines/sensors
    params:
      - profile
      - sensors
      - learner
      - finetune.arms
      - finetune.budget
      - finetune.cf_share
      - finetune.steps
      - finetune.lr
      - finetune.warmup_steps
      - profiles.smoke.sensors
      - profiles.smoke.learner
      - profiles.smoke.finetune
    outs:
      - data/learner/${item.arm}_s${item.seed}/model.pt
      - data/learner/${item.arm}_s${item.seed}/last.pt:
          persist: true
    metrics:
      - data/learner/${item.arm}_s${item.seed}/metrics.json:
          cache: false
    plots:
      - data/learner/${item.arm}_s${item.seed}/history.csv:
          cache: false
          x: epoch
          y: val_loss

  evaluate_finetuned:          # every fine-tuned arm and seed in closed loop, as evaluate_learner the pre-trained one
    matrix:
      arm: ${finetune.arms}
      seed: ${finetune.seeds}
    cmd: python -m flows.evaluate --agents learner --checkpoint data/learner/${item.arm}_s${item.seed}/model.pt --out data/eval_learner/${item.arm}_s${item.seed}
    deps:
      - data/towns
      - data/learner/${item.arm}_s${item.seed}/model.pt
      - flows/evaluate.py
      - flows/evaluate_route.py
      - flows/common.py
      - pipelines/leaderboard
      - pipelines/learner
      - pipelines/sensors
      - pipelines/world
    params:
      - profile
      - world
      - evaluate
      - learner.controller
      - profiles.smoke.world
      - profiles.smoke.evaluate
    outs:
      - data/eval_learner/${item.arm}_s${item.seed}:
          persist: true

  report:                      # Tables 1 and 2, the paired comparisons, data sizes, figures; headline metrics
    cmd: python -m flows.report
    deps:
      - data/eval                # the expert's rows
      - data/eval_learner        # every policy's (the evaluate_learner and evaluate_finetuned outs)
      - data/learner             # each arm's metrics.json: frames by origin
      - data/cf_report/quality.json
      - flows/report.py
      - flows/common.py
      - pipelines/report
      - pipelines/leaderboard    # scoring and the outcome types it reads
    params:
      - profile
      - towns.test
      - evaluate.town
      - finetune.arms
      - finetune.seeds
      - finetune.cf_share        # results.md states the run's settings
      - finetune.steps
      - finetune.lr
      - learner.train.batch_size
      - report
      - profiles.smoke.towns
      - profiles.smoke.finetune
      - profiles.smoke.learner
      - profiles.smoke.report
    outs:
      - data/report/results.md:  # the results page a committed run's README links to
          cache: false
      - data/report/table1.md:
          cache: false
      - data/report/table2.md:
          cache: false
      - data/report/what_it_hits.md:
          cache: false
      - data/report/policies.csv:
          cache: false
      - data/report/comparisons.json:
          cache: false
      - data/report/comparisons.md:
          cache: false
      - data/report/data_sizes.json:
          cache: false
      - data/report/figures
    metrics:
      - data/report/metrics.json   # cached: `dvc exp show` reads each experiment's headline figures from the cache
    plots:
      - data/report/ds_by_policy.csv:
          cache: false
          template: bar_horizontal
          x: DS
          y: label             # policy / route set
      - data/report/infractions_by_policy.csv:
          cache: false
          template: bar_horizontal
          x: per_km
          y: label             # policy / infraction
