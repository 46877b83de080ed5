"""The getup primitives' stratified start kinds (``task_options.stratified``): with it, every
evaluation's scenarios hold each kind of start in proportion to its share (4 scenarios: 2
pushed, 1 out of walking, 1 placed lying) while the kind uniforms together stay uniform,
the sampler builds the kind it is given, the option is part of the resolved config (so it
is part of a run's identity), and (``-m slow``: one MJX compile, about 50 s) the stratified
evaluator runs. Without it the kinds are drawn from the scenario keys, as before; the
default suite's getup null-policy check (tests/test_task_null_policy.py) runs the same
evaluator with those kinds.
"""
import collections

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from oll import tasks
from oll.curriculum import Curriculum


def _getup(scenarios=4, **opts):
    with open("configs/curriculum/oll2014.yaml") as f:
        spec = yaml.safe_load(f)
    spec["layers"] = [dict(l, scenarios=scenarios) for l in spec["layers"]]
    cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
    layer = cur.layers["GetUp_Front_Primitive"]
    return cur, tasks.make(layer.task, cur, layer, **dict(layer.task_options, **opts))


@pytest.fixture(scope="module")
def stratified():
    return _getup(stratified=True)


def _counts(task, key, n):
    kinds = np.asarray(task.info["scenario_kinds"](key, n))
    names = task.info["start_kinds"]
    return collections.Counter(names[k] for k in kinds)


@pytest.mark.parametrize("n,expect", [(4, (2, 1, 1)), (8, (4, 2, 2)), (64, (32, 16, 16))])
def test_every_evaluation_holds_each_kind_in_proportion(stratified, n, expect):
    _, task = stratified
    for seed in range(25):
        c = _counts(task, jax.random.PRNGKey(seed), n)
        assert (c["pushed"], c["out of walking"], c["placed lying"]) == expect, (seed, c)


def test_without_it_the_mix_varies_from_generation_to_generation():
    _, task = _getup()
    pushed = {_counts(task, jax.random.PRNGKey(s), 4)["pushed"] for s in range(40)}
    assert len(pushed) >= 3  # e.g. 0..4 pushed of 4: the swing stratifying removes
    keys = jax.random.split(jax.random.PRNGKey(0), 4)
    drawn = np.asarray(jax.vmap(task.info["start_kind"])(keys))
    assert np.array_equal(np.asarray(task.info["scenario_kinds"](jax.random.PRNGKey(0), 4)),
                          drawn)  # unstratified: the kinds are the keys' own


def test_the_kind_uniforms_together_stay_uniform(stratified):
    _, task = stratified
    # the kind uniforms of many evaluations together cover [0, 1) evenly
    us = np.concatenate([np.asarray(task.info["scenarios"](jax.random.PRNGKey(s), 4)[1])
                         for s in range(500)])
    assert us.min() >= 0.0 and us.max() < 1.0
    hist, _ = np.histogram(us, bins=10, range=(0, 1))
    assert hist.min() > 0.7 * hist.mean()  # uniform over [0, 1)


def test_the_sampler_builds_the_kind_it_is_given(stratified):
    cur, task = stratified
    theta = jnp.asarray(cur.registry.defaults, jnp.float32)
    sample = jax.jit(task.info["sample_start"])
    key = jax.random.PRNGKey(3)
    q_push, v_push, _ = sample(theta, key, jnp.float32(0.1))
    q_walk, _, _ = sample(theta, key, jnp.float32(0.6))
    q_lie, v_lie, _ = sample(theta, key, jnp.float32(0.9))
    assert np.allclose(np.asarray(v_lie), 0.0)  # placed lying: at rest
    assert np.abs(np.asarray(v_push)).max() > 0.1  # tipped over
    assert not np.allclose(np.asarray(q_push), np.asarray(q_walk))
    assert not np.allclose(np.asarray(q_push), np.asarray(q_lie))


def test_the_option_is_part_of_the_resolved_config():
    assert tasks.resolved_config("getup_front_primitive")["stratified"] is False
    assert tasks.resolved_config("getup_front_primitive", stratified=True)["stratified"] is True
    with pytest.raises(Exception, match="stratifed"):
        _getup(stratifed=True)  # a misspelt option is refused, naming it


@pytest.mark.slow
def test_the_stratified_evaluator_runs_and_the_null_policy_fails(stratified):
    """One compiled evaluation of 4 stratified scenarios: finite, inside [failure, 0], and
    the null policy (hold the start pose) scores the failure value."""
    cur, task = stratified
    theta = jnp.asarray(cur.registry.defaults, jnp.float32)
    f = jax.jit(task.evaluate)
    key = jax.random.PRNGKey(11)
    f_skill, m = f(theta, key, jnp.asarray(True))
    f_null, _ = f(theta, key, jnp.asarray(False))
    failure = task.info["failure"]
    assert np.isfinite(float(f_skill)) and failure <= float(f_skill) <= 0.0
    assert float(f_null) == pytest.approx(failure)
    assert float(m["fitness_min"]) <= float(f_skill) <= float(m["fitness_max"])
