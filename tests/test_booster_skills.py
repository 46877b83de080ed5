"""Skills on the Booster T1 in MuJoCo C (envs.booster.skills): the joint tables of the skill
language, the T1 library files, the kick, the getups and the null policy.

Numbers measured on our T1 model in MuJoCo C (docs/league.md, "Skills on the T1 and K1")."""
import os

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_enable_concurrency_optimized_scheduler=false")

import mujoco
import numpy as np
import pytest

from envs.booster import constants as BC
from envs.skills import compiler as C
from envs.skills import language as L
from envs.skills import tables as TB
from envs.skills.joints import joint_limits

T1_TEXT = "STARTSKILL A\nSTARTSTATE\nsettar {} 10 end\nwait 0.1 end\nENDSTATE\nENDSKILL\n"


def test_nao_table_is_the_old_nao_constants():
    assert C.EFFECTOR_ORDER[:2] == ("EFF_H1", "EFF_H2") and C.N_JOINTS == 24
    lo, hi = joint_limits(0)
    np.testing.assert_array_equal(TB.NAO.limits()[0], lo)
    np.testing.assert_array_equal(TB.NAO.limits()[1], hi)
    assert C.INITIAL_POSE_DEG["EFF_H2"] == -45.0 and C.INITIAL_POSE[1] == -45.0 * np.pi / 180


@pytest.mark.parametrize("robot", ["T1", "K1"])
def test_booster_table_is_the_servers_actuators(robot):
    t = TB.booster_table(robot)
    assert t.effectors == BC.actuators(robot) and t.n_default == len(BC.actuators(robot))
    np.testing.assert_array_equal(np.array([t.lower, t.upper]).T, BC.joint_ranges(robot))
    np.testing.assert_allclose(t.initial_pose(), BC.stand_pose(robot))
    assert ("WAIST" in t.groups) == (robot == "T1")


def _mirrored_axis(a):  # a hinge axis is a pseudovector: reflecting y -> -y maps it so
    return np.array([-a[0], a[1], -a[2]])


@pytest.mark.parametrize("robot", ["T1", "K1"])
def test_mirror_rule_matches_the_models_hinge_axes(robot):
    from envs.booster.model import build_model

    m = build_model(robot)
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    axis = {a: d.xaxis[m.joint(j).id] for a, j in zip(BC.actuators(robot), BC.joints(robot))}
    t = TB.booster_table(robot)
    for a in t.effectors:
        other, neg = L.mirror_effector(a, t)
        image = _mirrored_axis(axis[a])
        same = np.allclose(image, axis[other], atol=0.02)
        flipped = np.allclose(image, -axis[other], atol=0.02)
        assert same != flipped and neg == flipped, (a, other, axis[a], axis[other])


def test_bad_effector_names_are_one_line_errors_naming_file_and_line():
    t1 = TB.booster_table("T1")
    with pytest.raises(L.SkillSyntaxError) as e:
        C.compile_text(T1_TEXT.format("EFF_LL1"), path="a.skl", table=t1)
    msg = str(e.value)
    assert msg.startswith("a.skl:3:8: expected a joint name (he1, he2, lae1 ... rle6")
    assert "\n" not in msg and e.value.line == 3
    with pytest.raises(L.SkillSyntaxError, match=r"b.skl:3:8: unknown joint 'LLE1' \(did you mean lle1"):
        C.compile_text(T1_TEXT.format("LLE1"), path="b.skl", table=t1)
    with pytest.raises(L.SkillSyntaxError, match="K1"):  # the K1 has no waist
        C.compile_text(T1_TEXT.format("te1"), path="c.skl", table=TB.booster_table("K1"))
    with pytest.raises(L.SkillSyntaxError, match="EFF_H1"):  # and the Nao none of these
        C.compile_text(T1_TEXT.format("lle1"), path="d.skl")


