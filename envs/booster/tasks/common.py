"""Shared machinery of the T1 training tasks: the MJX world, the per-cycle rollout under the
server's PD law, what the tasks measure, and the batched evaluation over scenarios.

One world per task kind and physics (``world``), built once per process from
``envs.booster.model.build_model("T1", mjx=True)`` (primitive colliders). A trial is one
``lax.scan`` over 20 ms agent cycles (``rollout``): the policy sees an :class:`Obs` (joint
angles and speeds, torso pose, gyro, a gravity accelerometer, the ball), returns an
``envs.booster.servo.MotorCommand``, and ``servo.cycle_mjx`` runs the four 5 ms steps. A
task's ``evaluate(theta, key, run=True)`` vmaps one trial over its scenarios and averages
(``mean_over_scenarios``); the optimiser vmaps that over the population, so a generation is
one jitted vmap(vmap(scan)) program. ``run`` False is the null policy through the same
compiled program.

Measurements: one definition each, shared by the MJX trials and the MuJoCo C replays
(``envs.booster.tasks.replay``). Standing is ``envs.booster.skills.standing`` itself
(:func:`standing` only renames the record's keys); the getup, kick and walk scores are the
Nao's ``envs.tasks.measure`` / ``envs.tasks.fitness`` functions applied to a T1 record (each
task module's ``score``), so a number means the same thing in training, on held-out
scenarios and in a MuJoCo C replay.
"""
from __future__ import annotations

import contextlib
import copy
import dataclasses
from typing import ClassVar
import functools
import io

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct

from envs.booster import constants as BC
from envs.booster import skills as CS
from envs.booster.servo import MotorCommand, cycle_mjx, joints
from envs.tasks.base import check_option_type

ROBOT = "T1"
CYCLE = 0.02  # s, one agent cycle
N_SUB = 4  # 5 ms physics steps per cycle
GRAVITY = 9.81


@dataclasses.dataclass(frozen=True)
class T1TaskConfig:
    """What every T1 task's config has: physics options (``envs.booster.model.BuildOptions``
    overrides, e.g. ``{"iterations": 2}``), completed by ``resolve()`` over the family's own
    ``PHYSICS_DEFAULTS`` (the getups need more solver iterations than the MJX default), and
    the model's randomisation per scenario (``perturbed_model``; 0: the model as built)."""

    PHYSICS_DEFAULTS: ClassVar[dict] = {}
    # options added after runs were recorded without them: the value that ran before
    LEGACY_OPTIONS: ClassVar[dict] = {"friction_noise": 0.0, "mass_noise": 0.0}
    physics: dict = dataclasses.field(default_factory=dict)
    friction_noise: float = 0.0  # every contact's sliding friction x uniform 1 +- this
    mass_noise: float = 0.0  # the torso's mass and inertia x uniform 1 +- this

    def resolve(self):
        for name in ("friction_noise", "mass_noise"):
            v = getattr(self, name)
            if not 0.0 <= v < 1.0:
                raise ValueError(f"{name} must be in [0, 1), got {v}")
        return dataclasses.replace(
            self, physics=resolve_physics({**self.PHYSICS_DEFAULTS, **dict(self.physics or {})}))


def resolve_physics(physics) -> dict:
    """The complete MJX physics options: BuildOptions' defaults (None -> the MJX values)
    with ``physics`` over them; an unknown option is a ValueError naming the known ones."""
    from envs.booster.model import BuildOptions

    physics = dict(physics or {})
    known = [f.name for f in dataclasses.fields(BuildOptions) if f.name != "ball_pos"]
    unknown = sorted(set(physics) - set(known))
    if unknown:
        raise ValueError(f"unknown physics option(s) {unknown}; known: {known}")
    full = {k: v for k, v in dataclasses.asdict(BuildOptions()).items() if k in known}
    full.update(iterations=4, ls_iterations=8, fluid=False, sensors=False,  # the MJX values
                self_collision=False)
    for key, value in physics.items():
        check_option_type(key, value, full[key])
    full.update(physics)
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in full.items()}


def world(with_ball: bool, physics=None):
    """(MjModel, mjx.Model) of the T1 on a floor (with the server's ball at (1, 0))."""
    full = resolve_physics(physics)
    return _world(with_ball, tuple(sorted(full.items())))


