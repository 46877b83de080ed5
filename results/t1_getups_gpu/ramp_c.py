"""Does easing into the after-skill stand help? The task's MuJoCo C trials with, once the
skill has ended, joint targets blended linearly over RAMP s from the joint angles measured
at the skill's end into the tasks' stand (``common.after_skill_command_c``, its defaults);
RAMP 0 is the task's own jump to the stand.

    python results/t1_getups_gpu/ramp_c.py PARAMS [--ramps 0 0.25 0.5 1] [--scenarios 32]
        [--seed 20261215] [--held-out-seed 20261216]

Prints one JSON line per seed and ramp: the C score, trials standing at the end, and how
the others ended (``anatomy_c.summary``).
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from anatomy_c import build, summary, tool_parser


class RampIntoStand:
    """``after(sim)`` for ``replay.getup_trial``: one object per trial (each worker gets a
    pickled copy), so it keeps the pose of its first call, the skill's end."""

    def __init__(self, ramp_s: float, gains: tuple):
        self.ramp_s, self.gains, self.q0, self.cycles = ramp_s, gains, None, 0

    def __call__(self, sim):
        from envs.booster.tasks import common

        cmd = common.after_skill_command_c(sim, *self.gains)
        if self.q0 is None:
            self.q0 = sim.q
        a = min(1.0, self.cycles * common.CYCLE / self.ramp_s) if self.ramp_s > 0 else 1.0
        self.cycles += 1
        return cmd.replace(q=(1.0 - a) * self.q0 + a * np.asarray(cmd.q))


def main(argv=None):
    p = tool_parser(__doc__, held_out=True)
    p.add_argument("--ramps", nargs="+", type=float, default=[0.0, 0.25, 0.5, 1.0])
    a = p.parse_args(argv)
    if any(r < 0 for r in a.ramps):
        raise SystemExit("error: --ramps: seconds >= 0")
    import jax

    cur, _, task = build(a)
    cfg = task.info["replay_c"].args[0]  # the task's resolved T1GetupConfig (a partial's)
    gains = (cfg.after_crouch_deg, cfg.after_lean_gain, cfg.after_rate_gain)
    theta = np.asarray(cur.registry.read_param_files([a.params]))
    for seed in (a.seed, a.held_out_seed):
        for r in a.ramps:
            out = task.info["replay_c"](theta, jax.random.PRNGKey(seed), trace=True,
                                        after=RampIntoStand(r, gains))
            s = summary(out.pop("anatomy"))
            print(json.dumps({"ramp_s": r, "seed": seed, "fitness_c": round(out["fitness"], 4),
                              **{k: s[k] for k in ("standing_at_end", "stood_then_fell_forward",
                                                   "stood_then_fell_backward",
                                                   "never_standing")}}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
