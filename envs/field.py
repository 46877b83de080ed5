"""The RoboCup 3D field: ground plane, goals, ball, contact pairs, and beaming.

World frame = SimSpark's field frame: x along the 30 m length towards the opponent (+x) goal,
y to the left, z up, origin at the centre spot. Goals sit behind the goal lines x = +/-15.

Collisions are explicit <pair>s only (see envs/nao/model.py): every robot collider against
the floor and the ball, capsule bumpers between robots, ball against floor (condim 6 with a
small rolling resistance, so a kicked ball slows down and stops), ball against the goal
posts and bar (capsules, ``BuildOptions.goal_colliders``, on by default; the robot does not
touch them, and the goal has no net: a ball between the posts rolls on behind the line). The ball's free joint also carries SimSpark's drag (0.01 linear,
5e-5 angular) as joint damping.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from envs.nao.colliders import SOLE_BOXES, robot_colliders, robot_prefix
from envs.nao.geometry import quat_mul, sole_corners, yaw_quat

# --- dimensions (facts section 5) ---
FIELD_LENGTH = 30.0
FIELD_WIDTH = 20.0
HALF_LENGTH = FIELD_LENGTH / 2
HALF_WIDTH = FIELD_WIDTH / 2
GOAL_WIDTH = 2.1
GOAL_DEPTH = 0.6
GOAL_HEIGHT = 0.8
GOAL_POST_RADIUS = 0.02  # visual/collider size of posts and bar (design choice)
PENALTY_DEPTH = 1.8
PENALTY_WIDTH = 6.0
CENTER_CIRCLE_RADIUS = 2.0
BALL_RADIUS = 0.042
BALL_MASS = 0.026
BALL_LINEAR_DRAG = 0.01  # N s / m  (SimSpark drag controller)
BALL_ANGULAR_DRAG = 5e-5  # N m s / rad
BEAM_HEIGHT = 0.4  # torso z of a beamed robot in the server rules
# Ball-floor contact as a direct spring-damper (stiffness 6000 /s^2, damping 10 /s per unit
# mass): natural frequency 77 rad/s (0.4 rad per 5 ms step, stable), restitution ~0.74 from a
# 1 m drop (SimSpark: 0.8 above 0.8 m/s). A positive (timeconst, dampratio) with such low
# damping makes MuJoCo's stiffness 1/(tc*ratio)^2 too stiff for the step and gains energy.
BALL_FLOOR_SOLREF = "-6000 -10"
# Ball against the goal posts and bar (capsules of GOAL_POST_RADIUS): the floor's soft spring
# lets a 10 m/s ball sink 13 cm, through a 2 cm post; this one (200 rad/s, 1.0 rad per 5 ms
# step, still stable) stops head-on shots up to ~10 m/s (about twice the robot's hardest
# kick) in front of the line, rebounding with ~0.4-0.5 of their speed.
GOAL_SOLREF = "-40000 -20"


def _fmt(v):
    if isinstance(v, (int, float, np.floating)):
        v = (v,)
    return " ".join(f"{float(a):.9g}" for a in v)


def add_assets(root):
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grass", type="2d", builtin="checker", width="64",
                  height="64", rgb1="0.2 0.52 0.22", rgb2="0.22 0.56 0.24")
    ET.SubElement(asset, "material", name="grass", texture="grass", texrepeat="16 10",
                  reflectance="0.0")
    ET.SubElement(asset, "texture", name="sky", type="skybox", builtin="gradient",
                  rgb1="0.6 0.7 0.9", rgb2="0.2 0.3 0.5", width="64", height="64")


def add_field(worldbody, options):
    """Floor plane, field lines (visual), goals (visual, or ball colliders if asked)."""
    ET.SubElement(worldbody, "light", name="sun", pos="0 0 8", dir="0 0 -1", directional="true",
                  diffuse="0.6 0.6 0.6", castshadow="false")
    ET.SubElement(worldbody, "geom", name="floor", type="plane",
                  size=_fmt((HALF_LENGTH + 2, HALF_WIDTH + 2, 0.1)), material="grass",
                  contype="0", conaffinity="0", group="0")
    white = "1 1 1 1"

    def line(name, pos, half):
        ET.SubElement(worldbody, "geom", name=name, type="box", pos=_fmt(pos), size=_fmt(half),
                      rgba=white, contype="0", conaffinity="0", group="2")

    w = 0.025
    line("line_touch_l", (0, HALF_WIDTH, 0.001), (HALF_LENGTH, w, 0.001))
    line("line_touch_r", (0, -HALF_WIDTH, 0.001), (HALF_LENGTH, w, 0.001))
    line("line_goal_p", (HALF_LENGTH, 0, 0.001), (w, HALF_WIDTH, 0.001))
    line("line_goal_n", (-HALF_LENGTH, 0, 0.001), (w, HALF_WIDTH, 0.001))
    line("line_centre", (0, 0, 0.001), (w, HALF_WIDTH, 0.001))
    for k in range(16):  # centre circle as short segments
        a = 2 * math.pi * k / 16
        seg = 2 * CENTER_CIRCLE_RADIUS * math.sin(math.pi / 16)
        ET.SubElement(worldbody, "geom", name=f"line_circle{k}", type="box",
                      pos=_fmt((CENTER_CIRCLE_RADIUS * math.cos(a),
                                CENTER_CIRCLE_RADIUS * math.sin(a), 0.001)),
                      size=_fmt((w, seg / 2, 0.001)), euler=_fmt((0, 0, math.degrees(a))),
                      rgba=white, contype="0", conaffinity="0", group="2")
    for sgn, tag in ((1, "p"), (-1, "n")):
        x0 = sgn * (HALF_LENGTH + GOAL_POST_RADIUS)
        r = GOAL_POST_RADIUS
        for ys, pt in ((1, "l"), (-1, "r")):
            ET.SubElement(worldbody, "geom", name=f"goal_{tag}_post_{pt}", type="capsule",
                          fromto=_fmt((x0, ys * (GOAL_WIDTH / 2 + r), 0,
                                       x0, ys * (GOAL_WIDTH / 2 + r), GOAL_HEIGHT)),
                          size=_fmt(r), rgba="1 1 0.2 1", contype="0", conaffinity="0",
                          group="2")
        ET.SubElement(worldbody, "geom", name=f"goal_{tag}_bar", type="capsule",
                      fromto=_fmt((x0, -(GOAL_WIDTH / 2 + r), GOAL_HEIGHT + r,
                                   x0, GOAL_WIDTH / 2 + r, GOAL_HEIGHT + r)),
                      size=_fmt(r), rgba="1 1 0.2 1", contype="0", conaffinity="0", group="2")
        # back of the net (visual only)
        ET.SubElement(worldbody, "geom", name=f"goal_{tag}_back", type="box",
                      pos=_fmt((sgn * (HALF_LENGTH + GOAL_DEPTH), 0, GOAL_HEIGHT / 2)),
                      size=_fmt((0.005, GOAL_WIDTH / 2, GOAL_HEIGHT / 2)),
                      rgba="1 1 1 0.3", contype="0", conaffinity="0", group="2")


def add_ball(worldbody, pos=(0.0, 0.0, BALL_RADIUS)):
    b = ET.SubElement(worldbody, "body", name="ball", pos=_fmt(pos))
    ET.SubElement(b, "freejoint", name="ball_root")
    i = 0.4 * BALL_MASS * BALL_RADIUS ** 2
    ET.SubElement(b, "inertial", pos="0 0 0", mass=_fmt(BALL_MASS), diaginertia=_fmt((i, i, i)))
    ET.SubElement(b, "geom", name="ball", type="sphere", size=_fmt(BALL_RADIUS),
                  rgba="1 0.5 0.1 1", contype="0", conaffinity="0", mass="0", group="0")


def add_contact_pairs(contact, types, with_ball, o, sole_spheres=None):
    """The explicit contact pairs of a world (see the module docstring). ``sole_spheres``
    ({box geom: [sphere geoms]}, ``envs.nao.colliders.sole_sphere_names``): with
    ``o.sole_spheres`` those boxes touch the floor by their spheres instead."""
    sole_spheres = sole_spheres or {}
    n = len(types)
    floor_friction = _fmt((o.floor_friction, o.floor_friction, 0.005, 0.0001, 0.0001))
    for i, t in enumerate(types):
        pre = robot_prefix(i, n)
        for g in robot_colliders(t, o.floor_contacts):
            on_floor = [pre + g]
            if o.sole_spheres and g in SOLE_BOXES:
                if pre + g not in sole_spheres:
                    raise ValueError(f"sole_spheres: geom {pre + g!r} has no sole spheres")
                on_floor = sole_spheres[pre + g]
            for name in on_floor:
                ET.SubElement(contact, "pair", name=f"floor-{name}", geom1="floor",
                              geom2=name, condim="3", friction=floor_friction)
    if with_ball:
        ET.SubElement(contact, "pair", name="floor-ball", geom1="floor", geom2="ball", condim="6",
                      friction=_fmt((0.6, 0.6, 0.005, o.ball_rolling_friction,
                                     o.ball_rolling_friction)),
                      solref=BALL_FLOOR_SOLREF,
                      solimp=_fmt((o.ball_floor_impedance, 0.95, 0.002, 0.5, 2)))
        which = "full" if o.ball_contacts == "full" else "ball_legs"
        for i, t in enumerate(types):
            pre = robot_prefix(i, n)
            for g in robot_colliders(t, which):
                ET.SubElement(contact, "pair", name=f"ball-{pre}{g}", geom1="ball",
                              geom2=pre + g, condim="3",
                              friction=_fmt((0.6, 0.6, 0.005, 0.0001, 0.0001)))
        if o.goal_colliders:
            for tag in ("p", "n"):
                for part in ("post_l", "post_r", "bar"):
                    ET.SubElement(contact, "pair", name=f"ball-goal_{tag}_{part}", geom1="ball",
                                  geom2=f"goal_{tag}_{part}", condim="3", solref=GOAL_SOLREF)
    if n > 1 and o.robot_robot:
        for i in range(n):
            for j in range(i + 1, n):
                for a in BUMPERS:
                    for b in BUMPERS:
                        ET.SubElement(contact, "pair",
                                      name=f"bump-{robot_prefix(i, n)}{a}-{robot_prefix(j, n)}{b}",
                                      geom1=f"{robot_prefix(i, n)}bump_{a}",
                                      geom2=f"{robot_prefix(j, n)}bump_{b}", condim="3")


# Capsule bumpers used only for robot-robot contact (one torso + four leg segments);
# envs/nao/model.py adds the geoms `{prefix}bump_{name}` when a world has several robots.
BUMPERS = ("torso", "l_thigh", "r_thigh", "l_shank", "r_shank")


# --------------------------------------------------------------------------------------
# goal checks


def ball_in_goal(ball_pos, side: int = 1):
    """True where the ball has wholly crossed the goal line of the goal at x = side*15,
    between the posts and below the bar (works on numpy or jax arrays, any leading shape)."""
    import jax.numpy as jnp

    x, y, z = ball_pos[..., 0], ball_pos[..., 1], ball_pos[..., 2]
    return ((side * x > HALF_LENGTH + BALL_RADIUS) & (jnp.abs(y) < GOAL_WIDTH / 2)
            & (z < GOAL_HEIGHT) & (side * x < HALF_LENGTH + GOAL_DEPTH))


# --------------------------------------------------------------------------------------
# beaming (placing robots and the ball)


def _set_poses(qpos, L, poses, joint_q, ball, z, xp):
    """qpos with robot r's torso at (x, y, z[r]) facing theta (rad about z), upright, its
    hinges at joint_q[r] (rad, JOINT order), and the ball at `ball` (x, y[, z])."""
    poses = xp.asarray(poses, dtype=float).reshape(L.n_robots, 3)
    z = xp.asarray(z, dtype=float).reshape(L.n_robots)
    root = xp.concatenate([poses[:, :2], z[:, None], yaw_quat(poses[:, 2])], -1)
    ra = L.root_qadr[:, None] + np.arange(7)[None]
    if xp is np:
        qpos = np.array(qpos, dtype=float)
        qpos[ra] = root
        if joint_q is not None:
            qpos[L.qadr] = np.asarray(joint_q, dtype=float).reshape(L.qadr.shape)
    else:
        qpos = qpos.at[ra].set(root)
        if joint_q is not None:
            qpos = qpos.at[L.qadr].set(xp.asarray(joint_q).reshape(L.qadr.shape))
    if ball is not None and L.has_ball:
        b = xp.asarray(ball, dtype=float)
        if b.shape[-1] == 2:
            b = xp.concatenate([b, xp.array([BALL_RADIUS])])
        bq = xp.concatenate([b, xp.array([1.0, 0.0, 0.0, 0.0])])
        sl = np.arange(L.ball_qadr, L.ball_qadr + 7)
        qpos = qpos.at[sl].set(bq) if xp is not np else _np_set(qpos, sl, bq)
    return qpos


def _np_set(a, idx, v):
    a[idx] = v
    return a


def _sole_min_z(geom_xpos, geom_xmat, geom_size, L):
    """(R,) lowest corner height of each robot's foot (and toe) boxes."""
    return sole_corners(geom_xpos, geom_xmat, geom_size, L)[..., 2].min(axis=-1)


