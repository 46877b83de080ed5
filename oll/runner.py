"""Run a curriculum (or some of its layers) in dependency order, resumably.

Two levels, as brax's ``train()`` is one jitted epoch in a host loop with a ``progress_fn``:

- ``train_layer`` learns ONE layer on top of a store ``theta`` (values learned so far,
  defaults elsewhere): its seeds applied, its open coordinates searched with
  ``LayerOptimizer`` one jitted epoch (``checkpoint_every`` generations) at a time, from a
  given optimiser state when resuming. After every epoch it hands the rows to
  ``progress_fn(layer, rows)`` and a ``LayerResult`` snapshot to ``checkpoint``; it returns
  the last snapshot: the store with the layer's values written in once it finished.
- ``run_curriculum`` is the loop over the schedule: it locks and identity-checks the run
  folder, restores the latest checkpoint, calls ``train_layer`` for each layer not yet
  completed with a checkpoint callback that exports a finished layer's parameter files and
  saves the run (store, optimiser state, completed layers, metrics) to orbax.

A run started again in the same directory continues from the last checkpoint and ends
bit-identical (on one backend) to a run that was never interrupted.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import time
from collections.abc import Callable, Sequence

import jax
import numpy as np

from oll import tasks as task_registry
from oll.checkpoint import Checkpointer, CheckpointError
from oll.curriculum import Curriculum, CurriculumError
from oll.deadline import Deadline, expired
from oll.logging import MetricsLogger, plot_learning_curve
from oll.optimize import LayerOptimizer, OptimizerError, OptState, Problem
from oll.rundir import RunFolder


@dataclasses.dataclass
class RunResult:
    theta: np.ndarray
    completed: list
    results: dict  # layer -> summary
    history: dict  # layer -> per-generation rows
    run_dir: str
    cards: list = dataclasses.field(default_factory=list)  # files of oll.tasks.write_cards
    stopped: str | None = None  # why a deadline ended the call early ("time limit", "SIGTERM")


@dataclasses.dataclass(frozen=True)
class LayerResult:
    """Where one layer's training stands (after an epoch, or at the end of ``train_layer``).

    ``theta`` is the store: the input store until the layer finishes, then with the
    selected values (``summary["selected"]``) of its open coordinates written in.
    ``summary`` and ``candidates`` (``{"best", "mean"}`` values of the open coordinates)
    are None until it finishes. ``rows`` holds every generation's metrics so far (resumed
    ones included), ``state`` the optimiser state, ``search`` its ``search_digest``."""

    name: str
    theta: np.ndarray
    rows: tuple
    state: OptState
    search: str
    finished: bool
    summary: dict | None = None
    candidates: dict | None = None

    @property
    def generation(self) -> int:
        return int(self.state.generation)


def apply_seeds(curriculum: Curriculum, layer_name: str, theta: np.ndarray) -> np.ndarray:
    """Copy learned values of each seed's source block into its destination (by name), then
    reset the layer's ``fresh`` parameters to their registry defaults (learned from scratch).
    """
    reg = curriculum.registry
    theta = theta.copy()
    for _, seed in curriculum.info[layer_name].seeds_from:
        src, dst = reg.blocks[seed.src], reg.blocks[seed.dst]
        for pname in dst.names:
            if pname in src.names:
                v = theta[reg.index(f"{seed.src}.{pname}")]
                i = reg.index(f"{seed.dst}.{pname}")
                theta[i] = np.clip(v, reg.lower[i], reg.upper[i])
    fresh = curriculum.layers[layer_name].fresh
    if fresh:
        idx = reg.indices(list(fresh))
        theta[idx] = np.asarray(reg.defaults, np.float64)[idx]
    return theta


def train_layer(curriculum: Curriculum, name: str, theta: np.ndarray, seed: int = 0, *,
                optimizer: dict | None = None, state: OptState | None = None,
                rows: Sequence[dict] = (), checkpoint_every: int = 10,
                max_generations: int | None = None, select: str = "mean",
                evaluate: Callable | None = None,
                checkpoint: Callable[[LayerResult], None] | None = None,
                progress_fn: Callable[[str, list], None] | None = None,
                deadline: Deadline | None = None) -> LayerResult:
    """Learn layer ``name`` on top of the store ``theta``; the ``LayerResult`` at the end.

    ``state`` (with ``rows``, the generations already run) resumes a search: it must be a
    state of this layer's search on this store (``run_curriculum`` checks the checkpoint's
    ``search_digest``). ``evaluate`` defaults to the layer's task (``oll.tasks.make``).
    ``max_generations`` ends the call after the first epoch that reaches it (the layer not
    finished). ``select`` is what the finished layer stores: ``"mean"`` (the search's final
    mean) or ``"best"`` (the best candidate seen). A search whose distribution goes
    non-finite raises ``OptimizerError`` before ``checkpoint`` sees it. ``deadline``
    (``oll.deadline.Deadline``) ends the call between epochs, after the epoch's
    ``checkpoint``, once its time limit or a SIGTERM says so (the layer not finished).
    """
    if select not in ("mean", "best"):
        raise ValueError(f"select must be 'mean' or 'best', got {select!r}")
    layer = curriculum.layers[name]
    if evaluate is None:
        evaluate = task_registry.make(layer.task, curriculum, layer,
                                      **layer.task_options).evaluate
    opt, fresh = layer_search(curriculum, name, theta, seed, optimizer, evaluate)
    state = fresh if state is None else state
    t0, budget = time.perf_counter(), layer.budget.generations
    snapshot = functools.partial(_layer_result, curriculum, name, theta, opt,
                                 search_digest(opt), select, t0)
    result = snapshot(state, tuple(rows)[: int(state.generation)])
    start = result.generation
    while not result.finished and (max_generations is None
                                   or result.generation - start < max_generations):
        if expired(deadline):
            break
        n = min(int(checkpoint_every), budget - result.generation)
        state, new = opt.run(result.state, result.generation + n, every=n)
        if deadline is not None:  # its generations' time, compile excluded
            deadline.epoch_done(sum(r["wall_time"] for r in new))
        check_search_finite(name, state, opt)
        if progress_fn is not None:
            progress_fn(name, new)
        result = snapshot(state, result.rows + tuple(new))
        if checkpoint is not None:
            checkpoint(result)
    return result


def _layer_result(curriculum, name, theta, opt, search, select, t0, state,
                  rows) -> LayerResult:
    """The snapshot of layer ``name`` at ``state`` on store ``theta``: with its stored
    values and summary once the budget is spent."""
    if int(state.generation) < curriculum.layers[name].budget.generations:
        return LayerResult(name, theta, rows, state, search, finished=False)
    reg, H = curriculum.registry, curriculum.info[name].H
    candidates = {"best": in_bounds(reg, H, state.best_values),
                  "mean": in_bounds(reg, H, opt.mean_values(state))}
    store = theta.copy()
    store[H] = candidates[select]
    summary = dict(_summary(name, state, list(rows), opt), selected=select,
                   layer_wall_time=time.perf_counter() - t0,
                   near_bounds={k: reg.near_bounds(H, v) for k, v in candidates.items()})
    return LayerResult(name, store, rows, state, search, True, summary, candidates)


def run_curriculum(curriculum: Curriculum, run_dir: str, seed: int = 0,
                   checkpoint_every: int = 10, layers: Sequence[str] | None = None,
                   init_theta: np.ndarray | None = None, resume: bool = True,
                   progress: bool = True, tensorboard: bool = True,
                   optimizer: dict | None = None,
                   on_layer_done: Callable[[str, dict], None] | None = None,
                   stop_after_generations: int | None = None,
                   select: str = "mean", files: dict | None = None,
                   agent_card: str = "none", concurrent: bool = False,
                   deadline: Deadline | None = None) -> RunResult:
    """Train the curriculum's layers (all, or ``layers`` and nothing else) in order.

    ``optimizer`` gives defaults for every layer's optimiser config (a layer's own
    ``optimizer`` entries win). ``select`` picks what a finished layer stores: ``"mean"``
    (the search distribution's final mean; robust when fitness is noisy, as with sampled
    scenarios) or ``"best"`` (the best candidate seen, judged on its own scenarios only).
    Both are exported (``params/<layer>.mean.txt``, ``params/<layer>.best.txt``).
    ``stop_after_generations`` ends the call early after that many generations in total
    (checkpointed), to test resumption. ``files`` ({relative path: text}, e.g. the resolved
    config) are written into the run folder once it is locked and its identity checked.
    ``agent_card`` (``quick``, ``full`` or ``none``): once every layer of the whole
    curriculum is completed, the task packages' cards of the run (``oll.tasks.write_cards``;
    none for a curriculum without a robot) are written into the run folder.
    ``concurrent``: learn the independent layers of each stage together in one program
    (``oll.stage``; the same results, bit for bit on CPU); off, one layer after another.
    ``deadline`` (``oll.deadline.Deadline``: a time limit, SIGTERM) ends the call between
    epochs, each checkpointed, so the same call again resumes without losing a generation;
    ``RunResult.stopped`` then says why.

    The run folder is locked for the call (a second process on it fails at once) and nothing
    in it is written before the run's identity has been checked against what it holds.
    """
    if select not in ("mean", "best"):
        raise ValueError(f"select must be 'mean' or 'best', got {select!r}")
    if int(checkpoint_every) < 1:
        raise ValueError(f"checkpoint_every must be an integer >= 1, got {checkpoint_every!r}")
    if agent_card not in task_registry.CARD_MODES:
        raise ValueError(f"agent_card must be one of {task_registry.CARD_MODES}, "
                         f"got {agent_card!r}")
    reg = curriculum.registry
    theta = np.array(reg.defaults if init_theta is None else reg.check(init_theta), np.float64)
    order, identity = _run_identity(curriculum, seed, layers, optimizer,
                                    None if init_theta is None else theta)
    with RunFolder(run_dir) as folder:
        folder.check_identity(identity)
        ckpt = Checkpointer(os.path.join(run_dir, "checkpoints"), identity)
        try:
            start = _restore(ckpt, run_dir, theta, resume)
            folder.record_identity(identity)
            for rel, text in (files or {}).items():
                folder.write_text(rel, text)
            _write_json(os.path.join(run_dir, "curriculum.json"), curriculum.describe())
            total = sum(curriculum.layers[n].budget.generations for n in order)
            log = MetricsLogger(run_dir, start.history, total, progress=progress,
                                tensorboard=tensorboard)
            loop = _run_layers
            if concurrent:
                from oll.stage import run_stages as loop
            try:
                end = loop(curriculum, run_dir, ckpt, order, start, seed,
                           checkpoint_every, optimizer, select, on_layer_done,
                           stop_after_generations, log.log, deadline=deadline)
            finally:
                log.close()
            if len(end.completed) == len(order):
                reg.write_param_file(
                    os.path.join(run_dir, "params", "all.txt"), end.theta,
                    header=f"{curriculum.name}: all parameters after {len(order)} layers")
            _write_json(os.path.join(run_dir, "results.json"), end.results)
            cards = task_registry.write_cards(curriculum, run_dir, agent_card,
                                              overwrite=end.ran > 0) \
                if set(end.completed) == set(curriculum.order) else []
            stopped = deadline.reason if deadline is not None \
                and len(end.completed) < len(order) else None
            return RunResult(end.theta, list(end.completed), dict(end.results),
                             dict(end.history), run_dir, cards, stopped)
        finally:
            ckpt.close()


@dataclasses.dataclass(frozen=True)
class _Progress:
    """A run between layers: the store, completed layers, their summaries and every layer's
    rows, the checkpointed layer in progress (``pending``: name, step, search digest) and
    the generations run by this call (``ran``); ``stage`` ({layer: search digest}) when the
    checkpoint is a concurrent one inside a stage (``oll.stage``)."""

    theta: np.ndarray
    completed: tuple = ()
    results: dict = dataclasses.field(default_factory=dict)
    history: dict = dataclasses.field(default_factory=dict)
    pending: tuple | None = None
    ran: int = 0
    stage: dict | None = None


def _restore(ckpt, run_dir, theta, resume) -> _Progress:
    """The run's progress from its latest checkpoint (identity checked), or a fresh start."""
    step = ckpt.latest_step()
    if step is None:
        return _Progress(theta)
    if not resume:
        raise CheckpointError(f"{run_dir} already holds checkpoints (latest {step}) and "
                              "resume is off; use a new run directory")
    meta = ckpt.read_meta(step)  # refuses a checkpoint of another run
    completed = tuple(meta["completed"])
    pending = (meta["layer"], step, meta.get("search")) \
        if meta["layer"] not in completed else None
    # The store first: a layer resumed mid-way is built on the values learned before it.
    store, _, _ = ckpt.restore(step, {"theta": theta})
    return _Progress(np.asarray(store["theta"], np.float64), completed, dict(meta["results"]),
                     {k: list(v) for k, v in meta["history"].items()}, pending,
                     stage=meta.get("stage") if pending is not None else None)


