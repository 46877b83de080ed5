"""KickOff_Kick_Behavior (envs.tasks.kickoff): two robots in one world, a touch, then the kick.

Default suite: Appendix A's f_kickoff on constructed records (every branch, the kicker
touching first, the toucher's double touch, a speed rise counted for the nearer robot);
the robot-robot gap against MuJoCo C's exact geom distances; the two-robot policy; the
registration. ``-m slow`` (minutes of MJX compile on 2 cores): sampled starts physically
valid (MuJoCo C's exact distances), the MuJoCo C replay, and the null policy with the other
tasks (tests/test_task_null_policy.py)."""
import jax
import jax.numpy as jnp
import mujoco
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
def kickoff():
    cur = _curriculum()
    return cur, tasks.make("kickoff_kick_behavior", cur, cur.layers["KickOff_Kick_Behavior"])


def _record(task, touch_at=None, kick_at=None, kicker_first=False, double=False,
            end=(2.0, 0.0, R), air=0.0):
    """A trial record (toucher robot 0, kicker robot 1): the toucher's contact at
    ``touch_at`` s (the ball nudged 3 cm), the kicker's at ``kick_at`` s sending the ball
    to ``end``, ``air`` m of it above 0.5 m. Times from the trial's start."""
    T = task.info["cycles"]
    t = (np.arange(T) + 1) * CYCLE
    ball = np.tile([0.0, 0.0, R], (T, 1))
    gaps = np.full((T, 2), 0.05)
    if touch_at is not None:
        k = round(touch_at / CYCLE) - 1
        gaps[k, 0] = -0.002
        ball[k + 1:, 1] -= 0.03
        if double:
            gaps[k + 5, 0] = -0.002
    if kick_at is not None:
        k = round(kick_at / CYCLE) - 1
        gaps[k, 1] = -0.003
        n = 60
        path = np.linspace(ball[k], np.array(end, float), n)
        if air > 0:
            path[5:5 + int(n * air / np.linalg.norm(np.subtract(end, ball[k])[:2])), 2] = 0.7
        ball[k + 1:k + 1 + n] = path
        ball[k + 1 + n:] = path[-1]
    if kicker_first:  # the kicker knocks the ball before any touch
        gaps[10, 1] = -0.002
        ball[11:, 0] += 0.02
    vel = np.gradient(ball, CYCLE, axis=0)
    started = t >= 0.2 + CYCLE - 1e-6
    rec = {"time": t.astype(np.float32), "ball": ball, "ball_vel": vel, "ball_gaps": gaps,
           "fallen": np.zeros((T, 2), bool), "touch_started": started,
           "kick_started": started}
    return {k: jnp.asarray(v) for k, v in rec.items()}


def test_f_kickoff_scores_every_branch_of_appendix_a(kickoff):
    _, task = kickoff
    score = jax.jit(task.info["score"])
    # a touch, then a kick into the goal: 100 + distBallForward + 2 distBallInAir
    f, m = score(_record(task, touch_at=0.6, kick_at=1.0, end=(15.5, 0.2, R), air=3.0))
    assert float(m["touched_first"]) == 1 and float(m["kicked"]) == 1
    assert float(m["in_goal"]) == 1
    assert float(f) == pytest.approx(100 + float(m["dist_forward"]) + 2 * float(m["dist_in_air"]))
    assert float(m["dist_forward"]) == pytest.approx(15.0 + R, abs=0.02)  # held at the line
    assert float(m["dist_in_air"]) > 2.0
    # a miss: wide of the post, over the bar, or short of the line
    for end in ((15.5, 1.5, R), (15.5, 0.0, 1.2), (6.0, 0.0, R)):
        f, m = score(_record(task, touch_at=0.6, kick_at=1.0, end=end))
        assert float(f) == 0.0, (end, {k: float(v) for k, v in m.items()})
    # -1: no touch; the kicker first (also the same cycle); a double touch; no kick
    for rec in (_record(task, kick_at=1.0, end=(15.5, 0.0, R)),
                _record(task, touch_at=1.2, kick_at=1.0, end=(15.5, 0.0, R)),
                _record(task, touch_at=1.0, kick_at=1.0, end=(15.5, 0.0, R)),
                _record(task, touch_at=0.6, kick_at=1.0, end=(15.5, 0.0, R),
                        kicker_first=True),
                _record(task, touch_at=0.4, kick_at=1.0, end=(15.5, 0.0, R), double=True),
                _record(task, touch_at=0.6)):
        f, m = score(rec)
        assert float(f) == -1.0, {k: float(v) for k, v in m.items()}


def test_a_speed_rise_counts_for_the_nearer_robot_only():
    from envs.tasks import measure

    T = 20
    gaps = np.full((2, T), 0.03)
    gaps[0, 8] = 0.004  # the toucher is nearer when the ball speeds up (no overlap sampled)
    vel = np.zeros((T, 3))
    vel[9:, 1] = 0.3
    c = np.asarray(measure.shared_contact_cycles(gaps, vel))
    assert c[0, 9] and not c[1].any()
    # one robot: the kick primitives' rule is unchanged
    np.testing.assert_array_equal(np.asarray(measure.contact_cycles(gaps[1], vel)),
                                  (np.arange(T) == 9))


