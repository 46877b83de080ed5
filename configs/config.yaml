# Default training job: the analytic layered benchmark, small enough for a laptop CPU.
#   python scripts/train.py                                  # whole curriculum
#   python scripts/train.py variant=sll                      # same budget, other masks
#   python scripts/train.py -m variant=seam,sll,cll seed=0,1 # sweep
#   python scripts/train.py curriculum=oll2014 layers=[GetUp_Front_Primitive]
# Re-running the same command resumes from its run directory's last checkpoint.
defaults:
  - curriculum: synthetic
  - optimizer: cma_es
  - _self_
  - preset: paper          # after _self_ so a preset's budget wins over the nulls below
  - override hydra/job_logging: stdout   # no train.log in the run folder (identity first)

variant: null            # an entry of the curriculum's `variants:` (alternative masks)
layers: null             # train only these layers (default: all, in dependency order)
seed: 0
checkpoint_every: 10     # generations per jitted epoch and per checkpoint
select: mean             # a finished layer stores the search mean (or: best candidate seen)
concurrent_layers: false # learn the independent layers of a stage together, one program (oll/stage.py)
resume: true             # continue from the run directory's last checkpoint
time_limit_s: null       # stop between epochs (each checkpointed) before this many seconds
                         # have passed; SIGTERM stops the same way (oll/deadline.py)
init_params: []          # parameter files applied in order onto the defaults before training
progress: true
tensorboard: true
task_options: {}         # passed to every layer's task (e.g. {body_type: 2}); layers' own win
task_packages: [oll.synthetic, envs.tasks]   # imported to find the layers' tasks
agent_card: quick        # a finished whole curriculum's card (quick|full|none), if its
                         # tasks' package has one (envs: the Nao's, MuJoCo C)
devices: 1               # evaluate the population on 1, N or "all" devices (one host or many)
distributed:             # multi-host: jax.distributed.initialize before anything else
  enabled: false
  coordinator_address: null   # "host:port" of process 0; null lets JAX detect SLURM etc.
  num_processes: null
  process_id: null
budget:                  # override every layer's budget (null keeps the curriculum's)
  generations: null
  population: null
  scenarios: null
run_dir: ${hydra:runtime.output_dir}

hydra:
  output_subdir: null    # no .hydra/ in the run folder: config_resolved.yaml is the record
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [progress, tensorboard, checkpoint_every, resume, run_dir, agent_card,
                       concurrent_layers, time_limit_s]
  run:
    dir: runs/${oc.select:curriculum.name,unnamed}/${hydra.job.override_dirname}
  sweep:
    dir: multirun/${oc.select:curriculum.name,unnamed}
    subdir: ${hydra.job.override_dirname}
