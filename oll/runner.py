"""Run a curriculum (or some of its layers) in dependency order, resumably.

For each layer: build ``theta_base`` from the store (values learned so far, defaults
elsewhere), apply its seeds, search its open coordinates with ``LayerOptimizer``, write the
best open values back to the store and to a readable parameter file. Every
``checkpoint_every`` generations the run is checkpointed; a run started again in the same
directory continues from the last checkpoint and ends bit-identical (on one backend) to a run
that was never interrupted.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
from typing import Callable, Sequence

import jax
import numpy as np

from oll import tasks as task_registry
from oll.checkpoint import Checkpointer, CheckpointError
from oll.curriculum import Curriculum, CurriculumError
from oll.logging import MetricsLogger, plot_learning_curve
from oll.optimize import LayerOptimizer, OptimizerError, Problem
from oll.rundir import RunFolder


@dataclasses.dataclass
class RunResult:
    theta: np.ndarray
    completed: list
    results: dict  # layer -> summary
    history: dict  # layer -> per-generation rows
    run_dir: str


def apply_seeds(curriculum: Curriculum, layer_name: str, theta: np.ndarray) -> np.ndarray:
    """Copy learned values of each seed's source block into its destination (by name)."""
    reg = curriculum.registry
    theta = theta.copy()
    for _, seed in curriculum.info[layer_name].seeds_from:
        src, dst = reg.blocks[seed.src], reg.blocks[seed.dst]
        for pname in dst.names:
            if pname in src.names:
                v = theta[reg.index(f"{seed.src}.{pname}")]
                i = reg.index(f"{seed.dst}.{pname}")
                theta[i] = np.clip(v, reg.lower[i], reg.upper[i])
    return theta


def run_curriculum(curriculum: Curriculum, run_dir: str, seed: int = 0,
                   checkpoint_every: int = 10, layers: Sequence[str] | None = None,
                   init_theta: np.ndarray | None = None, resume: bool = True,
                   progress: bool = True, tensorboard: bool = True,
                   optimizer: dict | None = None,
                   on_layer_done: Callable[[str, dict], None] | None = None,
                   stop_after_generations: int | None = None,
                   select: str = "mean", files: dict | None = None) -> RunResult:
    """Train the curriculum's layers (all, or ``layers`` and nothing else) in order.

    ``optimizer`` gives defaults for every layer's optimiser config (a layer's own
    ``optimizer`` entries win). ``select`` picks what a finished layer stores: ``"mean"``
    (the search distribution's final mean; robust when fitness is noisy, as with sampled
    scenarios) or ``"best"`` (the best candidate seen, judged on its own scenarios only).
    Both are exported (``params/<layer>.mean.txt``, ``params/<layer>.best.txt``).
    ``stop_after_generations`` ends the call early after that many generations in total
    (checkpointed), to test resumption. ``files`` ({relative path: text}, e.g. the resolved
    config) are written into the run folder once it is locked and its identity checked.

    The run folder is locked for the call (a second process on it fails at once) and nothing
    in it is written before the run's identity has been checked against what it holds.
    """
    if select not in ("mean", "best"):
        raise ValueError(f"select must be 'mean' or 'best', got {select!r}")
    if int(checkpoint_every) < 1:
        raise ValueError(f"checkpoint_every must be an integer >= 1, got {checkpoint_every!r}")
    reg = curriculum.registry
    theta = np.array(reg.defaults if init_theta is None else reg.check(init_theta), np.float64)
    order, identity = _run_identity(curriculum, seed, layers, optimizer,
                                    None if init_theta is None else theta)
    with RunFolder(run_dir) as folder:
        folder.check_identity(identity)
        ckpt = Checkpointer(os.path.join(run_dir, "checkpoints"), identity)
        try:
            return _run_locked(curriculum, run_dir, folder, ckpt, order, identity, theta, seed,
                               checkpoint_every, resume, progress, tensorboard, optimizer,
                               on_layer_done, stop_after_generations, select, files or {})
        finally:
            ckpt.close()


