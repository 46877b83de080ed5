"""The sim-to-sim gap measurements (envs.agents.rcssmj.gap): one definition per measurement,
the same parameter files in every place.

Default part: the definitions on hand-made records, MuJoCo C's walk and kick against the
numbers of docs/league.md, the parameter folder, and bad input (an unknown place or
measurement, a missing folder, bad MJX physics options) as one-line errors naming it.
``-m slow``: MJX against MuJoCo C on our model (two MJX compiles, ~40 s each on the 2-core
machine, cold cache), and the live server against MuJoCo C (starts rcssservermj 0.2.1 in
its own venv, as tests/test_rcssmj_live.py). The tolerances are the gaps measured on
2026-12-23 (docs/league.md, "Sim-to-sim gap (T1)") with a margin: they catch a change of
the measurement or of a place, not the physics' own spread.
"""
import math
import shutil

import numpy as np
import pytest

from envs.agents.rcssmj import gap


@pytest.fixture(scope="module")
def params(t1):  # the tasks' after-getup stand: the T1 tasks registered
    return gap.load_params()


# --- definitions ---------------------------------------------------------------------------

def test_walk_measure_is_along_the_start_heading(t1):
    yaw = math.pi / 2  # heading +y: forward is +y, left is -x
    n = 100
    pos = np.zeros((n, 3))
    pos[:, 1] = np.linspace(0.01, 1.0, n)
    pos[:, 0] = -0.1
    pos[:, 2] = 0.6
    m = gap.walk_measure(pos, np.ones(n), (0.0, 0.0, 0.6), yaw)
    assert m["distance"] == pytest.approx(1.0) and m["sideways"] == pytest.approx(0.1)
    assert m["speed_last_half"] == pytest.approx((1.0 - pos[49, 1]) / (50 * 0.02))
    assert m["fell"] is False
    pos[-1, 2] = 0.1  # the torso below half its stand height: the tasks' fall
    assert gap.walk_measure(pos, np.ones(n), (0.0, 0.0, 0.6), yaw)["fell"] is True


def test_kick_and_getup_measures(t1):
    n = 150
    ball = np.tile([1.0, 0.0, 0.11], (n, 1))
    ball[-1, :2] = (4.0, -0.5)
    torso = np.tile([0.7, 0.1, 0.66], (n, 1))
    up = np.ones(n)
    m = gap.kick_measure(ball, up, torso, ball[0], 0)
    assert (m["ball_forward"], m["ball_sideways"]) == pytest.approx((3.0, -0.5))
    assert m["standing_at_end"] and not m["fell"]
    up[:5] = 0.0  # fallen before the skill's start (index 10) does not count
    assert not gap.kick_measure(ball, up, torso, ball[0], 10)["fell"]
    z = np.full(350, 0.1)
    z[100:] = 0.66  # stands from the end of cycle 101 (2.02 s) on
    g = gap.getup_measure(np.ones(350), np.c_[np.zeros((350, 2)), z])
    assert g["getup_time"] == pytest.approx(2.02) and g["torso_z_max"] == pytest.approx(0.66)
    # the task's window is the first 300 cycles: standing in 200 of them (100 not)
    assert g["standing_s"] == pytest.approx(4.0) and g["standing_at_end"]
    assert g["task_score"] == pytest.approx(-2.0)  # fitness.getup: minus the time not standing
    lying = gap.getup_measure(np.ones(350), np.c_[np.zeros((350, 2)), np.full(350, 0.1)])
    assert lying["getup_time"] is None and lying["standing_s"] == 0.0
    assert lying["task_score"] == pytest.approx(-6.0) and not lying["standing_at_end"]


def test_the_getup_stand_after_the_skill(t1):
    """``--getup-stand``: the getup tasks' after-skill stand (their config's defaults) or the
    plain stand; anything else a one-line error."""
    from envs.booster.tasks.getup import T1GetupConfig

    d = T1GetupConfig()
    assert gap.getup_after("task") == (d.after_crouch_deg, d.after_lean_gain, d.after_rate_gain)
    assert gap.getup_after("task") != (0.0, 0.0, 0.0)
    assert gap.getup_after("plain") == (0.0, 0.0, 0.0)
    assert gap.load_params(getup_stand="plain").getup_after == (0.0, 0.0, 0.0)
    with pytest.raises(gap.GapError, match="--getup-stand 'lean'"):
        gap.getup_after("lean")


# --- MuJoCo C ------------------------------------------------------------------------------

def test_mujoco_c_walk_and_kick(t1, params):
    """A 100-cycle walk and the kick in MuJoCo C (docs/league.md: the walk's 500 cycles make
    1.21 m; the kick 9.30 m forward at 3 s, the robot falls)."""
    w = gap.measure("c", params, ("walk",), walk_cycles=100)["walk"]
    assert w["cycles"] == 100 and not w["fell"] and 0.05 < w["distance"] < 0.4, w
    k = gap.measure("c", params, ("kick",))["kick"]
    assert k["ball_forward"] == pytest.approx(9.30, abs=0.05), k
    assert k["task_score"] == pytest.approx(k["ball_forward"] - 1.0, abs=1e-3)  # fell: -1
    assert k["fell"] and k["start_gap"] >= 0.01


def test_a_params_folder_overrides_the_library(t1, tmp_path):
    from envs.walk import param_file

    shutil.copy(param_file("T1"), tmp_path / "T1_walk.txt")
    (tmp_path / "t1_getup_back.params").write_text("")
    P = gap.load_params(str(tmp_path))
    assert P.sources["walk"] == str(tmp_path / "T1_walk.txt")
    assert str(tmp_path / "t1_getup_back.params") in P.sources["getup_back"]
    assert "library defaults" in P.sources["kick"]


