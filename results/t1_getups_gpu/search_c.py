"""A T1 getup layer searched with the project's CMA-ES, each generation scored in MuJoCo C.

The layer's optimiser (``oll.optimize.LayerOptimizer``: evosax CMA-ES over the layer's open
coordinates, the bound penalty, the best candidate and the search mean) with its two halves
split: ``propose`` asks for a population, every candidate is replayed in the server's model
on the generation's scenarios, trial for trial as ``eval_layer.py --mujoco-c`` replays them
(``info["replay_c_population"]``: the MJX task's starts and model draws, its policy, its
``getup.score``), and ``update`` tells the fitness. Why: the T1 getups learned in MJX stood
in fewer C trials than MJX said; the server is MuJoCo C, so a search scored there asks
directly whether a getup can stay up on it. An exploration on the 2-core CPU, not a learned
layer of the curriculum; its files can seed one (``init_params``).

    python results/t1_getups_gpu/search_c.py OUT --init PARAMS [--layer T1_GetUp_Back]
        [--generations 40] [--population 12] [--scenarios 16] [--std-init 0.1]
        [--processes 2] [--seed 20261225] [--option KEY=VALUE ...]

``--seed`` keys the search (its generations' scenarios); the held-out evaluations of
these tools use 20261215.

Resumable: ``OUT/checkpoints`` (orbax, ``oll.checkpoint``) after every generation; the same
command continues from the last one, and a different configuration is refused.
``OUT/metrics.jsonl`` has one line per generation (rewritten from the checkpoint on resume),
``OUT/params/`` the search mean and best candidate as registry parameter files.
"""
import argparse
import concurrent.futures
import json
import multiprocessing
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from anatomy_c import add_layer_arguments, build


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out", help="run folder (created; an existing one is resumed)")
    p.add_argument("--init", required=True, help="registry parameter file to start from")
    p.add_argument("--generations", type=int, default=40, help="total, resumed ones included")
    p.add_argument("--population", type=int, default=12)
    p.add_argument("--std-init", type=float, default=0.1)
    p.add_argument("--processes", type=int, default=os.cpu_count() or 1)
    add_layer_arguments(p, scenarios=16)
    p.set_defaults(seed=20261225)  # not the held-out evaluations' 20261215
    a = p.parse_args(argv)
    if a.generations < 1 or a.processes < 1:
        p.error("--generations and --processes must be >= 1")
    return a


def main(argv=None):
    a = parse(argv)
    cur, layer, task = build(a)
    import jax
    import jax.numpy as jnp

    from oll.checkpoint import Checkpointer
    from oll.optimize import LayerOptimizer, Problem
    from oll.runner import in_bounds

    if "replay_c_population" not in task.info:
        raise SystemExit(f"error: task {layer.task!r} has no MuJoCo C population replay")
    reg = cur.registry
    base = reg.read_param_files([a.init])
    open_idx = reg.indices(list(layer.selection))
    opt = LayerOptimizer(Problem(reg, open_idx, base), task.evaluate, a.population,
                         {"std_init": a.std_init})
    identity = {"init": os.path.abspath(a.init), "layer": a.layer, "curriculum": a.curriculum,
                "options": sorted(a.option), "population": a.population,
                "std_init": a.std_init, "scenarios": a.scenarios, "seed": a.seed,
                "init_values": [float(v) for v in base[open_idx]]}
    os.makedirs(os.path.join(a.out, "params"), exist_ok=True)
    ckpt = Checkpointer(os.path.join(a.out, "checkpoints"), identity)
    state = opt.init(jax.random.PRNGKey(a.seed))
    history = []
    step = ckpt.latest_step()
    if step is not None:
        _, state, meta = ckpt.restore(step, {"theta": jnp.asarray(base)}, state)
        history = meta["history"]
        print(f"resumed at generation {step}", flush=True)
    propose, update = jax.jit(opt.propose), jax.jit(opt.update)
    names = list(layer.selection)

    def export(state):
        """The search mean and best candidate as parameter files (float32 bounds made
        readable); returns the mean."""
        g = int(state.generation)
        mean = np.asarray(base, np.float64).copy()
        mean[open_idx] = in_bounds(reg, open_idx, opt.mean_values(state))
        best = np.asarray(base, np.float64).copy()
        best[open_idx] = in_bounds(reg, open_idx, state.best_values)
        reg.write_param_file(os.path.join(a.out, "params", f"{a.layer}.mean.txt"), mean,
                             names, f"layer {a.layer}: search mean after {g} generations "
                             "(MuJoCo C)")
        reg.write_param_file(os.path.join(a.out, "params", f"{a.layer}.best.txt"), best,
                             names, f"layer {a.layer}: best candidate after {g} generations "
                             f"(MuJoCo C, {float(state.best_fitness):.3f} on its "
                             "generation's scenarios)")
        return mean

    replay = task.info["replay_c_population"]
    ctx = multiprocessing.get_context("spawn")  # never fork a process that holds jax
    with open(os.path.join(a.out, "metrics.jsonl"), "w") as log:  # the checkpoint's rows
        log.writelines(json.dumps(row) + "\n" for row in history)
    with concurrent.futures.ProcessPoolExecutor(a.processes, mp_context=ctx) as pool, \
            open(os.path.join(a.out, "metrics.jsonl"), "a") as log:
        while int(state.generation) < a.generations:
            t0 = time.perf_counter()
            prop = propose(state)
            res = replay(np.asarray(prop.theta), prop.k_eval, pool=pool)
            fit = jnp.asarray([r["fitness"] for r in res], jnp.float32)
            end = jnp.asarray([r["standing_at_end"] for r in res], jnp.float32)
            state, m = update(state, prop, fit, {"standing_at_end": end})
            row = {k: float(v) for k, v in m.items()}
            row["generation"] = int(state.generation)
            row["seconds"] = round(time.perf_counter() - t0, 1)
            history.append(row)
            ckpt.save(int(state.generation), {"theta": jnp.asarray(base)}, state,
                      {"history": history})
            log.write(json.dumps(row) + "\n")
            log.flush()
            mean = export(state)
            near = reg.near_bounds(open_idx, mean[open_idx])
            print(f"gen {row['generation']}: mean {row['mean']:.3f} best {row['best']:.3f} "
                  f"standing {row['task/standing_at_end']:.2f} sigma {row['sigma']:.3f} "
                  f"{row['seconds']} s" + (f"; mean near bounds: {near}" if near else ""),
                  flush=True)
    export(state)  # also when a finished search is run again
    ckpt.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
