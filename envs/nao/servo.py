"""The servo model: agent-side P(D) law -> target joint velocity -> simulator velocity servo.

Simulator side (SimSpark): each hinge follows a target motor velocity, clipped at the joint's
max speed (6.1395 rad/s; type 2's ankles differ), with motor force capped at 10 N m; ODE
solves it as a velocity constraint. Here too: each hinge's frictionloss row (force bound
+/-10 N m) gets its reference shifted from velocity 0 to the command u, so MuJoCo's constraint
solver drives the joint to u with at most 10 N m, jointly with the contacts (see
envs/nao/model.py for why not a stiff velocity actuator). The command lives in d.ctrl of a
kv = 0 `velocity` actuator (ctrlrange = +/- max speed). `physics_step_mjx` / `physics_step_c`
replace mjx.step / mj_step.

Agent side (the release's joint command path): per 20 ms cycle
    e   = target - q                       (target clipped to the joint range)
    vel = clip(kp * e + kd * (e - e_prev), +/- max speed)
with the release's kp = 0.15 and kd = 0.01 per degree of error, i.e. kp = 0.15 * 180/pi
= 8.594 (rad/s)/rad and kd = 0.573 (per-cycle difference). Gains live in `ServoConfig`
(a flax.struct pytree: scalars or per-joint arrays, optimisable, never literals in code).
"""
from __future__ import annotations

import math
from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct

from envs.nao import constants as C
from envs.nao.geometry import xp_of
from envs.nao.solver import uses_exact_linesearch

KP_RELEASE = 0.15 * 180.0 / math.pi  # (rad/s) per rad of error
KD_RELEASE = 0.01 * 180.0 / math.pi


@struct.dataclass
class ServoConfig:
    """Agent-side joint controller. kp/kd: scalars or (n_hinges,) arrays; `scale` multiplies
    the output per joint (the skill language's setscale)."""

    kp: jax.Array | float = KP_RELEASE
    kd: jax.Array | float = KD_RELEASE
    scale: jax.Array | float = 1.0
    clip_targets: bool = struct.field(pytree_node=False, default=True)


# The whole-robot config other modules pass around (servo gains now; room for more).
NaoConfig = ServoConfig


def velocity_command(cfg: ServoConfig, target, q, e_prev, jnt_range, max_speed):
    """Target joint velocities (rad/s) from joint-angle targets (rad). Returns (vel, e).

    All arrays share the trailing hinge axis; works on numpy (MuJoCo C) or jax (MJX)."""
    xp = xp_of(target, q, e_prev)
    if cfg.clip_targets:
        target = xp.clip(target, jnt_range[..., 0], jnt_range[..., 1])
    e = target - q
    vel = cfg.scale * (cfg.kp * e + cfg.kd * (e - e_prev))
    vel = xp.clip(vel, -max_speed, max_speed)
    return vel, e


@struct.dataclass
class ServoRows:
    """Where the servo constraint rows sit and how stiff they are."""

    b: Any  # (nfric,) damping B = 2 / (dmax tc) of each row
    ctrl_lo: Any  # (nu,)
    ctrl_hi: Any
    dof: np.ndarray = struct.field(pytree_node=False)  # (nfric,) dof of each friction row
    act_of_row: np.ndarray = struct.field(pytree_node=False)  # (nfric,) actuator of that dof
    # MJX only: solve with envs.nao.solver's exact line search (the model asks for it)
    exact_linesearch: bool = struct.field(pytree_node=False, default=False)


def servo_rows(m) -> ServoRows:
    """Friction rows (the first rows of the constraint set, in dof order: there are no
    equality constraints) of an MjModel or mjx.Model built by envs.nao. Index fields are
    static; B and the ctrl range are numpy (MjModel) or jax (mjx.Model, traceable)."""
    is_c = isinstance(m, mujoco.MjModel)
    xp = np if is_c else jnp
    if is_c:
        dofs = np.nonzero(np.asarray(m.dof_frictionloss) > 0)[0]
    else:
        dofs = np.nonzero(np.asarray(m._impl.dof_hasfrictionloss))[0]
    act_dof = np.asarray(m.jnt_dofadr)[np.asarray(m.actuator_trnid)[:, 0]]
    lookup = {int(d): a for a, d in enumerate(act_dof)}
    act_of_row = np.array([lookup[int(d)] for d in dofs])
    solref = m.dof_solref[dofs]
    solimp = m.dof_solimp[dofs]
    tc = xp.maximum(solref[:, 0], 2 * m.opt.timestep)
    dmax = xp.clip(solimp[:, 1], mujoco.mjMINIMP, mujoco.mjMAXIMP)
    b = 2.0 / (dmax * tc)
    cr = m.actuator_ctrlrange
    return ServoRows(b=b, ctrl_lo=cr[:, 0], ctrl_hi=cr[:, 1], dof=dofs, act_of_row=act_of_row,
                     exact_linesearch=uses_exact_linesearch(m))


def servo_aref_shift(rows: ServoRows, ctrl, xp=jnp):
    """Amount to add to the friction rows' reference acceleration so that they drive each
    joint's velocity to clip(ctrl) instead of 0: B * u."""
    u = xp.clip(ctrl, rows.ctrl_lo, rows.ctrl_hi)[rows.act_of_row]
    return rows.b * u


def physics_step_mjx(m, d, rows: ServoRows):
    """One MJX physics step with the velocity servo (replaces mjx.step; Euler integrator).
    The constraint solve is MJX's, or envs.nao.solver's exact line search when the model
    was built with it (BuildOptions.linesearch, the default)."""
    from mujoco import mjx
    from mujoco.mjx._src import solver as mjx_solver

    from envs.nao import solver as exact_solver

    d = mjx.fwd_position(m, d)
    d = mjx.fwd_velocity(m, d)
    n = rows.dof.size
    aref = d._impl.efc_aref.at[:n].add(servo_aref_shift(rows, d.ctrl))
    d = d.tree_replace({"_impl.efc_aref": aref})
    d = mjx.fwd_actuation(m, d)
    d = mjx.fwd_acceleration(m, d)
    d = (exact_solver if rows.exact_linesearch else mjx_solver).solve(m, d)
    return mjx.euler(m, d)


def physics_step_c(m, d, rows: ServoRows) -> None:
    """The same step for MuJoCo C (in place), replacing mujoco.mj_step."""
    mujoco.mj_fwdPosition(m, d)
    mujoco.mj_fwdVelocity(m, d)
    n = rows.dof.size
    # MuJoCo C keeps only active rows, but friction rows are always active and come first
    d.efc_aref[:n] += servo_aref_shift(rows, d.ctrl, np)
    mujoco.mj_fwdActuation(m, d)
    mujoco.mj_fwdAcceleration(m, d)
    mujoco.mj_fwdConstraint(m, d)
    mujoco.mj_Euler(m, d)


def default_max_speed(body_type: int) -> np.ndarray:
    s = C.max_speeds(body_type)
    return np.array([s[n] for n in C.joint_names(body_type)])
