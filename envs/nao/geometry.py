"""Rigid-body helpers shared by the model, beaming, the fall test and the tasks (one copy each).

Quaternions are MuJoCo's (w, x, y, z). Every function takes numpy or jax arrays with any
leading batch shape and answers in the same kind (jax if any input is a jax array or tracer),
so MuJoCo C code, MJX code and the per-cycle measurements use the same formulas.

- :func:`quat_mul`, :func:`yaw_quat`, :func:`quat_to_mat`: quaternion algebra;
- :func:`torso_axes`: the torso's forward / left / up axes in the world;
- :func:`box_corners`, :func:`sole_corners`: corners of box geoms, of the robot's soles
  (foot and toe boxes), used to beam a robot onto the floor and to tip it over an edge.
"""
from __future__ import annotations

import numpy as np


def xp_of(*arrays):
    """``jax.numpy`` if any argument is a jax array (tracers are), else ``numpy``."""
    try:
        import jax
    except ImportError:  # pragma: no cover
        return np
    if any(isinstance(a, jax.Array) for a in arrays):
        import jax.numpy as jnp

        return jnp
    return np


def quat_mul(a, b):
    """Hamilton product a * b (apply b, then a)."""
    xp = xp_of(a, b)
    a, b = xp.asarray(a), xp.asarray(b)
    w1, x1, y1, z1 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    w2, x2, y2, z2 = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return xp.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], -1)


def yaw_quat(theta):
    """Rotation by ``theta`` (rad) about the world z axis."""
    xp = xp_of(theta)
    theta = xp.asarray(theta, dtype=float) if xp is np else xp.asarray(theta)
    zero = xp.zeros_like(theta)
    return xp.stack([xp.cos(theta / 2), zero, zero, xp.sin(theta / 2)], -1)


def quat_to_mat(q):
    """(..., 3, 3) rotation matrix (body -> world) of a unit quaternion."""
    xp = xp_of(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r = xp.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    return r.reshape(q.shape[:-1] + (3, 3))


def torso_axes(quat):
    """(forward, left, up): the body x, y, z axes in the world (columns of R), normalised
    quaternion."""
    xp = xp_of(quat)
    quat = xp.asarray(quat)
    R = quat_to_mat(quat / xp.linalg.norm(quat, axis=-1, keepdims=True))
    return R[..., :, 0], R[..., :, 1], R[..., :, 2]


_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)


def box_corners(geom_xpos, geom_xmat, geom_size, ids):
    """(ids.shape + (8, 3)) world corners of the box geoms ``ids`` (any integer array)."""
    xp = xp_of(geom_xpos, geom_xmat, geom_size)
    ids = np.asarray(ids)
    pos = geom_xpos[ids]
    mat = geom_xmat[ids].reshape(ids.shape + (3, 3))
    half = geom_size[ids]
    return pos[..., None, :] + xp.einsum("...ij,...cj->...ci", mat, half[..., None, :] * _SIGNS)


def sole_geoms(L):
    """(n_robots, 4) geom ids of each robot's sole boxes: left foot, right foot, left toe,
    right toe (the foot again where the type has no toes, so corner sets stay rectangular)."""
    return np.concatenate([L.foot_geoms, np.where(L.toe_geoms >= 0, L.toe_geoms,
                                                  L.foot_geoms)], -1)


def sole_corners(geom_xpos, geom_xmat, geom_size, L):
    """(n_robots, 32, 3) world corners of every robot's foot and toe boxes (from
    :func:`sole_geoms`; a foot standing in for a missing toe repeats its corners)."""
    c = box_corners(geom_xpos, geom_xmat, geom_size, sole_geoms(L))
    return c.reshape(c.shape[0], -1, 3)


def lowest_z(geom_xpos, geom_xmat, geom_size, geom_type, ids):
    """Lowest world z of the box, sphere and capsule geoms ``ids`` (other types ignored):
    how far a robot is above the floor when placing it."""
    import mujoco

    xp = xp_of(geom_xpos, geom_xmat, geom_size)
    ids = np.asarray(ids)
    R = geom_xmat[ids].reshape(-1, 3, 3)
    size = geom_size[ids]
    t = np.asarray(geom_type)[ids]
    box = xp.sum(xp.abs(R[:, 2, :]) * size, axis=-1)
    capsule = size[:, 0] + xp.abs(R[:, 2, 2]) * size[:, 1]
    ext = xp.where(t == int(mujoco.mjtGeom.mjGEOM_BOX), box,
                   xp.where(t == int(mujoco.mjtGeom.mjGEOM_SPHERE), size[:, 0], capsule))
    known = np.isin(t, [int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_SPHERE),
                        int(mujoco.mjtGeom.mjGEOM_CAPSULE)])
    return xp.min(xp.where(known, geom_xpos[ids, 2] - ext, xp.inf))
