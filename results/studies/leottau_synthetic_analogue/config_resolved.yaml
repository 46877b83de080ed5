curriculum:
  name: synthetic
  layer_defaults:
    population: 16
    scenarios: 2
  blocks:
    a:
      size: 24
      lower: -5
      upper: 5
      scale: 0.5
    b:
      size: 24
      lower: -5
      upper: 5
      scale: 0.5
    seam:
      size: 2
      lower: -3
      upper: 3
      scale: 0.5
  layers:
  - name: Sub_A
    id: L1.1
    task: synthetic_sub
    open:
    - a
    generations: 150
    task_options:
      block: a
      target_seed: 1
  - name: Sub_B
    id: L1.2
    task: synthetic_sub
    open:
    - b
    generations: 150
    task_options:
      block: b
      target_seed: 2
  - name: Joint
    id: L2.1
    task: synthetic_joint
    uses:
    - Sub_A
    - Sub_B
    generations: 60
    open:
    - seam
    reopen:
    - a[0:3]
    - b[0:3]
    task_options:
      blocks:
      - a
      - b
      target_seeds:
      - 1
      - 2
      seam_block: seam
      seam_dims: 3
  variants:
    seam: {}
    sll:
      Joint:
        reopen: []
    cll:
      Joint:
        reopen:
        - a
        - b
    scratch:
      Joint:
        reopen:
        - a
        - b
        fresh:
        - a
        - b
    auto:
      Joint:
        seam: auto
        reopen:
        - a
        - b
optimizer:
  strategy: CMA_ES
  std_init: 1.0
  bound_penalty: 1.0
layer: Joint
variants:
- sll
- seam
- cll
- scratch
seeds:
- 0
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
- 9
generations: null
train_ancestors: true
init_params: []
heldout_seed: 1
checkpoint_every: 10
progress: false
task_options: {}
task_packages:
- oll.synthetic
- envs.tasks
devices: 1
tradeoff:
  metric: error
  threshold: auto
  lower_is_better: true
  indices:
  - error
budget:
  generations: null
  population: null
  scenarios: null
run_dir: runs/studies/leottau_synthetic
