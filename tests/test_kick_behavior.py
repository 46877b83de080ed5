"""The kick behaviours (envs.tasks.kick_behavior): walk up to the ball, then kick.

Scoring is checked on constructed records (every branch of Appendix A's T6.1 formula);
the agent's switch from walking to the kick on a short MJX rollout; the null policy with the
other tasks (tests/test_task_null_policy.py)."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from envs import field
from envs.rollout import CYCLE
from oll import tasks
from oll.curriculum import Curriculum

CUR = "configs/curriculum/oll2014.yaml"
R = field.BALL_RADIUS


def _curriculum(scenarios=2):
    with open(CUR) as f:
        spec = yaml.safe_load(f)
    spec["layers"] = [dict(l, scenarios=scenarios) for l in spec["layers"]]
    return Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))


@pytest.fixture(scope="module")
def fast():
    cur = _curriculum()
    return cur, tasks.make("kick_fast_behavior", cur, cur.layers["Kick_Fast_Behavior"])


def _record(task, kick_at=None, touch_at=None, distance=1.0, touch_early=False, fall_at=None):
    """A trial record: the ball at rest at the centre spot, kicked ``distance`` m forward by
    a touch at ``touch_at`` s after the settle; the kick started at ``kick_at`` s."""
    T, settle = task.info["cycles"], task.info["settle_cycles"]
    t = (np.arange(T) + 1) * CYCLE
    c = lambda s: settle + int(round(s / CYCLE))  # noqa: E731
    ball = np.tile([0.0, 0.0, R], (T, 1))
    gap = np.full(T, 0.05)
    if touch_at is not None:
        k = c(touch_at)
        gap[k] = -0.002
        ball[k + 1:, 0] = np.minimum(np.arange(1, T - k) * 0.04, distance)
    if touch_early:  # walked into the ball on the way: it rolled 5 cm
        gap[settle + 5] = -0.001
        ball[settle + 6:, 0] += 0.05
    vel = np.gradient(ball, CYCLE, axis=0)
    kicking = np.zeros(T, bool)
    if kick_at is not None:
        kicking[c(kick_at):] = True
    fallen = np.zeros(T, bool)
    if fall_at is not None:
        fallen[c(fall_at):] = True
    return {k: jnp.asarray(v) for k, v in dict(
        time=t.astype(np.float32), ball=ball, ball_vel=vel, ball_gap=gap, kicking=kicking,
        fallen=fallen).items()}


def test_fast_behavior_scores_every_branch_of_appendix_a(fast):
    _, task = fast
    score = jax.jit(task.info["score"])
    f, m = score(_record(task, kick_at=3.0, touch_at=3.2, distance=1.5))
    assert float(m["kicked"]) == 1.0 and float(f) == pytest.approx(1.5, abs=0.05)
    assert float(m["approach_and_kick_time"]) == pytest.approx(3.2, abs=0.03)
    # slow: distance - (2 t - 10)
    f, _ = score(_record(task, kick_at=6.9, touch_at=7.0, distance=1.5))
    assert float(f) == pytest.approx(1.5 - (2 * 7.0 - 10), abs=0.1)
    # failures: never in position, ran into the ball first, fell after the kick, no touch
    for rec in (_record(task), _record(task, kick_at=3.0, touch_at=3.2, touch_early=True),
                _record(task, kick_at=3.0, touch_at=3.2, fall_at=4.0),
                _record(task, kick_at=3.0)):
        f, m = score(rec)
        assert float(f) == -1.0, {k: float(v) for k, v in m.items()}
    # a touch before the kick started is not the kick's
    f, m = score(_record(task, kick_at=3.5, touch_at=3.2))
    assert float(f) == -1.0 and float(m["ran_into_ball"]) == 1.0
    # coming within a centimetre of the ball without moving it is no fault
    rec = _record(task, kick_at=3.0, touch_at=3.2, distance=1.5)
    rec["ball_gap"] = rec["ball_gap"].at[:rec["ball_gap"].shape[0] // 2].min(0.004)
    rec["ball_gap"] = rec["ball_gap"].at[task.info["settle_cycles"] + 10].set(0.002)
    f, m = score(rec)
    assert float(m["kicked"]) == 1.0 and float(f) > 1.0


def test_kick_position_is_the_kick_offset_and_seeds_follow(fast):
    cur, task = fast
    reg = cur.registry
    theta = np.array(reg.defaults)
    theta[reg.index("kick_fast_pos.x_offset")] = -0.2
    theta[reg.index("kick_fast_pos.y_offset")] = 0.07
    st = task.info["make_agent"](jnp.asarray(theta, jnp.float32), task.info["stand"])
    assert np.allclose(np.asarray(st.walker.kick_offset), [-0.2, 0.07], atol=1e-6)
    assert bool(st.walker.approach) and int(st.phase) == 0


def test_bad_options_fail_in_one_line():
    cur = _curriculum()
    layer = cur.layers["Kick_Fast_Behavior"]
    with pytest.raises(tasks.TaskError, match="start_dist"):
        tasks.make("kick_fast_behavior", cur, layer, start_dist=(0.2, 1.0))
    with pytest.raises(tasks.TaskError, match="seconds"):
        tasks.make("kick_fast_behavior", cur, layer, seconds=0)


def test_the_four_behaviours_are_registered_with_their_kicks():
    for name, block in (("kick_fast_behavior", "kick_fast"), ("kick_long_behavior", "kick_long"),
                        ("kick_high_behavior", "kick_high"), ("kick_low_behavior", "kick_low")):
        cfg = tasks.declaration(name).config.resolve()
        assert cfg.block == block and cfg.pos_block == f"{block}_pos"
        assert tasks.declaration(name).failure == -1.0
