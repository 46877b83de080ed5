"""Concurrent layers: the independent layers of one stage learned in ONE jitted program.

The layers of a stage of the curriculum DAG (``Curriculum.stages()``: one level, so neither
is an ancestor of the other) need nothing from each other, so they can advance together:
one compiled generation

    proposes for every layer      (each layer's own ``LayerOptimizer.propose`` on its own
                                   state pytree, with its own key),
    evaluates every population    (each with its own task, in its own vmapped call: tasks
                                   differ, so they cannot share a batch),
    updates every layer           (its own ``update``),

as ``oll.study`` steps many searches of one layer. Each layer's optimiser and initial state
come from ``oll.runner.layer_search`` exactly as a run one layer at a time builds them, and
the ask/tell pieces are the same code, so each layer's search is the one it has alone (bit
for bit on CPU: ``tests/test_stage.py``, the analytic benchmark).

One thing differs from one at a time: every layer of a concurrent stage is built on the
store as it was when the stage began, where one at a time the second layer's frozen base
already held the first's learned values. By the DAG a layer does not read what a parallel
layer learns (it would ``use`` it otherwise), so the fitness, and with it the search, is the
same; a task that does read another layer's parameters without declaring it is outside this
guarantee.

A layer that spends its budget leaves the program (its files are exported as in a run one
layer at a time); the rest continue in a new program, compiled once for that set of layers.
Layers with ``seam: auto`` (their seam is chosen on the store when they start) and stages of
one layer go through the ordinary one-layer path (``oll.runner._run_layers``), so the
schedule's order is kept and those checkpoints are the ordinary ones.

Checkpoints of a stage in progress hold every unfinished layer's state: the orbax ``opt``
item is ``{"base": store the stage began on, "states": {layer: OptState}}`` and the meta
names them with their search digests (``stage``). Only a concurrent run resumes such a
checkpoint; the ordinary path refuses it with that reason. A concurrent run resumes the
ordinary checkpoints (one layer in progress) too: that layer continues from its state, its
stage-mates start fresh beside it.
"""
from __future__ import annotations

import dataclasses
import functools
import os
import time
from collections.abc import Callable, Mapping, Sequence

import jax
import numpy as np

from oll import tasks as task_registry
from oll.checkpoint import CheckpointError
from oll.curriculum import Curriculum
from oll.deadline import expired
from oll.optimize import OptState, run_steps


def concurrent_groups(curriculum: Curriculum, order: Sequence[str]) -> list[list[str]]:
    """``order`` (a run's schedule) cut into groups learned together: the layers of one
    stage, consecutive in the schedule, in schedule order. A ``seam: auto`` layer is a group
    of its own (its seam is chosen on the store it starts from), which cuts its stage there:
    the concatenated groups are ``order`` itself."""
    level = {n: curriculum.info[n].level for n in order}
    groups: list[list[str]] = []
    for n in order:
        alone = curriculum.layers[n].seam == "auto"
        last = groups[-1] if groups else None
        if (last and not alone and curriculum.layers[last[0]].seam != "auto"
                and level[last[0]] == level[n]
                and all(curriculum.parallel(m, n) for m in last)):
            last.append(n)
        else:
            groups.append([n])
    return groups


class StageProgram:
    """The jitted generation of several layers' searches (``opts``, one per layer)."""

    def __init__(self, opts):
        self.opts = tuple(opts)
        self.compile_time: float | None = None
        self._step = None

    def generation(self, states, _=None):
        # Each layer on its own state pytree (not vmapped over stacked states: XLA rounds
        # CMA-ES's update differently then, see oll.study) and its own task.
        props = [o.propose(s) for o, s in zip(self.opts, states)]
        evaluated = [o.evaluate_population(p.theta, p.k_eval) for o, p in zip(self.opts, props)]
        out = [o.update(s, p, f, m) for o, s, p, (f, m) in zip(self.opts, states, props,
                                                                 evaluated)]
        return tuple(x[0] for x in out), tuple(x[1] for x in out)

    def step_fn(self, states):
        if self._step is None:
            t0 = time.perf_counter()
            self._step = jax.jit(self.generation).lower(states).compile()
            self.compile_time = time.perf_counter() - t0
        return self._step


