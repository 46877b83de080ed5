"""The PPO baseline through brax (envs/ppo, scripts/ppo.py; issue 19 item 4).

Default suite: the modules import (brax included), configs check, brax's step arithmetic,
the CMA-ES layer's budget, the course the final evaluation uses. Slow: the env resets and
steps (shapes, finite observations, the null action earns ~0, a fall ends the episode with
the course's penalty) and a tiny PPO run through the CLI writes its run folder.
"""
import json
import os
import subprocess
import sys

import pytest

from envs.ppo import env as E
from envs.ppo import train as T

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_env_is_a_brax_env_and_sizes_add_up():
    from brax.envs.base import Env

    assert issubclass(E.NaoSprintEnv, Env)
    assert E.obs_size(22) == E.OBS_SIZE == 83
    assert E.obs_size(24) == 89  # type 4: two toe hinges in q, qd and the last action
    cfg = E.SprintEnvConfig().resolve()
    assert cfg.episode_length == 500 and cfg.settle_cycles == 25
    assert cfg.physics["linesearch"] == "exact"  # the walk tasks' solver (BuildOptions)
    for bad in ({"episode_seconds": 0.0}, {"action_scale": -1.0}, {"body_type": 7},
                {"xy_noise": -0.1}):
        with pytest.raises(ValueError):
            E.SprintEnvConfig(**bad).resolve()


def test_ppo_config_checks_and_brax_step_arithmetic():
    cfg = T.PPOConfig().check()
    assert cfg.steps_per_training_step == 256 * 20 * 32
    c = T.PPOConfig(num_timesteps=1_000_000, num_evals=10)
    # brax: ceil(1e6 / (9 epochs x 163,840)) = 1 training step per epoch
    assert c.epochs == 9 and c.training_steps_per_epoch == 1
    assert c.planned_env_steps == 9 * 163_840
    assert T.PPOConfig(num_evals=1, num_timesteps=100, batch_size=4, num_minibatches=2,
                       num_envs=4, unroll_length=5).check().planned_env_steps == 5 * 4 * 2 * 3
    assert c.eval_env_steps(500) == 10 * 128 * 500
    for bad in ({"num_envs": 3000}, {"num_evals": 0}, {"discounting": 1.5},
                {"learning_rate": 0.0}, {"policy_hidden": ()}, {"wall_budget_s": -1.0}):
        with pytest.raises(ValueError):
            T.PPOConfig(**bad).check()
    kw = cfg.brax_kwargs()
    assert kw["num_envs"] == 2048 and "wall_budget_s" not in kw


def test_wall_budget_stop_rule():
    assert not T.over_budget(100.0, 50.0, None, 1, 10)  # no budget
    assert not T.over_budget(100.0, 50.0, 200.0, 1, 10)  # the next lap fits
    assert T.over_budget(160.0, 50.0, 200.0, 3, 10)  # it would not
    assert T.over_budget(250.0, 0.0, 200.0, 1, 10)  # the compile alone overran
    assert not T.over_budget(500.0, 50.0, 200.0, 10, 10)  # the last evaluation: done anyway


def test_overrides_parse_by_field_type():
    c = T.with_overrides(T.PPOConfig(), ["num_envs=8", "learning_rate=1e-3",
                                         "policy_hidden=32,32", "max_grad_norm=none",
                                         "normalize_observations=false", "num_timesteps=1_000"])
    assert (c.num_envs, c.learning_rate, c.policy_hidden, c.max_grad_norm,
            c.normalize_observations, c.num_timesteps) == (8, 1e-3, (32, 32), None, False, 1000)
    e = T.with_overrides(E.SprintEnvConfig(), ["episode_seconds=2", "action_scale=0.3"])
    assert e.episode_seconds == 2.0 and e.resolve().episode_length == 100
    with pytest.raises(ValueError, match="unknown key"):
        T.with_overrides(T.PPOConfig(), ["num_env=8"])
    with pytest.raises(ValueError, match="num_envs"):
        T.with_overrides(T.PPOConfig(), ["num_envs=many"])


