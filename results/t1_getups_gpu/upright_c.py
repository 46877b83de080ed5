"""Standing, or only low? The task's MuJoCo C trials with the tasks' stand crouched by
several angles (ankle gains 1, 0.05: ``balance_c.pitch_feedback``), counting at the end both
the task's standing test (upright within 30 deg and torso above 85 % of the stand height)
and upright alone, with the upright trials' torso heights. Why: a deeper crouch lowers
the torso toward that height band, where an upright robot stops counting as standing.

    python results/t1_getups_gpu/upright_c.py PARAMS [--crouch 15 20 25 30]
        [--scenarios 32] [--seed 20261215] [--held-out-seed 20261216]
"""
import functools
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from anatomy_c import build, tool_parser
from balance_c import pitch_feedback


def main(argv=None):
    p = tool_parser(__doc__, held_out=True)
    p.add_argument("--crouch", nargs="+", type=float, default=[15.0, 20.0, 25.0, 30.0])
    a = p.parse_args(argv)
    if not all(0.0 <= c <= 30.0 for c in a.crouch):
        raise SystemExit(f"error: --crouch: degrees in [0, 30] (the tasks' range), got {a.crouch}")
    import jax

    from envs.booster.skills import HEIGHT_FRACTION, UPRIGHT_DEG, stand_height
    from envs.booster.tasks import replay

    cur, _, task = build(a)
    theta = np.asarray(cur.registry.read_param_files([a.params]))
    ends = []
    anatomy = replay.anatomy

    def anatomy_and_end(trace, window):  # the traces reach the main process only here
        ends.append((float(trace["up"][-1]), float(trace["torso_pos"][-1][2])))
        return anatomy(trace, window)

    replay.anatomy = anatomy_and_end
    try:
        for seed in (a.seed, a.held_out_seed):
            for c in a.crouch:
                ends.clear()
                out = task.info["replay_c"](theta, jax.random.PRNGKey(seed), trace=True,
                                            after=functools.partial(pitch_feedback,
                                                                    (1.0, 0.05, 0.0, c)))
                e = np.asarray(ends)
                up = e[:, 0] >= np.cos(np.radians(UPRIGHT_DEG))
                print(json.dumps({
                    "seed": seed, "crouch_deg": c, "fitness_c": round(out["fitness"], 4),
                    "standing_at_end": round(out["standing_at_end"] * len(e)),
                    "upright_at_end": int(up.sum()), "of": len(e),
                    "upright_torso_z": ([round(float(e[up, 1].min()), 3),
                                         round(float(e[up, 1].max()), 3)] if up.any() else None),
                    "standing_min_z": round(HEIGHT_FRACTION * stand_height("T1"), 3)}),
                      flush=True)
    finally:
        replay.anatomy = anatomy
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
