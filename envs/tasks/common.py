"""Shared machinery of the skill training tasks: one MJX world per task, start-state pools,
a skill policy, per-cycle recording and the batched evaluation over scenarios.

A task's ``evaluate(theta, key)`` (one candidate, all its scenarios) is pure and jittable:
it reads the skill's parameters from ``theta`` through the registry, samples ``n_scenarios``
start states from ``key`` (server-like beam noise around pre-settled poses), runs every
scenario as one ``rollout_world`` under ``vmap``, and averages the per-scenario fitness. The
optimiser vmaps it over the population, so a generation is one vmap(vmap(scan)) program.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct

from envs.rollout import JointCommand, init_state, rollout_world, substeps
from envs.skills import engine

BEAM_XY_NOISE = 0.05  # m, the server's beam noise (since 2015)
BEAM_YAW_NOISE = math.radians(10.0)


def world(body_type: int = 0, n_robots: int = 1, with_ball: bool = True, physics=None):
    """(MjModel, mjx.Model) of the task world, built once per process and kind.

    ``physics``: overrides of ``envs.nao.model.BuildOptions`` (e.g. ``{"iterations": 1}``, the
    speed/accuracy choices of docs/benchmarks.md), given to a task as
    ``task_options.physics``; an unknown option raises ``ValueError`` naming the known ones.
    """
    from envs.nao.model import BuildOptions

    physics = dict(physics or {})
    known = {f.name for f in dataclasses.fields(BuildOptions)}
    unknown = sorted(set(physics) - known)
    if unknown:
        raise ValueError(f"unknown physics option(s) {unknown}; known: {sorted(known)}")
    return _world(body_type, n_robots, with_ball, tuple(sorted(physics.items())))


@functools.cache
def _world(body_type, n_robots, with_ball, physics_items):
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        from mujoco import mjx
    from envs.nao import build_model

    m = build_model(body_type, n_robots=n_robots, with_ball=with_ball, **dict(physics_items))
    return m, mjx.put_model(m)


def yaw_quat(yaw):
    """Rotation by ``yaw`` about z (wxyz), the field module's beam convention."""
    from envs.field import _yaw_quat

    return _yaw_quat(yaw, jnp)


def quat_mul(a, b):
    w1, x1, y1, z1 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    w2, x2, y2, z2 = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return jnp.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                      w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2],
                     -1)


def place_robot(qpos, root_qadr: int, xy, yaw):
    """Move a robot rigidly: its root rotated by ``yaw`` about z (around the origin, where the
    pool state stands) and translated to ``xy``. Joint angles are unchanged."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    p = qpos[root_qadr:root_qadr + 3]
    new_p = jnp.array([c * p[0] - s * p[1] + xy[0], s * p[0] + c * p[1] + xy[1], p[2]])
    q = quat_mul(yaw_quat(yaw), qpos[root_qadr + 3:root_qadr + 7])
    return qpos.at[root_qadr:root_qadr + 3].set(new_p).at[root_qadr + 3:root_qadr + 7].set(q)


@struct.dataclass
class SkillPolicyState:
    skill: engine.SkillState
    start_time: jax.Array  # s: the skill starts here; before it the hold pose is commanded
    hold: jax.Array  # (H,) rad


def skill_policy(params, obs, ps: SkillPolicyState):
    """Hold a pose until ``start_time``, then run the keyframe skill (pure; vmap-safe)."""
    started = obs.time >= ps.start_time - 1e-6
    st, targets, scales = engine.step(ps.skill)
    st = jax.tree.map(lambda new, old: jnp.where(started, new, old), st, ps.skill)
    targets = jnp.where(started, targets, ps.hold)
    scales = jnp.where(started, scales, jnp.ones_like(scales))
    return JointCommand(targets, scales), ps.replace(skill=st)


@dataclasses.dataclass(frozen=True)
class BallGap:
    """Distance (m) between the ball's surface and the nearest robot collider (boxes,
    spheres, capsules), from geom poses: negative when they overlap."""

    geoms: np.ndarray  # robot collider geom ids
    types: np.ndarray
    sizes: np.ndarray  # (G, 3)
    ball_radius: float

    @classmethod
    def of(cls, m: mujoco.MjModel):
        ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
        # the ball's pair partners that belong to a robot (not the floor or goal: world body)
        ids = sorted({int(g) for a, b in zip(m.pair_geom1, m.pair_geom2)
                      for g in (a, b) if ball in (a, b) and g != ball
                      and m.geom_bodyid[g] != 0})
        if not ids:
            raise ValueError("model has no ball-robot contact pairs")
        return cls(np.array(ids), np.array(m.geom_type[ids]), np.array(m.geom_size[ids]),
                   float(m.geom_size[ball][0]))

    def __call__(self, geom_xpos, geom_xmat, ball_pos):
        p = geom_xpos[self.geoms]
        R = geom_xmat[self.geoms].reshape(-1, 3, 3)
        local = jnp.einsum("gji,gj->gi", R, ball_pos - p)  # ball centre in each geom frame
        size = jnp.asarray(self.sizes)
        box = jnp.linalg.norm(local - jnp.clip(local, -size, size), axis=-1)
        sphere = jnp.linalg.norm(local, axis=-1) - size[:, 0]
        seg = local.at[:, 2].set(local[:, 2] - jnp.clip(local[:, 2], -size[:, 1], size[:, 1]))
        capsule = jnp.linalg.norm(seg, axis=-1) - size[:, 0]
        t = jnp.asarray(self.types)
        d = jnp.where(t == int(mujoco.mjtGeom.mjGEOM_BOX), box,
                      jnp.where(t == int(mujoco.mjtGeom.mjGEOM_SPHERE), sphere, capsule))
        return jnp.min(d) - self.ball_radius


@dataclasses.dataclass(frozen=True)
class Recorder:
    """What a task records every cycle (kept small: scalars and the ball's position)."""

    ball_gap: BallGap | None
    ball_qadr: int

    def __call__(self, s):
        from envs.skills.fall import standing

        o = s.obs
        rec = {"standing": standing(o.torso_quat, o.torso_pos[..., 2]),
               "fallen": _fallen(o), "time": s.time}
        if self.ball_qadr >= 0:
            rec["ball"] = o.ball_pos
            rec["ball_vel"] = o.ball_vel
            if self.ball_gap is not None:
                rec["ball_gap"] = self.ball_gap(s.data.geom_xpos, s.data.geom_xmat, o.ball_pos)
        return rec


def _fallen(o):
    from envs.nao.obs import fallen

    return fallen(o)


def scenario_keys(key, n):
    return jax.random.split(key, n)


def make_evaluator(mx, n_cycles: int, start_fn: Callable, fitness_fn: Callable,
                   recorder: Recorder, n_scenarios: int):
    """``evaluate(theta, key)``: start states from ``start_fn(theta, key) -> (data,
    policy_state)`` per scenario, a rollout each, ``fitness_fn(traj, theta) -> (f, metrics)``
    per scenario, averaged over scenarios."""
    n_sub = substeps(mx)

    def one(theta, key):
        data, ps = start_fn(theta, key)
        s0 = init_state(mx, data, ps)
        _, traj = rollout_world(mx, skill_policy, None, s0, n_cycles, record=recorder,
                                n_substeps=n_sub)
        return fitness_fn(traj, theta)

    def evaluate(theta, key):
        f, m = jax.vmap(one, in_axes=(None, 0))(theta, scenario_keys(key, n_scenarios))
        return jnp.mean(f), jax.tree.map(jnp.mean, m)

    return evaluate

