"""The Booster T1 curriculum (configs/curriculum/t1.yaml, tasks in envs.booster.tasks): it
builds with real blocks from its own task package, bad options fail with one line naming
their place, every T1 task's null policy (stand still) scores the task's failure value,
kick starts keep their clearance in MuJoCo C, the MuJoCo C replays score through the same
functions as the MJX trials, and one layer trains and resumes on a tiny budget.

The T1 package is imported by the ``t1`` fixture (tests/conftest.py), which restores the
task registry afterwards, so the Nao's registry tests (tests/test_task_null_policy.py
counts every declared task) see the registry they expect. The default cases compile one
MJX program (the front getup's null policy, 14 s on the 2 cores); the kick's, the back
getup's and the walk's null policy, the kick trained and resumed, and the full
curriculum's quick run are ``-m slow`` (62 s and 69 s for the kick's two alone).
"""
import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from oll import tasks

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
T1_YAML = os.path.join(ROOT, "configs", "curriculum", "t1.yaml")
SKILL_BLOCKS = {"t1_getup_front": "t1_getup_front", "t1_getup_back": "t1_getup_back",
                "t1_kick": "t1_kick"}


def _spec():
    with open(T1_YAML) as f:
        return yaml.safe_load(f)


def _curriculum(scenarios=2, **budget):
    from oll.config import build_curriculum

    return build_curriculum(_spec(), {"scenarios": scenarios, **budget})


# --- the curriculum ----------------------------------------------------------------------

def test_the_curriculum_builds_with_real_blocks(t1):
    from envs import walk
    from envs.skills.compiler import load_skill

    cur = _curriculum()
    assert list(cur.order) == ["T1_GetUp_Front", "T1_GetUp_Back", "T1_Walk_ToTarget",
                               "T1_Kick"]
    assert {cur.layers[n].task for n in cur.order} == {
        "t1_getup_front", "t1_getup_back", "t1_walk_to_target", "t1_kick"}
    reg = cur.registry
    for block, skill in SKILL_BLOCKS.items():
        sk = load_skill(skill, robot="T1")
        sl = reg.block_slice(block)
        n = sk.n_pose_params if block == "t1_kick" else sk.n_params
        assert sl.stop - sl.start == n, block
        np.testing.assert_allclose(reg.defaults[sl], np.asarray(sk.defaults)[:n], atol=1e-6)
    sl = reg.block_slice("t1_kick_pos")
    assert reg.names[sl.start:sl.stop] == ("t1_kick_pos.x_offset", "t1_kick_pos.y_offset")
    sl = reg.block_slice("t1_walk")
    t1_walk = walk.walk_param_dict("T1")
    np.testing.assert_allclose(reg.defaults[sl], [t1_walk[k] for k in walk.WALK_PARAM_NAMES],
                               rtol=1e-6)
    # real bounds: not the generic +-1 of a block declared by size, every default inside
    lo, hi, d = reg.lower, reg.upper, reg.defaults
    assert np.all(lo < hi) and np.all(lo <= d) and np.all(d <= hi)
    generic = (lo == -1.0) & (hi == 1.0)
    assert generic.mean() < 0.25, [reg.names[i] for i in np.flatnonzero(generic)]
    # CLI: the file names its package, so its blocks are the real ones there too
    from oll.curriculum import _from_file

    assert _from_file(T1_YAML).registry.size == reg.size


def test_blocks_without_a_provider_are_an_error_naming_them():
    from oll.curriculum import Curriculum, CurriculumError

    with pytest.raises(CurriculumError, match="t1_getup_front.*no task package provides it"):
        Curriculum.from_dict(_spec())


