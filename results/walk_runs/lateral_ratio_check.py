"""What-if check (not the task): the tied sideways step limit at the hand-tuned y/x ratio.

    python results/walk_runs/lateral_ratio_check.py RATIO WALK_PARAMS c|mjx

Walk_GoToTarget ties max_step_size_y to max_step_size_x (Appendix A, H2,1: one learned
value). This record measures the learned set with the tie at y = RATIO * x (the task option
``step_y_ratio``; the hand-tuned type-0 set has 77.0079 / 100 = 0.770079) with the task's
own measurement code:
- ``c``: MuJoCo C (envs.tasks.course_cli.evaluate_course, as scripts/evaluate.py course):
  forward10, the training course and the held-out course noise-free, then the held-out
  course with start-noise seeds 4-11;
- ``mjx``: scripts/eval_layer.py on the held-out course, 24 scenarios, seed 7.
The getups are the learned GetUp_Back of 2026-12-23 and the hand-written front, as in
training. Output: one JSON object (c) or eval_layer.py's JSON (mjx) on stdout.
"""
import json
import runpy
import sys

GETUP = "results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt"


def main():
    ratio, params, where = float(sys.argv[1]), sys.argv[2], sys.argv[3]
    files = [GETUP, params]
    if where == "mjx":
        sys.argv = ["eval_layer.py", "--layer", "Walk_GoToTarget", "--option", "course=heldout",
                    "--option", f"step_y_ratio={ratio}",
                    "--scenarios", "24", "--seed", "7", "--params", *files, "--json"]
        runpy.run_path("scripts/eval_layer.py", run_name="__main__")
        return
    from envs.tasks.course_cli import evaluate_course

    out = {"ratio": ratio, "params": files}
    opt = {"step_y_ratio": ratio}

    def brief(r):
        return {"score": r["score"], "falls": r["falls"], "targets_reached": r["targets_reached"],
                "mean_speed": r["mean_speed"],
                "fell_on": [leg["leg"] for leg in r["legs"] if leg["falls"] > 0]}

    for course in ("forward10", "gototarget", "heldout"):
        out[course] = brief(evaluate_course(course, "Walk_GoToTarget", files,
                                            task_options=opt))
    out["heldout_by_seed"] = {s: brief(evaluate_course("heldout", "Walk_GoToTarget", files,
                                                       seed=s, task_options=opt))
                              for s in range(4, 12)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
