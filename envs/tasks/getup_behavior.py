"""The getup behaviours of the OLL article's Appendix A: GetUp_Front_Behavior (L4.1) and
GetUp_Back_Behavior (L4.2), PLLR: the getup primitive's parameters reopened and learned
again on the same fall-and-getup task, followed by a walk.

Trial:
- The start is the getup primitive's own: its ``sample_start`` (pushed from standing, out
  of walking or placed lying), built from the primitive's config (``getup_options``
  over its defaults), so the start distribution is exactly the primitive's.
- The walking agent (``envs.tasks.walking``) runs it with the learned walk sets and both
  getups from the parameter vector. It holds the start pose until it detects the fall,
  waits until the torso is still (or ``max_wait``), runs GetUp_Front or GetUp_Back (face down
  or up, from the accelerometer), and recovers.
- Once the getup window (``max_fall`` + the primitive's window) has passed, it walks to
  ``n_directions`` targets ``walk_distance`` m from its start, in random directions,
  ``walk_seconds`` each.

Fitness (Appendix A, T4.1/T4.2): ``-timeNotStanding - (fell over after standing ? 5)``.
timeNotStanding is the primitive's measurement over its window from the fall's detection.
A fall after standing is a fall the agent detects once it walks again, after the robot
stood at some moment since the first fall (a getup that never stood is not "after
standing": its time not standing already scores it).

The null policy never gets up (the detection still happens) and scores ``-window``, the
primitive's failure value.
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp

from envs.rollout import CYCLE
from envs.tasks import common, measure, starts, walking
from envs.tasks import fitness as F
from oll import tasks

FELL_AFTER_STANDING = 5.0


@dataclasses.dataclass(frozen=True)
class GetupBehaviorConfig(walking.WalkTaskConfig):
    sets: dict = dataclasses.field(default_factory=lambda: {
        "default": "walk_goto", "sprint": "walk_sprint", "positioning": "", "approach": ""})
    primitive: str = "getup_front_primitive"  # the getup task whose starts and window are used
    getup_options: dict = dataclasses.field(default_factory=dict)  # over its defaults
    skill_block: str = "getup_front"  # the block this behaviour re-learns (its blocks())
    n_directions: int = 3
    walk_distance: float = 1.5  # m: targets this far from the start
    walk_seconds: float = 1.5  # s per target
    primitive_config: dict = dataclasses.field(default_factory=dict)  # filled in

    def resolve(self):
        if not (isinstance(self.n_directions, int) and self.n_directions >= 1):
            raise ValueError(f"n_directions must be an integer >= 1, got {self.n_directions!r}")
        for name in ("walk_distance", "walk_seconds"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        opts = {"body_type": self.body_type, "physics": self.physics, **self.getup_options}
        prim = tasks.resolved_config(self.primitive, **opts)
        return dataclasses.replace(super().resolve(), primitive_config=prim)

    def blocks(self) -> dict:
        """The getup block this behaviour re-learns, provided by the primitive's skill."""
        skill = tasks.declaration(self.primitive).config.skill
        return {self.skill_block: skill}


def build_getup_behavior(curriculum, layer, cfg: GetupBehaviorConfig):
    from mujoco import mjx  # noqa: F401  (WalkParts builds the world)

    from envs.nao.layout import layout
    from envs.rollout import init_state, rollout_world
    from envs.skills.fall import standing

    opts = {"body_type": cfg.body_type, "physics": cfg.physics, **cfg.getup_options}
    prim = tasks.make(cfg.primitive, curriculum, layer, **opts)
    window = cfg.primitive_config["window"]
    max_fall = cfg.primitive_config["max_fall"]
    parts = walking.WalkParts(curriculum, cfg, with_ball=False)
    mx = parts.mx
    walk_start = round((max_fall + window) / CYCLE)
    seg = round(cfg.walk_seconds / CYCLE)
    n_cycles = walk_start + cfg.n_directions * seg
    n = layer.budget.scenarios
    f32 = jnp.float32
    root = int(layout(parts.m).root_qadr[0])

    def course(key, xy):
        """Targets ``walk_distance`` m from the start in random directions, back to back."""
        a = jax.random.uniform(key, (cfg.n_directions,), minval=-math.pi, maxval=math.pi)
        targets = xy + cfg.walk_distance * jnp.stack([jnp.cos(a), jnp.sin(a)], -1)
        i = jnp.arange(cfg.n_directions)
        return {"kind": jnp.zeros(cfg.n_directions, jnp.int32), "target": targets.astype(f32),
                "start": (walk_start + i * seg).astype(jnp.int32),
                "end": (walk_start + (i + 1) * seg).astype(jnp.int32)}

    def make_agent(theta, key, q, hold, run=True):
        front, back = parts.getups(theta, q[parts.qadr])
        xy = q[root:root + 2]
        return walking.agent_state(parts.eng, parts.sets(theta), front, back, course(key, xy),
                                   0, hold, run, held=True)

    def record(s):
        o = s.obs
        ps = s.policy_state
        return {"standing": standing(o.torso_quat, o.torso_pos[..., 2]), "time": s.time,
                "detected": ps.mode != walking.HELD, "falls": ps.falls}

    def score(rec):
        mm = measure.getup(rec, common.trigger_time(rec, "detected"), window)
        stood = jnp.any(jnp.asarray(rec["standing"], bool) & jnp.asarray(rec["detected"], bool))
        fell_after = stood & (rec["falls"][-1] > 0)
        f = F.getup(mm["time_not_standing"]) - FELL_AFTER_STANDING * fell_after
        return f, {**{k: jnp.asarray(v, f32) for k, v in mm.items()},
                   "fell_after_standing": fell_after.astype(f32)}

    def state_start(theta, key, run=True):
        """(qpos, qvel, agent state) of one scenario: the primitive's start, the agent."""
        k_start, k_course = jax.random.split(key)
        q, v, hold = prim.info["sample_start"](theta, k_start)
        return q, v, make_agent(theta, k_course, q, hold, run)

    def one(theta, key, run):
        q, v, ps = state_start(theta, key, run)
        d = starts.forward(mx, q, v)
        _, rec = rollout_world(mx, parts.policy, None, init_state(mx, d, ps), n_cycles,
                               record=record, n_substeps=parts.n_sub)
        return score(rec)

    evaluate = common.mean_over_scenarios(one, n)

    def start_kind(key):
        return prim.info["start_kind"](jax.random.split(key)[0])

    info = {"body_type": cfg.body_type, "cycles": n_cycles, "failure": -window,
            "start_kind": start_kind, "start_kinds": prim.info["start_kinds"],
            "policy": parts.policy, "score": score, "record": record, "stand": parts.stand,
            "skill": prim.info["skill"], "state_start": state_start}
    return tasks.Task(layer.task, evaluate, n, info)


def declare_getup_behavior(name: str, **defaults):
    cfg = GetupBehaviorConfig(**defaults)
    window = tasks.declaration(cfg.primitive).config.window
    tasks.declare(name, cfg, build_getup_behavior, failure=-window)


declare_getup_behavior("getup_front_behavior", primitive="getup_front_primitive",
                       skill_block="getup_front")
declare_getup_behavior("getup_back_behavior", primitive="getup_back_primitive",
                       skill_block="getup_back")
