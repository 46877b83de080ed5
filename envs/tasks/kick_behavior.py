"""The kick behaviours of the OLL article's Appendix A (L6.1-L6.4): walk up to the ball,
then kick. One declaration each: Kick_Fast_Behavior, Kick_Long_Behavior, Kick_High_Behavior,
Kick_Low_Behavior.

Trial (as Walk_ApproachToKick's, ``envs.tasks.approach``):
- The ball rests near the centre spot (uniform +-``ball_noise``). The robot stands
  ``start_dist`` m from it at any bearing and heading.
- After ``settle`` s the walking agent (``envs.tasks.walking``) walks to the kick position.
  That position is the kick's own (x, y) offset from the ball (its ``pos_block``: what
  Kick_Fast_Behavior reopens), in the frame whose x axis points from the ball to the
  opponent goal.
- On the way it uses Walk_GoToTarget and Walk_Sprint beyond 1 m of the ball, and
  Walk_ApproachToKick with the approach controller within it. After a fall it runs the
  learned getups.
- The kick skill starts from the joint angles of the first cycle in which the robot
  is in position, walking and upright: its torso within ``position_tol`` of the kick
  position and within ``heading_tol_deg`` of the kick heading. After the skill the robot
  holds the kick's final pose. The trial lasts ``seconds``.

Scored by Appendix A's formula (``envs.tasks.fitness``) over ``envs.tasks.measure.kick``,
with the skill's start at the trigger. The measurement is the kick primitives' own, except
for one rule:
- ``kicked`` needs a touch after the kick started and the ball at rest until then. Moving
  it more than ``ball_moved`` before the kick is running into it (``ran_into_ball``),
  the approach task's rule. The primitives' 1 cm start clearance does not apply: walking up
  close to the ball is no fault;
- ``fell`` counts falls after the kick started;
- approachAndKickTime runs from the end of the settle to the end of the kick's first touch.

A kick that never starts is a failure (-1). So the null policy (stand still, never walk)
scores -1 in every scenario, the task's failure value.
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
from flax import struct

from envs.behaviors import pose_from_obs
from envs.nao.obs import fallen
from envs.rollout import CYCLE, JointCommand
from envs.skills import engine
from envs.tasks import common, measure, walking
from envs.tasks import fitness as F
from envs.tasks.dribble import GOAL
from oll import tasks

FAILURE = -1.0
APPROACHING, KICKING = 0, 1


@dataclasses.dataclass(frozen=True)
class KickBehaviorConfig(walking.WalkTaskConfig):
    sets: dict = dataclasses.field(default_factory=lambda: {
        "default": "walk_goto", "sprint": "walk_sprint", "positioning": "",
        "approach": "walk_approach"})
    tie_step_xy: bool = False
    params_block: str = "approach"  # the 7 approach-controller parameters
    skill: str = "kick_fast"  # library skill (envs/skills/library/<skill>.skl)
    block: str = ""  # registry block of its keyframe parameters ("" = the skill's name)
    pos_block: str = ""  # registry block of its ball offsets ("" = block + "_pos")
    seconds: float = 15.0  # s after the settle
    ball_noise: float = 1.0  # m, uniform +-
    start_dist: tuple[float, float] = (1.0, 3.0)  # m, robot from the ball, uniform
    position_tol: float = 0.05  # m: in position to kick
    heading_tol_deg: float = 10.0
    ball_moved: float = 0.03  # m: the ball moved this far before the kick = ran into it
    kick_speed: float = 1e3  # m/s: the kick waits until the torso is slower (1e3: no wait)

    def resolve(self):
        lo, hi = self.start_dist
        if not 0.5 <= lo <= hi:
            raise ValueError(f"start_dist must be (low, high) with 0.5 <= low <= high, got "
                             f"{self.start_dist}")
        for name in ("seconds", "position_tol", "heading_tol_deg", "ball_noise", "ball_moved",
                     "kick_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        block = self.block or self.skill
        return dataclasses.replace(super().resolve(), block=block,
                                   pos_block=self.pos_block or f"{block}_pos")

    def blocks(self) -> dict:
        """{registry block: library skill} of the kick blocks this task opens."""
        return {self.block: self.skill, self.pos_block: self.skill}


@struct.dataclass
class KickAgentState:
    """The walking agent until it is in position, then the kick (its tables from theta)."""

    walker: walking.WalkAgentState
    kick: engine.SkillState
    phase: jax.Array  # APPROACHING or KICKING (the skill runs, then holds its final pose)
    position_tol: jax.Array
    heading_tol: jax.Array  # rad
    max_speed: jax.Array  # m/s: the torso's horizontal speed below which the kick may start


def make_kick_agent(walk_policy):
    """``policy(params, obs, state)``: the walking agent, switching once to the kick."""

    def policy(params, obs, s: KickAgentState):
        cmd, walker = walk_policy(params, obs, s.walker)
        w = s.walker
        pose = pose_from_obs(obs)
        target, heading = walking.kick_position(obs.ball_pos[:2], jnp.asarray(w.goal),
                                                jnp.asarray(w.kick_offset))
        h_err = jnp.arctan2(jnp.sin(pose[2] - heading), jnp.cos(pose[2] - heading))
        there = (jnp.linalg.norm(pose[:2] - target) < s.position_tol) & (
            jnp.abs(h_err) < s.heading_tol)
        slow = jnp.linalg.norm(obs.torso_vel.reshape(-1)[:2]) < s.max_speed
        begin = (s.phase == APPROACHING) & there & slow & w.run & (w.cycle >= 0) & (
            w.mode == walking.WALK) & ~fallen(obs)
        kick = jax.tree.map(lambda a, b: jnp.where(begin, a, b), common.restart(s.kick, obs.q),
                            s.kick)
        kst, k_targets, k_scales = engine.step(kick)
        kicking = (s.phase == KICKING) | begin
        targets = jnp.where(kicking, k_targets, cmd.targets)
        scales = jnp.where(kicking, k_scales, cmd.scale)
        new = s.replace(
            walker=jax.tree.map(lambda old, n: jnp.where(kicking, old, n), w, walker),
            kick=jax.tree.map(lambda a, b: jnp.where(kicking, a, b), kst, kick),
            phase=jnp.where(kicking, KICKING, APPROACHING))
        return JointCommand(targets, scales), new

    return policy


def build_kick_behavior(curriculum, layer, cfg: KickBehaviorConfig, fitness, name: str):
    from envs.skills.compiler import load_skill

    parts = walking.WalkParts(curriculum, cfg, with_ball=True)
    reg = curriculum.registry
    sk = load_skill(cfg.skill, cfg.body_type)
    sl, psl = reg.block_slice(cfg.block), reg.block_slice(cfg.pos_block)
    if (sl.stop - sl.start) + (psl.stop - psl.start) != sk.n_params:
        raise ValueError(f"blocks {cfg.block!r}+{cfg.pos_block!r} have "
                         f"{(sl.stop - sl.start) + (psl.stop - psl.start)} parameters, skill "
                         f"{cfg.skill!r} {sk.n_params}")
    asl = walking.approach_slice(reg, cfg.params_block)
    settle = parts.settle
    n = layer.budget.scenarios
    n_cycles = settle + round(cfg.seconds / CYCLE)
    goal = jnp.asarray(GOAL, jnp.float32)
    gap = common.BallGap.of(parts.m)
    policy = make_kick_agent(parts.policy)
    f32 = jnp.float32

    def skill_theta(theta):
        return jnp.concatenate([theta[sl], theta[psl]])

    def kick_offset(theta):
        """The kick position's (x back, y left) offset from the ball: the skill's own."""
        return sk.ball_offset(skill_theta(theta))[:2]

    def sample_start(key):
        return parts.ball_start(key, cfg.ball_noise, cfg.start_dist)

    def make_agent(theta, q0, run=True):
        front, back = parts.getups(theta, q0)
        walker = walking.agent_state(parts.eng, parts.sets(theta), front, back, None, settle,
                                     parts.stand, run, goal=goal, approach=True,
                                     approach_params=theta[asl], kick_offset=kick_offset(theta))
        kick = engine.init(sk, skill_theta(theta), q0, body_type=cfg.body_type)
        return KickAgentState(walker, kick, jnp.int32(APPROACHING), f32(cfg.position_tol),
                              f32(math.radians(cfg.heading_tol_deg)), f32(cfg.kick_speed))

    def record(s):
        o = s.obs
        return {"ball": o.ball_pos, "ball_vel": o.ball_vel, "fallen": fallen(o),
                "time": s.time, "kicking": s.policy_state.phase == KICKING,
                "ball_gap": gap(s.data.geom_xpos, s.data.geom_xmat, o.ball_pos)}

    def score(rec):
        start = common.trigger_time(rec, "kicking")  # -1: never in position
        started = start >= 0.0
        ball = jnp.asarray(rec["ball"])
        b0 = ball[settle - 1] if settle > 0 else ball[0]
        at = jnp.where(started, start, 1e6)
        mm = measure.kick(rec, b0, at)
        t = measure.times(rec)
        moved = jnp.linalg.norm(ball[:, :2] - b0[:2], axis=-1) > cfg.ball_moved
        ran_into = jnp.any(moved & (t <= at + 1e-4))
        # the kick primitives' ``kicked``, except that walking up close to the ball is no
        # fault here: only moving it before the kick is (the approach task's rule)
        mm["kicked"] = started & ~ran_into & (mm["n_touches"] >= 1) & (
            mm["ball_travel"] > measure.MIN_KICK_TRAVEL) & (
            mm["dist_forward"] > measure.BACKWARD_LIMIT)
        mm["ran_into_ball"] = ran_into
        mm["kick_started"] = started
        mm["approach_time"] = jnp.where(started, start - settle * CYCLE, cfg.seconds)
        mm["approach_and_kick_time"] = jnp.where(
            mm["kicked"], start + mm["kick_time"] - settle * CYCLE, cfg.seconds)
        return fitness(mm), {k: jnp.asarray(v, jnp.float32) for k, v in mm.items()}

    evaluate = parts.ball_evaluator(sample_start, make_agent, record, score, n_cycles, n,
                                    policy=policy)
    info = {"body_type": cfg.body_type, "cycles": n_cycles, "settle_cycles": settle,
            "failure": FAILURE, "sample_start": sample_start, "make_agent": make_agent,
            "policy": policy, "score": score, "record": record, "stand": parts.stand,
            "skill": cfg.skill, "started_metric": "kick_started", "ball_task": True}
    return tasks.Task(name, evaluate, n, info)


def declare_kick_behavior(name: str, fitness, **defaults):
    """Register kick behaviour ``name``: ``fitness(measurements) -> f`` and its defaults."""

    def build(curriculum, layer, cfg):
        return build_kick_behavior(curriculum, layer, cfg, fitness, name)

    tasks.declare(name, KickBehaviorConfig(**defaults), build, failure=FAILURE)


# Appendix A (T6.1-T6.4) over the measurements; t = approachAndKickTime
def fast_behavior_fitness(m):
    return F.kick_behavior(m["kicked"] & ~m["fell"], m["dist_forward"],
                           m["approach_and_kick_time"])


def long_behavior_fitness(m):
    return F.kick_behavior(m["kicked"], m["dist_forward"], m["approach_and_kick_time"])


def high_behavior_fitness(m):
    return F.kick_behavior(m["kicked"], m["dist_in_air_forward"], m["approach_and_kick_time"])


def low_behavior_fitness(m):
    return F.kick_behavior(m["kicked"] & ~m["above_goal"], m["dist_forward"],
                           m["approach_and_kick_time"])


declare_kick_behavior("kick_fast_behavior", fast_behavior_fitness, skill="kick_fast")
declare_kick_behavior("kick_long_behavior", long_behavior_fitness, skill="kick_long")
declare_kick_behavior("kick_high_behavior", high_behavior_fitness, skill="kick_long",
                      block="kick_high")
declare_kick_behavior("kick_low_behavior", low_behavior_fitness, skill="kick_long",
                      block="kick_low")
