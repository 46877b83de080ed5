"""No task rewards doing nothing: for every declared task, a robot that holds its stand pose
and runs no skill (the null policy) scores the task's failure value in every scenario, and
the hand-written start skill scores above it on average. A task that declares a
``started_metric`` (the kick behaviours, whose hand-tuned approach mostly ends in a late or
failed kick) must instead at least start more often than the null policy.

Loops over the registry, so a new task is checked without editing this file. One build and
one compiled evaluator per task serve both policies (the policy is an input), 2 scenarios
(getups: 3, one of each kind of start: placed lying, pushed, out of walking). The default
suite checks one task of the getup and the kick primitives (tasks declared with the same
config type share their builder: the six kicks, the two getups); ``-m slow`` checks the
others, the behaviours, the walk courses, the dribble, the approach and the two-robot
kickoff (``SLOW_FAMILIES``: each compiles for over a minute on 2 cores).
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


def _family(name):
    return type(tasks.declaration(name).config).__name__


# the first task of each family runs by default, the rest under -m slow; so do families
# whose one task compiles for more than a minute on 2 cores (the two-robot kickoff ~150 s;
# the behaviours and the walking-agent tasks 76-105 s each: with them the default suite ran
# 21 min, with the walk course 13.4 min): the default suite checks the primitives' builders
SLOW_FAMILIES = {"KickoffBehaviorConfig", "GetupBehaviorConfig", "KickBehaviorConfig",
                 "ApproachConfig", "DribbleConfig", "WalkCourseConfig"}
_FIRST = {}
for _n in DECLARED:
    _FIRST.setdefault(_family(_n), _n)
NULL_CASES = [n if _FIRST[_family(n)] == n and _family(n) not in SLOW_FAMILIES
              else pytest.param(n, marks=pytest.mark.slow) for n in DECLARED]


def _curriculum(scenarios=2):
    spec = _load(CUR)
    spec["layers"] = [dict(l, scenarios=scenarios) for l in spec["layers"]]
    return Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))


def test_every_robot_task_is_declared_with_a_failure_value():
    robot = [n for n in tasks.available() if not n.startswith("synthetic_")]
    assert sorted(robot) == DECLARED and len(DECLARED) == 19
    assert all(tasks.declaration(n).failure is not None for n in DECLARED)


def _covering_key(task, n):
    """A key whose ``n`` scenarios draw every kind of start the task has (getups: placed
    lying, pushed, out of walking)."""
    kinds = task.info["start_kinds"]
    for seed in range(200):
        key = jax.random.PRNGKey(seed)
        drawn = {int(task.info["start_kind"](k)) for k in jax.random.split(key, n)}
        if drawn == set(range(len(kinds))):
            return key
    raise AssertionError(f"no key in 200 draws covers {kinds} with {n} scenarios")


def test_every_family_has_a_default_null_policy_check():
    defaults = [c for c in NULL_CASES if isinstance(c, str)]
    assert {_family(n) for n in defaults} == {_family(n) for n in DECLARED} - SLOW_FAMILIES
    assert len(defaults) == len({_family(n) for n in DECLARED} - SLOW_FAMILIES) == 2


@pytest.mark.parametrize("task_id", NULL_CASES)
def test_null_policy_scores_the_failure_value(task_id):
    getup = "getup" in task_id  # one scenario of each kind of start
    cur = _curriculum(3 if getup else 2)
    layer = next(l for l in cur.layers.values() if l.task == task_id)
    opts = dict(layer.task_options)
    if getup:  # the getup behaviours pass their primitive's start options on
        shares = dict(push_share=1 / 3, walk_share=1 / 3)
        if hasattr(tasks.declaration(task_id).config, "getup_options"):
            opts["getup_options"] = {**opts.get("getup_options", {}), **shares}
        else:
            opts.update(shares)
    task = tasks.make(task_id, cur, layer, **opts)
    failure = task.info["failure"]
    key = _covering_key(task, 3) if getup else jax.random.PRNGKey(0)
    ev = jax.jit(jax.vmap(task.evaluate, in_axes=(None, None, 0)))
    f, m = ev(jnp.asarray(cur.registry.defaults, jnp.float32), key, jnp.array([False, True]))
    f = np.asarray(f)
    lo, hi = np.asarray(m["fitness_min"]), np.asarray(m["fitness_max"])
    # (walk courses: a standing torso's sway over stop segments, well under a millimetre)
    assert lo[0] == pytest.approx(failure, abs=1e-3), (task_id, m)
    assert hi[0] == pytest.approx(failure, abs=1e-3), (task_id, m)
    started = task.info.get("started_metric")
    if started is None:
        assert f[1] > failure, (task_id, f, {k: np.asarray(v)[1] for k, v in m.items()})
    else:  # behaviours whose hand-written start mostly fails: it must at least get going
        assert np.asarray(m[started])[1] > np.asarray(m[started])[0], (task_id, m)
