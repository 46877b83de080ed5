"""Appendix A fitness functions and the trial measurements they read, on constructed
trajectories: every failure branch (fall, miss, double touch, over the bar, out of goal, a
start touching the ball), the kick time, the goal-line clip, the touch task's path length,
the high kick's forward-only flight, and the getup window."""
import jax.numpy as jnp
import numpy as np
import pytest

from envs.rollout import CYCLE
from envs.tasks import fitness as F
from envs.tasks import kick as K
from envs.tasks import measure

FITNESS = {"touch": K.touch_fitness, "kickoff": K.kickoff_fitness, "fast": K.fast_fitness,
           "long": K.long_fitness, "high": K.high_fitness, "low": K.low_fitness}


def kick_fitness(kind, m):
    return FITNESS[kind](m)

T = 150  # 3 s of cycles
SKILL_START = 0.2


def trajectory(ball_path, gap, fallen=None):
    ball = np.asarray(ball_path, np.float32)
    vel = np.gradient(ball, CYCLE, axis=0)
    return {"ball": jnp.asarray(ball), "ball_gap": jnp.asarray(gap, jnp.float32),
            "ball_vel": jnp.asarray(vel),
            "fallen": jnp.asarray(np.zeros(len(ball), bool) if fallen is None else fallen)}


def kick_path(distance, height=0.0, hit_cycle=20, lateral=0.0):
    """Ball at rest, hit at ``hit_cycle``, moves ``distance`` forward (a parabola of peak
    ``height`` over the first half), then rests; robot foot gap closes only at the hit."""
    s = np.clip((np.arange(T) - hit_cycle) / 40.0, 0, 1)
    x = distance * s
    z = 0.042 + height * np.sin(np.pi * np.clip(s * 2, 0, 1))
    ball = np.stack([x, lateral * s, z], 1)
    gap = np.full(T, 0.1)
    gap[hit_cycle - 1:hit_cycle + 1] = -0.001  # colliders overlap: contact
    return ball, gap


BALL0 = jnp.array([0.0, 0.0, 0.042])


def measured(ball, gap, fallen=None):
    return measure.kick(trajectory(ball, gap, fallen), BALL0, SKILL_START)


def test_good_fast_kick_scores_distance_minus_late_penalty():
    m = measured(*kick_path(3.0, hit_cycle=20))  # contact at 0.4 s: 0.2 s after the start
    assert bool(m["kicked"]) and int(m["n_touches"]) == 1
    assert float(m["kick_time"]) == pytest.approx(0.2, abs=1e-5)
    assert float(kick_fitness("fast", m)) == pytest.approx(3.0, abs=1e-4)
    m = measured(*kick_path(3.0, hit_cycle=40))  # contact 0.6 s after the start: 0.35 s late
    assert float(kick_fitness("fast", m)) == pytest.approx(3.0 - 0.35, abs=1e-4)


def test_fall_and_miss_are_failures():
    ball, gap = kick_path(3.0)
    fallen = np.zeros(T, bool)
    fallen[100:] = True
    m = measured(ball, gap, fallen)
    assert bool(m["fell"]) and float(kick_fitness("fast", m)) == -1.0
    assert float(kick_fitness("long", m)) > 0  # the long kick does not punish falling
    miss = measured(np.tile([0.0, 0.0, 0.042], (T, 1)), np.full(T, 0.05))
    assert not bool(miss["kicked"])
    for kind in ("fast", "long", "high", "low", "kickoff", "touch"):
        assert float(kick_fitness(kind, miss)) == -1.0, kind
    nudge = measured(*kick_path(0.05))  # touched, but the ball moved < 0.1 m
    assert not bool(nudge["kicked"]) and float(kick_fitness("long", nudge)) == -1.0
    back = measured(*kick_path(-1.0))  # kicked backwards
    assert float(kick_fitness("long", back)) == -1.0


def test_touch_task_branches():
    ball, gap = kick_path(0.3)
    one = measured(ball, gap)
    assert float(kick_fitness("touch", one)) == pytest.approx(10 - 0.3, abs=1e-4)
    gap2 = gap.copy()
    gap2[80:82] = -0.001  # a second, separate contact: double touch
    two = measured(ball, gap2)
    assert int(two["n_touches"]) == 2 and float(kick_fitness("touch", two)) == -1.0
    flicker = gap.copy()
    flicker[21:24] = [0.01, 0.003, -0.001]  # gap never opens past the release distance
    assert int(measured(ball, flicker)["n_touches"]) == 1
    fallen = np.zeros(T, bool)
    fallen[-1] = True
    assert float(kick_fitness("touch", measured(ball, gap, fallen))) == -1.0


