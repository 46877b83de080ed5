# Cherubini et al.'s attacking task on our Nao, layered: the approach gait (the walk set the
# robot approaches the ball with), then the ball approach (the approach controller), then the
# kick after the approach, each learned on top of the previous (SLL). Blocks the tasks read
# but no layer opens (getups, the walking agent's other walk sets) keep the hand-tuned values.
# Budgets are set by the study (configs/studies/cherubini_attack.yaml: 10 evaluations per
# open parameter and layer).
name: attack_layered
layer_defaults: {population: 16, scenarios: 8}
blocks:
  getup_front: {size: 9}
  getup_back: {size: 26}
  kick_fast: {size: 33}
  kick_fast_pos: {names: [x_offset, y_offset]}
  walk_goto: &walk27
    names: [max_step_size_angle, max_step_size_x, max_step_size_y, shift_amount, walk_height,
            step_height, fraction_still, fraction_on_ground, fraction_moving, fraction_in_air,
            phase_length, default_com_pos_x, pid_step_size_x, pid_step_size_y, pid_step_size_rot,
            max_normal_com_error, max_acceptable_com_error, fwd_offset, fwd_offset_factor,
            swing_ankle_offset, pid_tilt, pid_roll, pid_com_x, pid_com_y, pid_com_z, pid_arm_x,
            pid_arm_y]
    lower: -1000
    upper: 1000
    scale: 1
  walk_sprint: *walk27
  walk_approach: *walk27
  approach: {names: [turn_dist, buff, est_vel_correction, nav_ball_collision, nav_ball_angle,
                     max_decel_x, max_decel_y], lower: -10, upper: 10, scale: 0.05}
layers:
  - {name: Approach_Gait, id: L1, task: walk_approach_to_kick, open: [walk_approach],
     generations: 17}
  - {name: Ball_Approach, id: L2, task: walk_approach_to_kick, open: [approach],
     uses: [Approach_Gait], generations: 5}
  - {name: Attack_Kick, id: L3, task: kick_fast_behavior, open: [kick_fast, kick_fast_pos],
     uses: [Approach_Gait, Ball_Approach], generations: 22}
