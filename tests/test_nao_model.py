"""Model card and kinematics of the SimSpark Nao against the facts (MuJoCo C only, fast)."""
import json
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from envs.nao import build_model, layout, model_card
from envs.nao import constants as C
from envs.nao.model import BuildOptions

TYPES = [0, 1, 2, 3, 4]
# facts section 4 (heterogeneous table): thigh = hip->knee, shank = knee->ankle
LEGS = {0: (0.12, 0.10, 0.11), 1: (0.13832, 0.11832, 0.11), 2: (0.12, 0.10, 0.11),
        3: (0.147868424, 0.127868424, 0.145908286), 4: (0.12, 0.10, 0.11)}


@pytest.fixture(scope="module", params=TYPES)
def card(request):
    return model_card(request.param)


def test_card_counts_and_mass(card):
    t = card["body_type"]
    assert card["n_hinges"] == (24 if t == 4 else 22)
    assert card["total_mass"] == pytest.approx(4.6071, abs=1e-6)


def test_card_ranges(card):
    names = C.joint_names(card["body_type"])
    assert list(card["joint_range_deg"]) == list(names)
    for n in names:
        assert card["joint_range_deg"][n] == pytest.approx(list(C.JOINT_RANGES_DEG[n]), abs=1e-3)
    # spot checks straight from the facts table
    r = card["joint_range_deg"]
    assert r["laj2"] == [-1, 95] and r["raj2"] == [-95, 1]
    assert r["llj4"] == [-130, 1] and r["rlj6"] == [-25, 45] and r["hj2"] == [-45, 45]


def test_card_lengths(card):
    t = card["body_type"]
    thigh, shank, hips = LEGS[t]
    assert card["thigh_length"] == pytest.approx(thigh, abs=1e-6)
    assert card["shank_length"] == pytest.approx(shank, abs=1e-6)
    assert card["hip_spacing"] == pytest.approx(hips, abs=1e-6)
    assert card["ankle_to_sole"] == pytest.approx(0.05, abs=1e-9)
    assert card["shoulder_spacing"] == pytest.approx(0.196, abs=1e-9)
    extra = (thigh - 0.12) + (shank - 0.10)
    assert card["torso_to_sole"] == pytest.approx(0.385 + extra, abs=1e-6)
    assert card["standing_height"] == pytest.approx(0.605 + extra, abs=1e-6)


def test_card_servo(card):
    t = card["body_type"]
    sp = card["servo"]["max_speed_rad_s"]
    assert card["servo"]["max_force_Nm"] == 10.0
    for n, v in sp.items():
        if t == 2 and n[1:] == "lj5":
            assert v == pytest.approx(8.80667)
        elif t == 2 and n[1:] == "lj6":
            assert v == pytest.approx(3.47234)
        else:
            assert v == pytest.approx(6.1395)


def test_body_masses_type0_and_type4():
    for t in (0, 4):
        m = build_model(t, with_ball=False)
        mass = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i): m.body_mass[i]
                for i in range(1, m.nbody)}
        for part, kg in C.MASSES.items():
            names = [part] if part in ("torso", "neck", "head") else [f"l_{part}", f"r_{part}"]
            for n in names:
                want = kg
                if t == 4 and part == "foot":
                    want = C.TYPE4_FOOT_MASS
                assert mass[n] == pytest.approx(want, abs=1e-9), n
        if t == 4:
            assert mass["l_toe"] == pytest.approx(C.TYPE4_TOE_MASS)


def test_cli_json():
    out = subprocess.run([sys.executable, "-m", "envs.nao", "--body-type", "2", "--json"],
                         capture_output=True, text=True, check=True).stdout
    card = json.loads(out)  # stdout must be clean JSON
    assert card["n_hinges"] == 22 and set(card["joint_range_deg"]) >= {"hj1", "llj7"} - {"llj7"}
    assert card["servo"]["max_speed_rad_s"]["llj5"] == pytest.approx(8.80667)


# ------------------------------------------------------------------ signs and frames


def _fk(m, q_named, body_type=0):
    d = mujoco.MjData(m)
    L = layout(m)
    names = C.joint_names(body_type)
    for n, v in q_named.items():
        d.qpos[L.qadr[0, names.index(n)]] = np.deg2rad(v)
    mujoco.mj_kinematics(m, d)
    return d


def _pos(m, d, body):
    return d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)].copy()


@pytest.fixture(scope="module")
def m0():
    return build_model(0, with_ball=False)