@functools.cache
def _world(with_ball, physics_items):
    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        from mujoco import mjx
    from envs.booster.model import build_model

    m = build_model(ROBOT, with_ball=with_ball, mjx=True, **dict(physics_items))
    return m, mjx.put_model(m)


@dataclasses.dataclass(frozen=True)
class Layout:
    """Where things sit in a T1 world (static ints and index arrays)."""

    J: object  # envs.booster.servo.Joints
    torso: int  # body id
    root_q: int  # qpos address of the torso's free joint
    root_v: int  # its qvel address
    ball_q: int  # qpos address of the ball's free joint (-1: no ball)
    ball_v: int  # its qvel address (-1: no ball)
    stand_q: np.ndarray  # qpos: stand pose, soles on the floor, at the origin heading +x
    stand_z: float  # torso height of that stand (envs.booster.skills.stand_height)

    @classmethod
    def of(cls, m):
        from envs.booster.model import TORSO

        torso = m.body(TORSO).id
        jnt = m.body_jntadr[torso]
        ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ball-root")
        return cls(joints(m, ROBOT), torso, int(m.jnt_qposadr[jnt]), int(m.jnt_dofadr[jnt]),
                   int(m.jnt_qposadr[ball]) if ball >= 0 else -1,
                   int(m.jnt_dofadr[ball]) if ball >= 0 else -1,
                   np.array(m.key("stand").qpos), CS.stand_height(ROBOT))


@struct.dataclass
class Obs:
    """What a policy sees each cycle (from the MJX state at the cycle's start)."""

    time: jax.Array  # s
    q: jax.Array  # (23,) joint angles, actuator order, rad
    dq: jax.Array  # (23,) rad/s
    torso_pos: jax.Array  # (3,) m
    torso_mat: jax.Array  # (3, 3) torso frame in the world
    gyro: jax.Array  # (3,) rad/s, torso frame
    accel: jax.Array  # (3,) m/s^2, torso frame: gravity only (the robot's own acceleration
    # is left out; the T1 walk set uses no accelerometer feedback)
    ball: jax.Array  # (3,) m (zeros without a ball)
    ball_vel: jax.Array  # (3,) m/s (zeros without a ball)


def observe(L: Layout, d) -> Obs:
    R = d.xmat[L.torso].reshape(3, 3)
    ball = d.qpos[L.ball_q:L.ball_q + 3] if L.ball_q >= 0 else jnp.zeros(3)
    ball_vel = d.qvel[L.ball_v:L.ball_v + 3] if L.ball_v >= 0 else jnp.zeros(3)
    return Obs(time=d.time, q=d.qpos[L.J.qadr], dq=d.qvel[L.J.dadr],
               torso_pos=d.xpos[L.torso], torso_mat=R,
               gyro=d.qvel[L.root_v + 3:L.root_v + 6],  # a free joint's: body frame
               accel=R.T @ jnp.array([0.0, 0.0, GRAVITY]), ball=ball, ball_vel=ball_vel)


def stand_gains():
    kp, kd = BC.stand_gains(ROBOT)
    return jnp.asarray(kp, jnp.float32), jnp.asarray(kd, jnp.float32)


def skill_command(target, scale, q, kp, kd) -> MotorCommand:
    """A skill cycle's command as ``envs.booster.skills.command``: the controller scale
    folded into the target (q + s (t - q)), gains kp, kd."""
    return MotorCommand(q=q + scale * (target - q), kp=kp, kd=kd)


def rollout(mx, L: Layout, d0, policy, ps0, n_cycles: int, record):
    """``n_cycles`` agent cycles from MJX data ``d0``: ``policy(obs, ps) -> (MotorCommand,
    ps)`` then four physics steps; ``record(obs_after, ps_after) -> {key: array}`` each cycle
    (the state at the cycle's end). Returns (the stacked record, leading axis cycles; the
    final policy state)."""

    def body(carry, _):
        d, ps = carry
        cmd, ps = policy(observe(L, d), ps)
        d = cycle_mjx(mx, d, cmd, L.J, N_SUB)
        return (d, ps), record(d, observe(L, d), ps)

    (_, ps), rec = jax.lax.scan(body, (d0, ps0), None, length=n_cycles)
    return rec, ps


