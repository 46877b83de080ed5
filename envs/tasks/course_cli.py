"""``scripts/evaluate.py course``: walk a course in MuJoCo C and print its score.

    python scripts/evaluate.py course --course configs/courses/gototarget.json --json
    python scripts/evaluate.py course --course heldout --params runs/x/params/all.txt \\
        --layer Walk_Sprint --json
    python scripts/evaluate.py course --course forward10 --video walk.mp4

The robot, its walking agent (walk engine, walk-set switching, getups after a fall) and the
score are the training task's own (``envs.tasks.goto``: the same agent state, policy
function, record and ``envs.tasks.course.score_leg``); only the physics is MuJoCo C instead
of MJX. ``--layer`` picks which walk sets are used where (Walk_GoToTarget: the goto set
everywhere; Walk_Sprint: the sprint set within 15 degrees of a far target); ``--params``
files (registry names such as ``walk_goto.phase_length``, e.g. a run's ``params/all.txt``)
are applied over the hand-tuned values. Each leg starts noise-free at the field centre
facing +x (``--seed N`` draws the task's start noise instead).

Prints per leg and in total: ``score`` (Appendix C.1), ``falls``, ``targets_reached`` (of
``targets``), ``seconds``, ``mean_speed`` (torso path length over time, m/s),
``distance_to_targets``, ``moved_on_stops``.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys
import time

from envs.cli_output import print_result

TOTALS = ("score", "falls", "targets_reached", "targets", "seconds", "distance_to_targets",
          "moved_on_stops")


def replay_leg(task, m, theta, leg: int, pose, frames=None, renderer=None, camera=None,
               every: int = 2, on_cycle=None) -> dict:
    """One leg in MuJoCo C with the task's agent; returns its metrics. ``on_cycle(i, obs,
    agent_state, record)``, if given, sees every cycle (``results/walk_runs/trace_falls.py``)."""
    import jax.numpy as jnp
    import numpy as np

    from envs.nao.sim import CSim

    info = task.info
    sim = CSim(m)
    sim.beam(np.asarray([pose], float), joint_q=np.asarray(info["stand"])[None])
    L = sim.L
    q0 = jnp.asarray(sim.d.qpos[L.qadr.reshape(-1)], jnp.float32)
    ps = info["make_agent"](jnp.asarray(theta, jnp.float32), leg, jnp.asarray(pose, jnp.float32),
                            q0)
    policy = _jitted(info["policy"])
    obs, pos, down = sim.obs, [], []
    for i in range(info["cycles"]):
        cmd, ps = policy(None, obs, ps)
        obs = sim.step(np.asarray(cmd.targets), scale=np.asarray(cmd.scale))
        rec = info["record"](_Obs(obs))
        pos.append(np.asarray(rec["pos"]))
        down.append(bool(rec["fallen"]))
        if on_cycle is not None:
            on_cycle(i, obs, ps, rec)
        if frames is not None and i % every == 0:
            renderer.update_scene(sim.d, camera=camera(sim.d))
            frames.append(renderer.render())
    rec = {"pos": jnp.asarray(np.stack(pos), jnp.float32), "fallen": jnp.asarray(down)}
    _, met = info["score"](rec, jnp.asarray(pose, jnp.float32), leg)
    return {k: float(v) for k, v in met.items()}


class _Obs:
    """What the task's recorder reads from a world state: its observation."""

    def __init__(self, obs):
        self.obs = obs


_JIT = {}


def _jitted(policy):
    import jax

    if policy not in _JIT:
        _JIT[policy] = jax.jit(policy)
    return _JIT[policy]


def evaluate_course(course: str, layer: str = "Walk_GoToTarget", param_files=(),
                    body_type: int = 0, seed=None, video=None, fps: int = 25,
                    curriculum="configs/curriculum/oll2014.yaml",
                    task_options: dict | None = None) -> dict:
    """Walk every leg of ``course`` in MuJoCo C; per-leg and total metrics. ``curriculum``: a
    file or a built curriculum (``envs.tasks.build.build_layer``). ``task_options`` go over
    the layer's own (``step_y_ratio=0.77``), as ``scripts/eval_layer.py --option``."""
    import jax
    import numpy as np

    from envs.tasks import common
    from envs.tasks.build import build_layer
    from envs.tasks.course import load_course

    c = load_course(course)  # a bad course file fails here, before any build
    cur, lay, options, task = build_layer(curriculum, layer, body_type=body_type,
                                          task_options={**(task_options or {}),
                                                        "course": course},
                                          scenarios=len(c.legs))
    if "make_agent" not in task.info:
        raise SystemExit(f"error: layer {layer!r} (task {lay.task!r}) is not a walk-course task")
    reg = cur.registry
    theta = reg.read_param_files(list(param_files)) if param_files else reg.defaults
    m = common.world(body_type, 1, False, options.get("physics"))[0]
    frames = renderer = camera = None
    every = 1
    if video:
        from envs.walk_cli import start_clip

        renderer, camera, frames, every = start_clip(m, fps)
    legs, t0 = [], time.perf_counter()
    for i, leg in enumerate(c.legs):
        if seed is None:
            pose = np.zeros(3)
        else:
            pose = np.asarray(task.info["start_pose"](jax.random.fold_in(
                jax.random.PRNGKey(seed), i)))
        met = replay_leg(task, m, theta, i, pose, frames, renderer, camera, every)
        legs.append({"leg": leg.name, **{k: round(v, 4) for k, v in met.items()}})
    out = {"course": c.name, "layer": layer, "body_type": body_type,
           "params": list(param_files), "legs": legs}
    out.update({k: round(sum(l[k] for l in legs), 4) for k in TOTALS})
    out["mean_speed"] = round(float(np.mean([l["mean_speed"] for l in legs])), 4)
    out["wall_seconds"] = round(time.perf_counter() - t0, 2)
    if video:
        from envs.walk_cli import finish_clip

        out["video"] = finish_clip(video, frames, every, renderer)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="evaluate.py course", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--course", required=True, help="course file, or a name in configs/courses")
    ap.add_argument("--layer", default="Walk_GoToTarget",
                    help="the walk layer whose set mapping to use (Walk_GoToTarget, Walk_Sprint)")
    ap.add_argument("--params", action="append", default=[], help="parameter files, in order")
    ap.add_argument("--body-type", type=int, default=0, choices=range(5))
    ap.add_argument("--seed", type=int, default=None, help="draw the task's start noise")
    ap.add_argument("--curriculum", default="configs/curriculum/oll2014.yaml")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="a task option over the layer's own, e.g. step_y_ratio=0.77 "
                    "(repeatable)")
    ap.add_argument("--physics", default="", metavar="KEY=VALUE,...",
                    help="MuJoCo C model options over the task's, as eval_layer.py --physics "
                    "(e.g. iterations=20)")
    ap.add_argument("--video", default=None, help="write a clip of every leg (.mp4 or .gif)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from envs.tasks.build import parse_option, parse_physics

    extra = dict(parse_option(kv, "--option") for kv in a.option)
    if a.physics:
        extra["physics"] = parse_physics(a.physics)

    try:
        with contextlib.redirect_stdout(io.StringIO()):
            out = evaluate_course(a.course, a.layer, a.params, a.body_type, a.seed, a.video,
                                  curriculum=a.curriculum, task_options=extra)
    except ValueError as e:  # a bad course file (CourseError) or task option
        print(f"error: {e}", file=sys.stderr)
        return 2
    print_result(out, a.json)
    return 0