def _level_quat(geom_xmat, L, xp):
    """(R, 4) rotation taking the mean sole normal of each robot onto world z."""
    mats = geom_xmat[L.foot_geoms].reshape(L.foot_geoms.shape + (3, 3))
    a = mats[..., :, 2].mean(1)  # (R, 3) mean foot z-axis
    a = a / xp.linalg.norm(a, axis=-1, keepdims=True)
    axis = xp.stack([a[:, 1], -a[:, 0], xp.zeros_like(a[:, 0])], -1)  # a x z
    s = xp.linalg.norm(axis, axis=-1)
    c = a[:, 2]
    ang = xp.arctan2(s, c)
    axis = axis / xp.maximum(s, 1e-12)[:, None]
    return xp.concatenate([xp.cos(ang / 2)[:, None], xp.sin(ang / 2)[:, None] * axis], -1)


def _apply_level(qpos, L, qcorr, xp):
    qa = L.root_qadr[:, None] + 3 + np.arange(4)[None]
    new = quat_mul(qcorr, qpos[qa])
    if xp is np:
        qpos = np.array(qpos)
        qpos[qa] = new
        return qpos
    return qpos.at[qa].set(new)


def beam(m, d, poses, joint_q=None, ball=None, z=None, clearance=0.0005, level=True):
    """MuJoCo C: place robots (and the ball) in `d` in place; zero velocities; mj_forward.

    poses: (n_robots, 3) x, y, theta (rad). joint_q: (n_robots, H) hinge angles (rad) or None
    (keep). level: tilt each torso so its soles are flat (a pose like the stand pose has the
    feet 5 deg toes-up under an upright torso). z: torso heights, or None to put each robot's
    lowest sole corner `clearance` above the floor (the rules' z = 0.4 is BEAM_HEIGHT)."""
    import mujoco

    from envs.nao.layout import layout

    L = layout(m)
    z0 = np.full(L.n_robots, 0.5) if z is None else z
    d.qpos[:] = _set_poses(d.qpos, L, poses, joint_q, ball, z0, np)
    d.qvel[:] = 0
    d.act[:] = 0
    d.ctrl[:] = 0
    if level:
        mujoco.mj_kinematics(m, d)
        d.qpos[:] = _apply_level(d.qpos, L, _level_quat(d.geom_xmat, L, np), np)
    if z is None:
        mujoco.mj_kinematics(m, d)
        low = _sole_min_z(d.geom_xpos, d.geom_xmat, m.geom_size, L)
        d.qpos[L.root_qadr + 2] += clearance - low
    mujoco.mj_forward(m, d)


def beam_mjx(m, d, poses, joint_q=None, ball=None, z=None, clearance=0.0005, level=True):
    """MJX (pure, jit/vmap-able): `beam` for an mjx.Data; returns the new data."""
    import jax.numpy as jnp
    from mujoco import mjx

    from envs.nao.layout import layout

    L = layout(m)
    z0 = jnp.full(L.n_robots, 0.5) if z is None else z
    qpos = _set_poses(d.qpos, L, poses, joint_q, ball, z0, jnp)
    d = d.replace(qpos=qpos, qvel=jnp.zeros_like(d.qvel), ctrl=jnp.zeros_like(d.ctrl),
                  act=jnp.zeros_like(d.act))
    if level:
        dk = mjx.kinematics(m, d)
        d = d.replace(qpos=_apply_level(d.qpos, L, _level_quat(dk.geom_xmat, L, jnp), jnp))
    if z is None:
        dk = mjx.kinematics(m, d)
        low = _sole_min_z(dk.geom_xpos, dk.geom_xmat, jnp.asarray(m.geom_size), L)
        d = d.replace(qpos=d.qpos.at[L.root_qadr + 2].add(clearance - low))
    return mjx.forward(m, d)
