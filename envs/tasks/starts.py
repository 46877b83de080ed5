"""Start states of the skill tasks, sampled per scenario from a key (pure and jittable).

Every start is physically valid by construction:

- kicks (:func:`behind_ball`): the settled stand pose is placed at the skill's offset from
  the ball plus the server's beam noise, then pushed straight back (along the line from the
  ball to the robot) by the least distance, found by bisection, that leaves every robot
  collider ``clearance`` clear of the ball; no start touches or overlaps the ball;
- getups (:func:`pushed` / :func:`placed_lying`): the fall is simulated inside the trial. A
  standing robot is tipped over its support edge (a rigid rotation of the whole standing
  robot, ``speed`` rad/s about the horizontal axis normal to the push direction, pivoting on
  the sole corners furthest along it), or the robot is placed lying face down / up with its
  lowest collider 2 mm above the floor, a random heading and a random tilt, or a stored
  mid-stride walking state (``envs.tasks.walking_falls``) is placed (:func:`place_state`)
  and tipped over on top of its own motion.
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from envs.nao.geometry import quat_mul, quat_to_mat, yaw_quat
from envs.tasks import common

LYING_CLEARANCE = 0.002  # m above the floor


def mjx():
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        from mujoco import mjx as m
    return m


def kinematics(mx, qpos):
    """mjx.Data with ``qpos`` (zero velocities) and its geom poses."""
    d = mjx().make_data(mx)
    d = d.replace(qpos=qpos, qvel=jnp.zeros_like(d.qvel))
    return mjx().kinematics(mx, d)


def forward(mx, qpos, qvel=None):
    """A forwarded mjx.Data at ``qpos`` / ``qvel`` (the start of a trial)."""
    d = mjx().make_data(mx)
    d = d.replace(qpos=qpos, qvel=jnp.zeros_like(d.qvel) if qvel is None else qvel)
    return mjx().forward(mx, d)


# ----------------------------------------------------------------------------------------
# Kicks
# ----------------------------------------------------------------------------------------


def push_clear(gap: common.BallGap, geom_xpos, geom_xmat, ball, direction, clearance,
               reach: float = 1.0, iters: int = 24):
    """Distance (m, >= 0) to translate the robot along the horizontal unit ``direction`` so
    that its gap to the ball is at least ``clearance``: 0 if it already is, else the upper
    end of a bisection on [0, reach], which always satisfies the clearance (``reach`` is
    beyond the robot's size), whether or not the gap grows monotonically."""
    step = jnp.concatenate([direction, jnp.zeros(1)])

    def g(s):
        return gap(geom_xpos + s * step, geom_xmat, ball)

    return bisect_clear(g, clearance, reach, iters)


def bisect_clear(g, clearance, reach: float = 1.0, iters: int = 24):
    """The least shift s in [0, ``reach``] with ``g(s) >= clearance`` (0 if ``g(0)`` already
    is), by bisection: the upper end, which always satisfies it when ``g(reach)`` does."""

    def body(_, lohi):
        lo, hi = lohi
        mid = 0.5 * (lo + hi)
        ok = g(mid) >= clearance
        return jnp.where(ok, lo, mid), jnp.where(ok, mid, hi)

    _, hi = jax.lax.fori_loop(0, iters, body, (jnp.float32(0.0), jnp.float32(reach)))
    return jnp.where(g(0.0) >= clearance, 0.0, hi)


def behind_ball(mx, gap: common.BallGap, stand_q, root: int, qadr, ball_qadr: int, ball0,
                offset, key, xy_noise: float, yaw_noise: float, joint_noise: float,
                clearance: float, max_x: float | None = None):
    """(qpos, gap at the start): the stand pose at ``offset`` (x, y, yaw) from the ball with
    uniform beam noise and Gaussian joint noise, pushed back until ``clearance`` clear.
    ``max_x``: the beam's x (after the noise) clamped to at most this, as the server keeps
    a beam in the robot's own half (x <= 0).
    In a world of several robots, ``root``/``qadr`` pick the robot that is placed, ``gap``
    must be that robot's (``BallGap.of(m, robot)``) and ``stand_q`` is the whole world's
    qpos, its other robots left where they are."""
    k1, k2, k3 = jax.random.split(key, 3)
    xy = ball0[:2] + offset[:2] + jax.random.uniform(k1, (2,), minval=-xy_noise,
                                                     maxval=xy_noise)
    if max_x is not None:
        xy = xy.at[0].set(jnp.minimum(xy[0], max_x))
    yaw = offset[2] + jax.random.uniform(k2, (), minval=-yaw_noise, maxval=yaw_noise)
    q = common.place_robot(stand_q, root, xy, yaw)
    q = q.at[qadr].add(joint_noise * jax.random.normal(k3, qadr.shape))
    q = q.at[ball_qadr:ball_qadr + 3].set(ball0).at[ball_qadr + 3:ball_qadr + 7].set(
        jnp.array([1.0, 0, 0, 0]))
    d = kinematics(mx, q)
    away = q[root:root + 2] - ball0[:2]
    n = jnp.linalg.norm(away)
    back = -jnp.array([jnp.cos(yaw), jnp.sin(yaw)])
    direction = jnp.where(n > 1e-3, away / jnp.maximum(n, 1e-9), back)
    s = push_clear(gap, d.geom_xpos, d.geom_xmat, ball0, direction, clearance)
    q = q.at[root:root + 2].add(s * direction)
    g = gap(d.geom_xpos + s * jnp.concatenate([direction, jnp.zeros(1)]), d.geom_xmat, ball0)
    return q, g


def rotate_offset(offset, bearing):
    """A ball offset (x, y, yaw) of a skill learned facing +x, turned by ``bearing`` (rad)
    about the ball: the same stance relative to the ball, approached from another side."""
    c, s = jnp.cos(bearing), jnp.sin(bearing)
    return jnp.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1],
                      offset[2] + bearing])


