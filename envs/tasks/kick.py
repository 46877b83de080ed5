"""The kick primitives of the OLL article's Appendix A, one declaration each:
KickOff_Touch (L1.3), KickOff_Kick (L1.4), Kick_Fast (L1.5), Kick_Long (L2.3), Kick_High
(L3.2), Kick_Low (L3.3).

Trial: the settled stand pose is placed at the skill's learned (x, y[, theta]) offset from a
motionless ball at the centre spot, plus the server's beam noise (+-5 cm, +-10 deg) and 1 deg
joint noise, then pushed back until every collider is ``clearance`` (1.5 cm) clear of the
ball (``envs.tasks.starts.behind_ball``). It holds that pose for ``settle`` s, runs the kick
and is scored ``seconds`` s after the kick started by its Appendix A formula over
``envs.tasks.measure.kick``. A gap below 1 cm at or before the kick's start voids the trial
(fitness -1), so no start can touch the ball.

Adding a kick = its skill files (``envs/skills/library``) + one ``declare_kick`` line.
"""
from __future__ import annotations

import dataclasses
import math

import jax.numpy as jnp
import numpy as np

from envs import field
from envs.rollout import CYCLE
from envs.tasks import common, measure, starts
from envs.tasks import fitness as F
from envs.tasks.base import RobotTaskConfig
from oll import tasks

FAILURE = -1.0
MAX_X_OFFSET = -0.13  # m: a nominal start closer than this would overlap the ball (a foot
# in line with it reaches 0.15 m ahead of the torso); the kicks' x_offset upper bound


@dataclasses.dataclass(frozen=True)
class KickConfig(RobotTaskConfig):
    skill: str = "kick_fast"  # library skill (envs/skills/library/<skill>.skl)
    block: str = ""  # registry block of its keyframe parameters ("" = the skill's name)
    pos_block: str = ""  # registry block of its standing offsets ("" = block + "_pos")
    seconds: float = 3.0  # s scored after the kick starts
    settle: float = 0.2  # s standing still before the kick starts
    ball: tuple[float, float] = (0.0, 0.0)  # ball spot, m
    beam_xy_noise: float = common.BEAM_XY_NOISE  # m, uniform +-
    beam_yaw_noise_deg: float = 10.0  # uniform +-
    joint_noise_deg: float = 1.0  # Gaussian sigma
    clearance: float = 0.015  # m: every start's gap to the ball (voided below 1 cm)
    # a fall in the scored window fails the trial (fitness -1). Appendix A has that for
    # Kick_Fast only (its formula includes it); the other kicks' formulas ignore falls, and a
    # long kick learned under them lands the kicker on its back (docs/results.md)
    fall_fails: bool = False

    def resolve(self):
        if self.clearance < measure.START_CLEARANCE:
            raise ValueError(f"clearance {self.clearance} is below the {measure.START_CLEARANCE}"
                             " m that voids a trial")
        block = self.block or self.skill
        return dataclasses.replace(super().resolve(), block=block,
                                   pos_block=self.pos_block or f"{block}_pos")

    def blocks(self) -> dict:
        """{registry block: library skill providing it} of the blocks this task opens."""
        return {self.block: self.skill, self.pos_block: self.skill}


FITNESS: dict = {}  # kick task name -> its Appendix A formula over measure.kick


def declare_kick(name: str, fitness, **defaults):
    """Register kick task ``name``: ``fitness(measurements) -> f`` and its defaults."""

    def build(curriculum, layer, cfg):
        return build_kick(curriculum, layer, cfg, fitness, name)

    FITNESS[name] = fitness
    tasks.declare(name, KickConfig(**defaults), build, failure=FAILURE)


def trial_fitness(cfg: KickConfig, fitness, m):
    """One trial's fitness: the task's formula over the measurements ``m``, failed by a fall
    when ``cfg.fall_fails``. Shared by the MJX task and the MuJoCo C replay."""
    f = fitness(m)
    return jnp.where(m["fell"], FAILURE, f) if cfg.fall_fails else f


def settled_stand(m, body_type: int, seconds: float = 1.0) -> np.ndarray:
    """qpos of a robot standing settled in its stand pose at the origin, heading +x (MuJoCo
    C; rigidly moved and noised per scenario)."""
    from envs.nao import stand_pose
    from envs.nao.sim import CSim

    sim = CSim(m)
    pose = stand_pose(body_type)
    sim.beam(np.zeros((1, 3)), joint_q=pose[None], ball=np.array([8.0, 8.0, 0.042]))
    for _ in range(round(seconds / CYCLE)):
        sim.step(pose)
    return np.array(sim.d.qpos)


