"""The Nao in MJX behind brax's environment interface, on the Sprint objective: walk straight
ahead for 10 s from a stop, falls penalised (the OLL article's Appendix C.2 forward walk, the
``forward10`` walk course of ``configs/courses``). A baseline for brax's PPO (issue 19 item
4) on the same world, servo and measurement as the CMA-ES walk tasks.

World and stepping are the walk tasks': ``envs.tasks.common.world`` (our model builder,
``BuildOptions`` defaults, so MJX's constraint solve uses ``envs.nao.solver``'s exact line
search as the walk tasks do), one env step = one 20 ms agent cycle of ``envs.rollout.step_cycle``
(the release's P(D) law to a velocity command, the velocity servo, 4 physics substeps, the
containment of exploded worlds). Start: as ``envs.tasks.goto`` (the walk course tasks): the
robot at the field centre (position +-``xy_noise``, heading +-``heading_noise_deg``) in the
walk engine's standing pose after standing ``settle`` s. The settle is simulated once, in
MuJoCo C at the origin, and ``reset`` moves that state rigidly to the drawn pose (the flat
floor makes the two the same start up to rounding), so ``reset`` compiles no physics scan.

Action (22 numbers in [-1, 1], brax's tanh-squashed policy output): joint-angle targets
``stand + action_scale * a`` (rad, JOINT order; the servo clips them to the joint ranges).
The null action (zeros) holds the standing pose: the walk tasks' null policy.

Reward per step: the torso's gain toward a target 10 m straight ahead of the start pose in
that step (m; ``dist_before - dist_after``), minus ``FALL_PENALTY`` = 5 (the course's
Fall) in the step the robot falls (``envs.nao.obs.fallen``, as the course record); a fall or a
diverged world ends the episode. Summed over an episode that ends at ``episode_seconds``
without a fall, the return telescopes to the distance gained toward the target, which is the
course score of ``forward10`` (``envs.tasks.course.score_leg``) up to its 5 mm dead band on
gains and its extrapolation for a target reached early (10 m in 10 s, never near); with a
fall, the return is the gain up to the fall minus 5, where the course (and the CMA-ES walking
agent, which gets up and walks on) also counts the gain after it. ``train.evaluate_policy``
scores a policy with the course measurement itself.

Observation (``OBS_SIZE`` = 83, heading-free: everything in the torso's or the heading's
frame): joint angles minus the stand pose (22), joint velocities x 0.1 (22), gyro (3),
gravity direction in the torso frame (3), accelerometer / g (3), torso velocity in the
heading frame (3, ground truth), torso height (1), foot forces / robot weight (2), the last
action (22), bearing of the target in the heading frame (cos, sin) (2).

Per-episode state lives in the pipeline state (``envs.rollout.WorldState.policy_state``),
which brax's ``AutoResetWrapper`` restores at a reset; ``state.info`` is not restored there.
"""
from __future__ import annotations

import contextlib
import dataclasses
import io
import math

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

with contextlib.redirect_stdout(io.StringIO()):  # mujoco.mjx prints "Failed to import warp"
    from brax.envs.base import Env, State

from envs.tasks.course import FALL_PENALTY
from envs.tasks.walking import WalkTaskConfig

CYCLE = 0.02  # s, one env step (envs.rollout.CYCLE)
SPRINT_TARGET = 10.0  # m straight ahead: the forward10 course's target
OBS_SIZE = 83  # with the 22 hinges of types 0-3


def obs_size(n_hinges: int) -> int:
    """Observation length: three per-hinge parts (angles, velocities, last action) and 17
    numbers of the torso, feet and target."""
    return 3 * n_hinges + 17