NOISE_TAG = 0x4D4F44  # folded into a scenario's key for its model draws


def noise_factors(key, friction_noise: float, mass_noise: float):
    """(friction factor, torso mass factor) of one scenario: uniform in 1 +- each noise
    (exactly 1 where a noise is 0)."""
    kf, km = jax.random.split(key)
    f = jax.random.uniform(kf, (), minval=1.0 - friction_noise, maxval=1.0 + friction_noise)
    s = jax.random.uniform(km, (), minval=1.0 - mass_noise, maxval=1.0 + mass_noise)
    return f, s


def scenario_noise(key, cfg: T1TaskConfig):
    """``noise_factors`` of the scenario ``key`` with ``cfg``'s noise, drawn from a key
    folded from it (the start's own draws stay what they were without randomisation); the
    MuJoCo C replays take the same factors."""
    return noise_factors(jax.random.fold_in(key, NOISE_TAG), cfg.friction_noise,
                         cfg.mass_noise)


def perturbed_model(mx, L: Layout, friction, mass):
    """MJX model ``mx`` with every contact's sliding friction (the geoms' and the explicit
    pairs', which MJX's contacts use) times ``friction`` and the torso's mass and inertia
    times ``mass``. Derived constants (``body_invweight0``, which scales the contacts'
    softness) stay the built model's. Why: a getup tuned on one model flips between
    standing and falling under 5 % of friction or 2 % of torso mass in MuJoCo C
    (docs/league.md)."""
    return mx.replace(
        geom_friction=mx.geom_friction.at[:, 0].multiply(friction),
        pair_friction=mx.pair_friction.at[:, :2].multiply(friction),
        body_mass=mx.body_mass.at[L.torso].multiply(mass),
        body_inertia=mx.body_inertia.at[L.torso].multiply(mass))


def perturbed_model_c(m: mujoco.MjModel, friction: float, mass: float) -> mujoco.MjModel:
    """A copy of MuJoCo C model ``m`` changed as :func:`perturbed_model` changes the MJX
    one (C mixes a contact's friction from its geoms': scaling every geom scales it)."""
    from envs.booster.model import TORSO

    m = copy.deepcopy(m)
    m.geom_friction[:, 0] *= float(friction)
    m.pair_friction[:, :2] *= float(friction)
    torso = m.body(TORSO).id
    m.body_mass[torso] *= float(mass)
    m.body_inertia[torso] *= float(mass)
    return m


def scenario_model(mx, L: Layout, key, cfg: T1TaskConfig):
    """The MJX model of scenario ``key`` (domain randomisation, ``cfg.friction_noise`` /
    ``mass_noise``); ``mx`` itself where both are 0, so such a task draws nothing."""
    if not cfg.friction_noise and not cfg.mass_noise:
        return mx
    return perturbed_model(mx, L, *scenario_noise(key, cfg))


def forward(mx, qpos, qvel=None):
    """MJX data at ``qpos`` (and ``qvel``), kinematics and contacts computed."""
    from mujoco import mjx

    d = mjx.make_data(mx)
    d = d.replace(qpos=jnp.asarray(qpos, d.qpos.dtype))
    if qvel is not None:
        d = d.replace(qvel=jnp.asarray(qvel, d.qvel.dtype))
    return mjx.forward(mx, d)


def rolling_ball(m, speed: float) -> mujoco.MjData:
    """MuJoCo C data of a T1 world (either variant, with the ball) at its stand keyframe with
    the ball at (1, 0) rolling without slip along +x at ``speed`` m/s: the start of the
    sim-to-sim ball rolls (how far the ball travels with and without the air)."""
    from envs.booster.model import BALL

    L = Layout.of(m)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    r = float(m.geom_size[m.geom(BALL).id][0])
    d.qpos[L.ball_q:L.ball_q + 3] = [1.0, 0.0, r]
    d.qvel[L.ball_v:L.ball_v + 6] = [speed, 0, 0, 0, speed / r, 0]
    mujoco.mj_forward(m, d)
    return d


