"""Run a learner study (learners x layered / all-at-once structures x seeds, equal budgets).

    python scripts/learner_study.py cherubini_synthetic            # configs/studies/<name>.yaml
    python scripts/learner_study.py cherubini_synthetic --seeds 0 1 --out /tmp/s

Run folders go to runs/studies/<name>/ (each run resumes there); the summary (results.json,
study.md, curves/learners.png) to results/studies/<name>/ unless --out is given.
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
    args = ap.parse_args(argv)
    from oll.learner_study import load_spec, run_learner_study
    from oll.study import StudyError

    try:
        spec = load_spec(os.path.join(ROOT, "configs"), args.name)
    except StudyError as e:
        raise SystemExit(f"error: {e}") from e
    run_dir = args.run_dir or os.path.join("runs", "studies", args.name)
    out = args.out or os.path.join("results", "studies", args.name)
    results = run_learner_study(spec["structures"], spec["learners"],
                                args.seeds or spec["seeds"], run_dir,
                                heldout_seed=spec["heldout_seed"], progress=args.progress)
    os.makedirs(os.path.join(out, "curves"), exist_ok=True)
    for rel in ("results.json", "study.md", os.path.join("curves", "learners.png")):
        shutil.copyfile(os.path.join(run_dir, rel), os.path.join(out, rel))
    with open(os.path.join(run_dir, "study.md")) as f:
        print(f.read())
    print(f"summary: {out}")
    return results


if __name__ == "__main__":
    main()
