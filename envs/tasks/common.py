"""Shared machinery of the skill training tasks: one MJX world per task and physics, the
skill policy (hold, trigger, skill; a null-policy switch), per-cycle recording and the
batched evaluation over scenarios.

A task's ``evaluate(theta, key[, run])`` (one candidate, all its scenarios) is pure and
jittable: it reads the skill's parameters from ``theta`` through the registry, samples
``n_scenarios`` start states from ``key`` (``envs.tasks.starts``), runs every scenario as one
``rollout_world`` under ``vmap``, and averages the per-scenario fitness. The optimiser vmaps
it over the population, so a generation is one vmap(vmap(scan)) program.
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

from envs.nao.geometry import quat_mul, yaw_quat
from envs.nao.obs import accel_fallen
from envs.rollout import CYCLE, JointCommand, init_state, rollout_world, substeps
from envs.skills import engine

BEAM_XY_NOISE = 0.05  # m, the server's beam noise (since 2015)
BEAM_YAW_NOISE = math.radians(10.0)


def world(body_type: int = 0, n_robots: int = 1, with_ball: bool = True, physics=None):
    """(MjModel, mjx.Model) of the task world, built once per process and kind.

    ``physics``: overrides of ``envs.nao.model.BuildOptions`` (e.g. ``{"iterations": 1}``, the
    speed/accuracy choices of docs/benchmarks.md), given to a task as
    ``task_options.physics``; an unknown option raises ``ValueError`` naming the known ones.
    A resolved (complete) option dict builds the same model as its overrides alone.
    """
    from envs.nao.model import BuildOptions
    from envs.tasks.base import resolve_physics

    full = resolve_physics(physics)
    default = dataclasses.asdict(BuildOptions())
    over = {k: v for k, v in full.items() if v != default[k]}
    return _world(body_type, n_robots, with_ball, tuple(sorted(over.items())))


@functools.cache
def _world(body_type, n_robots, with_ball, physics_items):
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        from mujoco import mjx
    from envs.nao import build_model

    m = build_model(body_type, n_robots=n_robots, with_ball=with_ball, **dict(physics_items))
    return m, mjx.put_model(m)


def place_robot(qpos, root_qadr: int, xy, yaw):
    """Move a robot rigidly: its root rotated by ``yaw`` about z (around the origin, where the
    pool state stands) and translated to ``xy``. Joint angles are unchanged."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    p = qpos[root_qadr:root_qadr + 3]
    new_p = jnp.array([c * p[0] - s * p[1] + xy[0], s * p[0] + c * p[1] + xy[1], p[2]])
    q = quat_mul(yaw_quat(yaw), qpos[root_qadr + 3:root_qadr + 7])
    return qpos.at[root_qadr:root_qadr + 3].set(new_p).at[root_qadr + 3:root_qadr + 7].set(q)


FALL_SMOOTHING = 0.9  # the release's fall detector: accel_s <- K accel_s + (1 - K) accel
STAND_ACCEL = (0.0, 0.0, 9.81)  # what the smoothed accelerometer reads standing


@struct.dataclass
class SkillPolicyState:
    """A trial's policy: hold ``hold`` until the skill's trigger, then run the skill.

    Kicks: the skill starts at the first cycle whose start time is at or after
    ``start_time``. Getups (``on_fall``): the agent detects the fall as the release's agent
    does, on its accelerometer smoothed with ``FALL_SMOOTHING`` (``accel``, starting at the
    standing reading) passing ``envs.nao.obs.accel_fallen``'s thresholds (about 0.28 s after a robot
    lands flat); that opens the scoring window (``detected``). The skill then starts at the
    first cycle the torso turns slower than ``still_rate`` rad/s, or ``max_wait`` s after the
    detection, from the joint angles of that moment. ``run`` False is the null policy: the
    detection still happens, but the hold pose is commanded throughout."""

    skill: engine.SkillState
    start_time: jax.Array  # s
    hold: jax.Array  # (H,) rad
    on_fall: jax.Array = False
    started: jax.Array = False
    run: jax.Array = True
    accel: jax.Array = STAND_ACCEL  # (3,) smoothed accelerometer, m/s^2
    detected: jax.Array = False
    detect_time: jax.Array = -1.0  # s
    still_rate: jax.Array = 0.5  # rad/s
    max_wait: jax.Array = 1.0  # s