def _run_layers(curriculum, run_dir, ckpt, order, run: _Progress, seed, checkpoint_every,
                optimizer, select, on_layer_done, stop_after, progress_fn,
                deadline: Deadline | None = None) -> _Progress:
    """``train_layer`` for each layer of ``order`` not yet completed, until the schedule
    ends or ``stop_after`` generations ran; the run's progress at the end."""
    for name in order:
        if name in run.completed:
            continue
        left = None if stop_after is None else stop_after - run.ran
        if (left is not None and left <= 0) or expired(deadline):
            break
        if run.stage is not None:
            raise CheckpointError(
                f"checkpoint {run.pending[1]} in {run_dir} was written by a concurrent run "
                f"inside the stage {sorted(run.stage)}; resume it with concurrent layers on "
                "(run_curriculum(concurrent=True), concurrent_layers=true); it was left "
                "untouched")
        cur = _with_chosen_seam(curriculum, name, run.theta, run_dir, optimizer,
                                checkpoint_every)
        state = _resume_state(cur, run_dir, ckpt, name, run, seed, optimizer)
        save = _saver(cur, run_dir, ckpt, run, on_layer_done)
        r = train_layer(cur, name, run.theta, seed, optimizer=optimizer, state=state,
                        rows=run.history.get(name, ()), checkpoint_every=checkpoint_every,
                        max_generations=left, select=select, checkpoint=save,
                        progress_fn=progress_fn, deadline=deadline)
        run = dataclasses.replace(
            _advance(run, r), pending=None,
            ran=run.ran + r.generation - (0 if state is None else int(state.generation)))
        if not r.finished:
            break
    return run