def _run_locked(curriculum, run_dir, folder, ckpt, order, identity, theta, seed,
                checkpoint_every, resume, progress, tensorboard, optimizer, on_layer_done,
                stop_after_generations, select, files):
    reg = curriculum.registry
    completed, results, history, pending = [], {}, {}, None
    step = ckpt.latest_step()
    if step is not None:
        if not resume:
            raise CheckpointError(f"{run_dir} already holds checkpoints (latest {step}) and "
                                  "resume is off; use a new run directory")
        meta = ckpt.read_meta(step)  # refuses a checkpoint of another run
        completed, results = list(meta["completed"]), dict(meta["results"])
        history = {k: list(v) for k, v in meta["history"].items()}
        pending = (meta["layer"], step, meta.get("search")) \
            if meta["layer"] not in completed else None
        # The store first: a layer resumed mid-way is built on the values learned before it.
        store, _, _ = ckpt.restore(step, {"theta": theta})
        theta = np.asarray(store["theta"], np.float64)
    folder.record_identity(identity)
    for rel, text in files.items():
        folder.write_text(rel, text)
    _write_json(os.path.join(run_dir, "curriculum.json"), curriculum.describe())
    total = sum(curriculum.layers[n].budget.generations for n in order)
    log = MetricsLogger(run_dir, history, total, progress=progress, tensorboard=tensorboard)
    ran = 0
    try:
        for name in order:
            if name in completed:
                continue
            layer = curriculum.layers[name]
            info = curriculum.info[name]
            task = task_registry.make(layer.task, curriculum, layer, **layer.task_options)
            opt, state = layer_search(curriculum, name, theta, seed, optimizer, task.evaluate)
            digest = search_digest(opt)
            history.setdefault(name, [])
            if pending is not None and pending[0] == name:
                if pending[2] is not None and pending[2] != digest:
                    raise CheckpointError(
                        f"checkpoint {pending[1]} in {run_dir}: layer {name!r} would resume on "
                        "another search (its frozen base, start or seeds differ from the "
                        "checkpointed ones); the checkpoint was left untouched")
                _, state, _ = ckpt.restore(pending[1], {"theta": theta}, state)
                history[name] = history[name][: int(state.generation)]
                pending = None
            elif pending is not None:
                raise CheckpointError(f"checkpoint is inside layer {pending[0]!r}, which this "
                                      f"run reaches only after {name!r}")
            t_layer = time.perf_counter()

            def on_epoch(state, rows, name=name, opt=opt, info=info, layer=layer,
                         digest=digest, t_layer=t_layer):
                nonlocal theta, ran
                check_search_finite(name, state, opt)
                history[name].extend(rows)
                log.log(name, rows)
                ran += len(rows)
                done = int(state.generation) >= layer.budget.generations
                if done:
                    best = _in_bounds(reg, info.H, state.best_values)
                    mean = _in_bounds(reg, info.H, opt.mean_values(state))
                    theta = theta.copy()
                    theta[info.H] = best if select == "best" else mean
                    completed.append(name)
                    results[name] = dict(_summary(name, state, history[name], opt),
                                         selected=select,
                                         layer_wall_time=time.perf_counter() - t_layer)
                    _export(run_dir, curriculum, name, theta, history[name], results[name],
                            {"best": best, "mean": mean})
                    if on_layer_done:
                        on_layer_done(name, results[name])
                ckpt.save(sum(len(v) for v in history.values()), {"theta": theta}, state, {
                    "completed": completed, "results": results, "history": history,
                    "layer": name, "search": digest})
                if stop_after_generations is not None and ran >= stop_after_generations:
                    raise _Stop()

            opt.run(state, layer.budget.generations, every=checkpoint_every, callback=on_epoch)
    except _Stop:
        pass
    finally:
        log.close()
    if len(completed) == len(order):
        reg.write_param_file(os.path.join(run_dir, "params", "all.txt"), theta,
                             header=f"{curriculum.name}: all parameters after {len(order)} layers")
    _write_json(os.path.join(run_dir, "results.json"), results)
    return RunResult(theta, completed, results, history, run_dir)


def search_digest(opt: LayerOptimizer) -> str:
    """A fingerprint of what a layer's search starts from: its open coordinates, the full
    frozen base (values learned before it, seeds applied), strategy and population. Stored in
    every checkpoint, so a resumed layer is shown to continue the same search."""
    p = opt.problem
    return _digest(np.asarray(p.open_idx, np.int64).tobytes(),
                   np.asarray(p.base, np.float64).tobytes(),
                   f"{opt.strategy_name}/{opt.population}".encode())


