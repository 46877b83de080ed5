# The 19 learned layers of the 2014 UT Austin Villa agent (OLL article, Appendix A, Figure 3).
# Budgets are the paper's (CMA-ES, population 150); 4,700 generations x 150 = 705,000 trials.
# Blocks give the registry layout; skill parameters are anonymous here (p0..) and walk sets
# carry the release's names. Real defaults, bounds and scales come from the task providers
# (envs.walk, envs.skills) when a layer runs; block sizes must match. Paradigm labels are
# NOT written here: `python -m oll.curriculum` derives them from the masks and the graph.
name: oll2014
layer_defaults: {population: 150, scenarios: 1}
blocks:
  getup_front: {size: 9}
  getup_back: {size: 26}
  kickoff_touch: {size: 12}
  kickoff_touch_pos: {names: [x_offset, y_offset, theta_offset]}
  kickoff_kick: {size: 59}
  kickoff_kick_pos: {names: [x_offset, y_offset, theta_offset]}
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
  kickoff_sync: {names: [touch_wait], lower: 0, upper: 5, scale: 0.2}
  # long kick: the kickoff kick's 59 pose parameters (seeded) + 11 speed-up parameters
  kick_long: {size: 70}
  kick_long_pos: {names: [x_offset, y_offset, theta_offset]}
  walk_sprint: *walk27
  kick_high: {size: 70}
  kick_high_pos: {names: [x_offset, y_offset, theta_offset]}
  kick_low: {size: 70}
  kick_low_pos: {names: [x_offset, y_offset, theta_offset]}
  walk_dribble: *walk27
  walk_approach: *walk27
  # approach-behaviour parameters learned with Walk_ApproachToKick (facts 1.4)
  approach: {names: [turn_dist, buff, est_vel_correction, nav_ball_collision, nav_ball_angle,
                     max_decel_x, max_decel_y], lower: -10, upper: 10, scale: 0.05}

layers:
  # layer 1
  - {name: GetUp_Front_Primitive, id: L1.1, task: getup_front_primitive,
     open: [getup_front], generations: 200}
  - {name: GetUp_Back_Primitive, id: L1.2, task: getup_back_primitive,
     open: [getup_back], generations: 200}
  - {name: KickOff_Touch_Primitive, id: L1.3, task: kickoff_touch_primitive,
     open: [kickoff_touch, kickoff_touch_pos], generations: 100}
  - {name: KickOff_Kick_Primitive, id: L1.4, task: kickoff_kick_primitive,
     open: [kickoff_kick, kickoff_kick_pos], generations: 300}
  - {name: Kick_Fast_Primitive, id: L1.5, task: kick_fast_primitive,
     open: [kick_fast, kick_fast_pos], generations: 300}
  # layer 2
  # walk layers: max_step_size_y (index 2) is not searched; the walk tasks tie it to
  # max_step_size_x (Appendix A, H2,1: one value for both). 14 scenarios = the 14 legs of
  # configs/courses/gototarget.json.
  - {name: Walk_GoToTarget, id: L2.1, task: walk_goto_target,
     open: ["walk_goto[0:2]", "walk_goto[3:]"], scenarios: 14,
     uses: [GetUp_Front_Primitive, GetUp_Back_Primitive], generations: 300}
  - {name: KickOff_Kick_Behavior, id: L2.2, task: kickoff_kick_behavior,
     reopen: [kickoff_touch_pos, kickoff_kick_pos], open: [kickoff_sync],
     uses: [KickOff_Touch_Primitive, KickOff_Kick_Primitive], generations: 100}
  - {name: Kick_Long_Primitive, id: L2.3, task: kick_long_primitive,
     open: [kick_long, kick_long_pos], generations: 300,
     seeds: [{from: kickoff_kick, to: kick_long}, {from: kickoff_kick_pos, to: kick_long_pos}]}
  # layer 3
  - {name: Walk_Sprint, id: L3.1, task: walk_sprint,
     open: ["walk_sprint[0:2]", "walk_sprint[3:]"], scenarios: 14,
     seeds: [{from: walk_goto, to: walk_sprint}],
     uses: [Walk_GoToTarget, GetUp_Front_Primitive, GetUp_Back_Primitive], generations: 300}
  - {name: Kick_High_Primitive, id: L3.2, task: kick_high_primitive,
     open: [kick_high, kick_high_pos], generations: 300,
     seeds: [{from: kick_long, to: kick_high}, {from: kick_long_pos, to: kick_high_pos}]}
  - {name: Kick_Low_Primitive, id: L3.3, task: kick_low_primitive,
     open: [kick_low, kick_low_pos], generations: 300,
     seeds: [{from: kick_long, to: kick_low}, {from: kick_long_pos, to: kick_low_pos}]}
  # layer 4
  - {name: GetUp_Front_Behavior, id: L4.1, task: getup_front_behavior,
     reopen: [getup_front], uses: [Walk_GoToTarget, Walk_Sprint], generations: 200}
  - {name: GetUp_Back_Behavior, id: L4.2, task: getup_back_behavior,
     reopen: [getup_back], uses: [Walk_GoToTarget, Walk_Sprint], generations: 200}
  - {name: Walk_PositionToDribble, id: L4.3, task: walk_position_to_dribble,
     open: [walk_dribble], scenarios: 8, seeds: [{from: walk_goto, to: walk_dribble}],
     uses: [Walk_GoToTarget, Walk_Sprint, GetUp_Front_Primitive, GetUp_Back_Primitive],
     generations: 300}
  # layer 5
  - {name: Walk_ApproachToKick, id: L5.1, task: walk_approach_to_kick,
     open: [walk_approach, approach], scenarios: 8, seeds: [{from: walk_dribble, to: walk_approach}],
     uses: [Walk_GoToTarget, Walk_Sprint, GetUp_Front_Primitive, GetUp_Back_Primitive],
     generations: 300}
  # layer 6
  - {name: Kick_Fast_Behavior, id: L6.1, task: kick_fast_behavior,
     reopen: [kick_fast_pos], scenarios: 8,
     uses: [Kick_Fast_Primitive, Walk_ApproachToKick, Walk_GoToTarget, Walk_Sprint],
     generations: 100}
  - {name: Kick_High_Behavior, id: L6.2, task: kick_high_behavior,
     reopen: [kick_high, kick_high_pos], scenarios: 8,
     uses: [Walk_ApproachToKick, Walk_GoToTarget, Walk_Sprint], generations: 300}
  - {name: Kick_Low_Behavior, id: L6.3, task: kick_low_behavior,
     reopen: [kick_low, kick_low_pos], scenarios: 8,
     uses: [Walk_ApproachToKick, Walk_GoToTarget, Walk_Sprint], generations: 300}
  - {name: Kick_Long_Behavior, id: L6.4, task: kick_long_behavior,
     reopen: [kick_long, kick_long_pos], scenarios: 8,
     uses: [Walk_ApproachToKick, Walk_GoToTarget, Walk_Sprint], generations: 300}
