"""Does balance feedback after a T1 getup keep up the trials that rise and topple? The task's
MuJoCo C trials (``replay.getup_task``, the same scenarios as ``eval_layer.py --mujoco-c``)
with, once the skill has ended, the stand pose plus a torso-pitch feedback on the ankle
(and hip) pitch targets instead of the plain stand.

    python results/t1_getups_gpu/balance_c.py PARAMS [--gains 0,0 1,0.1 0.5,0.05,-0.5]
        [--scenarios 32] [--seed 20261215]

Gains ``ka,kr[,kh]``: ankle pitch targets + ka * pitch + kr * pitch rate, hip pitch targets
+ kh * pitch (rad per rad, rad per rad/s; pitch = the torso's forward lean, positive
forward; ``0,0`` is the task's plain stand). Prints one JSON line per gain set: the C score,
trials standing at the end, and ``anatomy_c.summary``'s counts.
"""
import argparse
import contextlib
import functools
import io
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def pitch_feedback(gains, sim):
    """The stand command with the ankle (and hip) pitch targets moved against the lean."""
    from envs.booster import constants as BC
    from envs.booster.servo import stand_command
    from envs.booster.tasks import replay

    ka, kr, kh = (list(gains) + [0.0, 0.0, 0.0])[:3]
    acts = BC.actuators("T1")
    stand = stand_command("T1")
    pitch = float(np.arcsin(np.clip(replay._forward_tilt(sim.d.xmat[sim.torso]), -1, 1)))
    rate = float(sim.d.qvel[sim.m.jnt_dofadr[sim.m.body(sim.torso).jntadr[0]] + 4])
    q = np.array(stand.q, np.float64)
    q[[acts.index("lle5"), acts.index("rle5")]] += ka * pitch + kr * rate
    q[[acts.index("lle1"), acts.index("rle1")]] += kh * pitch
    return stand.replace(q=q)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("params")
    p.add_argument("--gains", nargs="+", default=["0,0", "1,0.1", "0.5,0.05,-0.5"])
    p.add_argument("--curriculum", default="configs/curriculum/t1.yaml")
    p.add_argument("--layer", default="T1_GetUp_Back")
    p.add_argument("--scenarios", type=int, default=32)
    p.add_argument("--seed", type=int, default=20261215)
    a = p.parse_args(argv)
    gain_sets = []
    for g in a.gains:
        try:
            vals = tuple(float(x) for x in g.split(","))
        except ValueError:
            raise SystemExit(f"error: --gains {g!r}: need ka,kr[,kh] numbers") from None
        if len(vals) not in (2, 3):
            raise SystemExit(f"error: --gains {g!r}: need ka,kr[,kh]")
        gain_sets.append(vals)
    with contextlib.redirect_stdout(io.StringIO()):
        import jax
    from anatomy_c import summary
    from envs.tasks.build import build_layer

    cur, layer, _, task = build_layer(a.curriculum, a.layer, scenarios=a.scenarios)
    theta = np.asarray(cur.registry.read_param_files([a.params]))
    for g in gain_sets:
        after = None if not any(g) else functools.partial(pitch_feedback, g)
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
