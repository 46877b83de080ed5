"""Leg kinematics of the simulated Nao: analytic inverse kinematics, forward kinematics, COM.

Frames. Everything is in the torso frame of the MuJoCo model (x forward, y left, z up),
origin at the torso body's origin, at the zero pose of the legs. A leg is the serial chain

    hip yaw-pitch (axis a1, 45 deg in the y-z plane) -> hip roll (+-x) -> hip pitch (+-y)
    -> knee (+-y) -> ankle pitch (+-y) -> ankle roll (+-x)

with the three hip axes through one point H, a thigh link ``l_t`` (hip -> knee pivot), a
shank link ``l_s`` (knee -> ankle pitch pivot), a short link ``l_r`` (ankle pitch pivot ->
ankle roll pivot, along z: 5 mm on the SimSpark Nao) and ``l_f`` (ankle roll pivot -> the
foot's reference point on the sole, straight below). Every vector is given in zero-pose
coordinates, so the chain follows the product-of-exponentials form

    R_thigh = Rot(a1, q1) Rot(a2, q2) Rot(a3, q3),   K = H + R_thigh l_t,
    R_shank = R_thigh Rot(a4, q4),                   A = K + R_shank l_s,
    R_ankle = R_shank Rot(a5, q5),                   P = A + R_ankle l_r,
    R_foot  = R_ankle Rot(a6, q6),                   S = P + R_foot l_f,

which is what MuJoCo computes for a chain of hinges whose body frames are aligned with the
torso at the zero pose.

Inverse kinematics (closed form, no iterations, differentiable, vmappable), given the foot
reference point S and foot orientation R_foot:
  1. P = S - R_foot l_f; the hip must lie in the ankle's sagittal plane (the plane normal to
     the pitch axes, which all stay parallel): with v = R_foot^T (P - H) that plane condition
     gives the ankle roll, s6 q6 = atan2(-v_y, -v_z). ``l_r`` lies along the ankle's z axis,
     so it does not change the roll; it only moves the ankle pitch pivot A.
  2. In the ankle frame, the hip-ankle distance fixes the knee by the law of cosines on the
     two (possibly offset) links ``l_t``, ``l_s``; the direction of the hip fixes the ankle
     pitch.
  3. The hip rotation R_thigh = R_ankle Rot(y, -(b4 + b5)) is split into the three hip
     angles. The tilted yaw-pitch axis is a1 = C (sigma e_z) with C = Rot(x, beta); since C
     commutes with the roll rotation, C^T R_thigh = Rz(sigma q1) Rx(s2 q2 - beta) Ry(p3 q3),
     a z-x-y Euler decomposition.

The same chain gives the reference forward kinematics (``leg_fk``); ``tests/test_ik.py``
checks both against MuJoCo's forward kinematics of ``envs.nao`` models of every body type.

``BodyTreeFK`` is a small forward kinematics of a whole MuJoCo body tree (hinges only,
root fixed at the origin) in JAX, used by the walk engine for the centre of mass.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp
from flax import struct

LEFT, RIGHT = 0, 1

# SimSpark Nao leg dimensions per body type (robocup3d-facts.md section 4): hip x offset
# (Hip1RelTorso_X), thigh z offset (ThighRelHip2_Z), ankle z offset (AnkleRelShank_Z).
_TYPE_DIMS = {
    0: (0.055, -0.04, -0.055),
    1: (0.055, -0.05832, -0.07332),
    2: (0.055, -0.04, -0.055),
    3: (0.072954143, -0.067868424, -0.082868424),
    4: (0.055, -0.04, -0.055),
}

# Joint limits in degrees (facts section 4), order j1..j6, for the left leg; right mirrors
# hip roll and ankle roll.
_LEFT_LIMITS_DEG = ((-90, 1), (-25, 45), (-25, 100), (-130, 1), (-45, 75), (-45, 25))
_RIGHT_LIMITS_DEG = ((-90, 1), (-45, 25), (-25, 100), (-130, 1), (-45, 75), (-25, 45))


@struct.dataclass
class LegGeometry:
    """Both legs' kinematic constants; leading axis 0 = left, 1 = right.

    hip (2,3): hip pivot H in the torso frame. l_t, l_s, l_r, l_f (2,3): links (see module
    doc). a1 (2,3): unit hip yaw-pitch axis. s2, p3, p4, p5, s6 (2,): signs of the other axes
    (a2 = s2 e_x, a3 = p3 e_y, ...). lower, upper (2,6): joint limits in rad.
    """

    hip: jnp.ndarray
    l_t: jnp.ndarray
    l_s: jnp.ndarray
    l_r: jnp.ndarray
    l_f: jnp.ndarray
    a1: jnp.ndarray
    s2: jnp.ndarray
    p3: jnp.ndarray
    p4: jnp.ndarray
    p5: jnp.ndarray
    s6: jnp.ndarray
    lower: jnp.ndarray
    upper: jnp.ndarray

    def leg(self, side: int) -> "LegGeometry":
        """The one-leg slice (no leading axis) of ``side`` (0 left, 1 right)."""
        return jax.tree_util.tree_map(lambda x: x[side], self)

    @property
    def hip_center(self):
        """Midpoint of the two hip pivots, the walk engine's origin."""
        return 0.5 * (self.hip[..., 0, :] + self.hip[..., 1, :])

    @property
    def leg_length(self):
        """Hip pivot to sole at the zero pose (vertical distance), per leg."""
        return -(self.l_t + self.l_s + self.l_r + self.l_f)[..., 2]