def test_high_low_and_kickoff_branches():
    lob = measured(*kick_path(6.0, height=1.5))
    assert float(lob["dist_in_air"]) > 1.0 and bool(lob["above_goal"])
    assert float(lob["dist_in_air_forward"]) == pytest.approx(float(lob["dist_in_air"]), 1e-5)
    assert float(kick_fitness("high", lob)) == pytest.approx(float(lob["dist_in_air_forward"]))
    assert float(kick_fitness("low", lob)) == -1.0  # over the goal's height
    low = measured(*kick_path(6.0, height=0.2))
    assert not bool(low["above_goal"]) and float(kick_fitness("low", low)) == pytest.approx(6.0)
    assert float(low["dist_in_air"]) == 0.0  # never above the opponents' height
    goal = measured(*kick_path(15.5, height=0.6))
    assert bool(goal["in_goal"])
    assert float(goal["dist_forward"]) == pytest.approx(15.042, abs=1e-4)  # stops at the line
    want = 100 + 15.042 + 2 * float(goal["dist_in_air"])
    assert float(kick_fitness("kickoff", goal)) == pytest.approx(want, rel=1e-5)
    wide = measured(*kick_path(15.5, height=0.6, lateral=3.0))
    assert not bool(wide["in_goal"]) and float(kick_fitness("kickoff", wide)) == 0.0
    ball, gap = kick_path(15.5)
    s = np.clip((np.arange(T) - 20) / 40.0, 0, 1)
    ball[:, 2] = np.where(s < 1, 0.042 + 1.5 * s, 0.042)  # 1.5 m up at the line, then drops
    over = measured(ball, gap)  # crosses the line above the bar, lands inside the goal
    assert not bool(over["in_goal"]) and float(kick_fitness("kickoff", over)) == 0.0


def test_a_start_touching_the_ball_is_a_failure_for_every_kick():
    ball, gap = kick_path(3.0, hit_cycle=20)
    for first in (5, 9):  # 0.1 s and 0.2 s (= the skill's start): gap below the clearance
        g = gap.copy()
        g[first - 1] = 0.008
        m = measured(ball, g)
        assert bool(m["contact_at_start"]) and not bool(m["kicked"]), first
        for kind in FITNESS:
            assert float(kick_fitness(kind, m)) == -1.0, (kind, first)
    g = gap.copy()
    g[10] = 0.008  # 0.22 s: after the skill started, a normal (near) contact
    assert not bool(measured(ball, g)["contact_at_start"])


def test_kick_time_runs_from_the_skill_start_to_the_first_touch():
    ball, gap = kick_path(3.0, hit_cycle=40)
    ball[15:40] += np.linspace(0, 0.05, 25)[:, None] * [1, 0, 0]  # ball creeps before the hit
    m = measured(ball, gap)
    assert float(m["kick_time"]) == pytest.approx(0.6, abs=1e-5)  # touch at 0.8 s


def test_a_ball_past_the_goal_line_stops_counting():
    ball, gap = kick_path(25.0, height=0.3)
    m = measured(ball, gap)
    assert bool(m["in_goal"]) and float(m["dist_forward"]) == pytest.approx(15.042, abs=1e-4)
    assert float(m["ball_path"]) == pytest.approx(15.042, abs=1e-3)
    assert float(kick_fitness("long", m)) == pytest.approx(15.042, abs=1e-3)


def test_touch_scores_the_path_length_not_the_displacement():
    ball, gap = kick_path(0.3)
    ball[80:] = ball[79] - np.clip((np.arange(T - 80) / 20.0), 0, 1)[:, None] * [0.3, 0, 0]
    m = measured(ball, gap)  # out 0.3 m and back: displacement 0, path 0.6 m
    assert float(m["ball_travel"]) < 0.01
    assert float(kick_fitness("touch", m)) == pytest.approx(10 - 0.6, abs=1e-3)


