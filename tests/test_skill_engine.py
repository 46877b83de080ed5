"""Keyframe executor: timing, running targets, scales, done, jit / vmap / scan, banks."""
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from envs.skills import compiler as C
from envs.skills import engine as E

TEXT = """
PARAM $a lower -50 upper 50 scale 1
PARAM $w lower 0.01 upper 1 scale 0.01
STARTSKILL S
  STARTSTATE
    settar EFF_LL3 $a EFF_LL4 -200 end
    inctar EFF_LL5 5 end
    setscale EFF_LL3 0.5 end
    wait $w end
  ENDSTATE
  STARTSTATE
    inctar EFF_LL3 10 EFF_LL5 5 end
    wait 0 end
  ENDSTATE
  STARTSTATE
    inctar EFF_LL3 10 end
    setscale EFF_LL3 2 end
    wait 0.1 end
  ENDSTATE
ENDSKILL
"""
J = C.EFF_INDEX


@pytest.fixture(scope="module")
def skill():
    return C.compile_text(TEXT, {"a": 20, "w": 0.06})["S"]


def _run(skill, theta=None, q0=None, n=12):
    st = E.init(skill, theta, jnp.zeros(22) if q0 is None else q0)
    out = []
    for _ in range(n):
        st, t, s = E.step(st)
        out.append((np.degrees(np.asarray(t)), np.asarray(s), bool(st.done), int(st.keyframe)))
    return out


def test_timing_targets_scales_and_done(skill):
    out = _run(skill)
    ll3 = [round(o[0][J["EFF_LL3"]], 4) for o in out]
    # kf0: 0.06 s = 3 cycles; kf1: wait 0 = 1 cycle; kf2: 0.1 s = 5 cycles; then done
    assert ll3[:9] == [20, 20, 20, 30, 40, 40, 40, 40, 40]
    ll5 = [round(o[0][J["EFF_LL5"]], 4) for o in out]
    assert ll5[:4] == [5, 5, 5, 10]  # relative to q0 = 0, accumulating
    sc = [o[1][J["EFF_LL3"]] for o in out]
    assert sc[:9] == [0.5] * 4 + [2.0] * 5  # setscale persists until changed
    assert [o[1][J["EFF_LL4"]] for o in out[:3]] == [1.0] * 3
    done = [o[2] for o in out]
    assert done.index(True) == 8 and all(done[8:])
    assert skill.duration() == pytest.approx(9 * 0.02)
    # after done the final targets stay
    assert all(o[0][J["EFF_LL3"]] == pytest.approx(40) for o in out[8:])


def test_targets_clipped_to_joint_range(skill):
    out = _run(skill, n=1)
    assert out[0][0][J["EFF_LL4"]] == pytest.approx(-130, abs=1e-3)  # knee range -130..1


def test_inctar_starts_from_current_pose(skill):
    q0 = jnp.zeros(22).at[J["EFF_LL5"]].set(math.radians(12))
    out = _run(skill, q0=q0, n=4)
    assert out[0][0][J["EFF_LL5"]] == pytest.approx(17, abs=1e-3)
    assert out[3][0][J["EFF_LL5"]] == pytest.approx(22, abs=1e-3)


def test_jit_vmap_scan_population(skill):
    pop = jnp.stack([jnp.array([a, w]) for a, w in [(10, 0.02), (20, 0.06), (-20, 0.2)]])

    @jax.jit
    def rollout(thetas):
        def one(th):
            st = E.init(skill, th, jnp.zeros(22))

            def body(st, _):
                st, t, s = E.step(st)
                return st, (t[J["EFF_LL3"]], st.done)

            _, (t, d) = jax.lax.scan(body, st, None, length=20)
            return t, d

        return jax.vmap(one)(thetas)

    t, d = rollout(pop)
    t = np.degrees(np.asarray(t))
    assert t.shape == (3, 20)
    assert t[0, 0] == pytest.approx(10, abs=1e-4) and t[2, 0] == pytest.approx(-20, abs=1e-4)
    first_done = np.argmax(np.asarray(d), axis=1)
    np.testing.assert_array_equal(first_done, [6, 8, 15])  # 1+1+5, 3+1+5, 10+1+5 cycles - 1