def test_unknown_options_fail_with_one_line_naming_their_place(t1):
    cur = _curriculum()
    layer = cur.layers["T1_Kick"]
    with pytest.raises(tasks.TaskOptionError) as e:
        tasks.make(layer.task, cur, layer, bogus=1)
    msg = str(e.value)
    assert "\n" not in msg and "'t1_kick'" in msg and "T1_Kick" in msg and "bogus" in msg
    with pytest.raises(tasks.TaskOptionError, match="T1_GetUp_Back.*unknown physics option"):
        layer = cur.layers["T1_GetUp_Back"]
        tasks.make(layer.task, cur, layer, physics={"iteratons": 2})
    with pytest.raises(tasks.TaskOptionError, match="T1_Kick.*clearance 0.005"):
        tasks.configure("t1_kick", cur.layers["T1_Kick"], clearance=0.005)
    # the Nao's options are not the T1's
    with pytest.raises(tasks.TaskOptionError, match="unknown task option.*body_type"):
        tasks.configure("t1_walk_to_target", cur.layers["T1_Walk_ToTarget"], body_type=2)


def test_train_refuses_a_bad_option_with_one_line(t1, tmp_path):
    from test_bad_input import _load_script, compose

    train = _load_script("train")
    run = tmp_path / "run"
    cfg = compose(["curriculum=t1", "preset=quick", "layers=[T1_Kick]",
                   "+task_options.bogus=1"], run)
    with pytest.raises(SystemExit) as e:
        train.train(cfg)
    msg = str(e.value)
    assert msg.startswith("error: ") and "\n" not in msg and "bogus" in msg, msg
    tasks.set_task_packages(None)


# --- null policies (MJX) -----------------------------------------------------------------

def _layer_task(layer_name, scenarios=2, **options):
    """(curriculum, task) of one T1 layer at ``scenarios`` scenarios."""
    cur = _curriculum(scenarios)
    layer = cur.layers[layer_name]
    return cur, tasks.make(layer.task, cur, layer, **options)


def _null_scores(layer_name, scenarios=2, **options):
    """Per-scenario fitness of the null policy (run=False) and the task's failure value."""
    cur, task = _layer_task(layer_name, scenarios, **options)
    theta = jnp.asarray(cur.registry.defaults, jnp.float32)
    f, m = jax.jit(task.evaluate, static_argnums=2)(theta, jax.random.PRNGKey(3), False)
    return task, float(f), {k: float(v) for k, v in m.items()}


@pytest.mark.parametrize("layer_name", [
    "T1_GetUp_Front",
    pytest.param("T1_GetUp_Back", marks=pytest.mark.slow),
    pytest.param("T1_Walk_ToTarget", marks=pytest.mark.slow),
    pytest.param("T1_Kick", marks=pytest.mark.slow),
])
def test_the_null_policy_scores_the_failure_value(t1, layer_name):
    task, f, m = _null_scores(layer_name)
    fail = tasks.declaration(task.name).failure
    assert task.info["failure"] == fail
    assert f == pytest.approx(fail) and m["fitness_min"] == m["fitness_max"] == pytest.approx(
        fail), m
    if "getup" in task.name:
        assert m["lying_at_start"] == 1.0  # the simulated fall laid the robot down
    if task.name == "t1_kick":
        assert m["start_gap"] >= 0.015 - 1e-4 and m["contact_at_start"] == 0.0


# --- starts ------------------------------------------------------------------------------

def test_kick_starts_keep_their_clearance_in_mujoco_c(t1):
    """The kick's sampler pushes every start back until each collider is 1.5 cm from the
    ball; MuJoCo C's own distance (envs.booster.skills.foot_ball_gap) agrees, also for a
    ballpose that would put the robot into the ball."""
    import mujoco

    from envs.booster import skills as CS
    from envs.booster.sim import CSim

    cur = _curriculum()
    layer = cur.layers["T1_Kick"]
    task = tasks.make(layer.task, cur, layer)
    m, _ = task.info["world"]
    sl = cur.registry.block_slice("t1_kick_pos")
    theta = jnp.asarray(cur.registry.defaults, jnp.float32)
    close = theta.at[sl.start].set(-0.15)  # x_offset: the torso 15 cm behind the ball centre
    sample = jax.jit(jax.vmap(task.info["sample_start"], in_axes=(None, 0)))
    sim = CSim(m, "T1")
    for th in (theta, close):
        qs, gaps = sample(th, jax.random.split(jax.random.PRNGKey(0), 6))
        for q, g in zip(np.asarray(qs, np.float64), np.asarray(gaps)):
            sim.d.qpos[:] = q
            mujoco.mj_forward(sim.m, sim.d)
            c_gap = CS.foot_ball_gap(sim)
            assert c_gap >= 0.015 - 2e-4 and abs(c_gap - g) < 1e-3, (c_gap, g)


