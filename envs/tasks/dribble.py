"""Walk_PositionToDribble (the OLL article's Appendix A L4.3, Appendix C.3: driveBallToGoal2).

Trial: the ball rests near the centre spot (uniform +-``ball_noise`` in x and y); the robot
stands ``start_dist`` m from it (uniform) in a uniformly random direction, with a random
heading, in the walk engine's standing pose. After ``settle`` s it dribbles the ball toward
the opponent's goal (+x) for ``seconds`` (15) s with the walking agent's dribble behaviour
(``envs.tasks.walking.dribble_target``: line up 0.18 m behind the ball on the ball-goal line,
then walk through it). The set being learned (the positioning slot) is used within 0.8 m of
the ball while lining up; Walk_GoToTarget and Walk_Sprint elsewhere; the learned getups after
a fall.

Measured (``envs.tasks.measure.dribble``, the one definition): the ball's gain toward the
goal and Leottau et al.'s dribbling indices (``speed_forward``, ``pct_speed_max``,
``pct_fault``, ``leottau_F``; the robot's pose is recorded for the fault state).

Fitness: the distance the ball gained toward the goal's centre (m), minus ``fall_penalty``
(1) if the robot fell. The article gives no value for this penalty; 1 is Walk_ApproachToKick's
fall penalty: a 15 s dribble gains 1-3 m, so goToTarget's 5 would drown the distance term
(the hand-tuned sets fall in about a third of these trials, mostly while circling the ball).
The null policy stands still: the ball never moves, every scenario scores 0.
"""
from __future__ import annotations

import dataclasses
import math

import jax.numpy as jnp

from envs import behaviors, field
from envs.nao.obs import fallen
from envs.rollout import CYCLE
from envs.tasks import measure, walking
from oll import tasks

FAILURE = 0.0
GOAL = (field.HALF_LENGTH, 0.0)  # the opponent goal's centre on its line


@dataclasses.dataclass(frozen=True)
class DribbleConfig(walking.WalkTaskConfig):
    sets: dict = dataclasses.field(default_factory=lambda: {
        "default": "walk_goto", "sprint": "walk_sprint", "positioning": "walk_dribble",
        "approach": ""})
    tie_step_xy: bool = False  # H4,3: 27 parameters, none tied
    seconds: float = 15.0  # s dribbling after the settle time
    ball_noise: float = 1.0  # m, ball position uniform +- about the centre spot
    start_dist: tuple[float, float] = (0.5, 2.0)  # m, robot from the ball, uniform
    fall_penalty: float = 1.0  # subtracted once if the robot fell

    def resolve(self):
        lo, hi = self.start_dist
        if not 0.3 <= lo <= hi:
            raise ValueError(f"start_dist must be (low, high) with 0.3 <= low <= high, got "
                             f"{self.start_dist}")
        if not (math.isfinite(self.seconds) and self.seconds > 0):
            raise ValueError(f"seconds must be > 0, got {self.seconds!r}")
        if not (math.isfinite(self.fall_penalty) and self.fall_penalty >= 0):
            raise ValueError(f"fall_penalty must be >= 0, got {self.fall_penalty!r}")
        if not 0 <= self.ball_noise <= 5:
            raise ValueError(f"ball_noise must be in [0, 5] m, got {self.ball_noise!r}")
        return super().resolve()


def build_dribble(curriculum, layer, cfg: DribbleConfig):
    parts = walking.WalkParts(curriculum, cfg, with_ball=True)
    settle = parts.settle
    n = layer.budget.scenarios
    n_cycles = settle + round(cfg.seconds / CYCLE)
    goal = jnp.asarray(GOAL, jnp.float32)

    def sample_start(key):
        """(robot pose (x, y, heading), ball xy) of one scenario."""
        return parts.ball_start(key, cfg.ball_noise, cfg.start_dist)

    def make_agent(theta, q0, run=True):
        front, back = parts.getups(theta, q0)
        return walking.agent_state(parts.eng, parts.sets(theta), front, back, None, settle,
                                   parts.stand, run, dribble=True, goal=goal)

    def score(rec):
        ball, down = rec["ball"], rec["fallen"]
        met = measure.dribble(rec, goal, settle)
        fell = jnp.any(down[settle:])
        f = met["ball_to_goal"] - cfg.fall_penalty * fell
        moved = jnp.sum(jnp.linalg.norm(jnp.diff(ball[settle - 1:], axis=0), axis=-1))
        return f, {**met, "fell": fell.astype(jnp.float32),
                   "ball_path": moved, "falls": jnp.sum(
                       down[settle:] & ~down[settle - 1:-1]).astype(jnp.float32)}

    def record(s):
        return {"ball": s.obs.ball_pos[:2], "fallen": fallen(s.obs),
                "pose": behaviors.pose_from_obs(s.obs)}

    evaluate = parts.ball_evaluator(sample_start, make_agent, record, score, n_cycles, n)

    info = {"body_type": cfg.body_type, "cycles": n_cycles, "settle_cycles": settle,
            "failure": FAILURE, "sample_start": sample_start, "make_agent": make_agent,
            "policy": parts.policy, "score": score, "record": record, "stand": parts.stand,
            "ball_task": True}
    return tasks.Task(layer.task, evaluate, n, info)


tasks.declare("walk_position_to_dribble", DribbleConfig(), build_dribble, failure=FAILURE)
