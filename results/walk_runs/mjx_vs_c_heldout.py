"""Matched MJX-vs-MuJoCo C check of a learned walk set on the held-out course.

    python results/walk_runs/mjx_vs_c_heldout.py WALK_PARAMS C_EVAL_DIR [SEEDS] [--physics K=V,...]

For every start-noise seed S (default 4-11) and leg i of configs/courses/heldout.json, MJX
runs the training task's own trial (``task.info["trial"]``: the same agent, getups, record
and leg score) from the start that ``scripts/evaluate.py course --seed S`` gives leg i in
MuJoCo C (the key ``fold_in(PRNGKey(S), i)``), and the result is set beside that replay's
leg, read from ``C_EVAL_DIR/c_heldout_seed<S>.json`` (written by eval_cpu.sh). So the two
engines are compared trial by trial on the same starts, with only the physics differing.
The getups are the learned GetUp_Back of 2026-12-23 and the hand-written front, as in
training. ``--physics`` changes MJX's model only (as ``scripts/eval_layer.py --physics``,
e.g. ``sole_spheres=true`` or ``iterations=20``), to ask which MJX physics predicts C.
Prints one JSON object: per trial both engines' score and falls, and the totals.
"""
import argparse
import contextlib
import io
import json
import os

GETUP = "results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("params")
    p.add_argument("c_dir")
    p.add_argument("seeds", nargs="?", default="4,5,6,7,8,9,10,11")
    p.add_argument("--physics", default="", help="MJX physics overrides, key=value,...")
    a = p.parse_args()
    params, c_dir = a.params, a.c_dir
    seeds = [int(s) for s in a.seeds.split(",")]
    with contextlib.redirect_stdout(io.StringIO()):
        import jax
        import jax.numpy as jnp
        import numpy as np

        from envs.tasks.build import build_layer
        from envs.tasks.course import load_course
    legs = load_course("heldout").legs
    cur, _, _, task = build_layer("configs/curriculum/oll2014.yaml", "Walk_GoToTarget",
                                  physics=a.physics, task_options={"course": "heldout"},
                                  scenarios=len(legs))
    theta = jnp.asarray(cur.registry.read_param_files([GETUP, params]), jnp.float32)
    pairs = [(s, i) for s in seeds for i in range(len(legs))]
    keys = jnp.stack([jax.random.fold_in(jax.random.PRNGKey(s), i) for s, i in pairs])
    leg_ix = jnp.asarray([i for _, i in pairs])
    trial = jax.jit(jax.vmap(task.info["trial"], in_axes=(None, 0, 0, None)))
    score, met = trial(theta, leg_ix, keys, jnp.asarray(True))
    score, falls = np.asarray(score), np.asarray(met["falls"])
    rows = []
    for k, (s, i) in enumerate(pairs):
        with open(os.path.join(c_dir, f"c_heldout_seed{s}.json")) as f:
            c_leg = json.load(f)["legs"][i]
        assert c_leg["leg"] == legs[i].name, (c_leg["leg"], legs[i].name)
        rows.append({"seed": s, "leg": legs[i].name,
                     "mjx": {"score": round(float(score[k]), 4), "falls": float(falls[k])},
                     "c": {"score": c_leg["score"], "falls": c_leg["falls"]}})
    total = {e: {"score_per_course": round(sum(r[e]["score"] for r in rows) / len(seeds), 3),
                 "falls_per_course": sum(r[e]["falls"] for r in rows) / len(seeds)}
             for e in ("mjx", "c")}
    total["trials"] = len(rows)
    total["fall_in_c_only"] = sum(r["c"]["falls"] > 0 and r["mjx"]["falls"] == 0 for r in rows)
    total["fall_in_mjx_only"] = sum(r["mjx"]["falls"] > 0 and r["c"]["falls"] == 0 for r in rows)
    total["fall_in_both"] = sum(r["mjx"]["falls"] > 0 and r["c"]["falls"] > 0 for r in rows)
    print(json.dumps({"params": [GETUP, params], "seeds": seeds, "mjx_physics": a.physics,
                      "totals": total, "trials": rows}))


if __name__ == "__main__":
    main()