def test_the_kick_world_has_the_servers_air(t1):
    """The kick task's world carries the server's air (fluid forces): a ball rolled at 6 m/s
    in it travels as in the server's physics (our C model) within 1 %; without the air it
    would travel over 20 % further, which is how far the MJX kick overshot C's."""
    from envs.booster.model import build_model
    from envs.booster.tasks import common, kick

    physics = kick.T1KickConfig().resolve().physics
    assert physics["fluid"] is True
    m_task = common.world(True, physics)[0]
    m_still = common.world(True)[0]  # the MJX default: no air
    server = common.ball_travel_c(build_model("T1", with_ball=True, mjx=False), 6.0, 3.0)
    assert m_task.opt.density == pytest.approx(1.2)
    assert abs(common.ball_travel_c(m_task, 6.0, 3.0) - server) < 0.01 * server
    assert common.ball_travel_c(m_still, 6.0, 3.0) > 1.2 * server


@pytest.mark.slow
def test_mjx_rolls_the_ball_through_the_air_as_mujoco_c(t1):
    """MJX computes the fluid forces as MuJoCo C does: the kick world's ball rolled at
    6 m/s for 3 s lands within 1 % of C's."""
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        from mujoco import mjx
    from envs.booster.tasks import common, kick

    m, mx = common.world(True, kick.T1KickConfig().resolve().physics)
    bq, d = common.Layout.of(m).ball_q, common.rolling_ball(m, 6.0)
    dx = jax.jit(lambda x: jax.lax.fori_loop(0, 600, lambda i, y: mjx.step(mx, y), x))(
        mjx.put_data(m, d))
    mjx_travel = float(dx.qpos[bq]) - float(d.qpos[bq])
    c_travel = common.ball_travel_c(m, 6.0, 3.0)
    assert abs(mjx_travel - c_travel) < 0.01 * c_travel, (mjx_travel, c_travel)


# --- MuJoCo C replays: the same scores ---------------------------------------------------

def test_mujoco_c_replays_score_the_null_policy_as_the_failure(t1):
    from envs.booster.tasks import getup, kick, replay

    r = replay.getup(face_down=True, null=True)
    assert r["fitness"] == pytest.approx(-getup.WINDOW) == pytest.approx(
        tasks.declaration("t1_getup_front").failure)
    r = replay.kick(null=True)
    assert r["fitness"] == kick.FAILURE and not r["kicked"] and r["start_gap"] >= 0.01


def test_the_scores_read_plain_arrays(t1):
    """getup.score / kick.score are the ones the MJX trials call; on hand-made records they
    give the Nao's definitions (envs.tasks.measure)."""
    from envs.booster.tasks import getup, kick

    T = 300
    up = np.zeros(T, bool)
    up[100:] = True  # stands from the end of cycle 100 (2.02 s) on
    f, m = getup.score(up, 0.0, 6.0)
    assert float(m["time_not_standing"]) == pytest.approx(2.0) and float(f) == pytest.approx(-2.0)
    f, _ = getup.score(up, -1.0, 6.0)  # not lying at the skill's start: a failed trial
    assert float(f) == -6.0
    ball = np.tile([1.0, 0.0, 0.11], (T, 1))
    rec = {"ball": ball, "ball_vel": np.zeros((T, 3)), "ball_gap": np.full(T, 0.05),
           "up": np.ones(T), "torso_pos": np.tile([0.7, 0.0, 0.66], (T, 1))}
    f, m = kick.score(rec, ball[0], 0.2, 0.11, 1.0)
    assert float(f) == kick.FAILURE and not bool(m["kicked"])
    ball2 = ball.copy()
    ball2[60:, 0] += np.linspace(0.0, 3.0, T - 60)
    rec2 = dict(rec, ball=ball2, ball_gap=np.where(np.arange(T) == 59, -0.001, 0.05))
    rec2["torso_pos"] = rec["torso_pos"].copy()
    rec2["torso_pos"][200:, 2] = 0.1  # lies on the floor after the kick: a fall
    f, m = kick.score(rec2, ball[0], 0.2, 0.11, 1.0)
    assert bool(m["kicked"]) and bool(m["fell"])
    assert float(f) == pytest.approx(float(m["dist_forward"]) - 1.0)


