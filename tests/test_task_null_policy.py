"""No task rewards doing nothing: for every declared task, a robot that holds its stand pose
and runs no skill (the null policy) scores the task's failure value in every scenario, and
the hand-written start skill scores above it on average.

Loops over the registry, so a new task is checked without editing this file. One build and
one compiled evaluator per task serve both policies (the policy is an input), 2 scenarios.
"""
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from oll import tasks
from oll.curriculum import Curriculum

CUR = "configs/curriculum/oll2014.yaml"


def _load(path):
    with open(path) as f:
        return yaml.safe_load(f)
DECLARED = sorted(tasks.declarations())


def _curriculum(scenarios=2):
    spec = _load(CUR)
    spec["layers"] = [dict(l, scenarios=scenarios) for l in spec["layers"]]
    return Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))


def test_every_robot_task_is_declared_with_a_failure_value():
    robot = [n for n in tasks.available() if not n.startswith("synthetic_")]
    assert sorted(robot) == DECLARED and len(DECLARED) == 8
    assert all(tasks.declaration(n).failure is not None for n in DECLARED)


@pytest.mark.parametrize("task_id", DECLARED)
def test_null_policy_scores_the_failure_value(task_id):
    cur = _curriculum()
    layer = next(l for l in cur.layers.values() if l.task == task_id)
    task = tasks.make(task_id, cur, layer, **dict(layer.task_options))
    failure = task.info["failure"]
    ev = jax.jit(jax.vmap(task.evaluate, in_axes=(None, None, 0)))
    f, m = ev(jnp.asarray(cur.registry.defaults, jnp.float32), jax.random.PRNGKey(0),
              jnp.array([False, True]))
    f = np.asarray(f)
    lo, hi = np.asarray(m["fitness_min"]), np.asarray(m["fitness_max"])
    assert lo[0] == pytest.approx(failure) and hi[0] == pytest.approx(failure), (task_id, m)
    assert f[1] > failure, (task_id, f, {k: np.asarray(v)[1] for k, v in m.items()})
