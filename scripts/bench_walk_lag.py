"""Why the walk does not reach the requested speed: the servo's lag, measured.

    python scripts/bench_walk_lag.py --body-type 0 --set default --seconds 10 --json

Walks straight forward at a saturating request (MuJoCo C, ``envs.walk_cli``) with the
release's servo gains and with them multiplied by ``--gains`` (a stiffer servo follows the
engine's joint targets more closely), and prints per run: the realised speed (torso
displacement over the walk), the engine's kinematic speed (the commanded step per phase
over the phase length, averaged over the walk), their ratio, the RMS joint tracking error of
the legs (commanded target minus actual angle, degrees) and falls. If the ratio rises toward
1 as the gains rise while the engine's commands stay the same, the lag between commanded and
realised joint angles (not the engine's step filter or the set's step cap) is what costs the
speed.
"""
import argparse
import contextlib
import io
import json
import sys



def run(body_type: int, which: str, seconds: float, gain: float) -> dict:
    import numpy as np

    from envs import walk
    from envs.nao.obs import fallen
    from envs.nao.servo import KD_RELEASE, KP_RELEASE, ServoConfig
    from envs.nao.sim import CSim
    from envs.walk_cli import WalkSim

    ws = WalkSim(body_type)
    ws.sim = CSim(ws.m, ServoConfig(kp=KP_RELEASE * gain, kd=KD_RELEASE * gain))
    params = walk.load_walk_params(body_type, which)
    ws.reset(params)
    legs = np.concatenate([ws.engine.leg_idx[0], ws.engine.leg_idx[1]])
    n_settle, n = 50, int(round(seconds / 0.02))
    for _ in range(n_settle):
        ws.step(params, np.zeros(3))
    start = np.array(ws.obs.torso_pos[:2])
    steps, errs, fell = [], [], False
    for _ in range(n):
        obs = ws.step(params, np.array([10.0, 0.0, 0.0]))
        steps.append(float(ws.state.step[0]))
        errs.append(np.asarray(ws.targets)[legs] - np.asarray(obs.q)[legs])
        if bool(fallen(obs)):
            fell = True
            break
    walked = len(steps) * 0.02
    realised = float(np.linalg.norm(np.array(ws.obs.torso_pos[:2]) - start) / walked)
    phase = float(params.phase_length)
    kinematic = float(np.mean(steps)) / phase  # commanded step per phase (m) / phase (s)
    return {"gain": gain, "realised_mps": round(realised, 4),
            "kinematic_mps": round(kinematic, 4), "ratio": round(realised / kinematic, 3),
            "leg_tracking_rms_deg": round(float(np.degrees(np.sqrt(np.mean(np.square(errs))))),
                                          2),
            "falls": int(fell), "seconds": round(walked, 2)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--body-type", type=int, default=0, choices=range(5))
    p.add_argument("--set", default="default")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--gains", default="1,2,4", help="servo gain multipliers")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    with contextlib.redirect_stdout(io.StringIO()):
        rows = [run(a.body_type, a.set, a.seconds, float(g)) for g in a.gains.split(",")]
    out = {"body_type": a.body_type, "set": a.set, "command": [10.0, 0.0, 0.0],
           "physics": "MuJoCo C", "runs": rows}
    print(json.dumps(out, indent=None if a.json else 1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