def test_bank_selects_skill_by_traced_index(skill):
    other = C.compile_text("STARTSKILL T\nSTARTSTATE\nsettar EFF_LA1 -90 end\nwait 0.04 end\n"
                           "ENDSTATE\nENDSKILL\n")["T"]
    bank = E.SkillBank([skill, other])
    thetas = bank.default_thetas()

    @jax.jit
    def first_targets(which):
        st = bank.init(thetas, which, jnp.zeros(22))
        st, t, _ = E.step(st)
        return t, st.n_keyframes

    t, nk = jax.vmap(first_targets)(jnp.array([0, 1]))
    t = np.degrees(np.asarray(t))
    assert t[0, J["EFF_LL3"]] == pytest.approx(20) and t[0, J["EFF_LA1"]] == pytest.approx(0)
    assert t[1, J["EFF_LA1"]] == pytest.approx(-90) and t[1, J["EFF_LL3"]] == pytest.approx(0)
    assert nk.tolist() == [3, 1]
    # the short skill finishes on time despite padding
    st = bank.init(thetas, 1, jnp.zeros(22))
    dones = []
    for _ in range(4):
        st, _, _ = E.step(st)
        dones.append(bool(st.done))
    assert dones == [False, True, True, True]


def test_concat_and_chain(skill):
    other = C.compile_text("STARTSKILL T\nSTARTSTATE\ninctar EFF_LL3 -5 end\nwait 0.02 end\n"
                           "ENDSTATE\nENDSKILL\n")["T"]
    both = C.concat_skills("ST", [skill, other])
    assert both.n_keyframes == 4 and both.param_names == ("a", "w")
    out = _run(both, n=11)
    assert out[9][0][J["EFF_LL3"]] == pytest.approx(35)  # running target carried over
    assert out[9][2]
    st = E.init(skill, None, jnp.zeros(22))
    walk = jnp.ones(22)
    np.testing.assert_allclose(E.chain_select(st, jnp.zeros(22), walk), 0.0)
    np.testing.assert_allclose(E.chain_select(st._replace(done=jnp.bool_(True)), jnp.zeros(22), walk), 1.0)


def test_effective_targets_fold_scale():
    q, t, s = jnp.array([0.1, 0.2]), jnp.array([1.1, -0.8]), jnp.array([0.5, 2.0])
    np.testing.assert_allclose(E.effective_targets(t, s, q), [0.6, -1.8], rtol=1e-6)


@pytest.mark.parametrize("wait_factor", [1.0, 0.9, 1.2])
def test_skill_table_holds_the_cycles_the_engine_commands_until_done(wait_factor):
    """The MuJoCo C replays' and the agent's table (``skill_table``) is as long as the
    jitted engine's run of the same parameters (``step`` while not done) and ends on its
    last targets, also when the waits differ from the defaults."""
    from envs.booster import constants as BC

    sk = C.load_skill("t1_getup_back", robot="T1")
    theta = np.asarray(sk.defaults, np.float64).copy()
    waits = [i for i, n in enumerate(sk.param_names) if n.endswith("_w")]
    theta[waits] *= wait_factor
    q0 = BC.stand_pose("T1")
    targets, scales = E.skill_table(sk, theta, q0)
    st, step, n, last = E.init(sk, theta, q0), jax.jit(E.step), 0, None
    while not bool(st.done):
        st, last, _ = step(st)
        n += 1
    assert len(targets) == len(scales) == n
    assert round(sk.duration(theta) / 0.02) - 1 <= n <= round(sk.duration(theta) / 0.02) + 1
    np.testing.assert_allclose(targets[-1], np.asarray(last), atol=1e-5)
