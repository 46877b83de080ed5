"""The Booster T1 and K1 of the league's MuJoCo server (RCSSServerMJ 0.2.1) for MuJoCo / MJX.

API
---
Files (envs.booster.assets): the server's robot.xml + LICENSE per robot are committed under
    envs/booster/data/; the wheel's full resources (meshes, the soccer world) go to a cache:
    python -m envs.booster.assets --wheel PATH.whl | --download  (docs/league.md, "Robots")
Facts (envs.booster.constants): actuators(robot) (server order), joints(robot) (MJCF
    names), joint_ranges, force_limits, stand_pose, stand_gains, REFERENCE, SERVER_DEFAULT_KP/KD
Model (envs.booster.model):
    build_model(robot="T1"|"K1", with_ball=False, mjx=False, options=None, **BuildOptions)
        -> mujoco.MjModel: robot on a floor, one motor per joint, keyframe "stand";
        mjx=True: primitive colliders, contacts only robot-floor / robot-ball / ball-floor
    model_facts(m, robot) -> {"mass", "hinges", "height"}; stand_qpos(m, robot)
Servo (envs.booster.servo), the server's law clip(kp (q*-q) + kd (dq*-dq) + tau, +-limit):
    MotorCommand(q, kp, kd, dq=0, tau=0); stand_command(robot); pd_torque(cmd, q, dq, limit)
    joints(m, robot) -> Joints; physics_step_c(m, d, cmd, J); physics_step_mjx(m, d, cmd, J);
    cycle_mjx(m, d, cmd, J, n_sub=4)
MuJoCo C (envs.booster.sim): CSim(m, robot, server=False).reset() / .step(cmd) / .run(s);
    server_world(robot): the server's own world and robot (from the cache)

Frames: the server's: x forward, y left, z up; torso at the origin of the floor.
"""
from envs.booster.constants import ACTUATORS, JOINTS

ROBOTS = tuple(ACTUATORS)

__all__ = ["ACTUATORS", "JOINTS", "ROBOTS"]