def geometry_from_facts(body_type: int) -> LegGeometry:
    """Leg geometry of a SimSpark body type from the published dimensions (facts section 4).

    Server frame (X right, Y forward, Z up) is converted to x forward, y left, z up.
    """
    hx, tz, az = _TYPE_DIMS[int(body_type)]
    hip = np.array([[-0.01, hx, -0.115], [-0.01, -hx, -0.115]])
    l_t = np.array([0.005, 0.0, tz - 0.08])
    l_s = np.array([0.0, 0.0, az - 0.045])
    l_r = np.array([0.0, 0.0, -0.005])
    l_f = np.array([0.0, 0.0, -0.045])
    r = np.sqrt(0.5)
    a1 = np.array([[0.0, r, -r], [0.0, r, r]])
    lim = np.deg2rad(np.array([_LEFT_LIMITS_DEG, _RIGHT_LIMITS_DEG], dtype=np.float64))
    two = lambda x: np.stack([x, x])
    return LegGeometry(
        hip=jnp.asarray(hip), l_t=jnp.asarray(two(l_t)), l_s=jnp.asarray(two(l_s)),
        l_r=jnp.asarray(two(l_r)), l_f=jnp.asarray(two(l_f)), a1=jnp.asarray(a1),
        s2=jnp.ones(2), p3=-jnp.ones(2), p4=-jnp.ones(2), p5=-jnp.ones(2), s6=jnp.ones(2),
        lower=jnp.asarray(lim[..., 0]), upper=jnp.asarray(lim[..., 1]),
    )


LEG_JOINTS = (
    ("llj1", "llj2", "llj3", "llj4", "llj5", "llj6"),
    ("rlj1", "rlj2", "rlj3", "rlj4", "rlj5", "rlj6"),
)


def _torso_body_id(m, joint: str = "llj1") -> int:
    """The root body (child of the world) of the tree holding hinge ``joint``."""
    import mujoco

    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
    if jid < 0:
        raise ValueError(f"model has no joint {joint!r}")
    b = int(m.jnt_bodyid[jid])
    while int(m.body_parentid[b]) != 0:
        b = int(m.body_parentid[b])
    return b


def zero_pose_frames(m, joint: str = "llj1"):
    """MjData after kinematics at the zero pose with the torso at the origin, the torso
    pose (pos, rot) used to express world quantities in the torso frame and the torso body
    id (the root of the tree holding hinge ``joint``)."""
    import mujoco

    d = mujoco.MjData(m)
    d.qpos[:] = 0.0
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            a = m.jnt_qposadr[j]
            d.qpos[a + 3] = 1.0
        elif m.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            d.qpos[m.jnt_qposadr[j]] = 1.0
    mujoco.mj_kinematics(m, d)
    tb = _torso_body_id(m, joint)
    return d, d.xpos[tb].copy(), d.xmat[tb].reshape(3, 3).copy(), tb


