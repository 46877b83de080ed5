"""The Appendix A tasks on batched MJX with the hand-written library skills (CPU).

The default suite's MJX check of every task is tests/test_task_null_policy.py (one compile
per task); the tests here that compile a rollout are `slow`."""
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


def curriculum(scenarios=2):
    spec = _load(CUR)
    spec["layers"] = [dict(l, scenarios=scenarios) for l in spec["layers"]]
    return Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))


def evaluate(layer_name, thetas, scenarios=2, **options):
    cur = curriculum(scenarios)
    layer = cur.layers[layer_name]
    task = tasks.make(layer.task, cur, layer, **options)
    ev = jax.jit(jax.vmap(task.evaluate, in_axes=(0, None)))
    f, m = ev(jnp.asarray(np.stack(thetas), jnp.float32), jax.random.PRNGKey(0))
    return cur, np.asarray(f), {k: np.asarray(v) for k, v in m.items()}


def test_provided_blocks_carry_the_skills_parameters():
    cur = curriculum()
    reg = cur.registry
    assert reg.blocks["kick_fast"].size == 33 and reg.blocks["kick_fast_pos"].size == 2
    assert reg.blocks["kick_high"].names == reg.blocks["kick_long"].names
    assert reg.blocks["getup_front"].size == 9 and reg.blocks["getup_back"].size == 26
    assert not reg.blocks["kick_fast"].names[0].startswith("p0")


def test_task_physics_options_reach_the_model():
    """``task_options.physics`` picks the model's speed/accuracy options; unknown ones fail."""
    from envs.tasks import common

    m, _ = common.world(0, 1, False, {"iterations": 1, "floor_contacts": "legs"})
    default, _ = common.world(0, 1, False)
    assert m.opt.iterations == 1 and default.opt.iterations == 4
    assert m.npair < default.npair
    assert common.world(0, 1, False, {"iterations": 1, "floor_contacts": "legs"})[0] is m
    with pytest.raises(ValueError, match="unknown physics option.*'iteratons'"):
        common.world(0, 1, False, {"iteratons": 1})
    cur = curriculum()
    layer = cur.layers["Kick_Fast_Primitive"]
    with pytest.raises(ValueError, match="unknown physics option"):
        tasks.make(layer.task, cur, layer, physics={"dt": 0.01})


@pytest.mark.slow
def test_fast_kick_hits_and_a_far_start_misses():
    cur = curriculum()
    reg = cur.registry
    good = reg.defaults.copy()
    far = good.copy()
    far[reg.index("kick_fast_pos.x_offset")] = reg.upper[reg.index("kick_fast_pos.x_offset")]
    far[reg.index("kick_fast_pos.x_offset")] = reg.lower[reg.index("kick_fast_pos.x_offset")]
    _, f, m = evaluate("Kick_Fast_Primitive", [good, far], seconds=2.0)
    assert m["kicked"][0] == 1.0 and m["fell"][0] == 0.0 and f[0] > 0.3, (f, m)
    assert 0.0 < m["kick_time"][0] < 0.5
    assert m["kicked"][1] == 0.0 and f[1] == -1.0, (f, m)


@pytest.mark.slow
@pytest.mark.parametrize("layer", ["Kick_Long_Primitive", "KickOff_Touch_Primitive",
                                   "KickOff_Kick_Primitive", "Kick_High_Primitive",
                                   "Kick_Low_Primitive"])
def test_kick_tasks_run_the_hand_written_skills(layer):
    cur = curriculum()
    _, f, m = evaluate(layer, [cur.registry.defaults])
    assert np.isfinite(f).all() and f[0] >= -1.0
    assert m["n_touches"][0] >= 0.5, m  # the hand-written skill reaches the ball


@pytest.mark.slow
@pytest.mark.parametrize("layer", ["GetUp_Front_Primitive", "GetUp_Back_Primitive"])
def test_getup_tasks_score_time_not_standing(layer):
    cur = curriculum()
    _, f, m = evaluate(layer, [cur.registry.defaults])
    assert -4.0 <= f[0] <= 0.0 and f[0] == pytest.approx(-m["time_not_standing"][0])


def test_unknown_task_option_is_a_clear_error():
    cur = curriculum()
    layer = cur.layers["GetUp_Front_Primitive"]
    with pytest.raises(tasks.TaskError, match="getup_front_primitive.*GetUp_Front_Primitive.*"
                                              "unknown task option.*'phyiscs'.*known options.*"
                                              "'physics'.*task_options"):
        tasks.make(layer.task, cur, layer, phyiscs={"iterations": 1})
