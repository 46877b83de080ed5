"""Does balance feedback after a T1 getup keep up the trials that rise and topple? The task's
MuJoCo C trials (``replay.getup_task``, the same scenarios as ``eval_layer.py --mujoco-c``)
with, once the skill has ended, the stand pose plus a torso-pitch feedback on the ankle
(and hip) pitch targets instead of the plain stand.

    python results/t1_getups_gpu/balance_c.py PARAMS [--gains 0,0 1,0.1 0.5,0.05,-0.5]
        [--scenarios 32] [--seed 20261215]

Gains ``ka,kr[,kh[,crouch]]``: ankle pitch targets + ka * pitch + kr * pitch rate, hip
pitch targets + kh * pitch (rad per rad, rad per rad/s; pitch = the torso's forward lean,
positive forward), on a stand crouched by ``crouch`` degrees (hip pitch - c, knee + 2 c,
ankle pitch - c: the trunk stays upright, the soles flat); ``0,0`` is the plain stand,
``1,0.05,0,20`` the getup tasks' after-skill stand (their ``after_*`` options' defaults).
Prints one JSON line per gain set: the C score, trials standing at the end, and
``anatomy_c.summary``'s counts.
"""
import argparse
import functools
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from anatomy_c import add_layer_arguments, build, summary


def pitch_feedback(gains, sim):
    """The stand command, crouched, with the ankle pitch targets moved against the lean
    (``common.after_skill_targets``, the getup tasks' own after-skill stand) and the hip
    pitch targets + kh * lean."""
    from envs.booster import constants as BC
    from envs.booster.servo import stand_command
    from envs.booster.tasks import common

    ka, kr, kh, crouch = (list(gains) + [0.0] * 4)[:4]
    acts = BC.actuators("T1")
    stand = stand_command("T1")
    R = sim.d.xmat[sim.torso].reshape(3, 3)
    rate = float(sim.d.qvel[sim.m.jnt_dofadr[sim.m.body(sim.torso).jntadr[0]] + 4])
    q = common.after_skill_targets(np.asarray(stand.q, np.float64), crouch, ka, kr, R, rate)
    lean = float(np.arcsin(np.clip(common.forward_tilt(R), -1.0, 1.0)))
    q[[acts.index("lle1"), acts.index("rle1")]] += kh * lean
    return stand.replace(q=q)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("params")
    p.add_argument("--gains", nargs="+", default=["0,0", "1,0.1", "0.5,0.05,-0.5"])
    add_layer_arguments(p)
    a = p.parse_args(argv)
    gain_sets = []
    for g in a.gains:
        try:
            vals = tuple(float(x) for x in g.split(","))
        except ValueError:
            raise SystemExit(f"error: --gains {g!r}: need ka,kr[,kh[,crouch]] numbers") from None
        if len(vals) not in (2, 3, 4):
            raise SystemExit(f"error: --gains {g!r}: need ka,kr[,kh[,crouch]]")
        gain_sets.append(vals)
    import jax

    cur, _, task = build(a)
    theta = np.asarray(cur.registry.read_param_files([a.params]))
    for g in gain_sets:
        after = functools.partial(pitch_feedback, g)  # "0,0": the plain stand
        out = task.info["replay_c"](theta, jax.random.PRNGKey(a.seed), trace=True, after=after)
        s = summary(out.pop("anatomy"))
        print(json.dumps({"params": a.params, "gains": g, "scenarios": a.scenarios,
                          "seed": a.seed, "fitness_c": out["fitness"],
                          **{k: s[k] for k in ("never_standing", "stood_then_fell_forward",
                                               "stood_then_fell_backward", "standing_at_end")}}),
              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
