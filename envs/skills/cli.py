"""``scripts/evaluate.py <skill> ...``: run one library skill from its task's start state.

    python scripts/evaluate.py getup_front --body-type 0 --json
    python scripts/evaluate.py getup_back --push --json
    python scripts/evaluate.py getup_front --start walking --walking-state 3 --json
    python scripts/evaluate.py kick_long --video docs/img/skill_kick_long.mp4

MuJoCo C replay of the skill's MJX training task (``envs.skills.sim``): the task's policy,
per-cycle record and measurement (``envs.tasks.measure``), so the metric names and
definitions are the ones ``scripts/eval_layer.py`` prints for the task (kicks: fitness,
kicked, kick_time, dist_forward, ...; getups: fitness, time_not_standing, standing_at_end).
Getups start as the task's starts without noise: placed lying face down / up 2 mm above the
floor (``--push`` / ``--start pushed``: the settled stand tipped over at ``--push-speed``;
``--start walking``: a stored walking state, ``envs.tasks.walking_falls``, tipped over on
top of its motion); the getup starts when
the robot is fallen and is measured over the task's 4 s from then, then held
(``standing_after_hold``). Kicks start as the task (settled stand moved to the skill's ball
offset, pushed back until 1.5 cm clear of the ball, no beam noise), ``--settle`` s (default
the task's 0.2) before the kick, measured over the task's window (``--after``).
"""
from __future__ import annotations

import argparse
import contextlib
import os
import sys

from . import LIBRARY_SKILLS, SKILL_PARAM_COUNTS
from envs.cli_output import print_result

GETUPS = {"getup_front": True, "getup_back": False}