def policy_state(skill, start_time, hold, on_fall=False, still_rate=0.5, max_wait=1.0):
    """A fresh :class:`SkillPolicyState` (every leaf an array, as ``lax.scan`` needs)."""
    f = jnp.float32
    return SkillPolicyState(skill, f(start_time), hold, jnp.bool_(on_fall), jnp.bool_(False),
                            jnp.bool_(True), jnp.asarray(STAND_ACCEL, f), jnp.bool_(False),
                            f(-1.0), f(still_rate), f(max_wait))


def restart(st: engine.SkillState, q) -> engine.SkillState:
    """The skill state ``st`` (tables from its parameters) started afresh from angles ``q``."""
    t, s = engine._apply(q, jnp.ones_like(q), st.abs_mask[0], st.values[0], st.scale_mask[0],
                         st.scale_values[0], st.lo, st.hi)
    return st._replace(keyframe=jnp.int32(0), elapsed=jnp.float32(0.0), done=jnp.bool_(False),
                       targets=t, scales=s)


def skill_policy(params, obs, ps: SkillPolicyState):
    """Hold a pose until the trigger, then run the keyframe skill (pure; vmap-safe)."""
    accel = FALL_SMOOTHING * ps.accel + (1.0 - FALL_SMOOTHING) * obs.accel.reshape(3)
    new_fall = ps.on_fall & ~ps.detected & accel_fallen(accel)
    detected = ps.detected | new_fall
    detect_time = jnp.where(new_fall, obs.time, ps.detect_time)
    still = jnp.linalg.norm(obs.gyro.reshape(3)) < ps.still_rate
    trigger = (obs.time >= ps.start_time - 1e-6) | (
        detected & (still | (obs.time - detect_time >= ps.max_wait - 1e-6)))
    begin = trigger & ~ps.started
    skill = jax.tree.map(lambda a, b: jnp.where(begin, a, b), restart(ps.skill, obs.q), ps.skill)
    started = ps.started | trigger
    active = started & ps.run
    st, targets, scales = engine.step(skill)
    st = jax.tree.map(lambda new, old: jnp.where(active, new, old), st, skill)
    targets = jnp.where(active, targets, ps.hold)
    scales = jnp.where(active, scales, jnp.ones_like(scales))
    return JointCommand(targets, scales), ps.replace(skill=st, started=started, accel=accel,
                                                     detected=detected,
                                                     detect_time=detect_time)


@dataclasses.dataclass(frozen=True)
class BallGap:
    """Distance (m) between the ball's surface and the nearest robot collider (boxes,
    spheres, capsules), from geom poses: negative when they overlap."""

    geoms: np.ndarray  # robot collider geom ids
    types: np.ndarray
    sizes: np.ndarray  # (G, 3)
    ball_radius: float

    @classmethod
    def of(cls, m: mujoco.MjModel, robot: int | None = None):
        """The gap to every robot's colliders, or to robot ``robot``'s alone (several robots
        in one world: ``envs.nao.layout`` order)."""
        ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
        # the ball's pair partners that belong to a robot (not the floor or goal: world body)
        ids = sorted({int(g) for a, b in zip(m.pair_geom1, m.pair_geom2)
                      for g in (a, b) if ball in (a, b) and g != ball
                      and m.geom_bodyid[g] != 0})
        if robot is not None:
            ids = [g for g in ids if g in set(robot_geoms(m, robot))]
        if not ids:
            raise ValueError("model has no ball-robot contact pairs")
        return cls(np.array(ids), np.array(m.geom_type[ids]), np.array(m.geom_size[ids]),
                   float(m.geom_size[ball][0]))

    def __call__(self, geom_xpos, geom_xmat, ball_pos):
        d = point_distances(self.geoms, self.types, self.sizes, geom_xpos, geom_xmat,
                            jnp.asarray(ball_pos)[None])
        return jnp.min(d) - self.ball_radius


