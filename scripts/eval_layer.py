"""Evaluate parameter vectors on one layer's task with held-out scenario seeds.

    python scripts/eval_layer.py --layer GetUp_Front_Primitive --scenarios 64 \
        --params runs/x/params/all.txt --json

Compares the curriculum's starting values (the hand-written skills) with each given
parameter file (later files override earlier ones, like the team's paramfiles): mean
fitness and task metrics over ``--scenarios`` scenarios drawn from ``--seed``, a key no
training run uses unless told to. Prints which device ran it.

``--option key=value`` replaces one of the layer's task options (``--option course=heldout``
evaluates a walk layer on the held-out course, one scenario per leg).

``--policy stand`` evaluates the null policy instead of the skills (hold the start pose,
run no skill): every scenario must score the task's failure value (printed as ``failure``),
or the task has a loophole. Both policies share one compiled evaluator.

``--mujoco-c`` also replays the same scenarios (keys, starts, model draws) in MuJoCo C for
tasks that have such a replay (the T1 getups, ``envs.booster.tasks.replay.getup_task``):
each candidate's ``mujoco_c`` entry holds the same keys plus ``per_scenario`` fitness.
"""
import argparse
import contextlib
import io
import json
import sys
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--curriculum", default="configs/curriculum/oll2014.yaml")
    p.add_argument("--layer", required=True)
    p.add_argument("--params", nargs="*", default=[], help="parameter files, applied in order")
    p.add_argument("--scenarios", type=int, default=32)
    p.add_argument("--seed", type=int, default=20261213)
    p.add_argument("--body-type", type=int, default=None,
                   help="Nao body type 0-4 (default: the layer's own, else 0)")
    p.add_argument("--physics", default="",
                   help="physics options as in task_options.physics, e.g. iterations=1,"
                        "floor_contacts=legs (docs/benchmarks.md)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="a task option over the layer's own, e.g. course=heldout (repeatable)")
    p.add_argument("--policy", choices=("skill", "stand"), default="skill",
                   help="skill: the parameter vectors' skills; stand: the null policy")
    p.add_argument("--task-packages", default=None, metavar="PKG,PKG",
                   help="packages that register the tasks (default: oll.tasks.TASK_PACKAGES)")
    p.add_argument("--mujoco-c", action="store_true",
                   help="also replay the same scenarios in MuJoCo C, trial for trial (tasks "
                        "with a C replay: the T1 getups)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    from oll.tasks import TaskError, set_task_packages

    if a.task_packages is not None:
        try:
            set_task_packages([x.strip() for x in a.task_packages.split(",")])
        except TaskError as e:
            raise SystemExit(f"error: --task-packages: {e}") from None
    with contextlib.redirect_stdout(io.StringIO()):
        import jax
        import jax.numpy as jnp
        import numpy as np
    from envs.tasks.build import build_layer, parse_option

    extra = dict(parse_option(kv, "--option") for kv in a.option)
    cur, layer, options, task = build_layer(a.curriculum, a.layer, physics=a.physics,
                                            body_type=a.body_type, task_options=extra,
                                            scenarios=a.scenarios)
    reg = cur.registry
    thetas = {"start": reg.defaults}
    if a.params:
        thetas["learned"] = reg.read_param_files(a.params)
    if a.policy == "stand" and "failure" not in task.info:
        raise SystemExit(f"error: task {layer.task!r} has no null policy")
    if a.mujoco_c and "replay_c" not in task.info:
        raise SystemExit(f"error: --mujoco-c: task {layer.task!r} has no MuJoCo C replay")
    if "failure" in task.info:
        ev = jax.jit(jax.vmap(task.evaluate, in_axes=(0, None, None)))
        args = (jnp.asarray(a.policy == "skill"),)
    else:
        ev, args = jax.jit(jax.vmap(task.evaluate, in_axes=(0, None))), ()
    t0 = time.perf_counter()
    f, m = ev(jnp.asarray(np.stack(list(thetas.values())), jnp.float32),
              jax.random.PRNGKey(a.seed), *args)
    f = np.asarray(f)
    out = {"layer": a.layer, "scenarios": a.scenarios, "seed": a.seed, "policy": a.policy,
           "failure": task.info.get("failure"), "physics": options.get("physics", {}),
           "options": extra,
           "device": str(jax.devices()[0].device_kind), "seconds": time.perf_counter() - t0}
    for i, name in enumerate(thetas):
        out[name] = {"fitness": float(f[i]), **{k: float(np.asarray(v)[i]) for k, v in m.items()}}
        if a.mujoco_c:  # the same keys, starts and model draws, simulated in MuJoCo C
            out[name]["mujoco_c"] = task.info["replay_c"](
                np.asarray(thetas[name]), jax.random.PRNGKey(a.seed), null=a.policy == "stand")
    print(json.dumps(out, indent=None if a.json else 1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
