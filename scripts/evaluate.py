"""Evaluate one behaviour of the simulated Nao and print its metrics.

    python scripts/evaluate.py walk --body-type 0 --command 0.3,0,0 --seconds 10 --json
    python scripts/evaluate.py getup_front --body-type 0 --json
    python scripts/evaluate.py course --course configs/courses/gototarget.json --json
    python scripts/evaluate.py agent --layer Kick_Fast_Behavior --scenarios 4 --json

The first argument picks the behaviour; the rest is that behaviour's own command line
(`walk` is handled by `envs.walk_cli`, `course` by `envs.tasks.course_cli`, `agent` (the
walking-agent tasks: dribble, approach, kick and getup behaviours) by `envs.tasks.agent_cli`, skills by
`envs.skills.cli`). Files given with
`--params` are read first (``oll.params.read_param_lines``); a bad one, or a name the
behaviour does not have, ends the run with a one-line error and exit status 2.
"""
import importlib
import sys



def param_files(rest) -> list:
    """The files a behaviour's command line gives with ``--params`` (also ``--params=F`` and
    argparse's abbreviations such as ``--par F``)."""
    import argparse

    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--params", action="append", default=[])
    return p.parse_known_args(rest)[0].params


def check_param_files(paths):
    """Read every ``--params`` file with the project's one reader before anything runs: a
    missing, binary or non-UTF-8 file, a name given twice or a non-finite value is an error
    naming file:line:col (a missing file used to be skipped silently)."""
    from oll.params import read_param_lines

    for path in paths:
        read_param_lines(path)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    what, rest = argv[0], argv[1:]
    if any(a == "--video" or a.startswith("--video=") for a in rest):
        from envs.cli_output import headless_gl

        headless_gl()  # before any behaviour module imports mujoco
    from envs.skills.language import SkillSyntaxError
    from oll.params import ParamError

    try:
        check_param_files(param_files(rest))
        if what == "walk":
            return importlib.import_module("envs.walk_cli").main(rest)
        if what == "course":
            return importlib.import_module("envs.tasks.course_cli").main(rest)
        if what == "agent":
            return importlib.import_module("envs.tasks.agent_cli").main(rest)
        return importlib.import_module("envs.skills.cli").main(what, rest)
    except (ParamError, SkillSyntaxError) as e:  # bad --params or skill files: one line
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