def _with_chosen_seam(curriculum, name, theta, run_dir, optimizer, checkpoint_every):
    """The curriculum as layer ``name`` trains in it: for a layer with ``seam: auto``, with
    the reopened parameters ``oll.seams.select_seam`` chooses on the current store (made
    once, in ``<run_dir>/seams/<layer>``, and read back from there on resume)."""
    layer = curriculum.layers[name]
    if layer.seam != "auto":
        return curriculum
    from oll import seams

    choice = seams.select_seam(curriculum, name, theta, os.path.join(run_dir, "seams", name),
                               optimizer=optimizer, checkpoint_every=checkpoint_every,
                               **seams.options_of(layer))
    return seams.with_reopen(curriculum, name, choice.reopen)


def _resume_state(curriculum, run_dir, ckpt, name, run: _Progress, seed, optimizer):
    """The checkpointed optimiser state of layer ``name`` when the run stopped inside it
    (refused if it belongs to another search, or to a layer the schedule reaches later);
    None for a fresh start."""
    if run.pending is None:
        return None
    layer, step, digest = run.pending
    if layer != name:
        raise CheckpointError(f"checkpoint is inside layer {layer!r}, which this "
                              f"run reaches only after {name!r}")
    opt, template = layer_search(curriculum, name, run.theta, seed, optimizer, None)
    if digest is not None and digest != search_digest(opt):
        raise CheckpointError(
            f"checkpoint {step} in {run_dir}: layer {name!r} would resume on "
            "another search (its frozen base, start or seeds differ from the "
            "checkpointed ones); the checkpoint was left untouched")
    _, state, _ = ckpt.restore(step, {"theta": run.theta}, template)
    return state