def test_booster_skill_compiles_to_actuator_columns_and_clips_to_t1_limits():
    from envs.skills import engine as E

    t1 = TB.booster_table("T1")
    sk = C.compile_text("STARTSKILL A\nSTARTSTATE\nsettar lle4 -50 rae2 30 end\nwait 0.04 end\n"
                        "ENDSTATE\nSTARTSTATE\nreset ARM_RIGHT end\nwait 0.02 end\nENDSTATE\n"
                        "ENDSKILL\nREFLECTSKILL A B\n", table=t1)
    a, b = sk["A"], sk["B"]
    assert a.abs_mask.shape == (2, 23) and a.effector_names == BC.actuators("T1")
    tgt, _, _ = E.run_open_loop(a, n_cycles=3)
    i = t1.index
    assert float(tgt[0, i["lle4"]]) == 0.0  # knee range starts at 0
    assert float(tgt[0, i["rae2"]]) == pytest.approx(np.radians(30), abs=1e-6)
    assert float(tgt[2, i["rae2"]]) == pytest.approx(BC.stand_pose("T1")[i["rae2"]], abs=1e-6)
    tb = np.degrees(b.tables_numpy()[0].targets[0])
    assert tb[i["rle4"]] == pytest.approx(-50) and tb[i["lae2"]] == pytest.approx(-30)  # roll negated


@pytest.mark.parametrize("name", ["t1_getup_front", "t1_getup_back", "t1_kick"])
def test_t1_library_files_compile_with_declared_parameters(name):
    skills = C.load_library(name)
    for s in skills.values():
        assert s.table is TB.booster_table("T1") and s.n_params > 10
        assert np.all((s.lower <= s.defaults) & (s.defaults <= s.upper))


def test_kick_ballpose_leaves_the_foot_clear_of_the_ball():
    from envs.booster import skills as BS

    for which in ("T1_KICK_LEFT", "T1_KICK_RIGHT"):
        sk = C.load_skill("t1_kick", which=which)
        assert BS.foot_ball_gap_at("T1", sk) >= BS.CLEARANCE
    from envs.booster.model import build_model
    from envs.booster.sim import CSim

    off = C.load_skill("t1_kick").tables_numpy()[1] + np.array([0.10, 0.0, 0.0])
    with pytest.raises(ValueError, match="cm from the ball"):  # 10 cm closer: too close
        BS.stand_behind_ball(CSim(build_model("T1", with_ball=True), "T1"), off)


KICK_MIN_X = 3.0  # m forward; measured (docs/league.md)


@pytest.mark.parametrize("which", ["T1_KICK_LEFT", "T1_KICK_RIGHT"])
def test_t1_kick_moves_the_ball_forward(which):
    from envs.booster import skills as BS

    r = BS.measure_kick("T1", "t1_kick", which=which)
    assert r["x"] >= KICK_MIN_X and abs(r["y"]) < 0.3 * r["x"], r


def test_null_policy_neither_kicks_nor_gets_up():
    from envs.booster import skills as BS

    r = BS.measure_kick("T1", "t1_kick", null=True)
    assert r["distance"] < 0.01 and r["standing_at_end"]
    for name, down in (("t1_getup_front", True), ("t1_getup_back", False)):
        g = BS.measure_getup("T1", name, down, null=True)
        assert g["getup_time"] is None
        assert g["trace"]["torso_pos"][:, 2].max() < 0.5 * BS.stand_height("T1")


GETUP_WINDOW = 6.0  # s: the target (lying -> standing for 1 s)


@pytest.mark.xfail(strict=True, reason="not yet: the searched keyframes throw the T1 up to "
                   "standing height for a moment, then it falls (docs/league.md)")
@pytest.mark.parametrize("name,down", [("t1_getup_front", True), ("t1_getup_back", False)])
def test_t1_getup_stands_up_within_the_window(name, down):
    from envs.booster import skills as BS

    g = BS.measure_getup("T1", name, down, hold=GETUP_WINDOW)
    assert g["getup_time"] is not None and g["getup_time"] <= GETUP_WINDOW, g["getup_time"]


def test_robot_line_selects_the_table_and_survives_printing():
    text = "ROBOT T1\n" + T1_TEXT.format("lle1")
    f = L.parse(text)
    assert f.table is TB.booster_table("T1")
    again = L.parse(L.format_file(f))
    assert again == f and again.table is f.table
    with pytest.raises(L.SkillSyntaxError, match="x.skl:1:7: unknown robot T9"):
        L.parse("ROBOT T9\n", "x.skl")
    with pytest.raises(L.SkillSyntaxError, match="ROBOT must be the first"):
        L.parse(T1_TEXT.format("EFF_H1") + "ROBOT T1\n")
