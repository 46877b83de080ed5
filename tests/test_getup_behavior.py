"""The getup behaviours (envs.tasks.getup_behavior): the primitive's fall and getup, then a
walk; -timeNotStanding, 5 more if the robot falls after standing (Appendix A, T4.1/T4.2).
Scoring on constructed records; the MJX null policy with the other tasks
(tests/test_task_null_policy.py)."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from envs.rollout import CYCLE
from oll import tasks
from oll.curriculum import Curriculum

CUR = "configs/curriculum/oll2014.yaml"


@pytest.fixture(scope="module")
def front():
    with open(CUR) as f:
        spec = yaml.safe_load(f)
    spec["layers"] = [dict(l, scenarios=2) for l in spec["layers"]]
    cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
    return cur, tasks.make("getup_front_behavior", cur, cur.layers["GetUp_Front_Behavior"])


def _record(task, detect=0.4, stand_at=2.4, fall_again=None):
    T = task.info["cycles"]
    t = (np.arange(T) + 1) * CYCLE
    detected = t > detect
    standing = t > stand_at
    falls = np.zeros(T, np.int32)
    if fall_again is not None:
        standing &= t < fall_again
        falls[t > fall_again + 0.3] = 1
    return {"time": jnp.asarray(t, jnp.float32), "detected": jnp.asarray(detected),
            "standing": jnp.asarray(standing), "falls": jnp.asarray(falls)}


def test_score_is_appendix_a(front):
    _, task = front
    score = jax.jit(task.info["score"])
    f, m = score(_record(task))
    assert float(f) == pytest.approx(-2.0, abs=0.03)  # stood 2 s after the detection
    assert float(m["fell_after_standing"]) == 0.0
    f, m = score(_record(task, fall_again=6.5))  # after the 4 s window: only the penalty
    assert float(f) == pytest.approx(-2.0 - 5.0, abs=0.03)
    f, _ = score(_record(task, stand_at=99.0))  # never stood: the failure value
    assert float(f) == pytest.approx(task.info["failure"]) == -4.0
    rec = _record(task, stand_at=99.0)  # a failed getup the agent takes for a new fall
    rec["falls"] = rec["falls"].at[-50:].set(1)
    f, m = score(rec)
    assert float(f) == -4.0 and float(m["fell_after_standing"]) == 0.0


def test_starts_are_the_primitives_and_identity_carries_them(front):
    cur, task = front
    prim = tasks.make("getup_front_primitive", cur, cur.layers["GetUp_Front_Primitive"])
    assert task.info["start_kinds"] == prim.info["start_kinds"]
    rc = tasks.resolved_config("getup_front_behavior", getup_options={"push_share": 0.9,
                                                                       "walk_share": 0.1})
    prim_rc = {k: v for k, v in rc.items() if k.startswith("primitive_config")}
    assert prim_rc and any(v == 0.9 for k, v in prim_rc.items() if k.endswith("push_share")), rc
    assert any(v not in ("", "unused") for k, v in prim_rc.items()
               if k.endswith("walking_states")), rc
    with pytest.raises(tasks.TaskError, match="push_share"):
        tasks.make("getup_front_behavior", cur, cur.layers["GetUp_Front_Behavior"],
                   getup_options={"push_share": 2.0})
    with pytest.raises(tasks.TaskError, match="n_directions"):
        tasks.make("getup_front_behavior", cur, cur.layers["GetUp_Front_Behavior"],
                   n_directions=0)


def test_pllr_labels_and_blocks():
    cur = Curriculum.from_yaml(CUR)
    for name, block in (("GetUp_Front_Behavior", "getup_front"),
                        ("GetUp_Back_Behavior", "getup_back")):
        assert cur.info[name].paradigms == ["PLLR"]
        task = cur.layers[name].task
        assert tasks.declaration(task).config.resolve().blocks() == {block: block}
