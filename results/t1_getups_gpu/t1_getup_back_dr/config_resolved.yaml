curriculum:
  name: t1
  task_packages:
  - envs.booster.tasks
  layer_defaults:
    population: 64
    scenarios: 16
  blocks:
    t1_getup_front: {}
    t1_getup_back: {}
    t1_walk:
      names:
      - max_step_size_angle
      - max_step_size_x
      - max_step_size_y
      - shift_amount
      - walk_height
      - step_height
      - fraction_still
      - fraction_on_ground
      - fraction_moving
      - fraction_in_air
      - phase_length
      - default_com_pos_x
      - pid_step_size_x
      - pid_step_size_y
      - pid_step_size_rot
      - max_normal_com_error
      - max_acceptable_com_error
      - fwd_offset
      - fwd_offset_factor
      - swing_ankle_offset
      - pid_tilt
      - pid_roll
      - pid_com_x
      - pid_com_y
      - pid_com_z
      - pid_arm_x
      - pid_arm_y
    t1_kick: {}
    t1_kick_pos:
      names:
      - x_offset
      - y_offset
  layers:
  - name: T1_GetUp_Front
    id: L1.1
    task: t1_getup_front
    open:
    - t1_getup_front
    generations: 150
  - name: T1_GetUp_Back
    id: L1.2
    task: t1_getup_back
    open:
    - t1_getup_back
    generations: 150
  - name: T1_Walk_ToTarget
    id: L1.3
    task: t1_walk_to_target
    open:
    - t1_walk
    generations: 150
  - name: T1_Kick
    id: L1.4
    task: t1_kick
    open:
    - t1_kick
    - t1_kick_pos
    population: 100
    generations: 200
optimizer:
  strategy: CMA_ES
  std_init: 1.0
  bound_penalty: 1.0
variant: null
layers:
- T1_GetUp_Back
seed: 0
checkpoint_every: 2
select: mean
concurrent_layers: true
resume: true
time_limit_s: 220
init_params:
- results/t1_getups_gpu/t1_getup_back_sc/params/T1_GetUp_Back.g90.best.txt
progress: false
tensorboard: false
task_options: {}
task_packages:
- oll.synthetic
- envs.tasks
agent_card: quick
devices: 1
distributed:
  enabled: false
  coordinator_address: null
  num_processes: null
  process_id: null
budget:
  generations: 75
  population: null
  scenarios: null
run_dir: runs/t1_getup_back_dr/run