def ball_travel_c(m, speed: float, seconds: float) -> float:
    """How far (m, along +x) the :func:`rolling_ball` start's ball travels in ``seconds``
    of MuJoCo C on ``m``."""
    bq, d = Layout.of(m).ball_q, rolling_ball(m, speed)
    x0 = d.qpos[bq]
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
    return float(d.qpos[bq] - x0)


def yaw_quat(yaw):
    return jnp.array([jnp.cos(yaw / 2), 0.0, 0.0, jnp.sin(yaw / 2)])


def place(qpos, L: Layout, xy, yaw):
    """qpos with the robot's root at ``xy`` (height kept) heading ``yaw`` (its start quat is
    the stand's identity)."""
    q = qpos.at[L.root_q:L.root_q + 2].set(xy)
    return q.at[L.root_q + 3:L.root_q + 7].set(yaw_quat(yaw))


# --- measurements ------------------------------------------------------------------------
# A trial's record is a dict of arrays over its cycles (entry i: the state at the END of cycle
# i), keyed as ``envs.booster.skills.run_skill``'s traces (``up``: the torso z axis' vertical
# component, ``torso_pos``) and ``envs.tasks.measure``'s records (``standing``, ``fallen``,
# ``ball``, ``ball_vel``, ``ball_gap``). The tests below are applied to MJX records inside jit
# and to MuJoCo C traces alike (plain arrays, ``jnp`` ops).

FALLEN_UP = 0.5  # torso z axis' vertical component below this: fallen (60 deg of tilt)
FALLEN_HEIGHT = 0.5  # ... or the torso below this share of its stand height


def standing(rec):
    """(T,) bool, the getups' standing test: ``envs.booster.skills.standing`` itself (torso
    upright within UPRIGHT_DEG, torso above HEIGHT_FRACTION of the stand height)."""
    return CS.standing({"up": rec["up"], "torso_pos": rec["torso_pos"]}, ROBOT)


def fallen(rec):
    """(T,) bool, the kick's and the walk's fall test: the torso tilted past 60 deg or below
    half its stand height. Looser than :func:`standing` on purpose: a kick or a walk may lean
    and crouch without falling (the walk engine's stance is below 85 % of the stand)."""
    return (rec["up"] < FALLEN_UP) | (rec["torso_pos"][..., 2]
                                      < FALLEN_HEIGHT * CS.stand_height(ROBOT))


def body_record(obs: Obs) -> dict:
    """The per-cycle entries every T1 trial records (``up``, ``torso_pos``)."""
    return {"up": obs.torso_mat[2, 2], "torso_pos": obs.torso_pos}


# --- after a getup: the balanced crouch ---------------------------------------------------

def forward_tilt(R, xp=np):
    """Sine of the torso's forward lean (negative: leaning back) from its world frame ``R``
    (3, 3): the z axis' horizontal component along the heading (the x axis on the floor)."""
    hx, hy = R[0, 0], R[1, 0]
    return (R[0, 2] * hx + R[1, 2] * hy) / (xp.sqrt(hx * hx + hy * hy) + 1e-9)


def _crouch_and_ankles():
    acts = BC.actuators(ROBOT)
    crouch, ankles = np.zeros(len(acts)), np.zeros(len(acts))
    for side in "lr":  # hip pitch - c, knee + 2 c, ankle pitch - c: trunk upright, soles flat
        crouch[[acts.index(side + "le1"), acts.index(side + "le4"), acts.index(side + "le5")]] = (
            -1.0, 2.0, -1.0)
        ankles[acts.index(side + "le5")] = 1.0
    return crouch, ankles


CROUCH_DIRECTION, ANKLE_PITCH = _crouch_and_ankles()


def after_skill_targets(stand_q, crouch_deg, lean_gain, rate_gain, R, pitch_rate, xp=np):
    """Joint targets once a getup has ended: the stand ``stand_q`` (actuator order) crouched
    by ``crouch_deg``, the ankle pitch targets moved against the lean by ``lean_gain`` rad
    per rad of forward lean plus ``rate_gain`` rad per rad/s of pitch rate (the torso's
    ``R`` and body-frame y rate). All zero: ``stand_q`` exactly. Why: on the plain stand
    every T1 back getup rose and then toppled in MuJoCo C (results/t1_getups_gpu)."""
    lean = xp.arcsin(xp.clip(forward_tilt(R, xp), -1.0, 1.0))
    return (stand_q + (crouch_deg * np.pi / 180.0) * CROUCH_DIRECTION
            + ANKLE_PITCH * (lean_gain * lean + rate_gain * pitch_rate))