# --- bad input -----------------------------------------------------------------------------

@pytest.mark.parametrize("argv,named", [
    (["--places", "c,moon"], "'moon'"),
    (["--places", ","], "(none)"),
    (["--only", "kick,dance"], "'dance'"),
    (["--params", "/nonexistent/params"], "'/nonexistent/params'"),
    (["--mjx-physics", "{iterations"], "--mjx-physics"),
    (["--mjx-physics", '{"iteratons": 2}'], "iteratons"),
    (["--walk-cycles", "1"], "--walk-cycles"),
])
def test_bad_input_is_one_line_naming_it(t1, capsys, argv, named):
    assert gap.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("gap: error: ") and err.count("\n") == 1 and named in err, err


def test_bad_place_in_the_library_call(params):
    with pytest.raises(gap.GapError, match="unknown place 'moon'; known: mjx, c, server"):
        gap.measure("moon", params)


# --- MJX against MuJoCo C (slow: MJX compiles) ---------------------------------------------

@pytest.mark.slow
def test_mjx_and_mujoco_c_kick(t1, params):
    """The same start (the ballpose, 10 cycles standing) in both: the ball goes forward as
    far within 5 % (measured with the kick task's air and self-collision: MJX 9.52 m, C
    9.30 m; 11.86 m in MJX without the air) and sideways within 0.5 m of C's (MJX 1.19 m
    left, C 1.38 m left; 0.07 m in MJX without self-collision: docs/league.md)."""
    c = gap.measure("c", params, ("kick",))["kick"]
    x = gap.measure("mjx", params, ("kick",))["kick"]
    print(f"\nkick C {c}\nkick MJX {x}")
    assert x["ball_forward"] == pytest.approx(c["ball_forward"], rel=0.05)
    assert x["fell"] == c["fell"] and x["standing_at_end"] == c["standing_at_end"]
    assert abs(x["ball_sideways"] - c["ball_sideways"]) < 0.5  # the measured gap: 0.19 m


@pytest.mark.slow
def test_mjx_and_mujoco_c_walk(t1, params):
    """The whole walk (500 cycles at 0.3 m/s): with the MJX sole spheres
    (``envs.booster.model``, ``mjx_soles``) MJX walks with C (measured 1.238 m against
    1.209 m forward, -0.194 / -0.161 m sideways, neither falls); with MJX's box-plane soles it
    fell within the first 40 cycles (docs/league.md)."""
    c = gap.measure("c", params, ("walk",))["walk"]
    x = gap.measure("mjx", params, ("walk",))["walk"]
    print(f"\nwalk C {c}\nwalk MJX {x}")
    assert not c["fell"] and not x["fell"]
    assert x["distance"] == pytest.approx(c["distance"], rel=0.1)
    assert abs(x["sideways"] - c["sideways"]) < 0.1


@pytest.mark.slow
def test_mjx_getup_follows_c_with_self_collision_and_air(t1, tmp_path):
    """The back getup of the MuJoCo C search's candidate for the task's starts
    (results/t1_getup_c_search_2026-12-23), placed lying: C gets it up at 2.12 s; MJX with
    the getup tasks' self-collision, air and 30 line-search iterations at the same moment
    and keeps it up about as long (measured: 2.12 s, task score -2.50 against C's -2.10;
    -4.90 at 20 line-search iterations), MJX without self-collision and air never
    (docs/league.md, "The getups on a GPU")."""
    src = "results/t1_getup_c_search_2026-12-23/t1_getup_back.taskstarts.best.txt"
    with open(src) as f:
        lines = [ln.removeprefix("t1_getup_back.") for ln in f if not ln.startswith("#")]
    (tmp_path / "t1_getup_back.params").write_text("".join(lines))
    P = gap.load_params(str(tmp_path), getup_stand="plain")
    c = gap.measure("c", P, ("getup_back",))["getup_back"]
    x = gap.measure("mjx", P, ("getup_back",))["getup_back"]
    old = gap.measure("mjx", P, ("getup_back",),
                      physics={"self_collision": False, "fluid": False})["getup_back"]
    print(f"\ngetup back C {c}\nMJX {x}\nMJX before {old}")
    assert c["getup_time"] == pytest.approx(2.12, abs=0.05)
    assert x["getup_time"] is not None and abs(x["getup_time"] - c["getup_time"]) < 0.1
    assert abs(x["task_score"] - c["task_score"]) < 1.0
    assert old["getup_time"] is None


# --- the live server (slow) ----------------------------------------------------------------

@pytest.fixture(scope="module")
def server_results(params):
    return gap.measure("server", params, ("walk", "kick", "getup_front"))


@pytest.mark.slow
def test_server_walk_agrees_with_mujoco_c(t1, params, server_results):
    c = gap.measure("c", params, ("walk",))["walk"]
    s = server_results["walk"]
    print(f"\nwalk server {s}\nwalk C {c}")
    assert not s["fell"] and not c["fell"]
    assert s["distance"] == pytest.approx(c["distance"], rel=0.1)  # 1.208 vs 1.209 m


@pytest.mark.slow
def test_server_kick_and_getup_against_mujoco_c(t1, params, server_results):
    c = gap.measure("c", params, ("kick", "getup_front"))
    s = server_results
    print(f"\nserver {s}\nC {c}")
    assert s["kick"]["ball_forward"] == pytest.approx(c["kick"]["ball_forward"], rel=0.15)
    assert s["kick"]["fell"] == c["kick"]["fell"]
    assert s["getup_front"]["getup_time"] is None and c["getup_front"]["getup_time"] is None
    assert s["getup_front"]["torso_z_max"] == pytest.approx(
        c["getup_front"]["torso_z_max"], abs=0.05)
