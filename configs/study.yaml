# A study: one layer learned by several paradigm variants x seeds, all runs in one program
# (oll.study). The default is the analytic benchmark's Figure-4-style comparison:
#   python scripts/study.py                         # seam vs SLL vs CLL, 5 seeds each
#   python scripts/study.py seeds=[0,1] generations=20
#   python scripts/study.py curriculum=oll2014 layer=Kick_Fast_Behavior variants=[seam,sll,cll]
# The layers the studied layer builds on are learned first, once (seed 0), in
# <run_dir>/ancestors (train_ancestors), unless init_params gives their values.
# Re-running the same command resumes from the study folder's last checkpoint.
defaults:
  - curriculum: synthetic
  - optimizer: cma_es
  - _self_
  - preset: paper
  - override hydra/job_logging: stdout

layer: Joint
variants: [seam, sll, cll]   # entries of the curriculum's `variants:`; null: the default masks
seeds: [0, 1, 2, 3, 4]
generations: null        # the layer's budget (must agree across variants) unless set
train_ancestors: true    # learn the layers it builds on first (seed 0), in <run_dir>/ancestors
init_params: []          # parameter files applied onto the defaults (then the ancestors run)
heldout_seed: 1          # scenarios on which each run's final search mean is evaluated again
heldout: true            # false: stop before the held-out evaluation (a GPU call); true evaluates
checkpoint_every: 10
time_limit_s: null       # stop between epochs (each checkpointed) before this many seconds
                         # have passed; SIGTERM stops the same way (oll/deadline.py)
progress: true
task_options: {}
task_packages: [oll.synthetic, envs.tasks]   # imported to find the layers' tasks
devices: 1
tradeoff: null           # {metric, threshold, lower_is_better, indices}: oll.tradeoff at the end
budget:                  # override every layer's budget (null keeps the curriculum's)
  generations: null
  population: null
  scenarios: null
run_dir: ${hydra:runtime.output_dir}

hydra:
  output_subdir: null
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [progress, checkpoint_every, run_dir, time_limit_s, heldout]
  run:
    dir: studies/${oc.select:curriculum.name,unnamed}/${layer}/${hydra.job.override_dirname}
