"""The agent card of a run (or of the hand-written agent): every behaviour in MuJoCo C.

    python scripts/evaluate_agent.py runs/oll2014/x --json     # the run's learned values
    python scripts/evaluate_agent.py --defaults                # the hand-written agent
    python scripts/evaluate_agent.py runs/x --quick            # one measurement per behaviour

A run's values are its ``params/all.txt`` (a finished curriculum), else its finished
layers' ``params/<layer>.txt`` in name order; the run's ``config_resolved.yaml`` rebuilds its
curriculum, so the course layers and the kick approach are measured with the run's own task
options, and its body type and walk ``step_y_ratio`` are the defaults of ``--body-type`` and
``--step-y-ratio`` (a folder without that file: the 2014 curriculum, type 0, ratio 1).
Writes ``agent_card.json`` and ``agent_card.md`` into the run folder (``--out DIR``
elsewhere) and prints the card (``envs.agent_card`` says what is measured).
"""
import argparse
import contextlib
import io
import json
import os
import sys


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_dir", nargs="?")
    p.add_argument("--defaults", action="store_true", help="the hand-written agent")
    p.add_argument("--params", action="append", default=[], help="parameter files instead")
    p.add_argument("--body-type", type=int, choices=range(5),
                   help="the robot (default: the run's, else 0)")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--approach-scenarios", type=int, default=8)
    p.add_argument("--step-y-ratio", type=float,
                   help="the walk layers' task option step_y_ratio (tied sideways step limit "
                   "= RATIO x forward; default: the run's, else 1, Appendix A's tie)")
    p.add_argument("--out", help="folder for agent_card.json/.md (default: the run folder)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.defaults + bool(a.run_dir) + bool(a.params) != 1:
        raise SystemExit("error: give a run folder, --params files or --defaults (one of them)")
    files = list(a.params)
    with contextlib.redirect_stdout(io.StringIO()):
        from envs.agent_card import (
            CURRICULUM,
            agent_card,
            card_markdown,
            run_param_files,
            run_robot,
            write_card,
        )
    curriculum, body_type, ratio = CURRICULUM, 0, 1.0
    if a.run_dir:
        if not os.path.isdir(a.run_dir):
            raise SystemExit(f"error: {a.run_dir}: no such run folder")
        files = run_param_files(a.run_dir)
        if not files:
            raise SystemExit(f"error: {a.run_dir}/params holds no learned parameter file")
        curriculum, body_type, ratio = _run_curriculum(a.run_dir, run_robot) or (
            curriculum, body_type, ratio)
    body_type = body_type if a.body_type is None else a.body_type
    ratio = ratio if a.step_y_ratio is None else a.step_y_ratio
    from oll.params import ParamError, read_param_lines

    try:
        for f in files:
            read_param_lines(f)
    except ParamError as e:
        raise SystemExit(f"error: {e}") from None
    from envs.walk import check_step_y_ratio

    try:
        check_step_y_ratio(ratio)
    except ValueError as e:
        raise SystemExit(f"error: --step-y-ratio: {e}") from None
    card = agent_card(files, body_type, a.quick, a.approach_scenarios, ratio, curriculum)
    out = a.out or a.run_dir
    if out:
        write_card(card, out)
    print(json.dumps(card) if a.json else card_markdown(card))
    return 0


def _run_curriculum(run_dir, run_robot):
    """(curriculum, body type, step_y_ratio) of a run folder from its resolved config, or
    None where it has none; a malformed config is a one-line error naming it."""
    from oll.config import RUN_CONFIG, ConfigError, run_curriculum
    from oll.curriculum import CurriculumError

    if not os.path.isfile(os.path.join(run_dir, RUN_CONFIG)):
        return None
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            _, cur = run_curriculum(run_dir)
        return (cur, *run_robot(cur, run_dir))
    except (ConfigError, CurriculumError, ValueError) as e:
        raise SystemExit(f"error: {e}") from None


if __name__ == "__main__":
    sys.exit(main())
