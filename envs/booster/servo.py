"""The server's joint law as a pure function, for MJX (jax) and MuJoCo C (numpy).

RCSSServerMJ (sim/simulation.py, `ctrl_motor`) drives every joint with three MuJoCo
actuators: a motor (ctrl = tau), a position actuator (gain kp, bias -kp q, ctrl = target q)
and a velocity actuator (gain kd, bias -kd dq, ctrl = target dq), then calls mj_step four
times per 20 ms cycle. MuJoCo sums them and clamps the sum with the joint's
actuatorfrcrange, explicitly (Euler), from the state at the start of each 5 ms step:

    torque = clip(kp (q* - q) + kd (dq* - dq) + tau, -limit, +limit)

Here that torque is computed per substep and written to the one motor per joint of
envs.booster.model (ctrlrange = the limit), so gains can differ per world in a batch
without touching the model. Commands hold per cycle, like the server's.
"""
from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct

from envs.booster import constants as C


@struct.dataclass
class MotorCommand:
    """One effector command per joint, actuator order; (H,) arrays or scalars.
    q, dq: targets (rad, rad/s); kp (N m/rad), kd (N m s/rad); tau: feed-forward (N m)."""

    q: Any
    kp: Any
    kd: Any
    dq: Any = 0.0
    tau: Any = 0.0


def stand_command(robot: str) -> MotorCommand:
    kp, kd = C.stand_gains(robot)
    return MotorCommand(q=C.stand_pose(robot), kp=kp, kd=kd)


def pd_torque(cmd: MotorCommand, q, dq, limit):
    """The server's joint torque (N m); numpy or jax, trailing axis = joints."""
    xp = jnp if any(isinstance(a, jax.Array) for a in (cmd.q, cmd.kp, q, dq)) else np
    tau = cmd.kp * (cmd.q - q) + cmd.kd * (cmd.dq - dq) + cmd.tau
    return xp.clip(tau, -limit, limit)


@struct.dataclass
class Joints:
    """Where a robot's joints sit (actuator order): static numpy index arrays."""

    qadr: np.ndarray = struct.field(pytree_node=False)
    dadr: np.ndarray = struct.field(pytree_node=False)
    act: np.ndarray = struct.field(pytree_node=False)
    limit: np.ndarray = struct.field(pytree_node=False)


def joints(m, robot: str, prefix: str = "", act_suffix: str = "") -> Joints:
    """Index tables of a model built by envs.booster.model (MjModel or mjx.Model: names are
    looked up on the MjModel, so pass that and reuse the tables). For the server's own
    world: prefix "r-" and act_suffix "_tau" (its motors)."""
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, prefix + j) for j in C.joints(robot)]
    act = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + a + act_suffix)
           for a in C.actuators(robot)]
    if min(ids) < 0 or min(act) < 0:
        raise ValueError(f"model has not the joints and actuators of the {robot} "
                         f"(prefix {prefix!r}, actuator suffix {act_suffix!r})")
    return Joints(qadr=np.asarray(m.jnt_qposadr[ids]), dadr=np.asarray(m.jnt_dofadr[ids]),
                  act=np.asarray(act), limit=C.force_limits(robot))


def physics_step_c(m, d, cmd: MotorCommand, J: Joints) -> None:
    """One 5 ms MuJoCo C step under the law (in place)."""
    d.ctrl[J.act] = pd_torque(cmd, d.qpos[J.qadr], d.qvel[J.dadr], J.limit)
    mujoco.mj_step(m, d)


def physics_step_mjx(m, d, cmd: MotorCommand, J: Joints):
    """One MJX step under the law (pure)."""
    from mujoco import mjx

    tau = pd_torque(cmd, d.qpos[J.qadr], d.qvel[J.dadr], J.limit)
    return mjx.step(m, d.replace(ctrl=d.ctrl.at[J.act].set(tau)))


def cycle_mjx(m, d, cmd: MotorCommand, J: Joints, n_sub: int = 4):
    """One 20 ms agent cycle: n_sub physics steps with the command held."""
    return jax.lax.fori_loop(0, n_sub, lambda _, x: physics_step_mjx(m, x, cmd, J), d)
