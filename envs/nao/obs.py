"""Observations of the Nao (the sensors behaviours need) and the fall detector.

`Obs` fields (SI units, MuJoCo world frame = field frame, x forward, y left, z up):
  q, qd        (H,)  joint angles (rad) / velocities (rad/s), JOINT_NAMES order (H = 22/24)
  gyro         (3,)  torso angular velocity in the torso frame, rad/s (SimSpark: deg/s)
  accel        (3,)  torso proper acceleration in the torso frame, m/s^2 (+9.81 z at rest),
                     finite difference of the torso velocity over the agent cycle
  foot_force   (2,)  left/right summed normal contact force of foot (+toe) on the floor, N
  foot_cop     (2,3) left/right centre of that force, world frame (0 when not in contact)
  torso_pos    (3,), torso_quat (4, wxyz), torso_up (3,) torso z-axis in world,
  torso_vel    (3,)  ground truth torso pose/velocity (world)
  ball_pos, ball_vel (3,)  ground truth (zeros in a world without ball)
  time         ()    seconds since the rollout started
With several robots every per-robot field gains a leading (n_robots,) axis; ball and time
do not.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct

from envs.nao.geometry import quat_to_mat, torso_axes, xp_of
from envs.nao.layout import Layout

GRAVITY = 9.81


@struct.dataclass
class Obs:
    q: jax.Array
    qd: jax.Array
    gyro: jax.Array
    accel: jax.Array
    foot_force: jax.Array
    foot_cop: jax.Array
    torso_pos: jax.Array
    torso_quat: jax.Array
    torso_up: jax.Array
    torso_vel: jax.Array
    ball_pos: jax.Array
    ball_vel: jax.Array
    time: jax.Array


def _torso_terms(qpos, qvel, L: Layout, prev_vel, dt_cycle, xp):
    ra = L.root_qadr[:, None] + np.arange(7)[None]
    rd = L.root_dadr[:, None] + np.arange(6)[None]
    root_q = qpos[ra]  # (R, 7)
    root_v = qvel[rd]  # (R, 6)
    pos, quat = root_q[:, :3], root_q[:, 3:]
    quat = quat / xp.linalg.norm(quat, axis=-1, keepdims=True)
    R = quat_to_mat(quat)  # (R, 3, 3) body -> world
    vel = root_v[:, :3]
    gyro = root_v[:, 3:]  # free-joint angular velocity is in the body frame
    acc_world = (vel - prev_vel) / dt_cycle + xp.array([0.0, 0.0, GRAVITY])
    accel = xp.einsum("rji,rj->ri", R, acc_world)
    return pos, quat, R[:, :, 2], vel, gyro, accel


def _ball_terms(qpos, qvel, L: Layout, xp):
    if not L.has_ball:
        return xp.zeros(3), xp.zeros(3)
    return qpos[L.ball_qadr:L.ball_qadr + 3], qvel[L.ball_dadr:L.ball_dadr + 3]


def _squeeze(L: Layout, fields: dict) -> dict:
    if L.n_robots == 1:
        return {k: (v[0] if k not in ("ball_pos", "ball_vel", "time") else v)
                for k, v in fields.items()}
    return fields


# ---------------------------------------------------------------- MJX (jax)


def foot_contacts_mjx(m, d, L: Layout):
    """(R, 2) summed normal force and (R, 2, 3) centre of pressure of the feet on the floor."""
    c = d._impl.contact
    dim = np.asarray(c.dim)
    adr = np.asarray(c.efc_address)
    ok = (dim == 3) & (adr >= 0)
    R = L.n_robots
    if not ok.any():
        return jnp.zeros((R, 2)), jnp.zeros((R, 2, 3))
    sel = np.where(ok)[0]
    idx = adr[sel][:, None] + np.arange(4)[None]
    fn = d._impl.efc_force[idx].sum(-1)  # (k,) pyramidal: normal = sum of facet forces
    g1, g2 = c.geom1[sel], c.geom2[sel]
    pos = c.pos[sel]
    floor = (g1 == L.floor_geom) | (g2 == L.floor_geom)
    other = jnp.where(g1 == L.floor_geom, g2, g1)
    feet = L.sole_geoms  # (R, 2, SOLE_GEOMS), -1 padded (no geom id is -1)
    hit = (other[None, None, None, :] == feet[..., None]).any(2) & floor[None, None, :]
    w = hit * fn[None, None, :]  # (R, 2, k)
    force = w.sum(-1)
    cop = jnp.einsum("rsk,kx->rsx", w, pos) / jnp.maximum(force, 1e-9)[..., None]
    return force, cop


def make_obs_mjx(m, d, L: Layout, prev_torso_vel, dt_cycle, time) -> Obs:
    qpos, qvel = d.qpos, d.qvel
    pos, quat, up, vel, gyro, accel = _torso_terms(qpos, qvel, L, prev_torso_vel, dt_cycle, jnp)
    bpos, bvel = _ball_terms(qpos, qvel, L, jnp)
    force, cop = foot_contacts_mjx(m, d, L)
    f = {"q": qpos[L.qadr], "qd": qvel[L.dadr], "gyro": gyro, "accel": accel, "foot_force": force,
             "foot_cop": cop, "torso_pos": pos, "torso_quat": quat, "torso_up": up, "torso_vel": vel,
             "ball_pos": bpos, "ball_vel": bvel, "time": jnp.asarray(time, dtype=qpos.dtype)}
    return Obs(**_squeeze(L, f))


# ---------------------------------------------------------------- MuJoCo C (numpy)


def foot_contacts_c(m: mujoco.MjModel, d: mujoco.MjData, L: Layout):
    R = L.n_robots
    force = np.zeros((R, 2))
    mom = np.zeros((R, 2, 3))
    f6 = np.zeros(6)
    for i in range(d.ncon):
        con = d.contact[i]
        g1, g2 = con.geom1, con.geom2
        if L.floor_geom not in (g1, g2):
            continue
        other = g2 if g1 == L.floor_geom else g1
        for r in range(R):
            for s in range(2):
                if other in L.sole_geoms[r, s]:
                    mujoco.mj_contactForce(m, d, i, f6)
                    force[r, s] += f6[0]
                    mom[r, s] += f6[0] * con.pos
    cop = mom / np.maximum(force, 1e-9)[..., None]
    return force, cop


def make_obs_c(m, d, L: Layout, prev_torso_vel, dt_cycle, time) -> Obs:
    qpos, qvel = np.array(d.qpos), np.array(d.qvel)
    pos, quat, up, vel, gyro, accel = _torso_terms(qpos, qvel, L, prev_torso_vel, dt_cycle, np)
    bpos, bvel = _ball_terms(qpos, qvel, L, np)
    force, cop = foot_contacts_c(m, d, L)
    f = {"q": qpos[L.qadr], "qd": qvel[L.dadr], "gyro": gyro, "accel": accel, "foot_force": force,
             "foot_cop": cop, "torso_pos": pos, "torso_quat": quat, "torso_up": up, "torso_vel": vel,
             "ball_pos": bpos, "ball_vel": bvel, "time": np.asarray(time, dtype=float)}
    return Obs(**_squeeze(L, f))


# ---------------------------------------------------------------- fall detector
# The one implementation of the release's fall rule: MJX rollouts, MuJoCo C replays, the
# tasks' per-cycle records and envs.skills.fall all call these.


def gravity_in_torso(torso_quat):
    """What a resting accelerometer would read: R^T (0, 0, g) in the torso frame."""
    xp = xp_of(torso_quat)
    fwd, left, up = torso_axes(torso_quat)
    return GRAVITY * xp.stack([fwd[..., 2], left[..., 2], up[..., 2]], -1)


def accel_fallen(accel):
    """The release's fall thresholds on an accelerometer reading (torso frame, m/s^2; this
    frame's x forward, y left): face down x < -7.5, on the back x > 6.5, on a side
    |y| > 6.5. numpy or jax, any leading shape."""
    xp = xp_of(accel)
    return (accel[..., 0] > 6.5) | (accel[..., 0] < -7.5) | (xp.abs(accel[..., 1]) > 6.5)


def torso_fallen(torso_quat, torso_z=None, min_height: float = 0.2):
    """The release's accelerometer rule on the noiseless gravity direction, plus height.

    The release (server frame, smoothed accelerometer) calls a fall when lying on the back
    (|a| > 6.5 along the back axis), face down (> 7.5 along the front axis), or on a side
    (|a_side| > 6.5). In this frame: g_t = R^T (0,0,g); back: g_t.x > 6.5; front:
    g_t.x < -7.5; side: |g_t.y| > 6.5 (:func:`accel_fallen`); or (when ``torso_z`` is
    given) the torso centre is below ``min_height``. numpy or jax, any leading shape."""
    out = accel_fallen(gravity_in_torso(torso_quat))
    if torso_z is not None:
        out = out | (torso_z < min_height)
    return out


def fallen(obs: Obs, min_height: float = 0.2):
    """:func:`torso_fallen` of an observation (with or without a robot axis)."""
    return torso_fallen(obs.torso_quat, obs.torso_pos[..., 2], min_height)
