"""Leg kinematics of the Booster T1 and K1, read from the compiled MuJoCo model.

Both robots have the leg chain (envs/booster/data/<robot>/robot.xml)

    hip pitch (y) -> hip roll (x) -> hip yaw (z) -> knee (y) -> ankle pitch (y) -> ankle roll (x)

but, unlike the Nao, the three hip axes do not meet in one point (the roll axis lies 20 mm
(T1) / 26 mm (K1) below the pitch axis, the K1's yaw axis 12 mm ahead of both) and the
links carry small lateral offsets (0.2 mm). So the inverse kinematics is a closed-form
solution of an idealised chain (hip axes through one point, links in the leg's sagittal
plane) followed by a fixed number of damped Gauss-Newton steps on the exact chain.

Frames and forward kinematics. Everything is in the torso frame (x forward, y left, z up)
at the zero pose. Joint k has anchor p_k and unit axis w_k (both at the zero pose, read
from MjData.xanchor / xaxis), so the chain is a product of exponentials:

    T(q) = G_1(q_1) ... G_6(q_6),   G_k(a) = (R_k = Rot(w_k, a), p_k - R_k p_k),

the foot reference point is S = T(q) s0 with s0 the sole point straight below the ankle
roll anchor (the lowest point of the foot's colliders) and the foot rotation is R(q) = R_1
... R_6: the identity means the sole as at the zero pose (flat, facing forward). This is
exactly what MuJoCo computes for a chain of hinges.

Inverse kinematics (``leg_ik``): given S and R, the ideal chain takes the hip centre H on
the pitch axis (in the yaw axis' x-z plane) and the links projected onto the x-z plane;
then, as for the Nao (envs/ik.py), the hip must lie in the ankle's sagittal plane (ankle roll), the hip-ankle distance fixes the knee (law of cosines) and the
hip direction the ankle pitch; the remaining hip rotation Ry(q1) Rx(q2) Rz(q3) is a y-x-z
Euler decomposition. ``n_iter`` damped Gauss-Newton steps on the residual (position / leg
length, rotation vector) then remove the idealisation's error (a few mm and degrees).
Everything is pure JAX: jit-, vmap- and grad-able, with no Python branching on data.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from envs import ik
from envs.booster import constants as C

LEFT, RIGHT = 0, 1
N_ITER = 3  # Gauss-Newton steps from the closed-form start (5-11 mm): ~1e-6 m after 2,
# float32 round-off after 3 (random walking poses, both robots)
DAMPING = 1e-6  # Levenberg damping of the normal equations (keeps a straight knee finite)


@struct.dataclass
class ChainGeometry:
    """Both legs' chains; leading axis 0 = left, 1 = right. All in the torso frame at the
    zero pose, m.

    anchor (2,6,3), axis (2,6,3): joint anchors and unit axes (hip pitch .. ankle roll).
    foot (2,3): the foot reference point s0. lower, upper (2,6): joint limits (rad).
    hip (2,3): the hip pitch anchor, the walk engine's hip pivot. ideal (2,4,3): the ideal
    chain's hip centre H, thigh H -> knee, shank knee -> ankle pitch and ankle pitch -> roll
    (the links in the x-z plane).
    """

    anchor: jnp.ndarray
    axis: jnp.ndarray
    foot: jnp.ndarray
    lower: jnp.ndarray
    upper: jnp.ndarray
    hip: jnp.ndarray
    ideal: jnp.ndarray

    def leg(self, side: int) -> ChainGeometry:
        """The one-leg slice (no leading axis) of ``side`` (0 left, 1 right)."""
        return jax.tree_util.tree_map(lambda x: x[side], self)

    @property
    def hip_center(self):
        return 0.5 * (self.hip[..., 0, :] + self.hip[..., 1, :])

    @property
    def leg_length(self):
        """Hip pitch anchor to sole at the zero pose (vertical distance), per leg."""
        return self.hip[..., 2] - self.foot[..., 2]


def leg_joint_names(robot: str) -> tuple:
    """MJCF hinge names of the (left, right) legs in chain order."""
    j = C.joints(robot)
    return j[-12:-6], j[-6:]


def geometry_from_model(m, robot: str) -> ChainGeometry:
    """The legs of a Booster model (envs.booster.model.build_model or the server's robot
    without a name prefix), read from its zero-pose kinematics."""
    import mujoco

    names = leg_joint_names(robot)
    d, tpos, trot, _ = ik.zero_pose_frames(m, names[0][0])
    anchor, axis, foot, lower, upper, ideal = [], [], [], [], [], []
    for side in names:
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in side]
        if min(ids) < 0:
            raise ValueError(f"model lacks leg joints {side}")
        anc = np.array([trot.T @ (d.xanchor[j] - tpos) for j in ids])
        ax = np.array([trot.T @ d.xaxis[j] for j in ids])
        ax /= np.linalg.norm(ax, axis=1, keepdims=True)
        for k, e in enumerate((1, 0, 2, 1, 1, 0)):
            if abs(abs(ax[k, e]) - 1.0) > 1e-6:
                raise ValueError(f"joint {side[k]} axis {ax[k]} is not along axis {e}")
        fb = int(m.jnt_bodyid[ids[5]])
        feet = {fb} | {b for b in range(m.nbody) if int(m.body_parentid[b]) == fb}
        s0 = anc[5] - np.array([0.0, 0.0, ik.sole_depth(m, d, feet, anc[5], trot, tpos)])
        H = np.array([anc[0, 0], anc[2, 1], anc[0, 2]])  # on the pitch axis, yaw axis' y
        xz = np.array([1.0, 0.0, 1.0])
        ideal.append([H, (anc[3] - H) * xz, (anc[4] - anc[3]) * xz, (anc[5] - anc[4]) * xz])
        lim = m.jnt_limited[ids].astype(bool)
        lower.append(np.where(lim, m.jnt_range[ids, 0], -np.pi))
        upper.append(np.where(lim, m.jnt_range[ids, 1], np.pi))
        anchor.append(anc)
        axis.append(ax)
        foot.append(s0)
    J = lambda x: jnp.asarray(np.array(x))
    return ChainGeometry(anchor=J(anchor), axis=J(axis), foot=J(foot), lower=J(lower),
                         upper=J(upper), hip=J(anchor)[:, 0], ideal=J(ideal))


# -- one leg ---------------------------------------------------------------------------------
def leg_fk(g: ChainGeometry, q):
    """Foot reference point (3,) and foot rotation (3,3) in the torso frame for one leg
    (``g = geometry.leg(side)``) and its six angles q (rad), product of exponentials."""
    R, t = jnp.eye(3), jnp.zeros(3)
    for k in range(6):
        Rk = ik.rot_axis(g.axis[k], q[k])
        t = t + R @ (g.anchor[k] - Rk @ g.anchor[k])
        R = R @ Rk
    return t + R @ g.foot, R


def _ideal_ik(g: ChainGeometry, target, R_foot):
    """Closed-form angles of the idealised chain (see module doc)."""
    sg = jnp.sign(jnp.array([g.axis[0, 1], g.axis[1, 0], g.axis[2, 2], g.axis[3, 1],
                             g.axis[4, 1], g.axis[5, 0]]))
    H, l_t, l_s, l_r = g.ideal[0], g.ideal[1], g.ideal[2], g.ideal[3]
    P = target - R_foot @ (g.foot - g.anchor[5])  # the ankle roll pivot
    v = R_foot.T @ (P - H)
    r6 = jnp.arctan2(-v[1], -v[2])  # hip in the ankle's sagittal plane
    R_a = R_foot @ ik.rot_x(r6).T
    A = P - R_a @ l_r  # the ankle pitch pivot
    w = R_a.T @ (H - A)
    w = w.at[1].set(0.0)
    nt2, ns2 = l_t @ l_t, l_s @ l_s
    c = jnp.clip((w @ w - nt2 - ns2) / (2.0 * jnp.sqrt(nt2 * ns2)), -1.0 + 1e-9, 1.0 - 1e-9)
    ang = lambda x: jnp.arctan2(x[..., 2], x[..., 0])
    b4 = jnp.arccos(c) - (ang(l_t) - ang(l_s))  # knee bend about +y (shank rotates back)
    u = ik.rot_y(-b4) @ l_t + l_s
    b5 = jnp.arctan2(jnp.sin(ang(-w) - ang(u)), jnp.cos(ang(-w) - ang(u)))
    # R_foot = R_hip Ry(b4) Ry(b5) Rx(r6), all angles about the +axes
    M = R_a @ ik.rot_y(-(b4 + b5))
    b = jnp.arcsin(jnp.clip(-M[1, 2], -1.0, 1.0))
    a = jnp.arctan2(M[0, 2], M[2, 2])
    cz = jnp.arctan2(M[1, 0], M[1, 1])
    return sg * jnp.stack([a, b, cz, b4, b5, r6])


def _residual(g: ChainGeometry, q, target, R_foot, scale):
    S, R = leg_fk(g, q)
    E = R_foot @ R.T
    rot = 0.5 * jnp.stack([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    return jnp.concatenate([(S - target) / scale, rot])


def leg_ik(g: ChainGeometry, target, R_foot, clip: bool = True, n_iter: int = N_ITER):
    """Six joint angles (rad) placing one leg's foot reference point at ``target`` (3,)
    with orientation ``R_foot`` (3,3), torso frame. Closed-form start, ``n_iter`` damped
    Gauss-Newton steps; unreachable poses end at a least-squares compromise; ``clip`` clips
    to the joint limits."""
    scale = jnp.maximum(g.hip[2] - g.foot[2], 1e-3)
    f = lambda q: _residual(g, q, target, R_foot, scale)

    def gn(q, _):
        r = f(q)
        Jm = jax.jacfwd(f)(q)
        dq = jnp.linalg.solve(Jm.T @ Jm + DAMPING * jnp.eye(6), Jm.T @ r)
        return q - dq, None

    q, _ = jax.lax.scan(gn, _ideal_ik(g, target, R_foot), None, length=n_iter)
    if clip:
        q = jnp.clip(q, g.lower, g.upper)
    return q


def legs_ik(geom: ChainGeometry, targets, R_feet, clip: bool = True):
    """Both legs at once: targets (2,3), R_feet (2,3,3) -> angles (2,6) (left, right)."""
    return jax.vmap(lambda g, t, r: leg_ik(g, t, r, clip))(geom, targets, R_feet)


def legs_fk(geom: ChainGeometry, q):
    """Both legs: q (2,6) -> (points (2,3), rotations (2,3,3))."""
    return jax.vmap(leg_fk)(geom, q)
