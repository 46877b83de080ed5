"""Seconds per CMA-ES generation of one real layer (its task, population and scenarios), and
the start-up and compile time a training run pays before its first generation.

    python scripts/bench_layer.py --layer GetUp_Front_Primitive --population 150 --scenarios 4
    python scripts/bench_layer.py --layer GetUp_Front_Primitive --physics iterations=2 --json

It builds the layer's task (``envs.tasks.build.build_layer``) and its search with the runner's own
``layer_search``, the code ``scripts/train.py`` runs (default optimiser settings; the
evaluation, which is what costs, is the same), compiles one jitted epoch of ``--every``
generations ahead of time, runs ``--epochs`` epochs and reports
the fastest. Projected layer time = start-up + compile + generations x s/gen (checkpointing and
export excluded: see docs/results.md for measured whole runs). XLA_FLAGS set by the caller are
reported, so command-buffer or autotune experiments are recorded with their figures.
"""
import argparse
import contextlib
import io
import json
import os
import sys
import time

T_PROCESS = time.perf_counter()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--curriculum", default="configs/curriculum/oll2014.yaml")
    p.add_argument("--layer", required=True)
    p.add_argument("--population", type=int, default=None, help="default: the layer's")
    p.add_argument("--scenarios", type=int, default=None, help="default: the layer's")
    p.add_argument("--generations", type=int, default=None,
                   help="for the projection only (default: the layer's budget)")
    p.add_argument("--every", type=int, default=2, help="generations per jitted epoch")
    p.add_argument("--epochs", type=int, default=2, help="timed epochs after the compile")
    p.add_argument("--physics", default="", help="as eval_layer.py --physics")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.every < 1 or a.epochs < 1:
        raise SystemExit("error: --every and --epochs must be >= 1")
    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        import jax
        import numpy as np

        from envs.nao.model import BuildOptions
        from oll.runner import layer_search
        from envs.tasks.build import build_layer
    t_imports = time.perf_counter() - T_PROCESS
    t0 = time.perf_counter()
    cur, layer, options, task = build_layer(
        a.curriculum, a.layer, physics=a.physics, population=a.population,
        scenarios=a.scenarios, generations=a.generations)
    with contextlib.redirect_stdout(io.StringIO()):
        opt, state = layer_search(cur, a.layer, np.asarray(cur.registry.defaults), a.seed,
                                   {}, task.evaluate)
    t_build = time.perf_counter() - t0
    epoch = opt.epoch_fn(a.every, state)
    compile_s = opt.compile_times[a.every]
    runs = []
    for _ in range(a.epochs):
        t0 = time.perf_counter()
        state, m = epoch(state)
        jax.block_until_ready(m)
        runs.append((time.perf_counter() - t0) / a.every)
    per_gen = min(runs)
    pop, scen, gens = layer.budget.population, layer.budget.scenarios, layer.budget.generations
    worlds = pop * scen
    cycles = task.info.get("cycles")  # 20 ms agent cycles per trial (a getup: fall + 4 s)
    dt = float(options.get("physics", {}).get("timestep", BuildOptions.timestep))
    steps = worlds * round(cycles * 0.02 / dt) if cycles else None
    startup = t_imports + t_build
    out = {
        "layer": a.layer, "device": str(jax.devices()[0].device_kind),
        "xla_flags": os.environ.get("XLA_FLAGS", ""), "physics": options.get("physics", {}),
        "population": pop, "scenarios": scen, "worlds": worlds, "generations": gens,
        "cycles_per_trial": cycles,
        "imports_s": round(t_imports, 2), "task_build_s": round(t_build, 2),
        "compile_s": round(compile_s, 2), "s_per_generation": round(per_gen, 4),
        "s_per_generation_all": [round(r, 4) for r in runs],
        "candidates_per_s": round(pop / per_gen, 1),
        "projected_layer_s": round(startup + compile_s + gens * per_gen, 1),
        "last_mean_fitness": float(np.asarray(m["mean"])[-1]),
    }
    if steps is not None:
        out["physics_steps_per_s"] = round(steps / per_gen)
    print(json.dumps(out, indent=None if a.json else 1), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