def robot_geoms(m: mujoco.MjModel, robot: int) -> list:
    """Ids of the geoms of robot ``robot`` (its torso's body tree) that are in any contact
    pair (floor, ball, robot-robot bumpers)."""
    from envs.nao.layout import layout

    torso = int(layout(m).torso_body[robot])
    paired = {int(g) for g in np.concatenate([m.pair_geom1, m.pair_geom2])}
    return sorted(g for g in paired if int(m.body_rootid[m.geom_bodyid[g]]) == torso)


def point_distances(geoms, types, sizes, geom_xpos, geom_xmat, points):
    """(P,) distance (m) from each of ``points`` (P, 3) to the nearest of the boxes, spheres
    and capsules ``geoms`` (0 inside a box, negative inside a sphere or capsule)."""
    p = geom_xpos[geoms]
    R = geom_xmat[geoms].reshape(-1, 3, 3)
    local = jnp.einsum("gji,pgj->pgi", R, points[:, None, :] - p[None])  # in each geom frame
    size = jnp.asarray(sizes)
    box = jnp.linalg.norm(local - jnp.clip(local, -size, size), axis=-1)
    sphere = jnp.linalg.norm(local, axis=-1) - size[:, 0]
    seg = local.at[..., 2].set(local[..., 2] - jnp.clip(local[..., 2], -size[:, 1], size[:, 1]))
    capsule = jnp.linalg.norm(seg, axis=-1) - size[:, 0]
    t = jnp.asarray(types)
    d = jnp.where(t == int(mujoco.mjtGeom.mjGEOM_BOX), box,
                  jnp.where(t == int(mujoco.mjtGeom.mjGEOM_SPHERE), sphere, capsule))
    return jnp.min(d, axis=-1)


def _surface_samples(gtype: int, size, spacing: float):
    """(K, 3) points in a geom's frame and (K,) radii that cover its surface: a box's surface
    grid, a capsule's axis (radius r), a sphere's centre (radius r)."""
    if gtype == int(mujoco.mjtGeom.mjGEOM_BOX):
        axes = [np.linspace(-s, s, max(2, int(np.ceil(2 * s / spacing)) + 1)) for s in size]
        g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        on = np.any(np.isclose(np.abs(g), np.asarray(size)[None]), axis=1)
        return g[on], np.zeros(int(on.sum()))
    if gtype == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return np.zeros((1, 3)), np.array([size[0]])
    n = max(2, int(np.ceil(2 * size[1] / spacing)) + 1)
    z = np.linspace(-size[1], size[1], n)
    return np.stack([np.zeros(n), np.zeros(n), z], -1), np.full(n, size[0])


@dataclasses.dataclass(frozen=True)
class RobotGap:
    """Least distance (m) between the colliders of two robots ``a`` and ``b`` of one world
    (boxes, spheres, capsules; negative or 0 when they touch), from geom poses.

    Each robot's surfaces are sampled every ``spacing`` m and measured against the other's
    exact shapes, both ways, so the true gap is at least the returned one minus
    ``spacing / sqrt(2)`` (a crossing between samples is missed by at most that)."""

    a: tuple  # (geoms, types, sizes, sample geom index, sample points, sample radii)
    b: tuple
    spacing: float

    @classmethod
    def of(cls, m: mujoco.MjModel, a: int = 0, b: int = 1, spacing: float = 0.02):
        def side(robot):
            ids = np.array(robot_geoms(m, robot))
            sg, sp, sr = [], [], []
            for g in ids:
                pts, rad = _surface_samples(int(m.geom_type[g]), m.geom_size[g], spacing)
                sg.append(np.full(len(pts), g)), sp.append(pts), sr.append(rad)
            return (ids, np.array(m.geom_type[ids]), np.array(m.geom_size[ids]),
                    np.concatenate(sg), np.concatenate(sp), np.concatenate(sr))

        return cls(side(a), side(b), spacing)

    @staticmethod
    def _samples(s, geom_xpos, geom_xmat):
        g, pts = s[3], jnp.asarray(s[4])
        R = geom_xmat[g].reshape(-1, 3, 3)
        return geom_xpos[g] + jnp.einsum("kij,kj->ki", R, pts)

    def __call__(self, geom_xpos, geom_xmat):
        ab = point_distances(*self.b[:3], geom_xpos, geom_xmat,
                             self._samples(self.a, geom_xpos, geom_xmat)) - self.a[5]
        ba = point_distances(*self.a[:3], geom_xpos, geom_xmat,
                             self._samples(self.b, geom_xpos, geom_xmat)) - self.b[5]
        return jnp.minimum(jnp.min(ab), jnp.min(ba))


