"""The T1's getup primitives, t1_getup_front and t1_getup_back (the OLL article's
GetUp_*_Primitive on the Booster T1), one declaration each.

Trial (the fall simulated inside it, a fresh start per scenario, as
``envs.booster.skills.lie_down`` does in MuJoCo C): the robot stands in its stand pose,
soles on the floor, at a random heading and +-``xy_noise`` m, joints noised by
``joint_noise_deg``; its torso is given a pitch rate in ``pitch_rate`` (rad/s, forward for
the front getup, backward for the back getup) and a roll rate in ``roll_rate``, and it falls
under the limp stand pose (stand gains x ``fall_kp_scale`` / ``fall_kd_scale``).

- the getup skill starts at the first cycle after ``min_fall`` s at which the torso turns
  slower than ``still_rate`` rad/s, at the latest at ``max_fall`` s, from the joint angles of
  that moment (stand gains, controller scales folded into the targets as
  ``envs.booster.skills.command``); after the skill the robot holds the stand crouched by
  ``after_crouch_deg`` with the ankle pitch targets moved against the torso's lean
  (``common.after_skill_targets``: on the plain stand every getup rose and toppled).
- fitness: the Nao's GetUp_*_Primitive fitness (``envs.tasks.fitness.getup`` of
  ``envs.tasks.measure.getup``): minus the time not standing over the ``window`` s that
  open at the skill's start, standing being ``envs.booster.skills.standing`` (torso upright
  within 30 deg, above 85 % of its stand height); never standing in the window scores
  ``-window``, the failure value. A trial in which the robot is not lying (torso z axis
  below 0.5 of vertical, ``envs.booster.skills.lie_down``'s test) when the skill starts is a
  failed trial for every candidate alike. :func:`score` is that measurement, shared with the
  MuJoCo C replays (``envs.booster.tasks.replay``: ``getup`` from ``lie_down``'s fall,
  ``getup_task`` from this task's own scenarios, trial for trial, as the task's
  ``info["replay_c"](theta, key, null=False)``; ``info["replay_c_population"]`` for a
  population on the same scenarios).

The null policy holds that after-skill stand (stand gains) after the fall and runs no skill.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar

import jax
import jax.numpy as jnp

from envs.booster.servo import MotorCommand
from envs.booster.tasks import common, replay
from envs.tasks import fitness, measure
from oll import tasks

LYING_UP = 0.5  # |torso z axis' vertical component| below this: lying (lie_down's test)
WINDOW = 6.0  # s from the skill's start (a T1 getup keyframe skill runs about 3 s)


def score(standing, start, window: float):
    """(fitness, measurements) of one getup trial from its (T,) ``standing`` record (cycle
    ends, 20 ms apart) and the skill's ``start`` (s; negative: the robot was not lying, a
    failed trial): ``envs.tasks.measure.getup`` and ``envs.tasks.fitness.getup``, as the
    Nao's getups. Pure ``jnp``: MJX trials and MuJoCo C traces alike."""
    m = measure.getup({"standing": standing}, start, window)
    return fitness.getup(m["time_not_standing"]), m