def after_skill_command_c(sim, crouch_deg: float, lean_gain: float, rate_gain: float):
    """:func:`after_skill_targets` as a MuJoCo C ``MotorCommand`` for ``sim``
    (``envs.booster.sim.CSim``) in its present state, with the stand's gains: the C
    replays' and the gap tool's after-getup stand."""
    from envs.booster.servo import stand_command

    stand = stand_command(sim.robot)
    root_v = int(sim.m.jnt_dofadr[sim.m.body(sim.torso).jntadr[0]])
    return stand.replace(q=after_skill_targets(
        stand.q, crouch_deg, lean_gain, rate_gain, sim.d.xmat[sim.torso].reshape(3, 3),
        sim.d.qvel[root_v + 4]))


# --- distances between the ball and the robot's colliders --------------------------------

@dataclasses.dataclass(frozen=True)
class BallGap:
    """Least distance (m) from the ball's surface to the robot's colliders (boxes, spheres,
    capsules): negative when they overlap."""

    geoms: np.ndarray
    types: np.ndarray
    sizes: np.ndarray
    radius: float

    @classmethod
    def of(cls, m):
        from envs.booster.model import BALL, robot_colliders

        ids = np.array(robot_colliders(m))
        ok = {int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_SPHERE),
              int(mujoco.mjtGeom.mjGEOM_CAPSULE)}
        bad = [int(t) for t in m.geom_type[ids] if int(t) not in ok]
        if bad:
            raise ValueError(f"colliders of types {bad}: only boxes, spheres and capsules "
                             "(build the model with mjx=True)")
        return cls(ids, np.array(m.geom_type[ids]), np.array(m.geom_size[ids]),
                   float(m.geom_size[m.geom(BALL).id][0]))

    def __call__(self, geom_xpos, geom_xmat, ball):
        p = geom_xpos[self.geoms]
        R = geom_xmat[self.geoms].reshape(-1, 3, 3)
        x = jnp.einsum("gji,gj->gi", R, ball[None] - p)  # ball centre in each geom's frame
        s = jnp.asarray(self.sizes)
        box = jnp.linalg.norm(x - jnp.clip(x, -s, s), axis=-1)
        sphere = jnp.linalg.norm(x, axis=-1) - s[:, 0]
        axis = x.at[:, 2].set(x[:, 2] - jnp.clip(x[:, 2], -s[:, 1], s[:, 1]))
        capsule = jnp.linalg.norm(axis, axis=-1) - s[:, 0]
        t = jnp.asarray(self.types)
        d = jnp.where(t == int(mujoco.mjtGeom.mjGEOM_BOX), box,
                      jnp.where(t == int(mujoco.mjtGeom.mjGEOM_SPHERE), sphere, capsule))
        return jnp.min(d) - self.radius


# --- evaluation ----------------------------------------------------------------------------

def mean_over_scenarios(one, n_scenarios: int):
    """``evaluate(theta, key, run=True)`` from ``one(theta, key, run) -> (f, metrics)`` of a
    scenario: vmapped over ``n_scenarios`` keys split from ``key``, averaged, plus the
    scenarios' ``fitness_min`` / ``fitness_max``."""

    def evaluate(theta, key, run=True):
        keys = jax.random.split(key, n_scenarios)
        f, met = jax.vmap(one, in_axes=(None, 0, None))(theta, keys, jnp.asarray(run, bool))
        out = {k: jnp.mean(jnp.asarray(v, jnp.float32)) for k, v in met.items()}
        out["fitness_min"], out["fitness_max"] = jnp.min(f), jnp.max(f)
        return jnp.mean(f), out

    return evaluate


def check_block(curriculum, block: str, n: int, what: str) -> slice:
    """The registry slice of ``block``, which must hold ``n`` parameters (``what``'s)."""
    sl = curriculum.registry.block_slice(block)
    if sl.stop - sl.start != n:
        raise ValueError(f"block {block!r} has {sl.stop - sl.start} parameters, {what} {n}")
    return sl