def _parser(skill):
    p = argparse.ArgumentParser(prog=f"evaluate.py {skill}", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--body-type", type=int, default=0, choices=range(5))
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--video", metavar="PATH", help="write a clip (.mp4 or .gif)")
    p.add_argument("--params", action="append", default=[], metavar="FILE",
                   help="extra parameter file(s) overriding the defaults (name<TAB>value)")
    p.add_argument("--side", choices=("left", "right"), default="left",
                   help="kicks: which leg (the right one is the REFLECTed skill)")
    p.add_argument("--push", action="store_true", help="getups: fall from standing (pushed); "
                   "the same as --start pushed")
    p.add_argument("--start", choices=("lying", "pushed", "walking"), default=None,
                   help="getups: placed lying (default), pushed from standing, or pushed "
                   "out of walking (a stored walking state, --walking-state)")
    p.add_argument("--walking-state", type=int, default=0,
                   help="getups with --start walking: which stored walking state")
    p.add_argument("--push-speed", type=float, default=None,
                   help="getups: tipping rate, rad/s (default 3.75 pushed, the task samples "
                   "2.5-5; 2.5 out of walking, the task samples 1-4)")
    p.add_argument("--hold", type=float, default=3.0, help="getups: seconds held after 4 s")
    p.add_argument("--after", type=float, default=None,
                   help="kicks: seconds measured from the kick's start (default: the task's, "
                        "e.g. 3 for kick_fast, 5 for kick_long)")
    p.add_argument("--settle", type=float, default=None,
                   help="kicks: seconds standing behind the ball before the kick (default: "
                        "the MJX task's, 0.2)")
    p.add_argument("--task", default=None,
                   help="kicks: which task's measurement (default: the skill's own task, e.g. "
                        "kick_long_primitive; kick_high_primitive / kick_low_primitive)")
    p.add_argument("--fall-fails", action="store_true",
                   help="kicks: score a fall as a failed trial (the task option fall_fails; "
                        "Appendix A has it for kick_fast only)")
    return p


def _quiet_imports():
    """Import the physics stack with stdout sent to stderr (``mujoco.mjx`` prints a warp
    notice on stdout), so --json output stays one clean object."""
    with contextlib.redirect_stdout(sys.stderr):
        import mujoco  # noqa: F401

        try:
            import mujoco.mjx  # noqa: F401
        except Exception:  # pragma: no cover - MJX is optional for the C path
            pass
        from . import sim  # noqa: F401
        import envs.nao.sim  # noqa: F401


def evaluate(skill: str, body_type: int = 0, side: str = "left", param_files=(),
             push: bool = False, hold: float = 3.0, after=None, settle=None, task=None,
             push_speed=None, start=None, walking_state: int = 0, fall_fails=None):
    """(metrics dict, trace, world) of one run; kicks: ``after`` / ``settle`` default to the
    task's window and settle time."""
    from .compiler import load_library
    from . import sim as S

    if skill not in LIBRARY_SKILLS:
        raise KeyError(f"unknown skill {skill!r}; known: {', '.join(LIBRARY_SKILLS)}")
    skills = load_library(skill, body_type, extra_param_files=param_files)
    names = LIBRARY_SKILLS[skill]
    sk = skills[names[1] if (side == "right" and len(names) > 1) else names[0]]
    world = S.make_world(body_type, with_ball=skill not in GETUPS)  # as the tasks' worlds
    if skill in GETUPS:
        met, tr = S.run_getup(world, sk, face_down=GETUPS[skill], push=push, hold=hold,
                              speed=push_speed, start=start, walking_state=walking_state)
    else:
        met, tr = S.run_kick(world, sk, settle=settle, seconds=after, task=task,
                             skill_name=skill, fall_fails=fall_fails)
    out = dict(skill=skill, name=sk.name, body_type=body_type, n_params=sk.n_params,
               n_keyframes=sk.n_keyframes, duration=round(sk.duration(), 3))
    out.update(met)
    return out, tr, world


def _headless_gl():
    """Off-screen rendering without a display: OSMesa (apt: libosmesa6). Must run before
    mujoco is imported."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "osmesa"
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")


def write_video(world, trace, path, fps: int = 25, size=(320, 240)):
    """Render a trace's qpos to a clip (tracking camera from the side)."""
    _headless_gl()
    import imageio
    import mujoco

    m = world.m
    r = mujoco.Renderer(m, size[1], size[0])
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.azimuth, cam.elevation, cam.distance = 120.0, -15.0, 1.4
    qs = trace.qpos
    step = max(1, int(round(50 / fps)))
    frames = []
    for q in qs[::step]:
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        cam.lookat[:] = [0.5 * (q[0] + d.qpos[-7]), q[1], 0.2] if abs(d.qpos[-7] - q[0]) < 1.5 \
            else [q[0], q[1], 0.2]
        r.update_scene(d, cam)
        frames.append(r.render())
    os.makedirs(os.path.dirname(os.path.abspath(path)) or ".", exist_ok=True)
    if path.endswith(".gif"):
        imageio.mimsave(path, frames, duration=1.0 / fps, loop=0)
    else:
        imageio.mimsave(path, frames, fps=fps, quality=6, macro_block_size=8)
    r.close()
    return path


def main(skill, argv=None) -> int:
    if skill in ("-h", "--help"):
        print(__doc__)
        return 0
    args = _parser(skill).parse_args(list(argv or []))
    if skill not in LIBRARY_SKILLS:
        print(f"unknown skill {skill!r}; known: {', '.join(LIBRARY_SKILLS)}", file=sys.stderr)
        return 2
    if args.video:
        _headless_gl()
    _quiet_imports()
    with contextlib.redirect_stdout(sys.stderr):
        out, tr, world = evaluate(skill, args.body_type, args.side, args.params, args.push,
                                  args.hold, args.after, args.settle, args.task,
                                  args.push_speed, args.start, args.walking_state,
                                  fall_fails=True if args.fall_fails else None)
        if args.video:
            out["video"] = write_video(world, tr, args.video)
    out["expected_n_params"] = SKILL_PARAM_COUNTS[skill]
    print_result(out, args.json)
    return 0