def _advance(run: _Progress, r: LayerResult) -> _Progress:
    """The run's progress with layer snapshot ``r`` in it."""
    history = {**run.history, r.name: list(r.rows)}
    if not r.finished:
        return dataclasses.replace(run, history=history)
    return dataclasses.replace(run, theta=r.theta, completed=run.completed + (r.name,),
                               results={**run.results, r.name: r.summary}, history=history)


def _saver(curriculum, run_dir, ckpt, run: _Progress, on_layer_done):
    """The checkpoint callback of one layer of the run: a finished layer's files exported
    (then ``on_layer_done``), and the run saved at its cumulative generation count."""

    def save(r: LayerResult):
        now = _advance(run, r)
        if r.finished:
            _export(run_dir, curriculum, r.name, r.theta, list(r.rows), r.summary,
                    r.candidates)
            if on_layer_done:
                on_layer_done(r.name, r.summary)
        ckpt.save(sum(len(v) for v in now.history.values()), {"theta": r.theta}, r.state, {
            "completed": list(now.completed), "results": now.results, "history": now.history,
            "layer": r.name, "search": r.search})

    return save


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
                  layers: Sequence[str] | None = None, optimizer: dict | None = None,
                  init_theta: np.ndarray | None = None) -> dict:
    """Write the parameter files of a run's latest checkpoint, also one taken mid-layer.

    For a layer still in progress (a run killed, or out of time) this writes
    ``params/<layer>.g<N>.mean.txt`` and ``.g<N>.best.txt`` (search mean and best candidate
    after N generations, over the values learned before it) and its learning curve so far,
    without building the layer's task or touching the checkpoints. The arguments must be
    those of the run (its identity is checked), ``init_theta`` too when the run started
    from parameter files (train.py's ``init_params``). Returns what was written.
    """
    reg = curriculum.registry
    _, identity = _run_identity(curriculum, seed, layers, optimizer,
                                None if init_theta is None else reg.check(init_theta))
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
        if meta.get("stage"):  # a concurrent run inside a stage: every unfinished layer
            from oll.stage import export_stage

            return export_stage(curriculum, run_dir, ckpt, step, meta, seed, optimizer)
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
        "mean": in_bounds(reg, H, opt.mean_values(state)),
        "best": in_bounds(reg, H, state.best_values)}, tag=f".g{gen}",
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


def in_bounds(reg, idx, values) -> np.ndarray:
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
