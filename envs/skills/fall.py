"""Fallen-state detection, the getup selector, and the forced-fall start states of the getup
tasks.

Frame: MuJoCo world (x forward, y left, z up); the torso's body axes are x forward, y left,
z up. ``g_t = R^T (0, 0, g)`` is what a resting accelerometer reads in the torso frame:
``g_t.x = g * forward_z``, so lying face down gives g_t.x ~ -9.81 and lying on the back
+9.81 (the release's rule, in this frame: back g_t.x > 6.5, front g_t.x < -7.5, side
|g_t.y| > 6.5).

- :func:`fallen` : the release's orientation rule (plus a low-torso check), which is
  ``envs.nao.obs.torso_fallen`` (one implementation for MJX, MuJoCo C and the tasks);
- :func:`standing`: the getup tasks' "standing" (upright and high enough);
- :func:`getup_choice`: 0 = face down -> GETUP_FRONT, 1 = face up -> GETUP_BACK; on a side
  the sign of forward_z still decides;
- :func:`place_lying` / :func:`push_velocity`: start lying face down / up, or the spin of a
  push that makes a standing robot fall (MuJoCo C data; ``envs.skills.sim.start_pushed``
  tips the robot over its sole edge).
All functions take numpy or jax arrays and keep leading batch axes.
"""
from __future__ import annotations

import math

import numpy as np

# one implementation of each (envs.nao): re-exported here for the getup code's callers
from envs.nao.geometry import lowest_z, quat_mul, torso_axes, xp_of, yaw_quat  # noqa: F401
from envs.nao.obs import GRAVITY, gravity_in_torso  # noqa: F401
from envs.nao.obs import torso_fallen as fallen  # noqa: F401

GETUP_FRONT, GETUP_BACK = 0, 1
STAND_UP_Z = 0.85  # torso z-axis . world z above this (about 32 deg of tilt) ...
STAND_MIN_HEIGHT = 0.25  # ... and torso centre above this (m): standing


def standing(quat, torso_z, min_up: float = STAND_UP_Z, min_height: float = STAND_MIN_HEIGHT):
    """Upright torso (z-axis within ~32 deg of vertical) at standing height."""
    up = torso_axes(quat)[2]
    return (up[..., 2] > min_up) & (torso_z > min_height)


def getup_choice(quat):
    """0 (GETUP_FRONT) when lying face down, 1 (GETUP_BACK) when face up: the torso's
    forward axis pointing down means face down."""
    xp = xp_of(quat)
    fwd = torso_axes(quat)[0]
    return xp.where(fwd[..., 2] < 0.0, GETUP_FRONT, GETUP_BACK).astype(xp.int32)


# ----------------------------------------------------------------------------------------
# Forced-fall start states
# ----------------------------------------------------------------------------------------


def lying_quat(face_down: bool, yaw: float = 0.0):
    """Torso orientation lying flat: pitched +90 deg (face down) or -90 deg (on the back)
    about its left axis, after a heading `yaw` (rad)."""
    pitch = math.pi / 2 if face_down else -math.pi / 2
    qp = np.array([math.cos(pitch / 2), 0, math.sin(pitch / 2), 0])
    return quat_mul(yaw_quat(yaw), qp)


def _lowest_collider_z(m, d, robot_geoms):
    """Lowest point of the robot's collider geoms (boxes, spheres, capsules) in the world."""
    return float(lowest_z(d.geom_xpos, d.geom_xmat, m.geom_size, m.geom_type, robot_geoms))


def robot_collider_geoms(m, prefix: str = ""):
    """Geoms (ids) of one robot that take part in floor contacts (group 0, not the floor)."""
    import mujoco

    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    body_of = m.geom_bodyid
    out = []
    for g in range(m.ngeom):
        if g == floor or m.geom_group[g] != 0:
            continue
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body_of[g]) or ""
        if name.startswith("ball"):
            continue
        if prefix and not name.startswith(prefix):
            continue
        if body_of[g] == 0:
            continue
        out.append(g)
    return out


def place_lying(m, d, root_qadr: int, face_down: bool, joint_qadr, joint_q, xy=(0.0, 0.0),
                yaw: float = 0.0, clearance: float = 0.002):
    """Put a robot (MuJoCo C data) lying face down / up with the given joint angles, its
    lowest collider `clearance` above the floor, at rest."""
    import mujoco

    d.qpos[root_qadr:root_qadr + 3] = [xy[0], xy[1], 0.3]
    d.qpos[root_qadr + 3:root_qadr + 7] = lying_quat(face_down, yaw)
    d.qpos[np.asarray(joint_qadr)] = joint_q
    d.qvel[:] = 0
    mujoco.mj_kinematics(m, d)
    low = _lowest_collider_z(m, d, robot_collider_geoms(m))
    d.qpos[root_qadr + 2] += clearance - low
    mujoco.mj_forward(m, d)


def push_velocity(face_down: bool, yaw: float = 0.0, speed: float = 2.5):
    """Torso angular velocity (world frame, rad/s) that tips a standing robot onto its front
    (face_down) or back: rotation about the robot's left axis."""
    w = speed if face_down else -speed
    return np.array([-math.sin(yaw) * w, math.cos(yaw) * w, 0.0])