def sole_depth(m, d, body_ids, point, rot, origin=None):
    """Distance from ``point`` straight down to the lowest point of the collision geoms of
    ``body_ids`` (in the torso frame given by rot and origin, default the Nao torso's)."""
    import mujoco

    lowest = np.inf
    paired = set(np.asarray(m.pair_geom1).tolist()) | set(np.asarray(m.pair_geom2).tolist())
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) not in body_ids:
            continue
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0 and g not in paired:
            continue
        org = d.xpos[_torso_body_id(m)] if origin is None else origin
        gpos = rot.T @ (d.geom_xpos[g] - org)
        gmat = rot.T @ d.geom_xmat[g].reshape(3, 3)
        size = m.geom_size[g]
        t = int(m.geom_type[g])
        if t == mujoco.mjtGeom.mjGEOM_BOX:
            ext = np.abs(gmat) @ size
            low = gpos[2] - ext[2]
        elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
            low = gpos[2] - size[0]
        elif t in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            ax = gmat[:, 2]
            low = gpos[2] - abs(ax[2]) * size[1] - size[0]
        else:  # mesh and others: use the bounding box
            ext = np.abs(gmat) @ m.geom_aabb[g][3:]
            low = gpos[2] - ext[2]
        lowest = min(lowest, low)
    return point[2] - lowest


def geometry_from_model(m) -> LegGeometry:
    """Leg geometry read from a MuJoCo model (mujoco.MjModel) with the joint names of
    ``envs.nao.constants``: joint anchors and axes at the zero pose, in the torso frame.

    The foot reference point is the sole point straight below the ankle roll pivot (the
    lowest point of the foot's collision geoms, the toe included for type 4).
    """
    import mujoco

    d, tpos, trot, _ = zero_pose_frames(m)
    hip, lt, ls, lr, lf, a1, signs, lower, upper = [], [], [], [], [], [], [], [], []
    for names in LEG_JOINTS:
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
        if min(ids) < 0:
            raise ValueError(f"model lacks leg joints {names}")
        anc = np.array([trot.T @ (d.xanchor[j] - tpos) for j in ids])
        ax = np.array([trot.T @ d.xaxis[j] for j in ids])
        H = anc[0]
        for k in (1, 2):
            if np.linalg.norm(anc[k] - H) > 1e-6:
                raise ValueError(f"hip joints {names[:3]} do not share a pivot")
        foot_body = int(m.jnt_bodyid[ids[5]])
        feet = {foot_body} | {b for b in range(m.nbody) if int(m.body_parentid[b]) == foot_body}
        depth = sole_depth(m, d, feet, anc[5], trot, tpos)
        hip.append(H)
        lt.append(anc[3] - anc[2])
        ls.append(anc[4] - anc[3])
        lr.append(anc[5] - anc[4])
        lf.append(np.array([0.0, 0.0, -depth]))
        a1.append(ax[0] / np.linalg.norm(ax[0]))
        sg = []
        for k, e in ((1, 0), (2, 1), (3, 1), (4, 1), (5, 0)):
            unit = np.zeros(3)
            unit[e] = 1.0
            dot = float(ax[k] @ unit)
            if abs(abs(dot) - 1.0) > 1e-6:
                raise ValueError(f"joint {names[k]} axis {ax[k]} is not along axis {e}")
            sg.append(np.sign(dot))
        signs.append(sg)
        rng = m.jnt_range[ids]
        lim = m.jnt_limited[ids].astype(bool)
        lower.append(np.where(lim, rng[:, 0], -np.pi))
        upper.append(np.where(lim, rng[:, 1], np.pi))
    for name, v in (("thigh", lt), ("shank", ls)):
        if max(abs(x[1]) for x in v) > 1e-6:
            raise ValueError(f"{name} link has a lateral offset; the IK assumes none")
    if max(np.linalg.norm(x[:2]) for x in lr) > 1e-6:
        raise ValueError("ankle pitch -> roll link is not along z")
    s = np.array(signs)
    J = jnp.asarray
    return LegGeometry(
        hip=J(np.array(hip)), l_t=J(np.array(lt)), l_s=J(np.array(ls)), l_r=J(np.array(lr)),
        l_f=J(np.array(lf)), a1=J(np.array(a1)), s2=J(s[:, 0]), p3=J(s[:, 1]),
        p4=J(s[:, 2]), p5=J(s[:, 3]), s6=J(s[:, 4]),
        lower=J(np.array(lower)), upper=J(np.array(upper)),
    )


