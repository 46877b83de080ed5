"""Walk_ApproachToKick: the approach controller, the kick position and the task's config.
Its null policy and a tiny-batch MJX run are in ``tests/test_task_null_policy.py``."""
import math

import jax.numpy as jnp
import numpy as np
import pytest

from envs.behaviors import GotoConfig
from envs.tasks import dribble, walking
from envs.tasks.blocks import APPROACH_SPEC
from oll import tasks

GOAL = jnp.asarray(dribble.GOAL)
DEFAULTS = jnp.asarray([APPROACH_SPEC[k][0] for k in walking.APPROACH_PARAMS])
OFFSET = jnp.asarray([-0.19, -0.05])


def _cmd(xy, heading=0.0, vel=(0.0, 0.0), ball=(0.0, 0.0), params=DEFAULTS):
    pose = jnp.array([xy[0], xy[1], heading])
    c, g = walking.approach_command(pose, jnp.asarray(vel), jnp.asarray(ball), GOAL, params,
                                    OFFSET, GotoConfig())
    return np.asarray(c), np.asarray(g)


def test_kick_position_turns_with_the_ball_goal_line():
    t, h = walking.kick_position(jnp.zeros(2), GOAL, OFFSET)
    assert np.allclose(np.asarray(t), [-0.19, -0.05]) and float(h) == pytest.approx(0.0)
    ball = jnp.array([15.0, 5.0])  # level with the goal line, to its left: goal is -y
    t, h = walking.kick_position(ball, GOAL, OFFSET)
    assert float(h) == pytest.approx(-math.pi / 2, abs=1e-6)
    assert np.allclose(np.asarray(t), [15.0 - 0.05, 5.0 + 0.19], atol=1e-6)


def test_approach_controller():
    # in position and facing the goal: stand still
    c, g = _cmd((-0.19, -0.05))
    assert np.allclose(c, 0.0) and np.allclose(g, [-0.19, -0.05])
    # behind the ball, 0.5 m back: walk forward, slower than the cap, faster farther away
    c1, _ = _cmd((-0.69, -0.05))
    c2, _ = _cmd((-0.39, -0.05))
    assert 0 < c2[0] < c1[0] <= walking.APPROACH_MAX_SPEED[0] and abs(c1[1]) < 1e-6
    # in front of the ball: the straight path is blocked, go round the side it is on
    _, g = _cmd((0.4, 0.1))
    assert g[1] > 0.2 and g[0] < 0  # beside and behind the ball, on the robot's (left) side
    _, g = _cmd((0.4, -0.1))
    assert g[1] < -0.2
    # far from the ball: go-to-target toward the kick position
    c, g = _cmd((-3.0, 0.0))
    assert c[0] > 1.0 and np.allclose(g, [-0.19, -0.05])
    # more deceleration allowed: faster near the target
    fast = DEFAULTS.at[5].set(2.0)
    assert _cmd((-0.39, -0.05), params=fast)[0][0] > c2[0]


def test_approach_config_and_failure():
    cfg = tasks.resolved_config("walk_approach_to_kick")
    assert cfg["sets.approach"] == "walk_approach" and cfg["params_block"] == "approach"
    assert tasks.declaration("walk_approach_to_kick").failure == pytest.approx(-15.7)
    with pytest.raises(ValueError, match="seconds must exceed"):
        tasks.configure("walk_approach_to_kick", seconds=10.0)
    with pytest.raises(ValueError, match="start_dist"):
        tasks.configure("walk_approach_to_kick", start_dist=(0.2, 1.0))
    with pytest.raises(ValueError, match="position_tol"):
        tasks.configure("walk_approach_to_kick", position_tol=0.0)