def _digest(*parts: bytes) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(part)
    return h.hexdigest()[:32]


def check_search_finite(name: str, state, opt: LayerOptimizer):
    """Stop a layer whose search distribution (mean, step size, covariance) went non-finite,
    before it is checkpointed: such a state can only produce NaN candidates from then on."""
    es = state.es_state
    bad = [f for f in ("mean", "std", "C") if getattr(es, f, None) is not None
           and not bool(np.all(np.isfinite(np.asarray(getattr(es, f)))))]
    if bad:
        raise OptimizerError(
            f"layer {name!r}: the search's {'/'.join(bad)} became non-finite by generation "
            f"{int(state.generation)} ({opt.strategy_name}); nothing was checkpointed after "
            "the last finite state. Lower optimizer.std_init or check the task's fitness.")


class _Stop(Exception):
    pass


def _run_identity(curriculum, seed, layers, optimizer=None, init_theta=None):
    """The layers a run trains, in order, and the identity its checkpoints must carry.

    The optimiser settings are part of it (they change the search), except ``devices``:
    the result does not depend on how many devices evaluate it; so are the task packages'
    registered defaults (``oll.tasks.register_defaults``: the physics options), each layer's
    resolved task config (``tasks``: ``oll.tasks.resolved_config``, defaults included, so a
    changed task default refuses an old checkpoint) and the initial parameters (``init``: a
    digest of ``init_theta``, or None for the defaults)."""
    order = list(curriculum.order)
    if layers:
        unknown = [n for n in layers if n not in curriculum.layers]
        if unknown:
            raise CurriculumError(f"unknown layer(s) {unknown}; layers: {order}")
        order = [n for n in order if n in set(layers)]
    tasks = {}
    for n in order:  # resolved task configs (defaults included); bad task options fail here
        layer = curriculum.layers[n]
        tasks[n] = task_registry.resolved_config(layer.task, **dict(layer.task_options))
    identity = {"curriculum": curriculum.fingerprint(), "seed": int(seed),
                "layers": order, "registry_size": curriculum.registry.size,
                "optimizer": {k: v for k, v in sorted((optimizer or {}).items())
                              if k != "devices"},
                "defaults": task_registry.result_defaults(), "tasks": tasks,
                "init": None if init_theta is None else _digest(
                    np.asarray(init_theta, np.float64).tobytes())}
    return order, identity


def layer_search(curriculum, name, theta, seed, optimizer, evaluate):
    """The optimiser of layer ``name`` on top of the store ``theta`` (its seeds applied), and
    its initial state for run seed ``seed``. ``evaluate`` may be None where nothing is run."""
    layer, info = curriculum.layers[name], curriculum.info[name]
    problem = Problem(curriculum.registry, info.H, apply_seeds(curriculum, name, theta))
    opt = LayerOptimizer(problem, evaluate, layer.budget.population,
                         {**(optimizer or {}), **dict(layer.optimizer)})
    key = jax.random.fold_in(jax.random.PRNGKey(seed), curriculum.order.index(name))
    return opt, opt.init(key)