def kickoff_pair(mx, gaps, robot_gap: common.RobotGap, stand_q, roots, qadrs, ball_qadr: int,
                 ball0, offsets, key, xy_noise: float, yaw_noise: float, joint_noise: float,
                 clearance: float, robot_clearance: float, reach: float = 1.0,
                 max_x: float | None = 0.0):
    """(qpos, (2,) gaps to the ball, gap between the robots) of a two-robot kickoff start.

    Robot 1 (the kicker) is placed first, robot 0 (the toucher) next, each as
    :func:`behind_ball` (its offset, beam noise, joint noise, the beam kept in the own half
    (torso x <= ``max_x``, the server's rule; the ball is at the centre spot), pushed back
    from the ball until ``clearance`` clear). Then the toucher is pushed further straight
    away from the ball until the robots' colliders are ``robot_clearance`` apart
    (``common.RobotGap``); moving away from the ball keeps it clear of the ball (and, the
    ball at x = 0, in the own half)."""
    k0, k1 = jax.random.split(key)
    q, _ = behind_ball(mx, gaps[1], stand_q, roots[1], qadrs[1], ball_qadr, ball0, offsets[1],
                       k1, xy_noise, yaw_noise, joint_noise, clearance, max_x)
    q, _ = behind_ball(mx, gaps[0], q, roots[0], qadrs[0], ball_qadr, ball0, offsets[0], k0,
                       xy_noise, yaw_noise, joint_noise, clearance, max_x)
    d = kinematics(mx, q)
    r0 = roots[0]
    away = q[r0:r0 + 2] - ball0[:2]
    direction = away / jnp.maximum(jnp.linalg.norm(away), 1e-9)
    step = jnp.concatenate([direction, jnp.zeros(1)])
    mine = jnp.zeros(d.geom_xpos.shape[0]).at[jnp.asarray(robot_gap.a[0])].set(1.0)[:, None]

    def g(s):
        return robot_gap(d.geom_xpos + s * mine * step, d.geom_xmat)

    s = bisect_clear(g, robot_clearance, reach)
    q = q.at[r0:r0 + 2].add(s * direction)
    d = kinematics(mx, q)
    ball_gaps = jnp.stack([gp(d.geom_xpos, d.geom_xmat, ball0) for gp in gaps])
    return q, ball_gaps, robot_gap(d.geom_xpos, d.geom_xmat)


