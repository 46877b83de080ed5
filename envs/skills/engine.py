"""The keyframe executor: a pure step function usable inside ``lax.scan`` and ``vmap``.

    st = init(skill, theta, q0)                  # q0: current joint angles (rad), shape (n,)
    st, targets, scales = step(st)               # once per agent cycle (dt = 0.02 s)
    cmd = effective_targets(targets, scales, q)  # controller scaling folded into the target

Semantics (one agent cycle per ``step``):
- entering keyframe k applies its macros to the running targets once: ``settar``/``reset``
  joints take their absolute value (plus any ``inctar`` after them), ``inctar`` joints add
  their delta, other joints keep their running target; ``setscale`` changes a joint's
  controller scale, which persists until changed (it starts at 1);
- keyframe k is commanded for whole cycles until its elapsed time reaches wait_k - 1e-4 s;
- after the last keyframe the skill is ``done`` and keeps commanding its final targets.
  A chain such as getup-then-walk switches on ``state.done`` (see :func:`chain_select`);
  two skills back to back are one skill (``compiler.concat_skills``).

The state carries the skill's keyframe tables, so ``step`` needs nothing but the state, and
one step function serves any skill of a :func:`init_bank` (several skills padded to a common
keyframe count and selected by index without Python branching).
Targets are clipped to the joint ranges when a keyframe sets them.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from .compiler import CompiledSkill
from .joints import joint_limits
from .tables import NAO, JointTable

END_TOLERANCE = 1e-4  # a keyframe ends when elapsed >= wait - 1e-4 s
DEFAULT_DT = 0.02


class SkillState(NamedTuple):
    keyframe: jax.Array  # int32 (): current keyframe
    elapsed: jax.Array  # float32 (): time spent in it (s)
    done: jax.Array  # bool (): the last keyframe has finished
    targets: jax.Array  # (n,) rad: running joint targets
    scales: jax.Array  # (n,): controller scales
    n_keyframes: jax.Array  # int32 ()
    abs_mask: jax.Array  # (K, n) bool
    values: jax.Array  # (K, n) rad
    scale_mask: jax.Array  # (K, n) bool
    scale_values: jax.Array  # (K, n)
    waits: jax.Array  # (K,) s
    lo: jax.Array  # (n,) joint lower limits, rad
    hi: jax.Array  # (n,)


def _apply(targets, scales, am, v, sm, sv, lo, hi):
    t = jnp.where(am, v, targets + v)
    t = jnp.clip(t, lo, hi)
    s = jnp.where(sm, sv, scales)
    return t, s


def _limits(n, body_type, table: JointTable = NAO):
    """Joint limits of the first n joints: the Nao's by body type, else the table's."""
    if table is NAO:
        lo, hi = joint_limits(body_type if body_type is not None else (4 if n > 22 else 0))
    else:
        lo, hi = table.limits()
    return jnp.asarray(lo[:n], jnp.float32), jnp.asarray(hi[:n], jnp.float32)


def init(skill: CompiledSkill, theta=None, q0=None, *, n_joints: int | None = None,
         body_type: int | None = None) -> SkillState:
    """Start a skill: tables from theta (the skill's parameter vector; defaults if None),
    running targets from q0 (current joint angles, rad; the skill's initial pose if None).
    Joint order and limits are those of the skill's table (the Nao's unless compiled for
    another robot); body_type only matters on the Nao."""
    theta = jnp.asarray(skill.defaults if theta is None else theta, jnp.float32)
    n = n_joints or (q0.shape[-1] if q0 is not None else skill.table.n_default)
    tab = skill.tables(theta)
    am = jnp.asarray(skill.abs_mask[:, :n])
    sm = jnp.asarray(skill.scale_mask[:, :n])
    return _start(am, tab.targets[:, :n], sm, tab.scales[:, :n], tab.waits,
                  jnp.int32(skill.n_keyframes), q0, n, body_type, skill.table)


def _start(am, v, sm, sv, waits, nk, q0, n, body_type, table: JointTable = NAO):
    from .compiler import INITIAL_POSE

    lo, hi = _limits(n, body_type, table)
    pose = INITIAL_POSE if table is NAO else table.initial_pose()
    q0 = jnp.asarray(pose[:n] if q0 is None else q0, jnp.float32)
    t, s = _apply(q0, jnp.ones(n, jnp.float32), am[0], v[0], sm[0], sv[0], lo, hi)
    return SkillState(
        keyframe=jnp.int32(0), elapsed=jnp.float32(0.0), done=jnp.bool_(False),
        targets=t, scales=s, n_keyframes=jnp.asarray(nk, jnp.int32), abs_mask=am,
        values=v.astype(jnp.float32), scale_mask=sm, scale_values=sv.astype(jnp.float32),
        waits=waits.astype(jnp.float32), lo=lo, hi=hi,
    )


def step(state: SkillState, dt: float = DEFAULT_DT):
    """One agent cycle: (new state, joint targets (rad), controller scales) where the
    targets and scales are the ones to command during this cycle."""
    out_t, out_s = state.targets, state.scales
    k = state.keyframe
    elapsed = state.elapsed + dt
    finished = elapsed >= state.waits[k] - END_TOLERANCE
    last = k >= state.n_keyframes - 1
    advance = finished & ~last & ~state.done
    done = state.done | (finished & last)
    nk = jnp.where(advance, k + 1, k)
    t, s = _apply(state.targets, state.scales, state.abs_mask[nk], state.values[nk],
                  state.scale_mask[nk], state.scale_values[nk], state.lo, state.hi)
    new = state._replace(
        keyframe=nk,
        elapsed=jnp.where(advance, 0.0, elapsed).astype(jnp.float32),
        done=done,
        targets=jnp.where(advance, t, state.targets),
        scales=jnp.where(advance, s, state.scales),
    )
    return new, out_t, out_s


def effective_targets(targets, scales, q):
    """Fold controller scaling into the target for a P servo: a controller whose output is
    scaled by s toward target t acts like the unscaled controller toward q + s (t - q)."""
    return q + scales * (targets - q)


def chain_select(state: SkillState, skill_targets, next_targets):
    """Targets of a chain 'this skill, then the next behaviour': the skill's until done."""
    return jnp.where(state.done, next_targets, skill_targets)


def run_open_loop(skill: CompiledSkill, theta=None, q0=None, n_cycles: int | None = None,
                  dt: float = DEFAULT_DT, n_joints: int | None = None):
    """Targets over time without physics (lax.scan): ((T, n) targets, (T, n) scales, (T,) done).

    Targets do not depend on sensors once a skill has started, so this is the whole skill;
    jitted once per (skill, length, joint count)."""
    if n_cycles is None:  # long enough for the default parameters
        n_cycles = int(round(skill.duration(None, dt) / dt)) + 1  # noqa: RUF046 (may be a numpy scalar)
    theta = jnp.asarray(skill.defaults if theta is None else theta, jnp.float32)
    n_joints = n_joints or skill.table.n_default
    if q0 is None:
        from .compiler import INITIAL_POSE

        q0 = (INITIAL_POSE if skill.table is NAO else skill.table.initial_pose())[:n_joints]
    return _open_loop_fn(skill, int(n_cycles), int(n_joints), float(dt))(
        theta, jnp.asarray(q0, jnp.float32))


def skill_table(skill: CompiledSkill, theta=None, q0=None, dt: float = DEFAULT_DT,
                n_joints: int | None = None):
    """(targets (n, H), scales (n, H)) of exactly the cycles a run of the skill commands
    with parameters ``theta``: up to and including the cycle its last keyframe ends, as the
    jitted engine's ``done`` stops it (``step`` while not done). Why: a table as long as
    the default parameters' run cuts a slower candidate short or holds a faster one's last
    target into cycles where the MJX trial already stands."""
    th = skill.defaults if theta is None else theta
    n = round(skill.duration(th, dt) / dt) + 1
    # run a whole number of TABLE_BUCKET cycles (one compile per bucket, not one per
    # candidate length) and cut at n: the same table
    run = -(-n // TABLE_BUCKET) * TABLE_BUCKET
    t, s, d = (np.asarray(x)[:n] for x in run_open_loop(skill, th, q0, run, dt, n_joints))
    n = int(np.argmax(d)) + 1 if d.any() else len(d)
    return t[:n], s[:n]


TABLE_BUCKET = 32  # cycles: skill_table's run lengths are multiples of it


_OPEN_LOOP_CACHE: dict = {}


def _open_loop_fn(skill, n_cycles, n_joints, dt):
    """The jitted open-loop scan of `skill` over n_cycles, compiled once per skill and length."""
    key = (id(skill), n_cycles, n_joints, dt)
    hit = _OPEN_LOOP_CACHE.get(key)
    if hit is not None and hit[1] is skill:
        return hit[0]

    def fn(theta, q0):
        st = init(skill, theta, q0, n_joints=n_joints)

        def body(st, _):
            st, t, s = step(st, dt)
            return st, (t, s, st.done)

        _, out = jax.lax.scan(body, st, None, length=n_cycles)
        return out

    fn = jax.jit(fn)
    _OPEN_LOOP_CACHE[key] = (fn, skill)  # the skill stays alive while cached
    return fn


# ----------------------------------------------------------------------------------------
# Several skills, one program: pad to a common keyframe count, select by index
# ----------------------------------------------------------------------------------------


class SkillBank:
    """A fixed set of skills that one state machine can run, chosen at init by index."""

    def __init__(self, skills: Sequence[CompiledSkill]):
        self.skills = tuple(skills)
        self.table = self.skills[0].table
        if any(s.table is not self.table for s in self.skills):
            raise ValueError("a SkillBank holds skills of one robot")
        self.k_max = max(s.n_keyframes for s in self.skills)
        self.names = tuple(s.name for s in self.skills)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def _padded(self, s: CompiledSkill, theta, n):
        tab = s.tables(theta)
        pad = self.k_max - s.n_keyframes

        def p(x, fill):
            x = jnp.asarray(x)
            if pad == 0:
                return x
            widths = [(0, pad)] + [(0, 0)] * (x.ndim - 1)
            return jnp.pad(x, widths, constant_values=fill)

        return (p(s.abs_mask[:, :n], False), p(tab.targets[:, :n], 0.0),
                p(s.scale_mask[:, :n], False), p(tab.scales[:, :n], 1.0), p(tab.waits, 0.0))

    def init(self, thetas, which, q0, *, body_type: int | None = None) -> SkillState:
        """thetas: one parameter vector per skill (a tuple); which: int32 index (traced ok)."""
        n = q0.shape[-1]
        parts = [self._padded(s, jnp.asarray(th, jnp.float32), n) for s, th in zip(self.skills, thetas)]
        stacked = [jnp.stack(x) for x in zip(*parts)]
        am, v, sm, sv, w = (x[which] for x in stacked)
        nk = jnp.asarray(np.array([s.n_keyframes for s in self.skills], np.int32))[which]
        return _start(am, v, sm, sv, w, nk, q0, n, body_type, self.table)

    def default_thetas(self):
        return tuple(jnp.asarray(s.defaults, jnp.float32) for s in self.skills)


# ----------------------------------------------------------------------------------------
# The rollout's policy hook: policy(params, obs, state) -> (joint targets, state)
# ----------------------------------------------------------------------------------------


def initial_policy_state(skill: CompiledSkill, n_joints: int = 22) -> SkillState:
    """A placeholder state meaning "not started": the policy builds the real one from its
    params (theta) and the first observation's joint angles."""
    st = init(skill, None, None, n_joints=n_joints)
    return st._replace(elapsed=jnp.float32(-1.0))


def make_policy(skill: CompiledSkill, n_joints: int = 22):
    """``policy(theta, obs, state) -> (targets, state)`` for ``envs.rollout``: starts the skill
    on the first cycle from theta and obs.q, then steps it; controller scales are folded into
    the targets. Define it once per skill (the rollout treats it as static)."""

    def policy(theta, obs, st):
        fresh = init(skill, theta, obs.q, n_joints=n_joints)
        started = st.elapsed >= 0.0
        st = jax.tree.map(lambda a, b: jnp.where(started, a, b), st, fresh)
        st, t, s = step(st)
        return effective_targets(t, s, obs.q), st

    return policy
