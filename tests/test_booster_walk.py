"""The walk engine on the Booster T1 and K1: leg IK against MuJoCo's own forward kinematics
of the compiled models, and the closed loop (engine -> server PD law -> MuJoCo C) walking,
turning and side-stepping without falling."""
import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from envs import walk
from envs.booster import constants as C
from envs.booster import legs
from envs.booster import walk as bw
from envs.booster.model import build_model

ROBOTS = ("T1", "K1")


@pytest.fixture(scope="module", params=ROBOTS)
def robot_model(request):
    return request.param, build_model(request.param)


def _walking_angles(rng, n):
    """Random leg angles (n, 2, 6) in a box around walking poses, right leg mirrored."""
    q = rng.uniform([-0.8, -0.15, -0.4, 0.2, -0.6, -0.3], [0.5, 0.3, 0.4, 1.6, 0.3, 0.3],
                    (n, 6))
    return np.stack([q, q * np.array([1, -1, -1, 1, 1, -1])], 1)


def _mujoco_feet(m, robot, g, q):
    """Foot reference points (2,3) and rotations (2,3,3) in the torso frame, from MuJoCo's
    mj_kinematics at leg angles q (2,6): the sole point of the zero pose carried by the foot
    body, the rotation relative to the zero pose."""
    d = mujoco.MjData(m)
    root = m.jnt_qposadr[m.body("torso").jntadr[0]]
    names = legs.leg_joint_names(robot)

    def fk(qq):
        d.qpos[:] = 0.0
        d.qpos[root + 3] = 1.0
        for s in (0, 1):
            for k, n in enumerate(names[s]):
                d.qpos[m.joint(n).qposadr[0]] = qq[s, k]
        mujoco.mj_kinematics(m, d)
        fb = [m.joint(names[s][5]).bodyid[0] for s in (0, 1)]
        t = m.body("torso").id
        Rt, xt = d.xmat[t].reshape(3, 3), d.xpos[t]
        return ([Rt.T @ (d.xpos[b] - xt) for b in fb],
                [Rt.T @ d.xmat[b].reshape(3, 3) for b in fb])

    x0, R0 = fk(np.zeros((2, 6)))
    s_body = [R0[s].T @ (np.asarray(g.foot[s]) - x0[s]) for s in (0, 1)]
    x, R = fk(q)
    return (np.array([x[s] + R[s] @ s_body[s] for s in (0, 1)]),
            np.array([R[s] @ R0[s].T for s in (0, 1)]))


def test_geometry_read_from_the_model(robot_model):
    robot, m = robot_model
    g = legs.geometry_from_model(m, robot)
    # hip pitch anchors mirror each other; the axes are the chain's (y, x, z, y, y, x)
    hip = np.asarray(g.hip)
    assert hip[0, 1] > 0.05 and np.allclose(hip[0] * [1, -1, 1], hip[1])
    ax = np.abs(np.asarray(g.axis))
    assert np.allclose(ax[:, np.arange(6), [1, 0, 2, 1, 1, 0]], 1.0)
    # leg length (hip pitch to sole): T1 ~0.56 m, K1 ~0.47 m, from the model's links
    assert 0.4 < float(g.leg_length[0]) < 0.6
    rng = np.array(C.joint_ranges(robot))[-12:].reshape(2, 6, 2)
    np.testing.assert_allclose(np.asarray(g.lower), rng[..., 0], atol=1e-6)


def test_ik_round_trip_against_mujoco_fk(robot_model):
    robot, m = robot_model
    g = legs.geometry_from_model(m, robot)
    qs = _walking_angles(np.random.default_rng(1), 40)
    solve = jax.jit(lambda t, r: legs.legs_ik(g, t, r))
    pos_err, rot_err = 0.0, 0.0
    for q in qs:
        S, R = _mujoco_feet(m, robot, g, q)
        qi = np.asarray(solve(jnp.asarray(S, jnp.float32), jnp.asarray(R, jnp.float32)))
        S2, R2 = _mujoco_feet(m, robot, g, qi)
        pos_err = max(pos_err, np.abs(S2 - S).max())
        for s in (0, 1):
            c = np.clip((np.trace(R2[s].T @ R[s]) - 1) / 2, -1, 1)
            rot_err = max(rot_err, float(np.arccos(c)))
    assert pos_err < 1e-3, pos_err
    assert rot_err < 0.01, rot_err


