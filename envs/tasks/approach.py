"""Walk_ApproachToKick (the OLL article's Appendix A L5.1).

Trial: the ball rests near the centre spot (uniform +-``ball_noise``); the robot stands
``start_dist`` m from it (uniform) in a uniformly random direction and heading. After
``settle`` s it walks to the kick position ``kick_offset`` behind the ball (in the frame
whose x axis points from the ball to the opponent goal) and stops there: Walk_GoToTarget
and Walk_Sprint beyond 1 m of the ball, the set being learned (the approach slot) and the
approach controller (``envs.tasks.walking.approach_command``, the 7 parameters of the
``approach`` block) within; the learned getups after a fall. The trial lasts ``seconds``.

In position: the torso within ``position_tol`` of the kick position and within
``heading_tol_deg`` of the kick heading. Fitness (Appendix A)::

    -timeTaken - (fell ? 1) - (timeTaken > 12 ? 0.7) - (ranIntoBall ? 0.5)
               - (speed when in position > 0.005 m/s ? 0.5)

with timeTaken the first time in position after the settle (the whole trial if never),
ranIntoBall the ball moving more than ``ball_moved`` before that time. The null policy never
gets there: ``-seconds - 0.7`` in every scenario (the task's failure value).
"""
from __future__ import annotations

import dataclasses
import math

import jax.numpy as jnp

from envs.behaviors import pose_from_obs
from envs.nao.obs import fallen
from envs.rollout import CYCLE
from envs.tasks import walking
from envs.tasks.dribble import GOAL
from oll import tasks

LATE = 12.0  # s: Appendix A's time limit
LATE_PENALTY, FALL_PENALTY, BALL_PENALTY, MOVING_PENALTY = 0.7, 1.0, 0.5, 0.5
MOVING = 0.005  # m/s


@dataclasses.dataclass(frozen=True)
class ApproachConfig(walking.WalkTaskConfig):
    sets: dict = dataclasses.field(default_factory=lambda: {
        "default": "walk_goto", "sprint": "walk_sprint", "positioning": "",
        "approach": "walk_approach"})
    tie_step_xy: bool = False
    params_block: str = "approach"  # registry block of the 7 approach parameters
    seconds: float = 15.0
    ball_noise: float = 1.0  # m, uniform +-
    start_dist: tuple[float, float] = (1.0, 3.0)  # m, robot from the ball, uniform
    kick_offset: tuple[float, float] = (-0.19, -0.05)  # m (x back, y left of the ball)
    position_tol: float = 0.05  # m
    heading_tol_deg: float = 10.0
    ball_moved: float = 0.03  # m: the ball moved this far = ran into it

    def resolve(self):
        lo, hi = self.start_dist
        if not 0.5 <= lo <= hi:
            raise ValueError(f"start_dist must be (low, high) with 0.5 <= low <= high, got "
                             f"{self.start_dist}")
        if not (math.isfinite(self.seconds) and self.seconds > LATE):
            raise ValueError(f"seconds must exceed Appendix A's {LATE} s limit, got "
                             f"{self.seconds!r}")
        for name in ("position_tol", "heading_tol_deg", "ball_moved", "ball_noise"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        return super().resolve()

    @property
    def failure(self) -> float:
        return -self.seconds - LATE_PENALTY


def build_approach(curriculum, layer, cfg: ApproachConfig):
    parts = walking.WalkParts(curriculum, cfg, with_ball=True)
    reg = curriculum.registry
    sl = walking.approach_slice(reg, cfg.params_block)
    settle = parts.settle
    n = layer.budget.scenarios
    n_cycles = settle + round(cfg.seconds / CYCLE)
    goal = jnp.asarray(GOAL, jnp.float32)
    offset = jnp.asarray(cfg.kick_offset, jnp.float32)
    tol_h = math.radians(cfg.heading_tol_deg)

    def sample_start(key):
        """(robot pose (x, y, heading), ball xy) of one scenario."""
        return parts.ball_start(key, cfg.ball_noise, cfg.start_dist)

    def make_agent(theta, q0, run=True):
        front, back = parts.getups(theta, q0)
        return walking.agent_state(parts.eng, parts.sets(theta), front, back, None, settle,
                                   parts.stand, run, goal=goal, approach=True,
                                   approach_params=theta[sl], kick_offset=offset)

    def score(rec):
        pose, speed, ball, down = rec["pose"], rec["speed"], rec["ball"], rec["fallen"]
        b0 = ball[settle - 1] if settle > 0 else ball[0]
        target, heading = walking.kick_position(b0, goal, offset)
        h_err = jnp.abs(jnp.arctan2(jnp.sin(pose[:, 2] - heading), jnp.cos(pose[:, 2] - heading)))
        there = (jnp.linalg.norm(pose[:, :2] - target, axis=-1) < cfg.position_tol) & (
            h_err < tol_h)
        there = there.at[:settle].set(False)
        reached = jnp.any(there)
        first = jnp.argmax(there)
        taken = jnp.where(reached, (first + 1 - settle) * CYCLE, cfg.seconds)
        fell = jnp.any(down[settle:])
        moved = jnp.linalg.norm(ball - b0, axis=-1) > cfg.ball_moved
        hit = jnp.any(moved & (jnp.arange(len(moved)) <= jnp.where(reached, first,
                                                                     len(moved))))
        moving = reached & (speed[first] > MOVING)
        f = (-taken - FALL_PENALTY * fell - LATE_PENALTY * (taken > LATE)
             - BALL_PENALTY * hit - MOVING_PENALTY * moving)
        return f, {"time_taken": taken, "reached": reached.astype(jnp.float32),
                   "fell": fell.astype(jnp.float32), "ran_into_ball": hit.astype(jnp.float32),
                   "moving_in_position": moving.astype(jnp.float32)}

    def record(s):
        return {"pose": pose_from_obs(s.obs), "speed": jnp.linalg.norm(s.obs.torso_vel[:2]),
                "ball": s.obs.ball_pos[:2], "fallen": fallen(s.obs)}

    evaluate = parts.ball_evaluator(sample_start, make_agent, record, score, n_cycles, n)

    info = {"body_type": cfg.body_type, "cycles": n_cycles, "settle_cycles": settle,
            "failure": cfg.failure, "sample_start": sample_start, "make_agent": make_agent,
            "policy": parts.policy, "score": score, "record": record, "stand": parts.stand,
            "ball_task": True}
    return tasks.Task(layer.task, evaluate, n, info)


_DEFAULTS = ApproachConfig()
tasks.declare("walk_approach_to_kick", _DEFAULTS, build_approach, failure=_DEFAULTS.failure)
