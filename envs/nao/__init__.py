"""The simulated (SimSpark) Nao for MuJoCo / MJX: model builder, servo, sensors.

API (everything below is importable from `envs.nao`)
----------------------------------------------------
Model
    build_model(body_type=0, n_robots=1, with_ball=True, options=None, body_types=None,
                **BuildOptions fields) -> mujoco.MjModel
        Field + n Naos (+ ball). body_types=(0, 3) mixes types. Options: timestep (0.005),
        iterations, ls_iterations, floor_contacts ("full"|"legs"|"feet"), ball_contacts, ...
    BuildOptions                 physics options dataclass (frozen)
    layout(model) -> Layout      index tables (qpos/dof/actuator addresses per robot, JOINT
                                 order), works on MjModel and mjx.Model, static under jit
    model_card(body_type) -> dict  the facts of a type (CLI: python -m envs.nao --body-type N)
Joints
    JOINT_NAMES (22), JOINT_NAMES_TOES (24), joint_names(body_type); ranges, masses, ... in
    envs.nao.constants; stand_pose(body_type) -> (H,) rad targets of the release's stand pose
Servo (agent side P(D) law; simulator side velocity constraint capped at 10 N m)
    ServoConfig(kp=8.594, kd=0.573, scale=1.0)  flax.struct pytree (NaoConfig is an alias)
    velocity_command(cfg, target, q, e_prev, jnt_range, max_speed) -> (vel, e)
    physics_step_mjx(m, d, servo_rows(m)) / physics_step_c(m, d, rows): one physics step
        with the servo (use these instead of mjx.step / mj_step)
Sensors
    Obs: q, qd (H,), gyro, accel (3,), foot_force (2,), foot_cop (2, 3), torso_pos,
        torso_quat (wxyz), torso_up, torso_vel, ball_pos, ball_vel, time (see envs.nao.obs)
    fallen(obs) -> bool          the release's accelerometer rule on the noiseless gravity
                                 direction, or torso below 0.2 m
MuJoCo C world (tests, baselines): CSim(model, cfg).beam(poses, joint_q, ball); .step(targets)
Batched MJX (envs.rollout):
    make_states(mjx_model, poses (B,R,3), joint_q=None, ball=None, policy_state=None)
        -> WorldState batch (beamed, forwarded)
    rollout(mjx_model, policy, params, states, n_cycles, cfg=None, record=None,
            params_batched=True) -> (final WorldState, trajectory of record(state))
        policy(params, obs, policy_state) -> (targets (H,) | JointCommand, policy_state)
        final.metrics: fallen, first_fall_time, time_fallen, diverged, diverge_time,
        nan_actions, max_ball_height, ball_in_goal, ball_goal_time
    rollout_world / step_cycle / init_state: one world, for callers that vmap themselves
Field: envs.field (dimensions, beam / beam_mjx, ball_in_goal)

Frames: MuJoCo world = SimSpark field frame (x to the opponent goal, y left, z up); robot
body frame x forward, y left, z up. Joint angles keep SimSpark's signs (positive hip pitch
flexes the hip, negative knee flexes the knee, positive ankle pitch lifts the toes).
"""
import importlib

# The API by submodule, imported on first use (PEP 562): importing a light submodule such as
# envs.nao.geometry or envs.nao.colliders does not build the MuJoCo model code, and
# envs.field (which needs those two) and envs.nao.model (which builds a world on the field)
# import each other in no cycle through this package.
_EXPORTS = {
    "constants": ("JOINT_NAMES", "JOINT_NAMES_TOES", "N_HINGES", "N_HINGES_TOES",
                  "joint_names", "stand_pose_deg"),
    "layout": ("Layout", "joint_ranges", "layout", "max_speeds"),
    "model": ("BuildOptions", "build_mjcf", "build_model"),
    "obs": ("Obs", "fallen", "gravity_in_torso"),
    "servo": ("NaoConfig", "ServoConfig", "physics_step_c", "physics_step_mjx", "servo_rows",
              "velocity_command"),
    "sim": ("CSim",),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}
__all__ = [  # noqa: PLE0604  (the names of _EXPORTS, sorted)
    *sorted(_WHERE), "model_card", "stand_pose"]


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(f"envs.nao.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'envs.nao' has no attribute {name!r}")


# `layout` names both a submodule and its main function. Importing a submodule sets the
# package attribute of that name, so once anything ran `import envs.nao.layout`,
# `from envs.nao import layout` would give the module. Bind the function eagerly (the
# module is light: numpy and the constants).
from envs.nao.layout import layout  # noqa: E402, F401


def stand_pose(body_type: int = 0):
    """Joint targets (rad, JOINT order of the type) of the release's stand pose."""
    import numpy as np

    from envs.nao.constants import joint_names, stand_pose_deg

    p = stand_pose_deg(body_type)
    return np.deg2rad([p[n] for n in joint_names(body_type)])


def model_card(body_type: int = 0) -> dict:
    from envs.nao.card import model_card as _mc

    return _mc(body_type)