@dataclasses.dataclass(frozen=True)
class SprintEnvConfig:
    """Typed defaults of the env; start distribution and settle are the walk tasks'."""

    body_type: int = 0
    physics: dict = dataclasses.field(default_factory=dict)  # BuildOptions overrides
    episode_seconds: float = 10.0  # the Sprint objective's 10 s
    settle: float = WalkTaskConfig.settle  # s standing in the stand pose before the episode
    heading_noise_deg: float = WalkTaskConfig.heading_noise_deg
    xy_noise: float = WalkTaskConfig.xy_noise
    action_scale: float = 0.5  # rad of target offset per unit action
    fall_penalty: float = FALL_PENALTY
    healthy_reward: float = 0.0  # per step while not fallen (0: the objective as it is)

    def resolve(self) -> SprintEnvConfig:
        from envs.tasks.base import resolve_physics

        if self.body_type not in range(5):
            raise ValueError(f"body_type must be 0-4, got {self.body_type}")
        for name in ("episode_seconds", "action_scale"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        for name in ("settle", "heading_noise_deg", "xy_noise", "fall_penalty"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if round(self.episode_seconds / CYCLE) < 1:
            raise ValueError("episode_seconds must be at least one 20 ms cycle")
        return dataclasses.replace(self, physics=resolve_physics(self.physics))

    @property
    def episode_length(self) -> int:
        """Env steps (20 ms cycles) per episode."""
        return round(self.episode_seconds / CYCLE)

    @property
    def settle_cycles(self) -> int:
        return round(self.settle / CYCLE)


@struct.dataclass
class EpisodeState:
    """What an episode carries beyond the physics (reset with the pipeline state)."""

    start: jax.Array  # (3,) beam pose x, y, heading
    target: jax.Array  # (2,) world xy of the sprint target
    last_action: jax.Array  # (H,)


def _hold(params, obs, ps):
    """The rollout policy of one env step: the targets are passed in as ``params``."""
    return params, ps


class NaoSprintEnv(Env):
    """brax ``Env`` (``reset(rng) -> State``, ``step(state, action) -> State``,
    ``observation_size``, ``action_size``, ``backend``) of one Nao on the Sprint objective."""

    def __init__(self, config: SprintEnvConfig | None = None):
        from mujoco import mjx

        from envs import walk as W
        from envs.nao.layout import layout
        from envs.rollout import substeps
        from envs.tasks import common
        from envs.tasks.walking import stand_pose

        self.config = cfg = (config or SprintEnvConfig()).resolve()
        self.m, self.mx = common.world(cfg.body_type, 1, False, cfg.physics)
        self.L = layout(self.m)
        self.n_sub = substeps(self.mx)
        self.d0 = mjx.make_data(self.mx)
        eng = W.WalkEngine.from_model(self.m, cfg.body_type)
        self.stand = jnp.asarray(stand_pose(eng, W.load_walk_params(cfg.body_type)), jnp.float32)
        self.weight = float(self.m.body_subtreemass[int(self.L.torso_body[0])]) * 9.81
        self._n_act = int(self.L.n_hinges)
        self._q0, self._v0, self._e0 = self._settled()

    # -- brax Env interface -------------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return obs_size(self._n_act)

    @property
    def action_size(self) -> int:
        return self._n_act

    @property
    def backend(self) -> str:
        return "mjx"

    @property
    def unwrapped(self):
        return self

    @property
    def dt(self) -> float:
        return CYCLE

    @property
    def episode_length(self) -> int:
        return self.config.episode_length

    def start_pose(self, rng):
        """(x, y, heading) of a start: the walk tasks' distribution (``WalkParts.start_pose``)."""
        cfg = self.config
        k1, k2 = jax.random.split(rng)
        xy = jax.random.uniform(k1, (2,), minval=-cfg.xy_noise, maxval=cfg.xy_noise)
        h = math.radians(cfg.heading_noise_deg)
        yaw = jax.random.uniform(k2, (), minval=-h, maxval=h)
        return jnp.concatenate([xy, yaw[None]])

    def _settled(self):
        """(qpos, qvel, e_prev) of the robot beamed at the origin, heading 0, in the stand
        pose and held there for ``settle`` s: MuJoCo C (``envs.nao.sim.CSim``, the same servo
        and physics step), once per env."""
        from envs.nao.sim import CSim

        sim = CSim(self.m)
        sim.beam(np.zeros((1, 3)), np.asarray(self.stand)[None])
        for _ in range(self.config.settle_cycles):
            sim.step(np.asarray(self.stand))
        return (np.asarray(sim.d.qpos, np.float32), np.asarray(sim.d.qvel, np.float32),
                np.asarray(sim.e_prev, np.float32))

    def reset(self, rng):
        """A standing start: the settled stand state moved rigidly to a pose drawn from the
        walk tasks' start distribution (the flat floor makes the physics invariant under the
        move). The target lies 10 m ahead of that pose, as ``forward10``'s in the course
        tasks (``envs.tasks.course.to_world``)."""
        from mujoco import mjx

        from envs.rollout import init_state
        from envs.tasks.common import place_robot

        pose = self.start_pose(rng)
        ra, rd = int(self.L.root_qadr[0]), int(self.L.root_dadr[0])
        qpos = place_robot(jnp.asarray(self._q0), ra, pose[:2], pose[2])
        c, s = jnp.cos(pose[2]), jnp.sin(pose[2])
        v = jnp.asarray(self._v0)
        lin = v[rd:rd + 3]  # world-frame linear velocity turns with the robot (the angular
        # velocity of a free joint is in the body frame and does not)
        qvel = v.at[rd:rd + 2].set(jnp.stack([c * lin[0] - s * lin[1], s * lin[0] + c * lin[1]]))
        d = mjx.forward(self.mx, self.d0.replace(qpos=qpos, qvel=qvel))
        target = pose[:2] + SPRINT_TARGET * jnp.stack([c, s])
        ep = EpisodeState(start=pose, target=target, last_action=jnp.zeros(self._n_act))
        ws = init_state(self.mx, d, ep)
        ws = ws.replace(e_prev=jnp.asarray(self._e0).reshape(ws.e_prev.shape))
        zero = jnp.zeros(())
        return State(pipeline_state=ws, obs=self._obs(ws), reward=zero, done=zero,
                     metrics={"progress": zero, "fell": zero}, info={})

    def step(self, state, action):
        from envs.nao.obs import fallen
        from envs.rollout import step_cycle

        ws = state.pipeline_state
        a = jnp.clip(jnp.nan_to_num(action), -1.0, 1.0)
        targets = self.stand + self.config.action_scale * a
        ep = ws.policy_state
        before = jnp.linalg.norm(ws.obs.torso_pos[:2] - ep.target)
        nw = step_cycle(self.mx, _hold, targets, ws, n_substeps=self.n_sub)
        nw = nw.replace(policy_state=ep.replace(last_action=a))
        after = jnp.linalg.norm(nw.obs.torso_pos[:2] - ep.target)
        progress = before - after
        down = fallen(nw.obs) | nw.metrics.diverged
        fell = fallen(nw.obs) & (state.done == 0)  # the first fall of the episode
        cfg = self.config
        reward = (progress - cfg.fall_penalty * fell
                  + cfg.healthy_reward * (~down).astype(jnp.float32))
        # an episode ended by a fall stays done (brax resets it; stepping on, as the
        # evaluation does, scores progress but no second penalty)
        done = jnp.maximum(state.done, down.astype(jnp.float32))
        # keep every key a wrapper added (brax's EvalWrapper adds "reward")
        metrics = {**state.metrics, "progress": progress, "fell": fell.astype(jnp.float32)}
        return state.replace(pipeline_state=nw, obs=self._obs(nw), reward=reward, done=done,
                             metrics=metrics)

    # -- observation ----------------------------------------------------------------------
    def _obs(self, ws):
        from envs.nao.obs import gravity_in_torso

        o, ep = ws.obs, ws.policy_state
        fwd = _heading(o.torso_quat)
        c, s = jnp.cos(fwd), jnp.sin(fwd)
        rot = jnp.array([[c, s], [-s, c]])  # world -> heading frame (xy)
        v = o.torso_vel
        v_h = jnp.concatenate([rot @ v[:2], v[2:3]])
        to_t = rot @ (ep.target - o.torso_pos[:2])
        bearing = to_t / jnp.maximum(jnp.linalg.norm(to_t), 1e-6)
        parts = [o.q - self.stand, 0.1 * o.qd, o.gyro, gravity_in_torso(o.torso_quat) / 9.81,
                 o.accel / 9.81, v_h, o.torso_pos[2:3], o.foot_force / self.weight,
                 ep.last_action, bearing]
        return jnp.concatenate([jnp.ravel(p).astype(jnp.float32) for p in parts])


def _heading(quat):
    """Yaw (rad) of the torso's forward axis projected on the floor."""
    from envs.nao.geometry import torso_axes

    fwd, _, _ = torso_axes(quat)
    return jnp.arctan2(fwd[..., 1], fwd[..., 0])


def null_policy_return(env: NaoSprintEnv, rng, steps: int | None = None) -> dict:
    """Return and fall of the null action (zeros: hold the stand pose) for ``steps``
    (default: one episode) from ``env.reset(rng)``; one world, jitted. For tests and docs."""
    n = steps or env.episode_length
    zeros = jnp.zeros(env.action_size)

    @jax.jit
    def run(rng):
        st = env.reset(rng)

        def body(s, _):
            s = env.step(s, zeros)
            return s, (s.reward, s.done)

        _, (r, d) = jax.lax.scan(body, st, None, length=n)
        return jnp.sum(r), jnp.max(d)

    ret, done = run(rng)
    return {"return": float(ret), "done": bool(np.asarray(done) > 0)}
