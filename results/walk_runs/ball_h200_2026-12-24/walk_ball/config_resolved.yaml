curriculum:
  name: oll2014
  layer_defaults:
    population: 150
    scenarios: 1
  blocks:
    getup_front:
      size: 9
    getup_back:
      size: 26
    kickoff_touch:
      size: 12
    kickoff_touch_pos:
      names:
      - x_offset
      - y_offset
      - theta_offset
    kickoff_kick:
      size: 59
    kickoff_kick_pos:
      names:
      - x_offset
      - y_offset
      - theta_offset
    kick_fast:
      size: 33
    kick_fast_pos:
      names:
      - x_offset
      - y_offset
    walk_goto:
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
      lower: -1000
      upper: 1000
      scale: 1
    kickoff_sync:
      names:
      - touch_wait
      lower: 0
      upper: 5
      scale: 0.2
    kick_long:
      size: 70
    kick_long_pos:
      names:
      - x_offset
      - y_offset
      - theta_offset
    walk_sprint:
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
      lower: -1000
      upper: 1000
      scale: 1
    kick_high:
      size: 70
    kick_high_pos:
      names:
      - x_offset
      - y_offset
      - theta_offset
    kick_low:
      size: 70
    kick_low_pos:
      names:
      - x_offset
      - y_offset
      - theta_offset
    walk_dribble:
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
      lower: -1000
      upper: 1000
      scale: 1
    walk_approach:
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
      lower: -1000
      upper: 1000
      scale: 1
    approach:
      names:
      - turn_dist
      - buff
      - est_vel_correction
      - nav_ball_collision
      - nav_ball_angle
      - max_decel_x
      - max_decel_y
      lower: -10
      upper: 10
      scale: 0.05
  layers:
  - name: GetUp_Front_Primitive
    id: L1.1
    task: getup_front_primitive
    open:
    - getup_front
    generations: 200
  - name: GetUp_Back_Primitive
    id: L1.2
    task: getup_back_primitive
    open:
    - getup_back
    generations: 200
  - name: KickOff_Touch_Primitive
    id: L1.3
    task: kickoff_touch_primitive
    open:
    - kickoff_touch
    - kickoff_touch_pos
    generations: 100
  - name: KickOff_Kick_Primitive
    id: L1.4
    task: kickoff_kick_primitive
    open:
    - kickoff_kick
    - kickoff_kick_pos
    generations: 300
  - name: Kick_Fast_Primitive
    id: L1.5
    task: kick_fast_primitive
    open:
    - kick_fast
    - kick_fast_pos
    generations: 300
  - name: Walk_GoToTarget
    id: L2.1
    task: walk_goto_target
    open:
    - walk_goto[0:2]
    - walk_goto[3:]
    scenarios: 14
    uses:
    - GetUp_Front_Primitive
    - GetUp_Back_Primitive
    generations: 300
  - name: KickOff_Kick_Behavior
    id: L2.2
    task: kickoff_kick_behavior
    reopen:
    - kickoff_touch_pos
    - kickoff_kick_pos
    open:
    - kickoff_sync
    uses:
    - KickOff_Touch_Primitive
    - KickOff_Kick_Primitive
    generations: 100
  - name: Kick_Long_Primitive
    id: L2.3
    task: kick_long_primitive
    open:
    - kick_long
    - kick_long_pos
    generations: 300
    seeds:
    - from: kickoff_kick
      to: kick_long
    - from: kickoff_kick_pos
      to: kick_long_pos
  - name: Walk_Sprint
    id: L3.1
    task: walk_sprint
    open:
    - walk_sprint[0:2]
    - walk_sprint[3:]
    scenarios: 14
    seeds:
    - from: walk_goto
      to: walk_sprint
    uses:
    - Walk_GoToTarget
    - GetUp_Front_Primitive
    - GetUp_Back_Primitive
    generations: 300
  - name: Kick_High_Primitive
    id: L3.2
    task: kick_high_primitive
    open:
    - kick_high
    - kick_high_pos
    generations: 300
    seeds:
    - from: kick_long
      to: kick_high
    - from: kick_long_pos
      to: kick_high_pos
  - name: Kick_Low_Primitive
    id: L3.3
    task: kick_low_primitive
    open:
    - kick_low
    - kick_low_pos
    generations: 300
    seeds:
    - from: kick_long
      to: kick_low
    - from: kick_long_pos
      to: kick_low_pos
  - name: GetUp_Front_Behavior
    id: L4.1
    task: getup_front_behavior
    reopen:
    - getup_front
    uses:
    - Walk_GoToTarget
    - Walk_Sprint
    generations: 200
  - name: GetUp_Back_Behavior
    id: L4.2
    task: getup_back_behavior
    reopen:
    - getup_back
    uses:
    - Walk_GoToTarget
    - Walk_Sprint
    generations: 200
  - name: Walk_PositionToDribble
    id: L4.3
    task: walk_position_to_dribble
    open:
    - walk_dribble
    scenarios: 8
    seeds:
    - from: walk_goto
      to: walk_dribble
    uses:
    - Walk_GoToTarget
    - Walk_Sprint
    - GetUp_Front_Primitive
    - GetUp_Back_Primitive
    generations: 300
  - name: Walk_ApproachToKick
    id: L5.1
    task: walk_approach_to_kick
    open:
    - walk_approach
    - approach
    scenarios: 8
    seeds:
    - from: walk_dribble
      to: walk_approach
    uses:
    - Walk_GoToTarget
    - Walk_Sprint
    - GetUp_Front_Primitive
    - GetUp_Back_Primitive
    generations: 300
  - name: Kick_Fast_Behavior
    id: L6.1
    task: kick_fast_behavior
    reopen:
    - kick_fast_pos
    scenarios: 8
    uses:
    - Kick_Fast_Primitive
    - Walk_ApproachToKick
    - Walk_GoToTarget
    - Walk_Sprint
    generations: 100
  - name: Kick_High_Behavior
    id: L6.2
    task: kick_high_behavior
    reopen:
    - kick_high
    - kick_high_pos
    scenarios: 8
    uses:
    - Walk_ApproachToKick
    - Walk_GoToTarget
    - Walk_Sprint
    generations: 300
  - name: Kick_Low_Behavior
    id: L6.3
    task: kick_low_behavior
    reopen:
    - kick_low
    - kick_low_pos
    scenarios: 8
    uses:
    - Walk_ApproachToKick
    - Walk_GoToTarget
    - Walk_Sprint
    generations: 300
  - name: Kick_Long_Behavior
    id: L6.4
    task: kick_long_behavior
    reopen:
    - kick_long
    - kick_long_pos
    scenarios: 8
    uses:
    - Walk_ApproachToKick
    - Walk_GoToTarget
    - Walk_Sprint
    generations: 300
  variants:
    seam: {}
    sll:
      Kick_Fast_Behavior:
        reopen:
        - kick_fast
        - kick_fast_pos
    cll:
      Kick_Fast_Behavior:
        reopen:
        - kick_fast
        - kick_fast_pos
        - walk_approach
        - approach
    auto:
      Kick_Fast_Behavior:
        seam: auto
        reopen:
        - kick_fast
        - kick_fast_pos
        - walk_approach
        - approach
    leottau_sll: {}
    leottau_pcll:
      Walk_PositionToDribble:
        reopen:
        - walk_goto.max_step_size_x
        - walk_goto.phase_length
        - walk_goto.fwd_offset
        - walk_goto.fwd_offset_factor
    leottau_cll:
      Walk_PositionToDribble:
        reopen:
        - walk_goto[0:2]
        - walk_goto[3:]
    leottau_scratch:
      Walk_PositionToDribble:
        reopen:
        - walk_goto[0:2]
        - walk_goto[3:]
        seeds: []
        fresh:
        - walk_dribble
        - walk_goto[0:2]
        - walk_goto[3:]
optimizer:
  strategy: CMA_ES
  std_init: 1.0
  bound_penalty: 1.0
variant: null
layers:
- Walk_PositionToDribble
- Walk_ApproachToKick
seed: 0
checkpoint_every: 5
select: mean
concurrent_layers: false
resume: true
time_limit_s: 365
init_params:
- results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt
- runs/walk/params/all.txt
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
  generations: null
  population: null
  scenarios: null
run_dir: runs/walk_ball