# ----------------------------------------------------------------------------------------
# Getups
# ----------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Colliders:
    """The robot's collider geoms (boxes, spheres, capsules) and its sole boxes."""

    geoms: np.ndarray
    types: np.ndarray
    sizes: np.ndarray
    soles: np.ndarray  # foot (and toe) box geom ids
    sole_sizes: np.ndarray

    @classmethod
    def of(cls, m: mujoco.MjModel):
        from envs.nao.layout import layout
        from envs.skills.fall import robot_collider_geoms

        ids = np.array(robot_collider_geoms(m))
        L = layout(m)
        soles = np.concatenate([np.asarray(L.foot_geoms).reshape(-1),
                                np.asarray(L.toe_geoms).reshape(-1)])
        soles = soles[soles >= 0]
        return cls(ids, np.array(m.geom_type[ids]), np.array(m.geom_size[ids]), soles,
                   np.array(m.geom_size[soles]))

    def lowest(self, geom_xpos, geom_xmat):
        """Lowest world z of any collider (``envs.nao.geometry.lowest_z``)."""
        from envs.nao.geometry import lowest_z

        sizes = jnp.zeros((int(self.geoms.max()) + 1, 3)).at[self.geoms].set(self.sizes)
        types = np.zeros(int(self.geoms.max()) + 1, int)
        types[self.geoms] = self.types
        return lowest_z(geom_xpos, geom_xmat, sizes, types, self.geoms)

    def sole_corners(self, geom_xpos, geom_xmat):
        """(N, 3) world corners of the sole boxes (``envs.nao.geometry.box_corners``)."""
        from envs.nao.geometry import box_corners

        sizes = jnp.zeros((int(self.soles.max()) + 1, 3)).at[self.soles].set(self.sole_sizes)
        return box_corners(geom_xpos, geom_xmat, sizes, self.soles).reshape(-1, 3)


def tipping_velocity(cols: Colliders, d, root: int, root_dof: int, qvel,
                     heading, speed):
    """qvel of a standing robot tipping as one rigid body over its support edge in the
    horizontal direction ``heading`` (rad, world) at ``speed`` rad/s."""
    u = jnp.array([jnp.cos(heading), jnp.sin(heading), 0.0])
    c = cols.sole_corners(d.geom_xpos, d.geom_xmat)
    low = c[:, 2] < jnp.min(c[:, 2]) + 0.005
    proj = jnp.where(low, c @ u, -jnp.inf)
    edge = low & (proj > jnp.max(proj) - 0.01)
    pivot = jnp.sum(jnp.where(edge[:, None], c, 0.0), 0) / jnp.maximum(jnp.sum(edge), 1)
    pivot = pivot.at[2].set(jnp.min(c[:, 2]))
    w = speed * jnp.cross(jnp.array([0.0, 0.0, 1.0]), u)  # world frame: tips the top along u
    p = d.qpos[root:root + 3]
    q = d.qpos[root + 3:root + 7]
    Rr = quat_to_mat(q / jnp.linalg.norm(q))
    return qvel.at[root_dof:root_dof + 3].set(jnp.cross(w, p - pivot)).at[
        root_dof + 3:root_dof + 6].set(Rr.T @ w)  # free joint: angular velocity in body frame


def place_state(qpos, qvel, root: int, root_dof: int, xy, yaw):
    """A heading-relative state (root at x = y = 0, yaw 0) moved to ``xy`` and turned by
    ``yaw``: the root pose and its world-frame linear velocity turn together (the free
    joint's angular velocity is in the body frame)."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    v = qvel[root_dof:root_dof + 2]
    qvel = qvel.at[root_dof:root_dof + 2].set(jnp.array([c * v[0] - s * v[1],
                                                         s * v[0] + c * v[1]]))
    return common.place_robot(qpos, root, xy, yaw), qvel


def _axis_quat(axis, angle):
    return jnp.concatenate([jnp.cos(angle / 2)[None], jnp.sin(angle / 2) * jnp.asarray(axis)])


def lying_quat(face_down: bool, yaw, tilt_pitch, tilt_roll):
    """Torso orientation lying face down / up after heading ``yaw``, tilted by small extra
    pitch and roll (rad)."""
    pitch = (math.pi / 2 if face_down else -math.pi / 2) + tilt_pitch
    q = quat_mul(yaw_quat(yaw), _axis_quat(jnp.array([0.0, 1.0, 0.0]), pitch))
    return quat_mul(q, _axis_quat(jnp.array([1.0, 0.0, 0.0]), tilt_roll))


def placed_lying(mx, cols: Colliders, base_q, root: int, qadr, lying_pose, face_down: bool,
                 xy, yaw, tilt_pitch, tilt_roll, joint_noise_q):
    """qpos of a robot placed lying (face down / up), lowest collider 2 mm above the floor."""
    q = base_q.at[root:root + 3].set(jnp.array([xy[0], xy[1], 0.3]))
    q = q.at[root + 3:root + 7].set(lying_quat(face_down, yaw, tilt_pitch, tilt_roll))
    q = q.at[qadr].set(lying_pose + joint_noise_q)
    d = kinematics(mx, q)
    return q.at[root + 2].add(LYING_CLEARANCE - cols.lowest(d.geom_xpos, d.geom_xmat))