@dataclasses.dataclass(frozen=True)
class Recorder:
    """What a task records every cycle: the record keys of ``envs.tasks.measure`` (kept
    small: scalars and the ball's position), plus ``started`` (the skill runs)
    and ``detected`` (a getup's fall detection)."""

    ball_gap: BallGap | None
    ball_qadr: int

    def __call__(self, s):
        from envs.nao.obs import fallen
        from envs.skills.fall import standing

        o = s.obs
        rec = {"standing": standing(o.torso_quat, o.torso_pos[..., 2]),
               "fallen": fallen(o), "time": s.time}
        if isinstance(s.policy_state, SkillPolicyState):
            rec["started"] = jnp.asarray(s.policy_state.started, bool)
            rec["detected"] = jnp.asarray(s.policy_state.detected, bool)
        if self.ball_qadr >= 0:
            rec["ball"] = o.ball_pos
            rec["ball_vel"] = o.ball_vel
            if self.ball_gap is not None:
                rec["ball_gap"] = self.ball_gap(s.data.geom_xpos, s.data.geom_xmat, o.ball_pos)
        return rec


def trigger_time(rec, key="started"):
    """Start time (s) of the cycle in which ``key`` (``started``: the skill; ``detected``: the
    fall detection) first held (-1 if never)."""
    on = rec[key]
    return jnp.where(jnp.any(on), rec["time"][jnp.argmax(on)] - CYCLE, -1.0)


def scenario_keys(key, n):
    return jax.random.split(key, n)


def mean_over_scenarios(one: Callable, n_scenarios: int):
    """``evaluate(theta, key, run=True)`` from ``one(theta, key, run) -> (f, metrics)`` of one
    scenario: vmapped over ``n_scenarios`` keys from ``key``, fitness and metrics averaged,
    plus the scenarios' ``fitness_min`` and ``fitness_max``."""

    def evaluate(theta, key, run=True):
        f, met = jax.vmap(one, in_axes=(None, 0, None))(
            theta, scenario_keys(key, n_scenarios), jnp.asarray(run, bool))
        out = {k: jnp.mean(v) for k, v in met.items()}
        out["fitness_min"], out["fitness_max"] = jnp.min(f), jnp.max(f)
        return jnp.mean(f), out

    return evaluate


def make_evaluator(mx, n_cycles: int, start_fn: Callable, fitness_fn: Callable,
                   recorder: Recorder, n_scenarios: int, scenarios_fn: Callable | None = None):
    """``evaluate(theta, key, run=True)``: start states from ``start_fn(theta, scenario) ->
    (data, policy_state)`` per scenario, a rollout each, ``fitness_fn(traj, theta) -> (f,
    metrics)`` per scenario, averaged over scenarios (plus the scenarios' ``fitness_min`` and
    ``fitness_max``). The scenarios are ``scenarios_fn(key, n_scenarios)``, a pytree with a
    leading axis of ``n_scenarios`` (default: that many keys split from ``key``). ``run``
    False evaluates the null policy (hold the start pose, run no skill) through the same
    compiled program when it is passed as an array."""
    scenarios_fn = scenarios_fn or scenario_keys
    n_sub = substeps(mx)

    def one(theta, key, run):
        data, ps = start_fn(theta, key)
        ps = ps.replace(run=jnp.asarray(run, bool))
        s0 = init_state(mx, data, ps)
        _, traj = rollout_world(mx, skill_policy, None, s0, n_cycles, record=recorder,
                                n_substeps=n_sub)
        return fitness_fn(traj, theta)

    def evaluate(theta, key, run=True):
        f, m = jax.vmap(one, in_axes=(None, 0, None))(theta, scenarios_fn(key, n_scenarios),
                                                      run)
        m = jax.tree.map(jnp.mean, m)
        return jnp.mean(f), {**m, "fitness_min": jnp.min(f), "fitness_max": jnp.max(f)}

    return evaluate