# -- rotations -------------------------------------------------------------------------------
def rot_x(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.stack([jnp.stack([o, z, z], -1), jnp.stack([z, c, -s], -1),
                      jnp.stack([z, s, c], -1)], -2)


def rot_y(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.stack([jnp.stack([c, z, s], -1), jnp.stack([z, o, z], -1),
                      jnp.stack([-s, z, c], -1)], -2)


def rot_z(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.stack([jnp.stack([c, -s, z], -1), jnp.stack([s, c, z], -1),
                      jnp.stack([z, z, o], -1)], -2)


def rot_axis(axis, a):
    """Rotation by angle a about a unit axis (Rodrigues)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    c, s = jnp.cos(a), jnp.sin(a)
    t = 1.0 - c
    return jnp.stack([
        jnp.stack([c + x * x * t, x * y * t - z * s, x * z * t + y * s], -1),
        jnp.stack([y * x * t + z * s, c + y * y * t, y * z * t - x * s], -1),
        jnp.stack([z * x * t - y * s, z * y * t + x * s, c + z * z * t], -1),
    ], -2)


def rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def _angle_xz(v):
    return jnp.arctan2(v[..., 2], v[..., 0])


def _wrap(a):
    return jnp.arctan2(jnp.sin(a), jnp.cos(a))


# -- one leg ---------------------------------------------------------------------------------
def leg_fk(g: LegGeometry, q):
    """Foot reference point S (3,) and foot rotation (3,3) in the torso frame, for one leg
    (``g = geometry.leg(side)``) and its six angles q (rad)."""
    R_th = rot_axis(g.a1, q[0]) @ rot_x(g.s2 * q[1]) @ rot_y(g.p3 * q[2])
    K = g.hip + R_th @ g.l_t
    R_sh = R_th @ rot_y(g.p4 * q[3])
    A = K + R_sh @ g.l_s
    R_a = R_sh @ rot_y(g.p5 * q[4])
    P = A + R_a @ g.l_r
    R_f = R_a @ rot_x(g.s6 * q[5])
    return P + R_f @ g.l_f, R_f


def leg_ik(g: LegGeometry, target, R_foot, clip: bool = True):
    """Six joint angles (rad) placing one leg's foot reference point at ``target`` (3,) with
    orientation ``R_foot`` (3,3), both in the torso frame. Unreachable distances stretch the
    leg straight toward the target; ``clip`` clips to the joint limits."""
    P = target - R_foot @ g.l_f
    v = R_foot.T @ (P - g.hip)
    # s6 * q6, the branch within +-90 deg (the hip is "above" the ankle in the foot frame)
    sgn = jnp.where(v[2] <= 0, 1.0, -1.0)
    r6 = jnp.arctan2(-sgn * v[1], -sgn * v[2])
    R_a = R_foot @ rot_x(r6).T
    A = P - R_a @ g.l_r
    w = R_a.T @ (g.hip - A)
    w = w.at[1].set(0.0)
    nt2, ns2 = g.l_t @ g.l_t, g.l_s @ g.l_s
    nt, ns = jnp.sqrt(nt2), jnp.sqrt(ns2)
    c = (w @ w - nt2 - ns2) / (2.0 * nt * ns)
    c = jnp.clip(c, -1.0 + 1e-9, 1.0 - 1e-9)
    b4 = jnp.arccos(c) - (_angle_xz(g.l_t) - _angle_xz(g.l_s))
    u = rot_y(-b4) @ g.l_t + g.l_s
    b5 = _wrap(_angle_xz(-w) - _angle_xz(u))
    R_th = R_a @ rot_y(-(b4 + b5))
    sigma = jnp.where(g.a1[2] >= 0, 1.0, -1.0)
    beta = jnp.arctan2(-sigma * g.a1[1], sigma * g.a1[2])
    M = rot_x(-beta) @ R_th
    b = jnp.arcsin(jnp.clip(M[2, 1], -1.0, 1.0))
    a = jnp.arctan2(-M[0, 1], M[1, 1])
    cc = jnp.arctan2(-M[2, 0], M[2, 2])
    q = jnp.stack([sigma * a, (b + beta) * g.s2, cc * g.p3, b4 * g.p4, b5 * g.p5, r6 * g.s6])
    if clip:
        q = jnp.clip(q, g.lower, g.upper)
    return q


def legs_ik(geom: LegGeometry, targets, R_feet, clip: bool = True):
    """Both legs at once: targets (2,3), R_feet (2,3,3) -> angles (2,6) (left, right)."""
    return jax.vmap(lambda g, t, r: leg_ik(g, t, r, clip))(geom, targets, R_feet)


def legs_fk(geom: LegGeometry, q):
    """Both legs: q (2,6) -> (points (2,3), rotations (2,3,3))."""
    return jax.vmap(leg_fk)(geom, q)


# -- whole-body forward kinematics for the centre of mass -------------------------------------
@struct.dataclass
class BodyTreeFK:
    """Forward kinematics of a MuJoCo body tree below a fixed root, hinge joints only.

    Built once from a model (``from_model``); ``com(q)`` gives the centre of mass in the
    torso frame for hinge angles ``q`` in the order of ``joint_names``.
    """

    parent: np.ndarray = struct.field(pytree_node=False)  # (nb,) index into bodies, -1 root
    pos: jnp.ndarray  # (nb,3) body offset in the parent frame
    rot: jnp.ndarray  # (nb,3,3) body rotation in the parent frame
    jnt_q: np.ndarray = struct.field(pytree_node=False)  # (nb,) index into q, -1 none
    jnt_axis: jnp.ndarray  # (nb,3) hinge axis, body frame
    jnt_pos: jnp.ndarray  # (nb,3) hinge anchor, body frame
    ipos: jnp.ndarray  # (nb,3) body COM, body frame
    mass: jnp.ndarray  # (nb,)

    @classmethod
    def from_model(cls, m, joint_names):
        """Bodies below the torso (root body with the free joint) of MuJoCo model ``m``;
        the torso is the root of the tree holding ``joint_names[0]``."""
        import mujoco

        tb = _torso_body_id(m, joint_names[0])
        bodies = [tb] + [b for b in range(m.nbody) if b != tb and _descends(m, b, tb)]
        index = {b: i for i, b in enumerate(bodies)}
        qidx = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n): i
                for i, n in enumerate(joint_names)}
        nb = len(bodies)
        parent = np.full(nb, -1)
        jq = np.full(nb, -1)
        axis = np.zeros((nb, 3))
        jpos = np.zeros((nb, 3))
        pos = np.zeros((nb, 3))
        rot = np.tile(np.eye(3), (nb, 1, 1))
        for i, b in enumerate(bodies):
            if i > 0:
                parent[i] = index[int(m.body_parentid[b])]
                pos[i] = m.body_pos[b]
                mat = np.zeros(9)
                mujoco.mju_quat2Mat(mat, m.body_quat[b])
                rot[i] = mat.reshape(3, 3)
            hinges = [j for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b])
                      if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
            if len(hinges) > 1:
                raise ValueError(f"body {b} has several hinges")
            if hinges:
                j = hinges[0]
                if j not in qidx:
                    raise ValueError(f"joint {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)}"
                                     " is not in joint_names")
                jq[i] = qidx[j]
                axis[i] = m.jnt_axis[j]
                jpos[i] = m.jnt_pos[j]
        # the root's own frame: express everything relative to the torso body frame
        J = jnp.asarray
        return cls(parent=parent, pos=J(pos), rot=J(rot), jnt_q=jq, jnt_axis=J(axis),
                   jnt_pos=J(jpos), ipos=J(m.body_ipos[bodies]), mass=J(m.body_mass[bodies]))

    def frames(self, q):
        """World (torso-frame) positions (nb,3) and rotations (nb,3,3) of every body."""
        q = jnp.asarray(q)
        xs, Rs = [], []
        for i, p in enumerate(self.parent):
            if p < 0:
                R, x = jnp.eye(3), jnp.zeros(3)
            else:
                R = Rs[p] @ self.rot[i]
                x = xs[p] + Rs[p] @ self.pos[i]
            if self.jnt_q[i] >= 0:
                Rj = rot_axis(self.jnt_axis[i], q[self.jnt_q[i]])
                x = x + R @ (self.jnt_pos[i] - Rj @ self.jnt_pos[i])
                R = R @ Rj
            xs.append(x)
            Rs.append(R)
        return jnp.stack(xs), jnp.stack(Rs)

    def com(self, q):
        """Centre of mass (3,) in the torso frame."""
        x, R = self.frames(q)
        c = x + jnp.einsum("bij,bj->bi", R, self.ipos)
        return (self.mass[:, None] * c).sum(0) / self.mass.sum()


def _descends(m, b, root):
    while b > 0:
        if b == root:
            return True
        b = int(m.body_parentid[b])
    return b == root
