"""Run a learner study (learners x layered / all-at-once structures x seeds, equal budgets).

    python scripts/learner_study.py cherubini_synthetic            # configs/studies/<name>.yaml
    python scripts/learner_study.py cherubini_synthetic --seeds 0 1 --out /tmp/s
    python scripts/learner_study.py cherubini_attack --time-limit-s 500   # GPU, resumable

Run folders go to runs/studies/<name>/ (each run resumes there); the summary (results.json,
study.md, curves/learners.png) to results/studies/<name>/ unless --out is given.
``--batched`` / ``--one-by-one`` override the study file's ``batched`` (every layer's
learners and seeds in one program, or each run alone); ``--time-limit-s`` stops between
epochs, each checkpointed (exit 0, no summary yet), and the same command resumes.
``--defer-heldout`` (batched) trains without the layer studies' held-out evaluations, each
mostly a compile of its own: the generations on a GPU, then the same command without it on a
CPU evaluates and writes the summary.
"""
import argparse
import os
import shutil

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("name", help="a study of configs/studies/ (e.g. cherubini_synthetic)")
    ap.add_argument("--seeds", type=int, nargs="+", help="override the study's seeds")
    ap.add_argument("--run-dir", help="where the runs go (default runs/studies/<name>)")
    ap.add_argument("--out", help="where the summary goes (default results/studies/<name>)")
    ap.add_argument("--progress", action="store_true")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--batched", dest="batched", action="store_true", default=None,
                      help="every layer's learners and seeds in one program")
    mode.add_argument("--one-by-one", dest="batched", action="store_false",
                      help="each run alone, one after another")
    ap.add_argument("--time-limit-s", type=float, help="stop between epochs after this long")
    ap.add_argument("--checkpoint-every", type=int, default=10, metavar="N",
                    help="generations between checkpoints (and deadline checks)")
    ap.add_argument("--defer-heldout", action="store_true",
                    help="stop each layer study before its held-out evaluation (batched); "
                         "the same command without it evaluates")
    ap.add_argument("--first", metavar="STRUCTURE",
                    help="train this structure of the study before the others")
    args = ap.parse_args(argv)
    if args.checkpoint_every < 1:
        ap.error(f"--checkpoint-every must be >= 1, got {args.checkpoint_every}")
    if args.time_limit_s is not None and not args.time_limit_s > 0:
        ap.error(f"--time-limit-s must be > 0, got {args.time_limit_s}")
    from oll.checkpoint import CheckpointError
    from oll.curriculum import CurriculumError
    from oll.deadline import Deadline
    from oll.learner_study import load_spec, run_learner_study
    from oll.optimize import OptimizerError
    from oll.study import StudyError
    from oll.tasks import TaskError

    try:
        spec = load_spec(os.path.join(ROOT, "configs"), args.name)
    except StudyError as e:
        raise SystemExit(f"error: {e}") from e
    run_dir = args.run_dir or os.path.join("runs", "studies", args.name)
    out = args.out or os.path.join("results", "studies", args.name)
    batched = spec["batched"] if args.batched is None else args.batched
    if args.defer_heldout and not batched:
        ap.error("--defer-heldout needs a batched study (--batched)")
    try:
        with Deadline(args.time_limit_s, catch_sigterm=True) as deadline:
            results = run_learner_study(spec["structures"], spec["learners"],
                                        args.seeds or spec["seeds"], run_dir,
                                        heldout_seed=spec["heldout_seed"],
                                        progress=args.progress, batched=batched,
                                        checkpoint_every=args.checkpoint_every,
                                        deadline=deadline, heldout=not args.defer_heldout,
                                        first=args.first)
    except (StudyError, CheckpointError, CurriculumError, OptimizerError, TaskError) as e:
        raise SystemExit(f"error: {e}") from e
    if results is None and deadline.reason is None:  # only deferred evaluations stopped it
        print(f"trained as far as the deferred held-out evaluations allow; the same command "
              f"without --defer-heldout evaluates and goes on ({run_dir})")
        return None
    if results is None:
        print(f"stopped ({deadline.reason}) after a checkpoint; the same command resumes "
              f"({run_dir})")
        return None
    os.makedirs(os.path.join(out, "curves"), exist_ok=True)
    for rel in ("results.json", "study.md", os.path.join("curves", "learners.png")):
        shutil.copyfile(os.path.join(run_dir, rel), os.path.join(out, rel))
    with open(os.path.join(run_dir, "study.md")) as f:
        print(f.read())
    print(f"summary: {out}")
    return results


if __name__ == "__main__":
    main()