def export_latest(curriculum: Curriculum, run_dir: str, seed: int = 0,
                  layers: Sequence[str] | None = None, optimizer: dict | None = None) -> dict:
    """Write the parameter files of a run's latest checkpoint, also one taken mid-layer.

    For a layer still in progress (a run killed, or out of time) this writes
    ``params/<layer>.g<N>.mean.txt`` and ``.g<N>.best.txt`` (search mean and best candidate
    after N generations, over the values learned before it) and its learning curve so far,
    without building the layer's task or touching the checkpoints. The arguments must be
    those of the run (its identity is checked). Returns what was written.
    """
    reg = curriculum.registry
    _, identity = _run_identity(curriculum, seed, layers, optimizer)
    for key in ("defaults", "tasks"):  # exporting simulates nothing: any task rules will do
        identity.pop(key)
    ckpt = Checkpointer(os.path.join(run_dir, "checkpoints"), identity)
    try:
        step = ckpt.latest_step()
        if step is None:
            raise CheckpointError(f"no checkpoint in {run_dir}")
        meta = ckpt.read_meta(step)
        name = meta["layer"]
        theta = np.array(reg.defaults, np.float64)
        if name in meta["completed"]:
            return {"layer": name, "completed": list(meta["completed"]), "files": [],
                    "note": "no layer in progress: the finished layers' files are in params/"}
        opt, template = layer_search(curriculum, name, theta, seed, optimizer, None)
        store, state, _ = ckpt.restore(step, {"theta": theta}, template)
        theta = np.asarray(store["theta"], np.float64)
        opt, _ = layer_search(curriculum, name, theta, seed, optimizer, None)
    finally:
        ckpt.close()
    gen = int(state.generation)
    rows = list(meta["history"][name])[:gen]
    H = curriculum.info[name].H
    files = _write_candidates(run_dir, curriculum, name, theta, {
        "mean": _in_bounds(reg, H, opt.mean_values(state)),
        "best": _in_bounds(reg, H, state.best_values)}, tag=f".g{gen}",
        note=f" after {gen} of {curriculum.layers[name].budget.generations} generations")
    if rows:
        path = os.path.join(run_dir, "curves", f"{name}.g{gen}.png")
        plot_learning_curve(rows, path, f"{name} (after {gen} generations)")
        files.append(path)
    return {"layer": name, "generation": gen, "best_fitness": float(state.best_fitness),
            "completed": list(meta["completed"]), "files": files}


def _summary(name, state, rows, opt) -> dict:
    first = rows[0]
    return {
        "best_fitness": float(state.best_fitness), "generations": int(state.generation),
        "population": opt.population, "dim": opt.problem.dim, "strategy": opt.strategy_name,
        "initial_mean_fitness": first["mean"], "initial_best_fitness": first["best"],
        "final_mean_fitness": rows[-1]["mean"], "nonfinite": int(state.n_nonfinite),
        "wall_time": float(sum(r["wall_time"] for r in rows)),
        "compile_time": float(opt.compile_time or 0.0),
    }


def _in_bounds(reg, idx, values) -> np.ndarray:
    """Float64 copies of optimiser values (float32, clipped there) exactly inside the bounds.

    A float32 bound such as 0.02 reads back as 0.0199999996 < 0.02; anything further out than
    float32 rounding is an error, not something to clip away.
    """
    v = np.asarray(values, np.float64)
    lo, hi = reg.lower[idx], reg.upper[idx]
    tol = 1e-6 * np.maximum(1.0, np.abs(v))
    if np.any(v < lo - tol) or np.any(v > hi + tol) or not np.all(np.isfinite(v)):
        raise ValueError(f"optimiser values outside their bounds: {v}")
    return np.clip(v, lo, hi)


def _export(run_dir, curriculum, name, theta, rows, summary, candidates):
    reg, info = curriculum.registry, curriculum.info[name]
    sel = [reg.names[i] for i in info.H]
    reg.write_param_file(os.path.join(run_dir, "params", f"{name}.txt"), theta, sel,
                         header=f"layer {name}: stored values ({summary['selected']}); best "
                                f"candidate fitness {summary['best_fitness']:.6g}")
    _write_candidates(run_dir, curriculum, name, theta, candidates)
    plot_learning_curve(rows, os.path.join(run_dir, "curves", f"{name}.png"),
                        f"{name} ({', '.join(info.paradigms)}, {info.H.size} open)")


def _write_candidates(run_dir, curriculum, name, theta, candidates, tag="", note=""):
    """``params/<layer><tag>.<kind>.txt`` for each candidate (values of the layer's open
    coordinates over ``theta``); returns the paths."""
    reg, H = curriculum.registry, curriculum.info[name].H
    sel, paths = [reg.names[i] for i in H], []
    for kind, values in candidates.items():
        full = theta.copy()
        full[H] = values
        paths.append(os.path.join(run_dir, "params", f"{name}{tag}.{kind}.txt"))
        reg.write_param_file(paths[-1], full, sel, header=f"layer {name}: {kind} of the "
                                                          f"search{note}")
    return paths


def _write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=1, default=float)