# --- training and resuming ---------------------------------------------------------------

@pytest.mark.slow
def test_a_layer_trains_and_resumes_on_a_tiny_budget(t1, tmp_path):
    """T1_Kick at 2 candidates x 2 scenarios: one generation, stopped, then resumed to two;
    the resumed run continues the checkpoint (its first generation is not redone) and writes
    the layer's parameter file with the kick's real names."""
    from oll.runner import run_curriculum

    cur = _curriculum(scenarios=1, population=2, generations=2)
    run = str(tmp_path / "run")
    kw = dict(layers=["T1_Kick"], checkpoint_every=1, progress=False, tensorboard=False)
    first = run_curriculum(cur, run, stop_after_generations=1, **kw)
    assert first.completed == []
    assert os.listdir(os.path.join(run, "checkpoints"))
    second = run_curriculum(cur, run, **kw)
    assert second.completed == ["T1_Kick"]
    with open(os.path.join(run, "metrics.jsonl")) as f:
        gens = [yaml.safe_load(line)["generation"] for line in f if '"T1_Kick"' in line]
    assert gens == [1, 2]
    text = open(os.path.join(run, "params", "T1_Kick.txt")).read()
    assert "t1_kick_pos.x_offset" in text and "t1_kick.kk1_le1" in text
    fit = second.results["T1_Kick"]["best_fitness"]
    assert np.isfinite(fit) and fit >= -2.0


@pytest.mark.slow
def test_the_quick_preset_runs_the_whole_curriculum_and_resumes(t1, tmp_path):
    """``python scripts/train.py curriculum=t1 preset=quick`` in-process (the default
    agent_card=quick: the Nao's agent card is not the T1's, so no card is written), then
    again on the same folder: nothing redone."""
    from test_bad_input import _load_script, compose

    train = _load_script("train")
    run = tmp_path / "run"
    cfg = compose(["curriculum=t1", "preset=quick"], run)
    r1 = train.train(cfg)
    assert r1.completed == ["T1_GetUp_Front", "T1_GetUp_Back", "T1_Walk_ToTarget", "T1_Kick"]
    n = sum(1 for _ in open(run / "metrics.jsonl"))
    r2 = train.train(cfg)
    assert r2.completed == r1.completed and sum(1 for _ in open(run / "metrics.jsonl")) == n
    assert (run / "params" / "all.txt").is_file()
    assert r1.cards == [] and not (run / "agent_card.json").exists()
    tasks.set_task_packages(None)


def test_the_command_line_tools_build_a_t1_layer_from_the_file_alone(t1):
    """``scripts/eval_layer.py --curriculum configs/curriculum/t1.yaml`` (``build_layer``)
    takes the file's own task_packages and passes no Nao ``body_type``; the Nao's agent
    card does not claim the T1 curriculum."""
    from envs.agent_card import is_robot_curriculum
    from envs.tasks.build import build_layer

    cur, layer, options, task = build_layer(T1_YAML, "T1_Kick", scenarios=1)
    assert task.name == "t1_kick" and layer.budget.scenarios == 1 and "body_type" not in options
    assert not is_robot_curriculum(cur)
    with pytest.raises(tasks.TaskOptionError, match="body_type"):
        build_layer(T1_YAML, "T1_Kick", body_type=2)
    tasks.set_task_packages(None)


# --- the getup task replayed in MuJoCo C, trial for trial ---------------------------------

