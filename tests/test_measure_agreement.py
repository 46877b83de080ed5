"""Training (batched MJX) and replay (MuJoCo C) measure the same trial alike.

The MJX task is built with every noise option off; the C replay (``envs.skills.sim``) starts
from the very start state the task sampled (``task.info["sample_start"]`` with the
scenario's key) and from its own noise-free rebuild of it, runs the same policy, recorder,
measurement and fitness, and the metrics must agree within the tolerances below. What is
left is the physics: MJX's Newton solve in float32 against MuJoCo C's in float64.

Measured on the 2-core development CPU (jax 0.10.2, mujoco-mjx 3.17, exact line search),
2026-12-15, the hand-written skill and four candidates with its block perturbed:

- kick_fast (5% of each range): |dist_forward| gaps 0.008 (hand-written: 1.053 m MJX,
  1.061 m C), 0.015, 0.039, 0.083, 0.000 m; max_height <= 1.7 mm; kick_time, n_touches,
  kicked equal in all five; candidate 3 falls in C and not in MJX (a perturbed stance near
  its balance limit). The replay's own start gives the same metrics as the task's start to
  every printed digit.
- getup_back placed lying (2%): time not standing 1.36/1.34, 2.80/2.82, 4.00/1.26,
  4.00/4.00, 3.64/3.66 s (MJX/C), fall detected at 0.20 s in all: within one cycle where the
  outcome agrees; candidate 2 stands in C and falls back in MJX (the getup is chaotic: GPU
  and CPU MJX disagree on such trials too, docs/results.md).

So the tests require the hand-written skill to agree within the tolerances, and at least 3
of the 5 trials (measured 4) to agree on every metric. One compile of each MJX task: the
module takes about 3 min here, hence ``slow``.
"""
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from oll import tasks
from oll.curriculum import Curriculum

CUR = "configs/curriculum/oll2014.yaml"

# |MJX - C| allowed per metric (measured gaps in the module docstring): the kick is one
# hit, distances agree to a few cm; the getup is compared by its outcome and its time not
# standing to a few cycles.
KICK_TOL = {"dist_forward": 0.10, "ball_travel": 0.10, "max_height": 0.03,
            "kick_time": 0.021}  # one cycle
KICK_EXACT = ("kicked", "fell", "contact_at_start", "in_goal", "n_touches")
GETUP_TOL = {"time_not_standing": 0.10, "fall_time": 0.021}
GETUP_EXACT = ("standing_at_end", "fell")


def _layer(name, **options):
    spec = yaml.safe_load(open(CUR))
    spec["layers"] = [dict(l, scenarios=1) for l in spec["layers"]]
    cur = Curriculum.from_dict(spec, blocks=tasks.provided_blocks(list(spec["blocks"])))
    layer = cur.layers[name]
    return cur, layer, tasks.make(layer.task, cur, layer, **options)


def _mjx_and_starts(task, thetas, key):
    """(per-candidate fitness and metrics of one scenario, the scenario's start states)."""
    ev = jax.jit(jax.vmap(task.evaluate, in_axes=(0, None)))
    f, m = ev(jnp.asarray(thetas, jnp.float32), key)
    skey = jax.random.split(key, 1)[0]  # common.scenario_keys(key, 1)[0]
    starts = [task.info["sample_start"](jnp.asarray(t, jnp.float32), skey) for t in thetas]
    return np.asarray(f), {k: np.asarray(v) for k, v in m.items()}, starts


def _candidates(reg, block, n, seed=0, rel=0.05):
    """Registry defaults and ``n`` candidates with the skill's block perturbed by ``rel`` of
    each parameter's range (clipped to the bounds)."""
    rng = np.random.default_rng(seed)
    sl = reg.block_slice(block)
    out = [reg.defaults.copy()]
    for _ in range(n):
        t = reg.defaults.copy()
        span = reg.upper[sl] - reg.lower[sl]
        t[sl] = np.clip(t[sl] + rel * span * rng.standard_normal(span.shape), reg.lower[sl],
                        reg.upper[sl])
        out.append(t)
    return np.stack(out)


def _skill_theta(reg, theta, blocks):
    return np.concatenate([theta[reg.block_slice(b)] for b in blocks])