@dataclasses.dataclass(frozen=True)
class T1GetupConfig(common.T1TaskConfig):
    # MJX at its default 4 / 8 solver iterations loses a lying T1's state (non-finite, the
    # torso thrown to 1.7 m) in the back getup; at 20 / 20 it follows MuJoCo C (torso peak
    # 0.88 m against 0.80 m, score -5.78 against -5.70: docs/league.md, the gap table).
    # A getup folds the limbs against each other and the torso, and its throw flies through
    # the server's air: without self-collision and air MJX's getups part from C's (a getup
    # learned without them stood in no C replay; with them the C search's back candidate
    # gets up at C's 2.12 s: docs/league.md, "The getups on a GPU"). Of the 120 contact
    # slots that brings, at most 16 were touching at a cycle's end in the getups' trials:
    # keeping the 48 deepest halves a step's time. 30 line-search iterations: at 20 the C
    # search's back candidate fell back after getting up (task score -4.90 against C's
    # -2.10), at 30 it stays up as at C's 100 / 50 (-2.50)
    PHYSICS_DEFAULTS: ClassVar[dict] = {"iterations": 20, "ls_iterations": 30,
                                        "self_collision": True, "fluid": True,
                                        "mjx_max_contacts": 48}
    # each scenario's model randomised (common.perturbed_model): in MuJoCo C a getup
    # tuned on the server's model flips between standing and falling on 5-8 of 32 falls
    # under 5 % more or less friction or 2 % more torso mass (docs/league.md)
    friction_noise: float = 0.1
    mass_noise: float = 0.05
    # after the skill (and in the null policy): the stand crouched by after_crouch_deg, the
    # ankle pitch targets moved against the torso's lean (common.after_skill_targets). On
    # the plain stand (all 0) every back getup rose and then toppled in MuJoCo C: the best
    # learned one stayed up in 6 of 32 trials; with (20, 1, 0.05) in 17, and in 23 of 32
    # other trials (results/t1_getups_gpu/README.md)
    after_crouch_deg: float = 20.0
    after_lean_gain: float = 1.0  # rad of ankle pitch per rad of forward lean
    after_rate_gain: float = 0.05  # rad per rad/s of pitch rate
    LEGACY_OPTIONS: ClassVar[dict] = {**common.T1TaskConfig.LEGACY_OPTIONS,
                                      "after_crouch_deg": 0.0, "after_lean_gain": 0.0,
                                      "after_rate_gain": 0.0}
    face_down: bool = True
    skill: str = "t1_getup_front"  # library skill (envs/skills/library/<skill>.skl)
    block: str = ""  # registry block of its parameters ("" = the skill's name)
    window: float = WINDOW  # s scored from the skill's start
    min_fall: float = 1.0  # s: the skill starts no earlier ...
    max_fall: float = 2.0  # s: ... and no later than this after the push
    still_rate: float = 0.5  # rad/s: ... at the first cycle the torso turns slower
    pitch_rate: tuple[float, float] = (1.5, 3.0)  # rad/s, uniform (lie_down pushes at 2)
    roll_rate: tuple[float, float] = (-0.8, 0.8)  # rad/s, uniform
    xy_noise: float = 0.05  # m, uniform +-
    joint_noise_deg: float = 2.0  # Gaussian sigma
    fall_kp_scale: float = 0.2  # the limp pose of lie_down
    fall_kd_scale: float = 0.5

    def resolve(self):
        if not 0.0 <= self.min_fall <= self.max_fall:
            raise ValueError(f"need 0 <= min_fall <= max_fall, got {self.min_fall}, "
                             f"{self.max_fall}")
        for name in ("pitch_rate", "roll_rate"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name} must be (low, high) with low <= high")
        if self.window <= 0:
            raise ValueError(f"window must be > 0, got {self.window}")
        if not 0.0 <= self.after_crouch_deg <= 30.0:
            raise ValueError(f"after_crouch_deg must be in [0, 30] (deg), got "
                             f"{self.after_crouch_deg}")
        for name in ("after_lean_gain", "after_rate_gain"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)}")
        return dataclasses.replace(super().resolve(), block=self.block or self.skill)

    def skill_blocks(self) -> dict:
        """{registry block: library skill providing it}."""
        return {self.block or self.skill: self.skill}

    @property
    def failure(self) -> float:
        return -self.window


def declare_getup(name: str, **defaults):
    cfg = T1GetupConfig(**defaults)
    tasks.declare(name, cfg, build_getup, failure=cfg.failure)


