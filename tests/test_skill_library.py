"""Library skills: parameter counts (Appendix A), blocks, fall detection, and physics runs."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from envs.skills import LIBRARY_SKILLS, SKILL_PARAM_COUNTS
from envs.skills import compiler as C
from envs.skills import fall as F

ROOT = os.path.join(os.path.dirname(__file__), "..")


@pytest.mark.parametrize("name", sorted(SKILL_PARAM_COUNTS))
def test_library_parameter_counts(name):
    skills = C.load_library(name)
    assert tuple(skills) == LIBRARY_SKILLS[name]
    first = skills[LIBRARY_SKILLS[name][0]]
    assert first.n_params == SKILL_PARAM_COUNTS[name]
    for s in skills.values():  # the mirrored skill shares the parameter block
        assert s.param_names == first.param_names
        np.testing.assert_array_equal(s.defaults, first.defaults)
        assert np.all(s.lower <= s.defaults) and np.all(s.defaults <= s.upper)
        assert np.all(s.scales > 0)


def test_blocks_match_the_curriculum_layout():
    want = {"getup_front": {"getup_front": 9}, "getup_back": {"getup_back": 26},
            "kickoff_touch": {"kickoff_touch": 12, "kickoff_touch_pos": 3},
            "kickoff_kick": {"kickoff_kick": 59, "kickoff_kick_pos": 3},
            "kick_fast": {"kick_fast": 33, "kick_fast_pos": 2},
            "kick_long": {"kick_long": 70, "kick_long_pos": 3}}
    for name, blocks in want.items():
        spec = C.load_skill(name).block_spec()
        assert {b: len(v["names"]) for b, v in spec.items()} == blocks
        pos = [b for b in spec if b.endswith("_pos")]
        if pos:
            assert spec[pos[0]]["names"][:2] == ("x_offset", "y_offset")


def test_long_kick_extends_the_kickoff_kick():
    """h1,4 seeds H2,3: the long kick's first 59 parameters are the kickoff kick's, in order."""
    kk, kl = C.load_skill("kickoff_kick"), C.load_skill("kick_long")
    assert [n.replace("kk_", "kl_") for n in kk.pose_names] == list(kl.pose_names[:59])
    assert kk.n_keyframes == kl.n_keyframes


def test_fall_detector_and_getup_choice():
    up = np.array([1.0, 0, 0, 0])
    down, back = F.lying_quat(True), F.lying_quat(False)
    side = np.array([math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0])  # rolled 90 deg
    q = np.stack([up, down, back, side, F.lying_quat(True, yaw=1.0)])
    np.testing.assert_array_equal(F.fallen(q), [False, True, True, True, True])
    assert F.getup_choice(q[1]) == F.GETUP_FRONT and F.getup_choice(q[2]) == F.GETUP_BACK
    assert F.getup_choice(q[4]) == F.GETUP_FRONT
    np.testing.assert_allclose(F.gravity_in_torso(down), [-9.81, 0, 0], atol=1e-9)
    np.testing.assert_array_equal(F.standing(q[:2], np.array([0.34, 0.34])), [True, False])
    import jax.numpy as jnp

    assert int(F.getup_choice(jnp.asarray(back))) == F.GETUP_BACK  # traceable


# ----------------------------------------------------------------------------------------
# Physics (MuJoCo C, the rollout's servo law): a few seconds each
# ----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def world():
    from envs.skills import sim as S

    return S.make_world(0)


def test_fast_kick_contacts_within_half_a_second(world):
    """The hand-written fast kick, replayed as its task measures it (envs.tasks.measure)."""
    from envs.skills import sim as S

    met, _ = S.run_kick(world, C.load_skill("kick_fast"))
    assert met["task"] == "kick_fast_primitive" and met["settle"] == 0.2
    assert met["kicked"] and met["n_touches"] == 1 and not met["contact_at_start"], met
    assert 0.0 < met["kick_time"] < 0.5 and not met["fell"], met
    assert 0.8 < met["dist_forward"] < 1.4 and met["fitness"] == met["dist_forward"], met


LEARNED_FAST = os.path.join(ROOT, "results", "kick_fast_300x150x2", "kick_fast.learned.params")


def test_learned_fast_kick_started_inside_the_ball_is_a_failed_trial():
    """The GPU-learned fast kick (results/, learned before starts were kept clear of the
    ball) stands 5 cm behind the ball centre: from that nominal start its leg is inside the
    ball, which is ejected by the contact, not kicked. The shared measurement voids such a
    trial (contact_at_start, fitness -1) however far the ball goes; from the task's start
    (pushed back until 1.5 cm clear) it is an ordinary, weak kick."""
    from envs.skills import sim as S

    skill = C.load_library("kick_fast", extra_param_files=[LEARNED_FAST])["KICK_FAST_LEFT"]
    world = S.make_world(0)
    nominal, _ = S.run_kick(world, skill, push_clear=False)
    assert nominal["contact_at_start"] and not nominal["kicked"], nominal
    assert nominal["fitness"] == -1.0 and nominal["dist_forward"] > 1.0, nominal
    clear, _ = S.run_kick(world, skill)
    assert not clear["contact_at_start"], clear
    assert clear["fitness"] < nominal["dist_forward"], (clear, nominal)


def test_kickoff_touch_moves_the_ball_a_little(world):
    from envs.skills import sim as S

    met, _ = S.run_kick(world, C.load_skill("kickoff_touch"))
    assert met["n_touches"] >= 1 and 0.0 < met["ball_travel"] < 0.5 and not met["fell"], met


@pytest.mark.slow
def test_long_kick_two_and_a_half_metres(world):
    from envs.skills import sim as S

    met, _ = S.run_kick(world, C.load_skill("kick_long"))
    assert met["kicked"] and met["dist_forward"] >= 2.3 and not met["fell"], met


@pytest.mark.parametrize("name,face_down", [("getup_front", True), ("getup_back", False)])
def test_getups_stand_from_lying_at_rest_and_stay_standing(world, name, face_down):
    """From lying at rest (settled 0.5 s) the getup's task metrics (4 s from its start) and
    a 3 s hold."""
    from envs.skills import sim as S

    skill = C.load_skill(name)
    S.start_lying(world, face_down)
    n = int(round(skill.duration() / S.CYCLE))
    tr = S.run_skill(world, skill, None, skill_cycles=n,
                     hold_cycles=int(round((S.GETUP_WINDOW + 3.0) / S.CYCLE)) - n)
    met = S.getup_metrics(tr)
    assert met["standing_at_end"] and met["standing_after_hold"], met
    assert met["time_not_standing"] < 2.0 and met["fitness"] == -met["time_not_standing"], met
    # standing through the last 2 s of the window and the whole hold (getup_back's deep squat
    # dips just under the standing height before ~2 s)
    a = tr.arrays()
    st = np.asarray(F.standing(a["torso_quat"], a["torso_pos"][:, 2]))
    assert st[a["t"] > 2.0].all(), met


@pytest.mark.parametrize("name,face_down", [("getup_front", True), ("getup_back", False)])
def test_getup_replay_reports_the_task_metrics(world, name, face_down):
    """The replay of the getup task's own start (tipped over, the getup starting at the
    first fallen cycle) reports measure.getup's metrics; the window opens at the fall."""
    from envs.skills import sim as S

    met, _ = S.run_getup(world, C.load_skill(name), face_down=face_down, push=True, hold=0.5)
    assert met["task"] == f"{name}_primitive" and met["fell"], met
    assert 0.1 < met["fall_time"] < 0.6, met
    assert 0.0 <= met["time_not_standing"] <= 4.0, met
    assert met["fitness"] == -met["time_not_standing"], met