def test_robot_gap_bounds_mujocos_exact_distance():
    """``RobotGap`` (sampled surfaces) is within spacing/sqrt(2) below MuJoCo C's exact least
    distance between the two robots' colliders when they are apart, and never positive when
    they overlap."""
    from envs.tasks import common

    m = common.world(0, 2, True)[0]
    d = mujoco.MjData(m)
    gap = common.RobotGap.of(m)
    g0, g1 = common.robot_geoms(m, 0), common.robot_geoms(m, 1)
    from envs.nao.layout import layout

    r1 = int(layout(m).root_qadr[1])
    ft = np.zeros(6)
    for dy in (0.6, 0.35, 0.3, 0.25, 0.2):
        mujoco.mj_resetData(m, d)
        d.qpos[r1 + 1] = dy  # robot 1 beside robot 0 (both in the model's initial pose)
        mujoco.mj_kinematics(m, d)
        exact = min(mujoco.mj_geomDistance(m, d, a, b, 1.0, ft) for a in g0 for b in g1)
        sampled = float(gap(jnp.asarray(d.geom_xpos), jnp.asarray(d.geom_xmat)))
        if exact > 0:  # apart: at most spacing/sqrt(2) short of the exact distance
            assert exact - gap.spacing / np.sqrt(2) - 1e-4 <= sampled <= exact + 1e-4, (
                dy, exact, sampled)
        else:  # overlapping: never reported apart (inside a box reads 0)
            assert sampled <= 1e-6, (dy, exact, sampled)


def test_pair_policy_runs_each_robot_its_own_skill(kickoff):
    cur, task = kickoff
    th = jnp.asarray(cur.registry.defaults, jnp.float32)
    th = th.at[cur.registry.index("kickoff_sync.touch_wait")].set(0.5)
    from envs.tasks import common

    q = jnp.asarray(common.world(0, 2, True)[0].qpos0, jnp.float32)
    ps = task.info["make_agent"](th, q)
    assert float(ps.kick.start_time) == pytest.approx(0.2)
    assert float(ps.touch.start_time) == pytest.approx(0.7)
    assert bool(ps.touch.run) and bool(ps.kick.run)
    assert not bool(task.info["make_agent"](th, q, False).touch.run)


def test_registered_with_its_blocks_and_labels():
    decl = tasks.declaration("kickoff_kick_behavior")
    assert decl.failure == -1.0
    cfg = decl.config.resolve()
    assert set(cfg.blocks()) == {"kickoff_touch", "kickoff_touch_pos", "kickoff_kick",
                                 "kickoff_kick_pos"}
    cur = Curriculum.from_yaml(CUR)
    assert cur.info["KickOff_Kick_Behavior"].paradigms == ["CILB", "PCLL"]
    with pytest.raises(tasks.TaskOptionError, match="'touch_bearing_deg' must be float"):
        tasks.resolved_config("kickoff_kick_behavior", touch_bearing_deg="left")
    layer = _curriculum().layers["KickOff_Kick_Behavior"]
    with pytest.raises(tasks.TaskError, match="robot_clearance"):
        tasks.make("kickoff_kick_behavior", _curriculum(), layer, robot_clearance=0.0)


def _exact_gaps(m, d, q):
    from envs.tasks import common

    d.qpos[:] = np.asarray(q, np.float64)
    mujoco.mj_forward(m, d)
    g0, g1 = common.robot_geoms(m, 0), common.robot_geoms(m, 1)
    ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
    ft = np.zeros(6)
    robots = min(mujoco.mj_geomDistance(m, d, a, b, 1.0, ft) for a in g0 for b in g1)
    to_ball = [min(mujoco.mj_geomDistance(m, d, a, ball, 1.0, ft) for a in g)
               for g in (g0, g1)]
    return robots, to_ball


@pytest.mark.slow
def test_starts_are_physically_valid(kickoff):
    """Default and random in-bounds offsets: the robots apart and clear of the ball, by
    MuJoCo C's exact distances, their torsos in the own half (the server's beam rule)."""
    from envs.nao.layout import layout
    from envs.tasks import common

    cur, task = kickoff
    reg = cur.registry
    m = common.world(0, 2, True)[0]
    d = mujoco.MjData(m)
    L = layout(m)
    rng = np.random.default_rng(0)
    thetas = [np.array(reg.defaults)]
    for _ in range(3):
        th = np.array(reg.defaults)
        for b in ("kickoff_touch_pos", "kickoff_kick_pos"):
            blk, sl = reg.blocks[b], reg.block_slice(b)
            th[sl] = rng.uniform(blk.lower, blk.upper)
        thetas.append(th)
    sample = jax.jit(jax.vmap(task.info["sample_start"], in_axes=(None, 0)))
    for th in thetas:
        q, ball_gaps, robot_gap = (np.asarray(x) for x in sample(
            jnp.asarray(th, jnp.float32), jax.random.split(jax.random.PRNGKey(1), 4)))
        for i in range(4):
            robots, to_ball = _exact_gaps(m, d, q[i])
            assert robots > 0.0 and robot_gap[i] >= 0.02 - 1e-4, (th, i, robots)
            assert min(to_ball) >= 0.015 - 1e-3, (th, i, to_ball)
            assert np.all(ball_gaps[i] >= 0.015 - 1e-4)
            assert np.all(q[i][L.root_qadr] <= 1e-6)  # torso x <= 0
            assert d.ncon == sum(1 for c in range(d.ncon)  # only feet on the floor
                                 if 0 in (m.geom_bodyid[d.contact.geom1[c]],
                                          m.geom_bodyid[d.contact.geom2[c]]))


@pytest.mark.slow
def test_mujoco_c_replay_of_the_hand_written_kickoff():
    from envs.tasks.agent_cli import evaluate_agent_task

    out = evaluate_agent_task("KickOff_Kick_Behavior", [], 0, 1, 0)
    r = out["scenarios"][0]
    assert r["fitness"] in (-1.0, 0.0) or r["fitness"] >= 100.0
    assert {"touched_first", "kicked", "in_goal", "touch_time"} <= set(r)
