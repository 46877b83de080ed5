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
    from envs.skills import sim as S

    met, _ = S.run_kick(world, C.load_skill("kick_fast"), after=2.0)
    assert met["touched"] and met["kick_time"] < 0.5, met
    assert met["ball_forward"] > 0.3 and not met["fell"], met


def test_learned_fast_kick_replays_with_the_task_settle_time():
    """The GPU-learned fast kick (results/, 300 generations) replays as docs/results.md says:
    far with the task's 0.2 s behind the ball, worse than the start after the CLI's 1 s."""
    from envs.skills.cli import evaluate

    pf = [os.path.join(ROOT, "results", "kick_fast_300x150x2", "kick_fast.learned.params")]
    short, _, _ = evaluate("kick_fast", param_files=pf, settle=0.2, after=3.0)
    long, _, _ = evaluate("kick_fast", param_files=pf, settle=1.0, after=3.0)
    assert short["ball_forward"] > 2.5 and not short["fell"], short
    assert long["ball_forward"] < 1.0, long


def test_kickoff_touch_moves_the_ball_a_little(world):
    from envs.skills import sim as S

    met, _ = S.run_kick(world, C.load_skill("kickoff_touch"), after=2.0)
    assert met["touched"] and 0.0 < met["ball_distance"] < 0.5 and not met["fell"], met


@pytest.mark.slow
def test_long_kick_three_metres(world):
    from envs.skills import sim as S

    met, _ = S.run_kick(world, C.load_skill("kick_long"), after=6.0)
    assert met["ball_forward"] >= 3.0 and not met["fell"], met


@pytest.mark.parametrize("push", [False, True])
@pytest.mark.parametrize("name,face_down", [("getup_front", True), ("getup_back", False)])
def test_getups_stand_within_4s_and_stay_standing(world, name, face_down, push):
    from envs.skills import sim as S

    met, tr = S.run_getup(world, C.load_skill(name), face_down=face_down, push=push, hold=3.0)
    assert met["standing_at_4s"] and met["standing_at_end"] and met["time_not_standing"] < 2.0, met
    # standing through the last 2 s of the window and the whole hold (getup_back's deep squat
    # dips just under the standing height before ~2 s)
    a = tr.arrays()
    t = a["t"] - a["t"][0]
    st = np.asarray(F.standing(a["torso_quat"], a["torso_pos"][:, 2]))
    assert st[t >= 2.0].all(), met


def test_evaluate_cli_prints_one_json_object():
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "evaluate.py"), "kick_fast",
                        "--body-type", "0", "--json", "--after", "1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["skill"] == "kick_fast" and out["n_params"] == 35 and out["touched"]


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
    from envs.skills import sim as S

    skill = C.load_skill("kick_fast")
    m = mjx.put_model(build_model(0))
    off = skill.tables_numpy()[1]
    poses = jnp.array([[[off[0], off[1], 0.0]]] * 2)
    stand = jnp.asarray(S.stand_pose(0))
    pstate = jax.tree.map(lambda x: jnp.stack([x, x]), E.initial_policy_state(skill))
    states = rollout.make_states(m, poses, stand, jnp.array([[0.0, 0.0]] * 2), pstate)
    thetas = jnp.stack([jnp.asarray(skill.defaults), jnp.asarray(skill.defaults) * 1.02])
    final, _ = rollout.rollout(m, E.make_policy(skill), thetas, states, 40)
    ball = np.asarray(final.obs.ball_pos)
    assert np.all(ball[:, 0] > 0.1), ball
