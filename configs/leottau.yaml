# Leottau et al.'s layered-learning study (../shared/papers/002) on the dribble layer:
# SLL / PCLL / CLL / from scratch (variants leottau_* of configs/curriculum/oll2014.yaml),
# 10 seeds each, indices %S_Fmax, %T_FS, F and time to threshold (oll.tradeoff):
#   python scripts/study.py --config-name leottau                      # the layer's budget
#   python scripts/study.py --config-name leottau generations=6 budget.population=4 \
#       budget.scenarios=1 task_options.seconds=6 run_dir=runs/studies/leottau_cpu
# Same keys as study.yaml (scripts/study.py checks them against it). The store is the
# registry's (hand-tuned walk sets, hand-written getups) unless init_params gives learned
# values (e.g. a walk run's params/all.txt); train_ancestors=true learns the layer's
# ancestors first (getups, Walk_GoToTarget, Walk_Sprint at the paper's budget: hours).
defaults:
  - curriculum: oll2014
  - optimizer: cma_es
  - _self_
  - preset: paper
  - override hydra/job_logging: stdout

layer: Walk_PositionToDribble
variants: [leottau_sll, leottau_pcll, leottau_cll, leottau_scratch]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
generations: null
train_ancestors: false
init_params: []
heldout_seed: 1
heldout: true            # false: stop before the held-out evaluation (a GPU call); true evaluates
checkpoint_every: 10
time_limit_s: null       # stop between epochs (each checkpointed); SIGTERM likewise
progress: true
task_options: {}
task_packages: [oll.synthetic, envs.tasks]
devices: 1
budget:
  generations: null
  population: null
  scenarios: null
# the trade-off analysis written at the end (oll.tradeoff: tradeoff.json / .md / png)
tradeoff:
  metric: leottau_F       # envs.tasks.measure.dribble's F, lower is better
  threshold: 27.0         # the paper's (F = 27 %); "auto": reached by every variant's mean curve
  lower_is_better: true
  indices: [pct_speed_max, pct_fault, leottau_F]
run_dir: ${hydra:runtime.output_dir}

hydra:
  output_subdir: null
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [progress, checkpoint_every, run_dir, time_limit_s, heldout]
  run:
    dir: studies/leottau/${layer}/${hydra.job.override_dirname}
