"""envs.nao.profile: the staged step is the real step, and the profile reports every stage."""
import contextlib
import io
import json

import jax
import numpy as np
import pytest

with contextlib.redirect_stdout(io.StringIO()):
    from mujoco import mjx

from envs.nao import build_model
from envs.nao.profile import STAGES, profile_step, stage_step, standing_states
from envs.nao.servo import physics_step_mjx, servo_rows


@pytest.fixture(scope="module")
def world():
    m = build_model(0, with_ball=False)
    mm = mjx.put_model(m)
    return m, mm, standing_states(m, mm, 2, seed=3)


@pytest.mark.slow  # compiles the physics step twice (about 55 s cold on 2 cores)
def test_stage_chain_equals_the_physics_step(world):
    _, mm, states = world
    d = jax.tree_util.tree_map(lambda x: x[0], states.data)
    want = jax.jit(lambda d: physics_step_mjx(mm, d, servo_rows(mm)))(d)
    got = jax.jit(lambda d: stage_step(mm, d))(d)
    np.testing.assert_allclose(np.asarray(got.qpos), np.asarray(want.qpos), atol=1e-6)
    np.testing.assert_allclose(np.asarray(got.qvel), np.asarray(want.qvel), atol=1e-4)


def test_standing_states_differ_only_in_hinge_velocities(world):
    m, _, states = world
    qvel = np.asarray(states.data.qvel)
    assert not np.allclose(qvel[0], qvel[1])
    free = [a for j, a in enumerate(m.jnt_dofadr) if m.jnt_type[j] == 0]
    for a in free:
        np.testing.assert_array_equal(qvel[:, a:a + 6], 0.0)
    with pytest.raises(ValueError, match="batch"):
        standing_states(m, mjx.put_model(m), 0)


@pytest.mark.slow  # compiles every stage on its own (about 2 min on 2 cores)
def test_profile_reports_every_stage(world, tmp_path):
    _, mm, states = world
    with pytest.raises(ValueError, match="repeats"):
        profile_step(mm, states, repeats=0)
    r = profile_step(mm, states, repeats=1)
    assert [s["stage"] for s in r["stages"]] == list(STAGES)
    assert all(s["ms"] > 0 for s in r["stages"])
    assert abs(sum(s["share"] for s in r["stages"]) - 1.0) < 1e-9
    assert r["batch"] == 2 and r["substeps"] == 4
    assert r["step_ms"] > 0 and r["cycle_ms"] > 0
    json.dumps(r)  # plain numbers: the script writes it as JSON


def test_cli_refuses_unknown_physics_options_in_one_line():
    from scripts.profile_step import physics_options

    assert physics_options("iterations=1,floor_contacts=legs") == {
        "iterations": 1, "floor_contacts": "legs"}
    assert physics_options("") == {}
    with pytest.raises(SystemExit, match="unknown option.*'iterationz'"):
        physics_options("iterationz=1")
    with pytest.raises(SystemExit, match="key=value"):
        physics_options("iterations")