# The article's Figure 4 on Kick_Fast_Behavior, for scripts/study.py (variants=[seam,sll,cll]):
# seam: the layer as above (reopen only the 2 offsets, after the approach and the kick were
# learned independently); sll: freeze the approach and learn all the kick's parameters;
# cll: learn the approach (walk set and controller) and the kick together.
variants:
  seam: {}
  sll: {Kick_Fast_Behavior: {reopen: [kick_fast, kick_fast_pos]}}
  cll: {Kick_Fast_Behavior: {reopen: [kick_fast, kick_fast_pos, walk_approach, approach]}}
  # the seam chosen by oll.seams among everything CLL reopens (sensitivity of the kick
  # behaviour's fitness to each of the 69 parameters, then a race of the candidate masks)
  auto: {Kick_Fast_Behavior: {seam: auto,
                              reopen: [kick_fast, kick_fast_pos, walk_approach, approach]}}
  # Leottau et al.'s study (../shared/papers/002: SLL / PCLL / CLL / from scratch on ball
  # dribbling) on Walk_PositionToDribble, for `python scripts/study.py --config-name leottau`.
  # The earlier layer is Walk_GoToTarget (go-to-target, the paper's first layer): its set
  # walk_goto walks the robot to the ball and, once lined up, through it (the pushing);
  # the layer's new set walk_dribble (seeded from walk_goto) lines the robot up behind the
  # ball. Walk_Sprint and the getups stay frozen in every variant.
  # leottau_sll: walk_goto frozen, walk_dribble learned (the layer as declared above; 27).
  leottau_sll: {}
  # leottau_pcll: the new set plus only the forward-speed part of walk_goto reopened (step
  # length, phase length, forward offsets: how fast it pushes; the paper's PCLL reopened
  # only how the distance drives v_x); 27 + 4.
  leottau_pcll: {Walk_PositionToDribble: {reopen: [walk_goto.max_step_size_x,
                                                   walk_goto.phase_length, walk_goto.fwd_offset,
                                                   walk_goto.fwd_offset_factor]}}
  # leottau_cll: the new set and all 26 learned walk_goto parameters together; 27 + 26.
  leottau_cll: {Walk_PositionToDribble: {reopen: ["walk_goto[0:2]", "walk_goto[3:]"]}}
  # leottau_scratch: CLL's mask without transfer: no seed, and walk_goto and walk_dribble
  # start from the registry defaults (the hand-tuned sets, before any layer learned them)
  # instead of Walk_GoToTarget's learned values; 27 + 26.
  leottau_scratch: {Walk_PositionToDribble: {reopen: ["walk_goto[0:2]", "walk_goto[3:]"],
                                             seeds: [], fresh: [walk_dribble, "walk_goto[0:2]",
                                                                "walk_goto[3:]"]}}