@pytest.fixture(scope="module")
def kick_runs():
    """MJX metrics and C replays (from the task's start and from the replay's own rebuild)
    of kick_fast: the hand-written parameters and four perturbed candidates."""
    from envs.skills import sim as S
    from envs.skills.compiler import load_skill

    cur, layer, task = _layer("Kick_Fast_Primitive", beam_xy_noise=0.0, beam_yaw_noise_deg=0.0,
                              joint_noise_deg=0.0)
    reg = cur.registry
    thetas = _candidates(reg, "kick_fast", 4)
    f, m, starts = _mjx_and_starts(task, thetas, jax.random.PRNGKey(3))
    skill = load_skill("kick_fast")
    blocks = ("kick_fast", "kick_fast_pos")
    np.testing.assert_allclose(_skill_theta(reg, thetas[0], blocks), skill.defaults, rtol=1e-6)
    world = S.make_world(0)
    cfg = S.task_config("kick_fast_primitive")
    runs = []
    for i, theta in enumerate(thetas):
        th = _skill_theta(reg, theta, blocks)
        tr = S.kick_trial(world, skill, th, cfg, np.asarray(starts[i][0], np.float64))
        c = S.kick_metrics(tr, "kick_fast_primitive", (0.0, 0.0, 0.042))
        c["fitness_task"] = float(f[i])
        rebuilt, _ = S.run_kick(world, skill, th)
        mj = {k: float(v[i]) for k, v in m.items()}
        print(i, "mjx", {k: round(mj[k], 4) for k in (*KICK_TOL, "n_touches", "fell")},
              "f", round(float(f[i]), 4))
        print("  c", {k: c[k] for k in ("fitness", *KICK_TOL, "n_touches", "fell")},
              "rebuilt", {k: rebuilt[k] for k in ("fitness", *KICK_TOL)})
        runs.append((float(f[i]), mj, c, rebuilt))
    return runs


def _agree(mj, c, exact, tol):
    """Names of the metrics on which an MJX and a C trial disagree."""
    bad = [k for k in exact if mj[k] != float(c[k])]
    return bad + [k for k, t in tol.items() if abs(mj[k] - c[k]) > t]


@pytest.mark.slow
def test_kick_fast_mjx_and_c_replay_agree(kick_runs):
    for i, (f, mj, c, rebuilt) in enumerate(kick_runs):
        for k in KICK_EXACT:  # the replay's own start is the task's start
            assert rebuilt[k] == c[k], (i, k, rebuilt[k], c[k])
        for k, tol in KICK_TOL.items():
            assert abs(rebuilt[k] - c[k]) <= 1e-3, (i, k, rebuilt[k], c[k])
    f, mj, c, _ = kick_runs[0]  # the hand-written kick: every metric and the fitness
    assert _agree(mj, c, KICK_EXACT, KICK_TOL) == [], (mj, c)
    assert abs(f - c["fitness"]) <= KICK_TOL["dist_forward"]
    ok = [i for i, r in enumerate(kick_runs) if not _agree(r[1], r[2], KICK_EXACT, KICK_TOL)]
    print("agree:", ok, "max |mjx - c|", {k: round(max(abs(r[1][k] - r[2][k]) for r in kick_runs), 4)
                                          for k in KICK_TOL})
    assert len(ok) >= 3, [(i, _agree(r[1], r[2], KICK_EXACT, KICK_TOL))
                          for i, r in enumerate(kick_runs)]


@pytest.mark.slow
def test_getup_back_mjx_and_c_replay_agree():
    from envs.skills import sim as S
    from envs.skills.compiler import load_skill

    cur, layer, task = _layer("GetUp_Back_Primitive", push_share=0.0, walk_share=0.0,
                              tilt_deg=0.0,
                              xy_noise=0.0, joint_noise_deg=0.0)
    reg = cur.registry
    thetas = _candidates(reg, "getup_back", 4, rel=0.02)
    f, m, starts = _mjx_and_starts(task, thetas, jax.random.PRNGKey(5))
    skill = load_skill("getup_back")
    world = S.make_world(0, with_ball=False)  # the task's world: no ball
    cfg = S.task_config("getup_back_primitive")
    keys = list(GETUP_TOL) + list(GETUP_EXACT)
    runs = []
    for i, theta in enumerate(thetas):
        q, v, hold_pose = starts[i]
        tr = S.getup_trial(world, skill, theta[reg.block_slice("getup_back")], cfg,
                           np.asarray(q), np.asarray(v), np.asarray(hold_pose))
        c = S.getup_metrics(tr, cfg.window)
        mj = {k: float(m[k][i]) for k in keys}
        print(i, "mjx", {k: round(mj[k], 4) for k in keys}, "| c", {k: c[k] for k in keys})
        runs.append((mj, c))
    print("max |mjx - c|", {k: round(max(abs(mj[k] - c[k]) for mj, c in runs), 4)
                            for k in GETUP_TOL})
    assert _agree(runs[0][0], runs[0][1], GETUP_EXACT, GETUP_TOL) == [], runs[0]
    ok = [i for i, (mj, c) in enumerate(runs) if not _agree(mj, c, GETUP_EXACT, GETUP_TOL)]
    print("agree:", ok)
    assert len(ok) >= 3, [(i, _agree(mj, c, GETUP_EXACT, GETUP_TOL)) for i, (mj, c) in
                          enumerate(runs)]