def test_frame_left_is_plus_y(m0):
    d = _fk(m0, {})
    assert _pos(m0, d, "l_foot")[1] > 0 > _pos(m0, d, "r_foot")[1]
    assert _pos(m0, d, "l_shoulder")[1] == pytest.approx(0.098)
    # zero pose: arms point forward (server +Y is MuJoCo +x), feet ahead of the ankles
    assert _pos(m0, d, "l_lowerarm")[0] > _pos(m0, d, "l_shoulder")[0] + 0.1
    assert _pos(m0, d, "l_foot")[0] > _pos(m0, d, "l_ankle")[0]


@pytest.mark.parametrize("side", ["l", "r"])
def test_leg_signs(m0, side):
    d0 = _fk(m0, {})
    f0 = _pos(m0, d0, f"{side}_foot")
    # positive hip pitch flexes the hip: the foot swings forward
    d = _fk(m0, {f"{side}lj3": 30})
    assert _pos(m0, d, f"{side}_foot")[0] > f0[0] + 0.05
    # negative knee flexes the knee: the foot goes back and up
    d = _fk(m0, {f"{side}lj4": -60})
    f = _pos(m0, d, f"{side}_foot")
    assert f[0] < f0[0] - 0.03 and f[2] > f0[2] + 0.02
    # positive ankle pitch lifts the toes
    d = _fk(m0, {f"{side}lj5": 20})
    fz = d.xmat[mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, f"{side}_foot")].reshape(3, 3)
    assert fz[2, 0] > 0.3  # foot x-axis points up
    # hip roll: positive moves the left leg out (left), the right leg in (left)
    d = _fk(m0, {f"{side}lj2": 20})
    assert _pos(m0, d, f"{side}_foot")[1] > f0[1] + 0.05
    # hip yaw-pitch: negative turns the toes outward and swings the leg forward
    d = _fk(m0, {f"{side}lj1": -40})
    fm = d.xmat[mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, f"{side}_foot")].reshape(3, 3)
    outward = 1 if side == "l" else -1
    assert outward * fm[1, 0] > 0.1
    assert _pos(m0, d, f"{side}_foot")[0] > f0[0]


def test_arm_signs(m0):
    d0 = _fk(m0, {})
    h0 = _pos(m0, d0, "l_lowerarm")
    d = _fk(m0, {"laj1": -90, "raj1": -90})  # arms down
    assert _pos(m0, d, "l_lowerarm")[2] < h0[2] - 0.1
    d = _fk(m0, {"laj2": 60, "raj2": -60})  # shoulder roll outward
    assert _pos(m0, d, "l_lowerarm")[1] > h0[1] + 0.05
    assert _pos(m0, d, "r_lowerarm")[1] < -h0[1] - 0.05


def test_stand_pose_in_this_frame(m0):
    """stand_pose(): knees bent forward, feet nearly flat (5 deg toes-up with an upright
    torso), left/right hip roll and ankle roll cancel (foot roll 0)."""
    from envs.nao import stand_pose

    q = np.rad2deg(stand_pose(0))
    d = _fk(m0, dict(zip(C.JOINT_NAMES, q)))
    for s in "lr":
        hip, knee, ankle = (_pos(m0, d, f"{s}_{b}") for b in ("hip2", "shank", "ankle"))
        assert knee[0] > hip[0] and knee[0] > ankle[0]
        fm = d.xmat[mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, f"{s}_foot")].reshape(3, 3)
        assert np.degrees(np.arcsin(fm[2, 0])) == pytest.approx(5.0, abs=0.1)
        assert abs(fm[2, 1]) < 1e-3


def test_contact_pairs_no_self_collision():
    m = build_model(0, n_robots=2, with_ball=True)
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)
    body_robot = {}
    for g in range(m.ngeom):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)
        body_robot[g] = name.split("_")[0] if name.startswith("r") and name[1].isdigit() else name
    for i in range(m.npair):
        g1, g2 = m.pair_geom1[i], m.pair_geom2[i]
        n1 = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g1)
        n2 = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g2)
        if n1.startswith(("r0_", "r1_")):
            assert n1[:3] != n2[:3], (n1, n2)
    one = build_model(0, with_ball=True)
    # 13 colliders against floor and ball, plus ball-floor and ball against the 2 x 3 goal
    # posts and bars
    assert one.npair == 13 + 13 + 1 + 6
    assert build_model(4, with_ball=False).npair == 15
    assert build_model(0, with_ball=False, options=BuildOptions(floor_contacts="feet")).npair == 2