@pytest.mark.slow  # 13 s of compiles; the IK round trip itself is tested unbatched above
def test_ik_vmaps_and_differentiates():
    m = build_model("T1")
    g = legs.geometry_from_model(m, "T1")
    q = jnp.asarray(_walking_angles(np.random.default_rng(2), 8), jnp.float32)
    S, R = jax.vmap(lambda qq: legs.legs_fk(g, qq))(q)
    qi = jax.vmap(lambda t, r: legs.legs_ik(g, t, r))(S, R)
    assert float(jnp.abs(qi - q).max()) < 1e-3
    grad = jax.grad(lambda t: legs.legs_ik(g, t, R[0])[:, 3].sum())(S[0])
    assert np.all(np.isfinite(np.asarray(grad))) and float(jnp.abs(grad).max()) > 0.1


def test_engine_for_robot_reads_the_description():
    eng = walk.WalkEngine.for_robot("K1")
    assert eng.names == C.actuators("K1") and eng.n_joints == 22 and eng.toe_idx is None
    assert [eng.names[i] for i in eng.leg_idx[1]] == list(C.RIGHT_LEG)
    assert eng.y_sep == pytest.approx(0.192, abs=1e-6)  # the K1's hip pitch anchors
    p = walk.load_walk_params("K1")
    s, tgt = eng.step(p, eng.init(), jnp.zeros(3), walk.WalkSensors(
        q=jnp.zeros(22), gyro=jnp.zeros(3), accel=jnp.array([0.0, 0.0, 9.81])))
    tgt = np.asarray(tgt)
    # standing: knees bent (walk height below the leg length), arms at the stand pose
    assert np.all(tgt[eng.leg_idx[:, 3]] > 0.3)
    np.testing.assert_allclose(tgt[eng.larm_idx], C.stand_pose("K1")[eng.larm_idx], atol=1e-5)
    assert float(s.time) == pytest.approx(0.02)


# -- the closed loop in MuJoCo C ------------------------------------------------------------
# robot: (cycles, command, the least forward distance (m), the torso's lowest height (m)).
# Measured on 2026-12-24: T1 0.42 m in 4 s; K1 1.21 m (its set from the MuJoCo C search of
# results/k1_walk_c_search_2026-12-24).
FORWARD = {"T1": (200, (0.3, 0.0, 0.0), 0.25, 0.5), "K1": (200, (0.3, 0.0, 0.0), 0.8, 0.4)}
# the most a turn on the spot may drift (m): measured T1 0.12 m, K1 0.45 m (its forward set
# swings the torso more)
TURN_DRIFT = {"T1": 0.3, "K1": 0.5}
Z_MIN = {"T1": 0.5, "K1": 0.4}  # stand: torso at 0.60 m (T1), 0.50 m (K1)


@pytest.fixture(scope="module")
def engines():
    return {r: (build_model(r), walk.WalkEngine.for_robot(r)) for r in ROBOTS}


def _walk(engines, robot, cmd, cycles):
    m, eng = engines[robot]
    out = bw.walk_in_c(robot, walk.load_walk_params(robot), np.tile(cmd, (cycles, 1)),
                       eng=eng, m=m)
    return bw.summary(out, Z_MIN[robot])


@pytest.mark.parametrize("robot", sorted(FORWARD))
def test_walks_forward_in_mujoco_c(engines, robot):
    cycles, cmd, dist, _ = FORWARD[robot]
    s = _walk(engines, robot, cmd, cycles)
    assert s["upright"], s
    assert s["dx"] > dist, s
    assert abs(s["dyaw"]) < 0.3, s


@pytest.mark.parametrize("robot", ROBOTS)
def test_turns_in_mujoco_c(engines, robot):
    s = _walk(engines, robot, (0.0, 0.0, 0.5), 200)
    assert s["upright"], s
    assert s["dyaw"] > 0.5, s  # 4 s at 0.5 rad/s requested: more than 0.5 rad to the left
    assert np.hypot(s["dx"], s["dy"]) < TURN_DRIFT[robot], s


@pytest.mark.slow
@pytest.mark.parametrize("robot", sorted(FORWARD))
def test_ten_seconds_forward(engines, robot):
    s = _walk(engines, robot, FORWARD[robot][1], 500)
    assert s["upright"] and s["dx"] > 1.0, s  # measured 1.21 m (T1), 3.21 m (K1)
    assert s["vx"] > 0.08, s


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS)
def test_side_step_requests_stay_upright(engines, robot):
    """Side steps do not fall; they do not yet move sideways much (see docs/league.md)."""
    for vy in (0.2, -0.2):
        s = _walk(engines, robot, (0.0, vy, 0.0), 250)
        assert s["upright"], s