def test_cma_budget_of_walk_sprint():
    b = T.cma_budget(os.path.join(ROOT, "configs/curriculum/oll2014.yaml"), "Walk_Sprint")
    # 0.5 s settle (25 cycles) + the gototarget course's longest leg (8 s, 400 cycles)
    assert (b["generations"], b["population"], b["scenarios"]) == (300, 150, 14)
    assert b["cycles_per_trial"] == 425 and b["course"] == "gototarget"
    assert b["world_cycles"] == 300 * 150 * 14 * 425 == 267_750_000
    with pytest.raises(ValueError, match="not a walk-course task"):
        T.cma_budget(os.path.join(ROOT, "configs/curriculum/oll2014.yaml"), "Kick_Fast_Primitive")


def test_final_evaluation_course_is_forward10():
    from envs.tasks import course as C

    shipped = C.load_course("forward10")
    ours = T.sprint_course(10.0)
    assert C.course_digest(ours) == C.course_digest(shipped)
    assert ours.cycles == E.SprintEnvConfig().resolve().episode_length


# ----------------------------------------------------------------------------------------
# slow: MJX compiles


def fall_action():
    """Both hip pitches (llj3, rlj3) driven 0.5 rad toward extension: the robot falls within
    0.4 s (measured: the fall is detected at step 16)."""
    import numpy as np

    from envs.nao.constants import JOINT_NAMES

    a = np.zeros(len(JOINT_NAMES), np.float32)
    a[[JOINT_NAMES.index("llj3"), JOINT_NAMES.index("rlj3")]] = -1.0
    return a


@pytest.fixture(scope="module")
def sprint_env():
    return E.NaoSprintEnv()


@pytest.mark.slow
def test_env_reset_step_null_action_and_fall(sprint_env):
    import jax
    import jax.numpy as jnp
    import numpy as np

    env = sprint_env
    assert (env.observation_size, env.action_size) == (83, 22)
    n = 100

    @jax.jit
    def run(rng, action):
        st = env.reset(rng)

        def body(s, _):
            s = env.step(s, action)
            return s, (s.reward, s.done, s.metrics["fell"], jnp.all(jnp.isfinite(s.obs)))

        _, out = jax.lax.scan(body, st, None, length=n)
        return st, out

    null = jnp.zeros(env.action_size)
    st, (r, done, fell, finite) = jax.device_get(run(jax.random.PRNGKey(0), null))
    assert st.obs.shape == (83,) and np.isfinite(st.obs).all() and float(st.done) == 0
    assert finite.all()
    assert not done.any() and not fell.any()
    assert abs(float(r.sum())) < 0.005  # standing still gains nothing toward the target (m)
    # a fall ends the episode: the course's penalty once, in the step of the fall
    _, (r, done, fell, finite) = jax.device_get(run(jax.random.PRNGKey(0), jnp.asarray(fall_action())))
    assert finite.all() and done.any()
    i = int(np.argmax(done > 0))
    assert fell[i] == 1 and fell.sum() == 1 and (done[i:] > 0).all()
    assert r[i] < -4.9


@pytest.mark.slow
def test_ppo_smoke_run_writes_its_folder(tmp_path):
    run_dir = tmp_path / "ppo"
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "ppo.py"), "--run-dir", str(run_dir),
           "--timesteps", "200", "--env", "episode_seconds=1", "--physics",
           "floor_contacts=feet", "--json"]
    for kv in ("num_envs=4", "batch_size=4", "num_minibatches=2", "unroll_length=5",
               "num_evals=2", "num_eval_envs=2", "final_eval_scenarios=2",
               "policy_hidden=16,16", "value_hidden=16,16"):
        cmd += ["--set", kv]
    env = dict(os.environ, XLA_FLAGS="--xla_cpu_enable_concurrency_optimized_scheduler=false")
    out = subprocess.run(cmd, check=False, cwd=ROOT, capture_output=True, text=True, env=env,
                         timeout=1500)
    assert out.returncode == 0, out.stderr[-3000:]
    for f in ("config.json", "curve.json", "curve.png", "metrics.json", "params.pkl"):
        assert (run_dir / f).is_file(), f
    m = json.loads((run_dir / "metrics.json").read_text())
    assert m["train_env_steps"] >= 200 and m["total_env_steps"] == (
        m["train_env_steps"] + m["eval_env_steps"] + m["final_eval_env_steps"])
    assert m["final"]["null_action"]["score"] == 0.0  # the dead band: standing scores 0
    curve = json.loads((run_dir / "curve.json").read_text())
    assert len(curve) == 2 and curve[0]["step"] == 0