@pytest.mark.slow  # 16 s (a subprocess); test_evaluate_reports_the_metric_names_of_eval_layer
# covers the same measurement in-process, test_walk_course the evaluate.py CLI's JSON
def test_evaluate_cli_prints_one_json_object():
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "evaluate.py"), "kick_fast",
                        "--body-type", "0", "--json", "--after", "1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["skill"] == "kick_fast" and out["n_params"] == 35 and out["kicked"]
    assert out["settle"] == 0.2 and out["seconds"] == 1.0


def test_evaluate_reports_the_metric_names_of_eval_layer():
    """evaluate.py (C replay) and eval_layer.py (MJX task) print the same measure.kick
    names, plus the fitness; the replay adds only named replay-only extras."""
    import jax.numpy as jnp

    from envs.skills.cli import evaluate
    from envs.tasks import measure

    out, _, _ = evaluate("kick_fast", after=1.0)
    t = np.arange(1, 6) * 0.02
    rec = {"time": t, "ball": np.zeros((5, 3)), "ball_vel": np.zeros((5, 3)),
           "ball_gap": np.ones(5), "fallen": np.zeros(5, bool)}
    names = set(measure.kick(rec, jnp.zeros(3), 0.0)) | {"fitness"}
    assert names <= set(out), names - set(out)


@pytest.mark.slow
def test_fast_kick_in_the_mjx_rollout():
    """The engine as the rollout's policy hook: a batch of two worlds (defaults and a
    perturbed candidate) kicks the ball forward."""
    import jax
    import jax.numpy as jnp

    from envs import rollout
    from mujoco import mjx

    from envs.nao.model import build_model
    from envs.skills import engine as E
    from envs.nao import stand_pose

    skill = C.load_skill("kick_fast")
    m = mjx.put_model(build_model(0))
    off = skill.tables_numpy()[1]
    poses = jnp.array([[[off[0], off[1], 0.0]]] * 2)
    stand = jnp.asarray(stand_pose(0))
    pstate = jax.tree.map(lambda x: jnp.stack([x, x]), E.initial_policy_state(skill))
    states = rollout.make_states(m, poses, stand, jnp.array([[0.0, 0.0]] * 2), pstate)
    thetas = jnp.stack([jnp.asarray(skill.defaults), jnp.asarray(skill.defaults) * 1.02])
    final, _ = rollout.rollout(m, E.make_policy(skill), thetas, states, 40)
    ball = np.asarray(final.obs.ball_pos)
    assert np.all(ball[:, 0] > 0.1), ball