def test_high_kick_counts_only_forward_flight():
    side = measured(*kick_path(0.5, height=1.5, lateral=6.0))  # a lob mostly sideways
    assert float(side["dist_in_air"]) > 1.5
    assert float(side["dist_in_air_forward"]) < 0.1 * float(side["dist_in_air"])
    back = measured(*kick_path(-0.2, height=1.5, lateral=0.0))
    assert float(back["dist_in_air_forward"]) == 0.0


def test_getup_window_opens_at_the_fall():
    t = (np.arange(250) + 1) * CYCLE
    standing = t > 1.5  # up 1.5 s into the trial
    rec = {"time": jnp.asarray(t), "standing": jnp.asarray(standing)}
    m = measure.getup(rec, 0.5)  # fell at 0.5 s: 1.0 s not standing of the next 4 s
    assert float(m["time_not_standing"]) == pytest.approx(1.0, abs=1e-5)
    assert bool(m["standing_at_end"]) and bool(m["fell"])
    late = measure.getup(rec, 2.0)  # window (2, 6] runs past the record (5 s): 1 s missing
    assert float(late["time_not_standing"]) == pytest.approx(1.0, abs=1e-5)
    assert not bool(late["standing_at_end"])
    never = measure.getup(rec, -1.0)
    assert float(never["time_not_standing"]) == 4.0 and not bool(never["fell"])
    assert float(F.getup(never["time_not_standing"])) == -4.0


def test_measurements_take_numpy_records():
    """The MuJoCo C replays pass plain numpy trajectories."""
    ball, gap = kick_path(3.0)
    rec = {"ball": ball, "ball_gap": gap, "ball_vel": np.gradient(ball, CYCLE, axis=0),
           "fallen": np.zeros(T, bool)}
    m = measure.kick(rec, np.array([0.0, 0.0, 0.042]), SKILL_START)
    assert bool(m["kicked"]) and float(m["dist_forward"]) == pytest.approx(3.0, abs=1e-4)


def test_a_foot_hovering_off_the_ball_is_no_touch():
    ball = np.tile([0.0, 0.0, 0.042], (T, 1))
    gap = np.full(T, 0.05)
    gap[20:40] = 0.0005  # within a millimetre, never overlapping, the ball never moves
    m = measured(ball, gap)
    assert int(m["n_touches"]) == 0 and float(kick_fitness("touch", m)) == -1.0


def test_kickoff_behavior_needs_the_first_touch():
    args = (jnp.array(True), jnp.array(True), jnp.array(16.0), jnp.array(2.0))
    assert float(F.kickoff_behavior(jnp.array(True), *args)) == 120.0
    assert float(F.kickoff_behavior(jnp.array(False), *args)) == -1.0


def test_getup_time_not_standing():
    standing = np.zeros(200, bool)
    standing[120:] = True
    tns = measure.time_not_standing(jnp.asarray(standing))
    assert float(tns) == pytest.approx(120 * CYCLE)
    assert float(F.getup(tns)) == pytest.approx(-2.4)


def test_ball_gap_matches_mujoco_geom_distance():
    """The ball-robot gap used for touches equals MuJoCo's own geom distance."""
    import mujoco

    from envs import field
    from envs.nao import stand_pose
    from envs.nao.layout import layout
    from envs.tasks import common

    m, _ = common.world(0, 1, True)
    gap = common.BallGap.of(m)
    assert all(m.geom_bodyid[g] != 0 for g in gap.geoms)  # robot colliders only
    d = mujoco.MjData(m)
    L = layout(m)
    field.beam(m, d, np.zeros((1, 3)), joint_q=stand_pose(0)[None], ball=np.array([1, 0, 0.042]))
    ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
    for x, y in [(0.3, 0.05), (0.15, 0.05), (0.12, 0.05), (0.0, 0.2), (-0.1, -0.05)]:
        d.qpos[L.ball_qadr:L.ball_qadr + 3] = [x, y, 0.042]
        mujoco.mj_forward(m, d)
        ref = min(mujoco.mj_geomDistance(m, d, ball, int(g), 1.0, None) for g in gap.geoms)
        mine = float(gap(jnp.asarray(d.geom_xpos), jnp.asarray(d.geom_xmat),
                         jnp.asarray(d.qpos[L.ball_qadr:L.ball_qadr + 3])))
        assert mine == pytest.approx(ref, abs=2e-4), (x, y)