def build_kick(curriculum, layer, cfg: KickConfig, fitness, name: str):
    from envs.nao.layout import layout
    from envs.skills import engine
    from envs.skills.compiler import load_skill

    sk = load_skill(cfg.skill, cfg.body_type)
    reg = curriculum.registry
    sl, psl = reg.block_slice(cfg.block), reg.block_slice(cfg.pos_block)
    n_theta = (sl.stop - sl.start) + (psl.stop - psl.start)
    if n_theta != sk.n_params:
        raise ValueError(f"blocks {cfg.block!r}+{cfg.pos_block!r} have {n_theta} parameters, "
                         f"skill {cfg.skill!r} {sk.n_params}")
    m, mx = common.world(cfg.body_type, 1, True, cfg.physics)
    L = layout(m)
    root, qadr, bq = int(L.root_qadr[0]), jnp.asarray(L.qadr[0]), int(L.ball_qadr)
    stand_q = jnp.asarray(settled_stand(m, cfg.body_type), jnp.float32)
    gap = common.BallGap.of(m)
    ball0 = jnp.array([cfg.ball[0], cfg.ball[1], field.BALL_RADIUS])
    n_cycles = round((cfg.settle + cfg.seconds) / CYCLE)
    noise = (cfg.beam_xy_noise, math.radians(cfg.beam_yaw_noise_deg),
             math.radians(cfg.joint_noise_deg))

    def skill_theta(theta):
        return jnp.concatenate([theta[sl], theta[psl]])

    def sample_start(theta, key):
        """(qpos, start gap to the ball) of one scenario."""
        off = sk.ball_offset(skill_theta(theta))
        off = jnp.concatenate([off, jnp.zeros(3 - off.shape[0])]) if off.shape[0] < 3 else off
        return starts.behind_ball(mx, gap, stand_q, root, qadr, bq, ball0, off, key, *noise,
                                  cfg.clearance)

    def start(theta, key):
        q, _ = sample_start(theta, key)
        d = starts.forward(mx, q)
        q0 = d.qpos[qadr]
        st = engine.init(sk, skill_theta(theta), q0, body_type=cfg.body_type)
        return d, common.policy_state(st, cfg.settle, q0)

    def score(rec, theta):
        mm = measure.kick(rec, ball0, cfg.settle)
        return trial_fitness(cfg, fitness, mm), {k: jnp.asarray(v, jnp.float32)
                                                  for k, v in mm.items()}

    rec = common.Recorder(gap, bq)
    ev = common.make_evaluator(mx, n_cycles, start, score, rec, layer.budget.scenarios)
    return tasks.Task(name, ev, layer.budget.scenarios,
                      {"skill": cfg.skill, "body_type": cfg.body_type, "seconds": cfg.seconds,
                       "cycles": n_cycles, "failure": FAILURE, "sample_start": sample_start})


# Appendix A's formulas over the measurements (envs.tasks.measure.kick)
def touch_fitness(m):
    """L1.3: the ball's path length, after exactly one touch."""
    return F.kickoff_touch(m["fell"] | m["contact_at_start"], m["n_touches"], m["ball_path"])


def kickoff_fitness(m):
    return F.kickoff_kick(m["kicked"], m["in_goal"], m["dist_forward"], m["dist_in_air"])


def fast_fitness(m):
    return F.kick_fast(m["kicked"], m["fell"], m["dist_forward"], m["kick_time"])


def long_fitness(m):
    return F.kick_long(m["kicked"], m["dist_forward"], m["kick_time"])


def high_fitness(m):
    """L3.2: forward (+x) distance in the air above the opponents' height."""
    return F.kick_high(m["kicked"], m["dist_in_air_forward"], m["kick_time"])


def low_fitness(m):
    return F.kick_low(m["kicked"], m["above_goal"], m["dist_forward"], m["kick_time"])


declare_kick("kickoff_touch_primitive", touch_fitness, skill="kickoff_touch", seconds=3.0)
declare_kick("kickoff_kick_primitive", kickoff_fitness, skill="kickoff_kick", seconds=8.0)
declare_kick("kick_fast_primitive", fast_fitness, skill="kick_fast", seconds=3.0)
declare_kick("kick_long_primitive", long_fitness, skill="kick_long", seconds=5.0)
declare_kick("kick_high_primitive", high_fitness, skill="kick_long", block="kick_high",
             seconds=5.0)
declare_kick("kick_low_primitive", low_fitness, skill="kick_long", block="kick_low",
             seconds=5.0)