def _rows(metrics, n, wall, population):
    """Metric rows as ``LayerOptimizer.run`` writes them."""
    rows = [{k: (int(v[j]) if np.issubdtype(np.asarray(v).dtype, np.integer)
                 else float(v[j])) for k, v in metrics.items()} for j in range(n)]
    for r in rows:
        r["wall_time"] = wall / n
        r["evaluations"] = r["generation"] * population
    return rows


def train_stage(curriculum: Curriculum, names: Sequence[str], theta: np.ndarray,
                seed: int = 0, *, optimizer: dict | None = None,
                states: Mapping[str, OptState] | None = None,
                rows: Mapping[str, Sequence[dict]] | None = None,
                checkpoint_every: int = 10, max_generations: int | None = None,
                select: str = "mean", evaluate: Mapping[str, Callable] | None = None,
                checkpoint: Callable[[list], None] | None = None,
                progress_fn: Callable[[str, list], None] | None = None,
                compile_log: list | None = None, deadline=None) -> list:
    """Learn the mutually independent layers ``names`` together on top of the store
    ``theta``; their ``oll.runner.LayerResult`` s at the end, in the order of ``names``.

    Like ``oll.runner.train_layer`` for each layer (``states`` and ``rows`` per layer resume
    searches; ``evaluate`` per layer defaults to its task), except: an epoch is
    ``checkpoint_every`` generations or up to the earliest end of a layer's budget;
    ``max_generations`` counts the generations of all layers together (a stage epoch of n
    generations over k layers counts n * k) and ends the call after the epoch reaching it;
    ``checkpoint`` gets the list of every layer's snapshot after each epoch. Each finished
    ``LayerResult.theta`` is ``theta`` with that layer's values written in (the caller
    merges them). ``compile_log``, if given, receives ``(layers, seconds)`` per program.
    ``deadline`` (``oll.deadline.Deadline``) ends the call between epochs, as in
    ``train_layer``.
    """
    from oll.runner import _layer_result, check_search_finite, layer_search, search_digest

    if select not in ("mean", "best"):
        raise ValueError(f"select must be 'mean' or 'best', got {select!r}")
    names = list(names)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if not curriculum.parallel(a, b):
                raise ValueError(f"layers {a!r} and {b!r} depend on each other; a stage "
                                 "learns only independent layers together")
    states, rows, evaluate = dict(states or {}), dict(rows or {}), dict(evaluate or {})
    opts, snapshot, t0 = {}, {}, time.perf_counter()
    for n in names:
        layer = curriculum.layers[n]
        ev = evaluate.get(n) or task_registry.make(layer.task, curriculum, layer,
                                                   **layer.task_options).evaluate
        opt, fresh = layer_search(curriculum, n, theta, seed, optimizer, ev)
        opt.compile_time = 0.0
        opts[n] = opt
        states.setdefault(n, fresh)
        snapshot[n] = functools.partial(_layer_result, curriculum, n, theta, opt,
                                        search_digest(opt), select, t0)
    results = {n: snapshot[n](states[n], tuple(rows.get(n, ()))[: int(states[n].generation)])
               for n in names}
    programs, ran = {}, 0
    while max_generations is None or ran < max_generations:
        active = [n for n in names if not results[n].finished]
        if not active or expired(deadline):
            break
        n_gen = min([int(checkpoint_every)] + [curriculum.layers[a].budget.generations
                                               - results[a].generation for a in active])
        key = tuple(active)
        if key not in programs:
            programs[key] = StageProgram([opts[a] for a in active])
        prog = programs[key]
        now = tuple(results[a].state for a in active)
        if prog._step is None:
            prog.step_fn(now)
            for a in active:  # the compile of every program the layer took part in
                opts[a].compile_time += prog.compile_time
            if compile_log is not None:
                compile_log.append((key, prog.compile_time))
        step = prog.step_fn(now)
        t1 = time.perf_counter()
        new, metrics = run_steps(step, now, n_gen)
        metrics = jax.device_get(metrics)
        wall = time.perf_counter() - t1
        if deadline is not None:
            deadline.epoch_done(wall)
        for a, st, m in zip(active, new, metrics):
            check_search_finite(a, st, opts[a])
        for a, st, m in zip(active, new, metrics):
            fresh_rows = _rows(m, n_gen, wall, opts[a].population)
            if progress_fn is not None:
                progress_fn(a, fresh_rows)
            results[a] = snapshot[a](st, results[a].rows + tuple(fresh_rows))
        ran += n_gen * len(active)
        if checkpoint is not None:
            checkpoint([results[n] for n in names])
    return [results[n] for n in names]


