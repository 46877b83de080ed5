# The Booster T1 curriculum (issue 20): four layers learned with CMA-ES in MJX on the T1
# (envs/booster/tasks; primitive colliders, the server's PD law, 20 ms cycles).
#   python scripts/train.py curriculum=t1 preset=quick    # CPU, minutes (tiny budget)
#   python scripts/train.py curriculum=t1                 # the budgets below: for a GPU
# Blocks: the skill blocks are declared without a size ({}): their names, sizes, defaults,
# bounds and scales are the library skills' (envs/skills/library/t1_*.skl and .params, read
# by envs.booster.tasks.blocks when the curriculum is built), so a retuned skill file needs
# no edit here; the walk block's values come from envs/walk_params/t1.txt. Without the
# package's providers such a block is an error naming it (oll.curriculum). Budgets: population x generations x
# scenarios trials per layer, sized for one GPU (a getup trial is 9 s of simulated time,
# a walk trial 8.2 s, a kick trial 3.2 s).
name: t1
task_packages: [envs.booster.tasks]
layer_defaults: {population: 64, scenarios: 16}
blocks:
  t1_getup_front: {}
  t1_getup_back: {}
  t1_walk:
    names: [max_step_size_angle, max_step_size_x, max_step_size_y, shift_amount, walk_height,
            step_height, fraction_still, fraction_on_ground, fraction_moving, fraction_in_air,
            phase_length, default_com_pos_x, pid_step_size_x, pid_step_size_y, pid_step_size_rot,
            max_normal_com_error, max_acceptable_com_error, fwd_offset, fwd_offset_factor,
            swing_ankle_offset, pid_tilt, pid_roll, pid_com_x, pid_com_y, pid_com_z, pid_arm_x,
            pid_arm_y]
  t1_kick: {}
  t1_kick_pos: {names: [x_offset, y_offset]}

layers:
  # layer 1: the getups from simulated falls (fitness: minus the time not standing over
  # the 6 s from the skill's start, envs.tasks.measure.getup)
  - {name: T1_GetUp_Front, id: L1.1, task: t1_getup_front, open: [t1_getup_front],
     generations: 150}
  - {name: T1_GetUp_Back, id: L1.2, task: t1_getup_back, open: [t1_getup_back],
     generations: 150}
  # the walk set (progress toward a target 4 m ahead in 8 s, fall penalty); standalone:
  # the trial does not get up after a fall yet, so it uses no getup layer
  - {name: T1_Walk_ToTarget, id: L1.3, task: t1_walk_to_target, open: [t1_walk],
     generations: 150}
  # the kick from standing behind the ball (keyframes and the ballpose offsets)
  - {name: T1_Kick, id: L1.4, task: t1_kick, open: [t1_kick, t1_kick_pos], population: 100,
     generations: 200}
