"""The goToTarget walk layers of the OLL article (Appendix A L2.1, L3.1; Appendix C.1, C.2):
Walk_GoToTarget and Walk_Sprint, one declaration each, on a walk course (``course``).

Trial: one leg of the course (``configs/courses/gototarget.json`` by default; every leg a
scenario, side by side). The robot stands at the field centre (heading uniform within
+-``heading_noise_deg``, position +-``xy_noise``) in the walk engine's standing pose, stands
for ``settle`` s, then walks the leg with the walking agent of ``envs.tasks.walking``: the
walk sets the layer maps to registry blocks (``sets``), switching per cycle, and the
learned getups after a fall. Fitness: the course score of Appendix C.1
(``envs.tasks.course.score_leg``) of a whole course: the mean leg score times the number of
legs. With scenarios a multiple of the legs every leg runs equally often; with fewer (a
quick CPU run), each generation runs consecutive legs from a random offset. Walk_Sprint
uses the set it learns only within 15 degrees of a target more than 1 m away,
Walk_GoToTarget's elsewhere.

The null policy stands still in the engine's standing pose: every leg scores 0 (a standing
torso sways well under a millimetre over a stop segment).
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp

from envs import field
from envs.nao.obs import fallen
from envs.rollout import init_state, rollout_world
from envs.tasks import common, course as C, walking
from oll import tasks

FAILURE = 0.0


@dataclasses.dataclass(frozen=True)
class WalkCourseConfig(walking.WalkTaskConfig):
    course: str = "gototarget"  # a shipped course name or a course file path
    course_digest: str = ""  # of the course's content (filled in)
    reach: float = C.REACH  # m: a target counts as reached this close

    def resolve(self):
        course = C.load_course(self.course)
        digest = C.course_digest(course)
        if self.course_digest and self.course_digest != digest:
            raise ValueError(f"course_digest: {self.course} has digest {digest}, the config "
                             f"names {self.course_digest}")
        if not (math.isfinite(self.reach) and self.reach > 0):
            raise ValueError(f"reach must be a finite number > 0, got {self.reach!r}")
        return dataclasses.replace(super().resolve(), course_digest=digest)


def declare_course_task(name: str, **defaults):
    tasks.declare(name, WalkCourseConfig(**defaults), build_course_task, failure=FAILURE)


def build_course_task(curriculum, layer, cfg: WalkCourseConfig):
    parts = walking.WalkParts(curriculum, cfg, with_ball=False)
    mx, settle = parts.mx, parts.settle
    course = C.load_course(cfg.course)
    arr = {k: jnp.asarray(v) for k, v in course.arrays().items()}
    n_legs = len(course.legs)
    n = layer.budget.scenarios
    n_cycles = settle + course.cycles

    def make_agent(theta, leg, pose, q0, run=True):
        """The agent state of one trial (also used by the MuJoCo C replay)."""
        front, back = parts.getups(theta, q0)
        leg_arr = {"kind": arr["kind"][leg], "target": C.to_world(arr["xy"][leg], pose),
                   "start": arr["start"][leg], "end": arr["end"][leg]}
        return walking.agent_state(parts.eng, parts.sets(theta), front, back, leg_arr, settle,
                                   parts.stand, run)

    def score(rec, pose, leg):
        """(leg score, metrics) from a trial's record: ``pos`` (T, 2), ``fallen`` (T,)."""
        pos, down = rec["pos"], rec["fallen"]
        fell_now = down & ~jnp.concatenate([jnp.zeros(1, bool), down[:-1]])
        pos0 = pos[settle - 1] if settle > 0 else pose[:2]
        _, met = C.score_leg(pos0, pos[settle:], fell_now[settle:], arr["kind"][leg],
                             C.to_world(arr["xy"][leg], pose), arr["start"][leg],
                             arr["end"][leg], cfg.reach)
        return met["score"], met

    def one(theta, leg, key, run):
        pose = parts.start_pose(key)
        d = field.beam_mjx(mx, parts.d0, pose[None], parts.stand[None])
        ps = make_agent(theta, leg, pose, d.qpos[parts.qadr], run)
        _, rec = rollout_world(mx, parts.policy, None, init_state(mx, d, ps), n_cycles,
                               record=record, n_substeps=parts.n_sub)
        return score(rec, pose, leg)

    def scenario_legs(key):
        """The leg of each scenario: every leg equally often when the scenarios are a
        multiple of the legs, else consecutive legs from an offset drawn from ``key`` (one
        per generation: every candidate runs the same legs, and over generations every leg
        is run)."""
        offset = 0 if n % n_legs == 0 else jax.random.randint(key, (), 0, n_legs)
        return (jnp.arange(n) + offset) % n_legs

    def evaluate(theta, key, run=True):
        k_legs, k_run = jax.random.split(key)
        keys = common.scenario_keys(k_run, n)
        f, met = jax.vmap(one, in_axes=(None, 0, 0, None))(theta, scenario_legs(k_legs), keys,
                                                          jnp.asarray(run, bool))
        # course totals: the mean leg times the number of legs
        out = {k: jnp.mean(v) * n_legs for k, v in met.items() if k != "mean_speed"}
        out["mean_speed"] = jnp.mean(met["mean_speed"])
        out["fitness_min"], out["fitness_max"] = jnp.min(f), jnp.max(f)
        return jnp.mean(f) * n_legs, out

    info = {"body_type": cfg.body_type, "cycles": n_cycles, "settle_cycles": settle,
            "failure": FAILURE, "course": course, "scenario_legs": scenario_legs,
            "start_pose": parts.start_pose, "make_agent": make_agent, "policy": parts.policy,
            "score": score, "record": record, "stand": parts.stand,
            "trial": one}  # (theta, leg, key, run) -> (score, metrics): one leg from key's start
    return tasks.Task(layer.task, evaluate, n, info)


def record(s):
    """Per cycle: torso xy and the fall test (``envs.nao.obs.fallen``)."""
    return {"pos": s.obs.torso_pos[:2], "fallen": fallen(s.obs)}


declare_course_task("walk_goto_target")
declare_course_task("walk_sprint", sets={"default": "walk_goto", "sprint": "walk_sprint",
                                         "positioning": "", "approach": ""})