def test_the_getup_tasks_c_replay_scores_the_null_policy_as_the_failure(t1):
    cur, task = _layer_task("T1_GetUp_Front", 2)
    out = task.info["replay_c"](cur.registry.defaults, jax.random.PRNGKey(5), null=True)
    assert out["per_scenario"] == [-6.0, -6.0] and out["fitness"] == -6.0
    assert out["lying_at_start"] == 1.0  # the task's pushed falls lie the robot down in C too
    assert 1.0 <= out["skill_start"] <= 2.0


@pytest.mark.slow
def test_the_getup_task_in_mjx_and_its_c_replay_agree_over_the_same_scenarios(t1):
    """The back getup's C search candidate over 8 of the task's scenarios (seed 20261215):
    measured 2026-12-25, MJX -5.32 / C -5.30, the library -5.45 / -5.13."""
    from envs.tasks.build import build_layer

    cand = os.path.join(ROOT, "results", "t1_getup_c_search_2026-12-23",
                        "t1_getup_back.taskstarts.best.txt")
    cur, layer, _, task = build_layer(T1_YAML, "T1_GetUp_Back", scenarios=8)
    theta = cur.registry.read_param_files([cand])
    key = jax.random.PRNGKey(20261215)
    f, m = jax.jit(task.evaluate)(jnp.asarray(theta, jnp.float32), key)
    c = task.info["replay_c"](theta, key)
    assert len(c["per_scenario"]) == 8
    assert c["lying_at_start"] == float(m["lying_at_start"]) == 1.0
    assert abs(c["skill_start"] - float(m["skill_start"])) < 0.1
    assert abs(c["fitness"] - float(f)) < 0.5, (c["fitness"], float(f))


def test_the_c_replay_gives_the_same_trials_in_worker_processes(t1):
    cur, task = _layer_task("T1_GetUp_Back", 2)
    replay = task.info["replay_c"]
    key = jax.random.PRNGKey(6)
    one = replay(cur.registry.defaults, key, processes=1)
    two = replay(cur.registry.defaults, key, processes=2)
    assert one == two and len(one["per_scenario"]) == 2


def test_the_c_replay_of_a_population_is_each_candidates_own_replay(t1):
    """``replay_c_population``: every candidate on the same scenarios, each result what
    ``replay_c`` gives for it alone, in one worker pool."""
    import concurrent.futures
    import multiprocessing

    cur, task = _layer_task("T1_GetUp_Back", 2)
    key = jax.random.PRNGKey(6)
    lib = np.asarray(cur.registry.defaults, np.float64)
    other = lib.copy()
    other[cur.registry.indices(["t1_getup_back"])] += 0.3 * cur.registry.scales[
        cur.registry.indices(["t1_getup_back"])]
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=ctx) as pool:
        both = task.info["replay_c_population"](np.stack([lib, other]), key, pool=pool)
    assert both[0] == task.info["replay_c"](lib, key, processes=1)
    assert both[1] == task.info["replay_c"](other, key, processes=1)
    assert both[0]["per_scenario"] != both[1]["per_scenario"]


def test_the_c_replay_traces_its_trials_without_changing_them(t1):
    """``trace=True`` adds each trial's anatomy and leaves every score as it was."""
    cur, task = _layer_task("T1_GetUp_Back", 2)
    key = jax.random.PRNGKey(6)
    plain = task.info["replay_c"](cur.registry.defaults, key, processes=1)
    traced = task.info["replay_c"](cur.registry.defaults, key, processes=1, trace=True)
    rows = traced.pop("anatomy")
    assert traced == plain and len(rows) == 2
    assert np.mean([r["standing_at_end"] for r in rows]) == plain["standing_at_end"]
    for r in rows:
        assert r["skill_end"] > 0 and r["longest_standing"] <= 6.0
    # ``after`` commands the cycles after the skill: the plain stand is the task's with its
    # after-skill options at 0, and differs from the default balanced crouch
    _, flat = _layer_task("T1_GetUp_Back", 2, after_crouch_deg=0.0, after_lean_gain=0.0,
                          after_rate_gain=0.0)
    stood = task.info["replay_c"](cur.registry.defaults, key, processes=1, after=_plain_stand)
    assert stood == flat.info["replay_c"](cur.registry.defaults, key, processes=1)
    assert stood["per_scenario"] != plain["per_scenario"]


