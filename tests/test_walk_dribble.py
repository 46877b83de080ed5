"""Walk_PositionToDribble: the dribble behaviour's target, the task's starts and config.
Its null policy and a tiny-batch MJX run are in ``tests/test_task_null_policy.py``."""
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from envs.tasks import dribble, walking
from oll import tasks

GOAL = jnp.asarray(dribble.GOAL)


def _target(robot_xy, ball=(0.0, 0.0), heading=0.0):
    pose = jnp.array([robot_xy[0], robot_xy[1], heading])
    t, h, aligned = walking.dribble_target(pose, jnp.asarray(ball), GOAL)
    return np.asarray(t), float(h), bool(aligned)


def test_dribble_lines_up_behind_the_ball_then_walks_through_it():
    # far behind, off the line: go to the point 0.18 m behind the ball
    t, h, aligned = _target((-1.0, 0.6))
    assert not aligned and np.allclose(t, [-walking.DRIBBLE_BEHIND, 0.0], atol=1e-6)
    assert h == pytest.approx(0.0, abs=1e-6)  # facing the goal
    # lined up behind: walk through the ball toward the goal
    t, _, aligned = _target((-0.3, 0.01))
    assert aligned and t[0] > 0.3 and abs(t[1]) < 1e-3
    # level with or ahead of the ball: go round its side, never through it
    for y in (0.1, -0.1):
        t, _, aligned = _target((0.05, y))
        assert not aligned and np.sign(t[1]) == np.sign(y) and abs(t[1]) >= 0.3
    # the ball elsewhere: everything turns with the ball-goal line
    ball = (2.0, 3.0)
    t, h, _ = _target((0.0, 0.0), ball)
    u = (np.asarray(dribble.GOAL) - ball) / np.linalg.norm(np.asarray(dribble.GOAL) - ball)
    assert np.allclose(t, np.asarray(ball) - walking.DRIBBLE_BEHIND * u, atol=1e-5)
    assert h == pytest.approx(math.atan2(u[1], u[0]), abs=1e-6)


def test_starts_keep_the_robot_clear_of_the_ball():
    import yaml

    from oll.curriculum import Curriculum

    with open("configs/curriculum/oll2014.yaml") as f:
        spec = yaml.safe_load(f)
    cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
    layer = cur.layers["Walk_PositionToDribble"]
    task = tasks.make(layer.task, cur, layer, **dict(layer.task_options))
    keys = jax.random.split(jax.random.PRNGKey(2), 2000)
    pose, ball = jax.vmap(task.info["sample_start"])(keys)
    dist = np.linalg.norm(np.asarray(pose[:, :2] - ball), axis=1)
    assert dist.min() >= 0.5 - 1e-5 and dist.max() <= 2.0 + 1e-5
    assert np.abs(np.asarray(ball)).max() <= 1.0 + 1e-6
    bearing = np.arctan2(*(np.asarray(pose[:, :2] - ball)[:, ::-1].T))
    assert np.histogram(bearing, 8, (-np.pi, np.pi))[0].min() > 150  # every direction
    assert task.info["cycles"] == 25 + 750


def test_dribble_config_is_checked():
    cfg = tasks.resolved_config("walk_position_to_dribble")
    assert cfg["sets.positioning"] == "walk_dribble" and cfg["sets.sprint"] == "walk_sprint"
    assert cfg["tie_step_xy"] is False and cfg["seconds"] == 15.0
    with pytest.raises(ValueError, match="start_dist"):
        tasks.configure("walk_position_to_dribble", start_dist=(0.1, 1.0))
    with pytest.raises(ValueError, match="fall_penalty"):
        tasks.configure("walk_position_to_dribble", fall_penalty=-1.0)
    with pytest.raises(ValueError, match="seconds"):
        tasks.configure("walk_position_to_dribble", seconds=0.0)
