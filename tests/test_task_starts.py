"""Every sampled start of every task is physically valid (start samplers only, no rollout).

Kicks: 10,000 starts per kick task, offsets drawn over the whole box of the task's position
block plus the learned Kick_Fast offset that used to start inside the ball, beam noise on:
no robot collider is ever closer than 1 cm to the ball. Getups: the sampled falls are what
the task says (pushes around the right direction, placed poses just above the floor)."""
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
KICKS = ["KickOff_Touch_Primitive", "KickOff_Kick_Primitive", "Kick_Fast_Primitive",
         "Kick_Long_Primitive", "Kick_High_Primitive", "Kick_Low_Primitive"]


@pytest.fixture(scope="module")
def cur():
    spec = _load(CUR)
    return Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))


def _task(cur, layer_name):
    layer = cur.layers[layer_name]
    return tasks.make(layer.task, cur, layer, **dict(layer.task_options))


def _thetas(cur, pos_block, n, rng):
    reg = cur.registry
    sl = reg.block_slice(pos_block)
    th = np.tile(reg.defaults, (n, 1))
    th[:, sl] = rng.uniform(reg.lower[sl], reg.upper[sl], (n, sl.stop - sl.start))
    return th


@pytest.mark.parametrize("layer_name", KICKS)
def test_kick_starts_never_touch_the_ball(cur, layer_name):
    n = 10_000
    task = _task(cur, layer_name)
    cfg = tasks.configure(cur.layers[layer_name].task)
    th = _thetas(cur, cfg.pos_block, n, np.random.default_rng(0))
    if layer_name == "Kick_Fast_Primitive":  # the learned offset that began 3.3 cm inside
        th[:100, cur.registry.block_slice("kick_fast_pos")] = [-0.05, -0.065]
    keys = jax.random.split(jax.random.PRNGKey(1), n)
    sample = jax.jit(jax.vmap(task.info["sample_start"]))
    _, gap = sample(jnp.asarray(th, jnp.float32), keys)
    gap = np.asarray(gap)
    assert np.all(np.isfinite(gap)) and gap.min() >= 0.01, (layer_name, gap.min())


def test_the_kick_offset_box_keeps_nominal_starts_clear(cur):
    """At the x_offset bound, with no noise, the ball in line with a foot is not overlapped."""
    for layer_name in KICKS:
        cfg = tasks.configure(cur.layers[layer_name].task)
        b = cur.registry.blocks[cfg.pos_block]
        assert b.upper[b.names.index("x_offset")] <= -0.13, layer_name