def _plain_stand(sim):
    from envs.booster.servo import stand_command

    return stand_command("T1")


def test_the_anatomy_of_a_trial_that_rises_and_topples():
    from envs.booster.tasks.replay import anatomy

    n, start = 400, 60  # the window is cycles 60-359 (6 s)
    st = np.zeros(n, bool)
    st[160:185] = True  # stands from the end of cycle 160 (2.02 s after the start) for 0.5 s
    tilt = np.zeros(n, np.float32)
    tilt[185] = -0.52  # leaning back when it stops standing
    a = anatomy({"standing": st, "start": start, "skill_end": 161, "forward_tilt": tilt}, 6.0)
    assert a == {"first_standing": 2.02, "skill_end": 2.02, "lost": 2.52,
                 "tilt_when_lost": -0.52, "longest_standing": 0.5, "standing_at_end": False}
    st[300:] = True  # up again to the end of the record
    a = anatomy({"standing": st, "start": start, "skill_end": 161, "forward_tilt": tilt}, 6.0)
    assert a["standing_at_end"] and a["longest_standing"] == 1.2 and a["lost"] == 2.52
    never = anatomy({"standing": np.zeros(n, bool), "start": start, "skill_end": 161,
                     "forward_tilt": tilt}, 6.0)
    assert never["first_standing"] is None and never["lost"] is None
    assert not never["standing_at_end"] and never["longest_standing"] == 0.0


# --- after the getup: the balanced crouch -------------------------------------------------

def test_the_after_skill_stand_is_the_stand_at_zero_and_leans_against_a_tilt(t1):
    from envs.booster import constants as BC
    from envs.booster.tasks import common

    stand = BC.stand_pose("T1")
    upright = np.eye(3)
    np.testing.assert_array_equal(common.after_skill_targets(stand, 0.0, 0.0, 0.0, upright, 0.3),
                                  stand)
    a = np.radians(10.0)  # leaning 10 deg forward about the torso's y axis, heading +x
    fwd = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    assert common.forward_tilt(fwd) == pytest.approx(np.sin(a))
    q = common.after_skill_targets(stand, 20.0, 1.0, 0.05, fwd, 0.2)
    qj = common.after_skill_targets(jnp.asarray(stand, jnp.float32), 20.0, 1.0, 0.05,
                                    jnp.asarray(fwd, jnp.float32), 0.2, jnp)
    np.testing.assert_allclose(np.asarray(qj), q, atol=1e-6)
    acts = BC.actuators("T1")
    c = np.radians(20.0)
    for side in "lr":
        i = {j: acts.index(side + j) for j in ("le1", "le4", "le5")}
        assert q[i["le1"]] == pytest.approx(stand[i["le1"]] - c)
        assert q[i["le4"]] == pytest.approx(stand[i["le4"]] + 2 * c)
        assert q[i["le5"]] == pytest.approx(stand[i["le5"]] - c + a + 0.05 * 0.2)
    others = [k for k, n in enumerate(acts) if n[1:] not in ("le1", "le4", "le5")]
    np.testing.assert_array_equal(q[others], stand[others])


def test_the_after_skill_options_keep_old_runs_identity_and_refuse_bad_values(t1):
    back = tasks.resolved_config("t1_getup_back")
    assert (back["after_crouch_deg"], back["after_lean_gain"], back["after_rate_gain"]) == (
        20.0, 1.0, 0.05)
    plain = tasks.resolved_config("t1_getup_back", after_crouch_deg=0.0, after_lean_gain=0.0,
                                  after_rate_gain=0.0)  # the runs recorded before the options
    assert not any(k.startswith("after_") for k in plain)
    with pytest.raises(tasks.TaskOptionError, match=r"after_crouch_deg must be in \[0, 30\]"):
        tasks.configure("t1_getup_back", None, after_crouch_deg=40.0)
    with pytest.raises(tasks.TaskOptionError, match="after_lean_gain must be finite"):
        tasks.configure("t1_getup_back", None, after_lean_gain=float("nan"))