def run_stages(curriculum, run_dir, ckpt, order, run, seed, checkpoint_every, optimizer,
               select, on_layer_done, stop_after, progress_fn, deadline=None):
    """``oll.runner._run_layers`` with each stage's independent layers learned together
    (``train_stage``); groups of one layer go through ``_run_layers`` itself."""
    from oll.runner import _run_layers

    for group in concurrent_groups(curriculum, order):
        todo = [n for n in group if n not in run.completed]
        if not todo:
            continue
        left = None if stop_after is None else stop_after - run.ran
        if (left is not None and left <= 0) or expired(deadline):
            break
        if run.stage is None and len(todo) == 1:
            run = _run_layers(curriculum, run_dir, ckpt, todo, run, seed, checkpoint_every,
                              optimizer, select, on_layer_done, stop_after, progress_fn,
                              deadline=deadline)
            if todo[0] not in run.completed:
                break
            continue
        run = _run_group(curriculum, run_dir, ckpt, todo, run, seed, checkpoint_every,
                         optimizer, select, on_layer_done, left, progress_fn, deadline)
        if not all(n in run.completed for n in todo):
            break
    return run


def _run_group(curriculum, run_dir, ckpt, todo, run, seed, checkpoint_every, optimizer,
               select, on_layer_done, left, progress_fn, deadline=None):
    """One group of a stage through ``train_stage``, resumed from the run's checkpoint
    (a concurrent one, or an ordinary one inside one of the group's layers)."""
    from oll.runner import _resume_state

    base, states = run.theta, {}
    if run.stage is not None:
        base, states = _resume_stage(curriculum, run_dir, ckpt, todo, run, seed, optimizer)
    elif run.pending is not None:
        name = run.pending[0]
        if name not in todo:
            raise CheckpointError(f"checkpoint is inside layer {name!r}, which this run "
                                  f"reaches only after {todo}")
        states[name] = _resume_state(curriculum, run_dir, ckpt, name, run, seed, optimizer)
    start = {n: int(s.generation) for n, s in states.items()}
    saved = _stage_saver(curriculum, run_dir, ckpt, run, base, on_layer_done)
    results = train_stage(curriculum, todo, base, seed, optimizer=optimizer, states=states,
                          rows={n: run.history.get(n, ()) for n in todo},
                          checkpoint_every=checkpoint_every, max_generations=left,
                          select=select, checkpoint=saved, progress_fn=progress_fn,
                          deadline=deadline)
    now = _merge(curriculum, run, results)
    ran = sum(r.generation - start.get(r.name, 0) for r in results)
    return dataclasses.replace(now, pending=None, stage=None, ran=run.ran + ran)


def _merge(curriculum, run, results):
    """The run's progress with the stage's snapshots in it: histories, and each layer
    finished since ``run`` completed (in schedule order) with its values written into the
    store."""
    theta, completed, summaries = run.theta.copy(), run.completed, dict(run.results)
    history = dict(run.history)
    for r in results:
        history[r.name] = list(r.rows)
        if r.finished and r.name not in run.completed:
            H = curriculum.info[r.name].H
            theta[H] = r.theta[H]
            completed += (r.name,)
            summaries[r.name] = r.summary
    return dataclasses.replace(run, theta=theta, completed=completed, results=summaries,
                               history=history)