def build_getup(curriculum, layer, cfg: T1GetupConfig):
    from envs.skills import engine
    from envs.skills.compiler import load_skill

    sk = load_skill(cfg.skill, robot=common.ROBOT)
    sl = common.check_block(curriculum, cfg.block, sk.n_params, f"skill {cfg.skill!r}")
    m, mx = common.world(False, cfg.physics)
    L = common.Layout.of(m)
    kp, kd = common.stand_gains()
    stand = jnp.asarray(L.stand_q[L.J.qadr], jnp.float32)
    stand_q = jnp.asarray(L.stand_q, jnp.float32)
    n_start = len(L.J.qadr)
    n_fall, n_min = round(cfg.max_fall / common.CYCLE), round(cfg.min_fall / common.CYCLE)
    n_cycles = n_fall + round(cfg.window / common.CYCLE)  # the whole window after any start
    sign = 1.0 if cfg.face_down else -1.0
    jn = math.radians(cfg.joint_noise_deg)

    def sample_start(key):
        """(qpos, qvel) of one scenario: the stand, placed and noised, pushed."""
        k = jax.random.split(key, 5)
        xy = jax.random.uniform(k[0], (2,), minval=-cfg.xy_noise, maxval=cfg.xy_noise)
        yaw = jax.random.uniform(k[1], (), minval=-math.pi, maxval=math.pi)
        q = common.place(stand_q, L, xy, yaw).at[L.J.qadr].add(
            jn * jax.random.normal(k[2], (n_start,)))
        pitch = jax.random.uniform(k[3], (), minval=cfg.pitch_rate[0], maxval=cfg.pitch_rate[1])
        roll = jax.random.uniform(k[4], (), minval=cfg.roll_rate[0], maxval=cfg.roll_rate[1])
        v = jnp.zeros(mx.nv).at[L.root_v + 4].set(sign * pitch).at[L.root_v + 3].set(roll)
        return q, v

    def policy(obs, ps):
        cyc, started, run, st = ps["cycle"], ps["started"], ps["run"], ps["skill"]
        still = jnp.linalg.norm(obs.gyro) < cfg.still_rate
        begin = ~started & (((cyc >= n_min) & still) | (cyc >= n_fall))
        fresh = engine.init(sk, ps["theta"], obs.q)
        st = jax.tree.map(lambda a, b: jnp.where(begin, a, b), fresh, st)
        started = started | begin
        active = started & run & ~st.done
        new, tgt, scl = engine.step(st)
        st = jax.tree.map(lambda a, b: jnp.where(active, a, b), new, st)
        skill_cmd = common.skill_command(tgt, scl, obs.q, kp, kd)
        stand_cmd = MotorCommand(q=common.after_skill_targets(
            stand, cfg.after_crouch_deg, cfg.after_lean_gain, cfg.after_rate_gain,
            obs.torso_mat, obs.gyro[1], jnp), kp=kp, kd=kd)
        limp = MotorCommand(q=stand, kp=kp * cfg.fall_kp_scale, kd=kd * cfg.fall_kd_scale)
        pick = jnp.where(active, 1, jnp.where(started, 0, 2))
        cmd = jax.tree.map(lambda a, b, c: jnp.where(pick == 1, a, jnp.where(pick == 0, b, c)),
                           skill_cmd, stand_cmd, limp)
        up = obs.torso_mat[2, 2]
        ps = dict(ps, cycle=cyc + 1, started=started, skill=st,
                  start=jnp.where(begin, cyc, ps["start"]),
                  lying=jnp.where(begin, jnp.abs(up) < LYING_UP, ps["lying"]))
        return cmd, ps

    def record(d, obs, ps):
        return common.body_record(obs)

    def one(theta, key, run):
        q, v = sample_start(key)
        mxs = common.scenario_model(mx, L, key, cfg)
        th = theta[sl]
        ps = {"cycle": jnp.int32(0), "started": jnp.bool_(False), "run": run,
              "skill": engine.init(sk, th, stand), "theta": th, "start": jnp.int32(n_fall),
              "lying": jnp.bool_(False)}
        d0 = common.forward(mxs, q, v)
        rec, ps = common.rollout(mxs, L, d0, policy, ps, n_cycles, record)
        start = jnp.where(ps["lying"], ps["start"] * common.CYCLE, -1.0)
        f, mm = score(common.standing(rec), start, cfg.window)
        return f, {"time_not_standing": mm["time_not_standing"],
                   "standing_at_end": mm["standing_at_end"], "lying_at_start": ps["lying"],
                   "skill_start": ps["start"] * common.CYCLE}

    ev = common.mean_over_scenarios(one, layer.budget.scenarios)
    replay_c = functools.partial(replay.getup_task, cfg, sample_start, sl,
                                 n_scenarios=layer.budget.scenarios)
    replay_c_population = functools.partial(replay.getup_task_population, cfg, sample_start,
                                            sl, n_scenarios=layer.budget.scenarios)
    return tasks.Task(layer.task, ev, layer.budget.scenarios,
                      {"skill": cfg.skill, "robot": common.ROBOT, "cycles": n_cycles,
                       "failure": cfg.failure, "sample_start": sample_start, "world": (m, mx),
                       "replay_c": replay_c, "replay_c_population": replay_c_population})


declare_getup("t1_getup_front", face_down=True, skill="t1_getup_front")
declare_getup("t1_getup_back", face_down=False, skill="t1_getup_back")