def _stage_saver(curriculum, run_dir, ckpt, run, base, on_layer_done):
    """The checkpoint callback of a stage: each layer's files exported once it finishes
    (then ``on_layer_done``), and the run saved with every unfinished layer's state."""
    from oll.runner import _export

    exported = set(run.completed)

    def save(results):
        for r in results:
            if r.finished and r.name not in exported:
                exported.add(r.name)
                _export(run_dir, curriculum, r.name, r.theta, list(r.rows), r.summary,
                        r.candidates)
                if on_layer_done:
                    on_layer_done(r.name, r.summary)
        now = _merge(curriculum, run, results)
        step = sum(len(v) for v in now.history.values())
        going = [r for r in results if not r.finished]
        meta = {"completed": list(now.completed), "results": now.results,
                "history": now.history}
        if going:  # the stage in progress: every unfinished layer's state, and its base
            meta.update(layer=going[0].name, search=going[0].search,
                        stage={r.name: r.search for r in going})
            opt = {"base": np.asarray(base, np.float64),
                   "states": {r.name: r.state for r in going}}
        else:  # the stage done: an ordinary between-layers checkpoint
            last = max(results, key=lambda r: r.generation)
            meta.update(layer=last.name, search=last.search)
            opt = last.state
        ckpt.save(step, {"theta": now.theta}, opt, meta)

    return save


def _resume_stage(curriculum, run_dir, ckpt, todo, run, seed, optimizer):
    """The base and unfinished layers' states of a concurrent checkpoint (each layer's
    search digest checked against its search rebuilt on the checkpointed base)."""
    from oll.runner import layer_search, search_digest

    _, step, _ = run.pending
    going = dict(run.stage)
    if set(going) != set(todo):
        raise CheckpointError(
            f"checkpoint {step} in {run_dir} holds the stage {sorted(going)} in progress, "
            f"but this run has {sorted(todo)} still to learn there; the checkpoint was left "
            "untouched")
    templates = {n: layer_search(curriculum, n, run.theta, seed, optimizer, None)[1]
                 for n in going}
    _, opt, _ = ckpt.restore(step, {"theta": run.theta},
                             {"base": np.asarray(run.theta, np.float64), "states": templates})
    base = np.asarray(opt["base"], np.float64)
    for n, digest in going.items():
        o, _ = layer_search(curriculum, n, base, seed, optimizer, None)
        if digest != search_digest(o):
            raise CheckpointError(
                f"checkpoint {step} in {run_dir}: layer {n!r} would resume on another search "
                "(its frozen base, start or seeds differ from the checkpointed ones); the "
                "checkpoint was left untouched")
    return base, dict(opt["states"])


def export_stage(curriculum, run_dir, ckpt, step, meta, seed, optimizer) -> dict:
    """``oll.runner.export_latest`` of a concurrent checkpoint inside a stage: the search so
    far of every unfinished layer (``params/<layer>.g<N>.mean.txt``, ``.best.txt``, its
    curve). Returns the first layer's entry, as for one layer, with ``stage``: every
    layer's, and ``files``: all of them."""
    from oll.logging import plot_learning_curve
    from oll.runner import _write_candidates, in_bounds, layer_search

    reg = curriculum.registry
    theta = np.array(reg.defaults, np.float64)
    names = list(meta["stage"])
    templates = {n: layer_search(curriculum, n, theta, seed, optimizer, None)[1]
                 for n in names}
    _, opt, _ = ckpt.restore(step, {"theta": theta}, {"base": theta, "states": templates})
    base = np.asarray(opt["base"], np.float64)
    per, files = {}, []
    for n in names:
        state = opt["states"][n]
        o, _ = layer_search(curriculum, n, base, seed, optimizer, None)
        gen, H = int(state.generation), curriculum.info[n].H
        got = _write_candidates(run_dir, curriculum, n, base, {
            "mean": in_bounds(reg, H, o.mean_values(state)),
            "best": in_bounds(reg, H, state.best_values)}, tag=f".g{gen}",
            note=f" after {gen} of {curriculum.layers[n].budget.generations} generations")
        rows = list(meta["history"][n])[:gen]
        if rows:
            path = os.path.join(run_dir, "curves", f"{n}.g{gen}.png")
            plot_learning_curve(rows, path, f"{n} (after {gen} generations)")
            got.append(path)
        per[n] = {"generation": gen, "best_fitness": float(state.best_fitness), "files": got}
        files += got
    first = per[names[0]]
    return {"layer": names[0], "generation": first["generation"],
            "best_fitness": first["best_fitness"], "stage": per,
            "completed": list(meta["completed"]), "files": files}
