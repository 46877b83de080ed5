"""Many independent searches of one layer in one program: paradigm variants x seeds.

A study trains one layer of a curriculum several times over, on top of one store (the
values learned before the layer): each *variant* (an entry of the curriculum's
``variants:``, e.g. the article's overlap, SLL and CLL masks for Kick_Fast_Behavior) with
each seed. All runs advance together. One jitted generation

    asks every run          (one after the other: each run's state is its own pytree),
    evaluates every candidate of every run in ONE vmapped call of the task
                            (variants whose resolved task configs agree share the call),
    tells every run         (likewise: vmapped, CMA-ES's matrix algebra would round
                            differently from a run of its own),

so a study of 3 variants x 5 seeds x 150 candidates is one batch of 2,250 rollouts per
generation instead of fifteen small ones. Each run keeps its own CMA-ES state, RNG key and
metrics, and ends where ``run_curriculum(variant, layers=[layer], seed=s, init_theta=store)``
ends: the same key derivation, the same ask/tell code (``LayerOptimizer.propose`` /
``update``); tests/test_study.py checks the two bit for bit on CPU.

The study folder is resumable like a training run (one orbax checkpoint of all runs every
``checkpoint_every`` generations, identity-checked, folder-locked) and ends with:
``results.json`` (per run: best, stored mean's held-out fitness and task metrics, summary;
per variant: mean and standard error over seeds), ``study.md`` (that table),
``metrics.jsonl`` (one row per run and generation, with ``variant`` and ``seed``),
``params/<variant>.s<seed>.txt`` (with the run's store: its final vector; a finished study
asked again returns its results and stores from these files without evaluating again)
and ``curves/study.png`` (mean +- standard error over seeds per generation, as the
article's Figure 4).
"""
from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from oll import tasks as task_registry
from oll.checkpoint import Checkpointer, CheckpointError
from oll.curriculum import Curriculum, CurriculumError
from oll.deadline import Deadline, expired
from oll.optimize import LayerOptimizer, run_steps
from oll.rundir import RunFolder
from oll.runner import _digest, check_search_finite, in_bounds, layer_search, search_digest

# what a study reports per run and variant; the figure's default
FINAL_METRICS = ("best_so_far", "heldout_mean")
# StudyResult.stopped of a study whose generations are done, its held-out evaluation left
# to a later call (run_study(heldout=False))
DEFERRED = "held-out evaluation deferred"


class StudyError(ValueError):
    """A study that cannot run as asked (unknown layer or variant, mismatched budgets)."""


@dataclasses.dataclass
class StudyResult:
    runs: dict  # "variant/s<seed>" -> summary
    variants: dict  # variant -> {metric: {mean, se, n, values}}
    history: dict  # "variant/s<seed>" -> per-generation rows
    run_dir: str
    stopped: str | None = None  # why a deadline ended the call early (oll.deadline), or DEFERRED
    stores: dict = dataclasses.field(default_factory=dict)  # run label -> full vector
    overhead_s: float = 0.0  # this call's seconds outside generations (build, compile, finish)


@dataclasses.dataclass
class _Arm:
    """One variant: its seeds' optimisers and the evaluation it joins. The seeds share one
    optimiser when they share a store (``opts`` then repeats one object)."""

    variant: str
    curriculum: Curriculum
    opts: tuple  # one LayerOptimizer per seed
    seeds: list
    group: int  # which shared evaluation it joins

    @property
    def opt(self) -> LayerOptimizer:
        """The first seed's optimiser: population, mask and dimension are every seed's."""
        return self.opts[0]

    @property
    def shared(self) -> bool:
        return all(o is self.opts[0] for o in self.opts)


def run_study(curricula: Mapping[str, Curriculum], layer: str, seeds: Sequence[int],
              run_dir: str, init_theta: np.ndarray | None = None,
              generations: int | None = None, checkpoint_every: int = 10,
              optimizer: dict | None = None, heldout_seed: int = 1,
              progress_fn: Callable[[int, dict], None] | None = None,
              stop_after_generations: int | None = None,
              files: dict | None = None, merge_evaluations: bool = True,
              deadline: Deadline | None = None,
              stores: Mapping[str, Mapping[int, np.ndarray]] | None = None,
              heldout: bool = True) -> StudyResult:
    """Train ``layer`` of every curriculum in ``curricula`` ({variant: Curriculum}) once per
    seed, all runs in one program (see the module docstring).

    ``init_theta`` is the store every run starts from (defaults if None); each variant
    applies its own seeds (``seeds:`` of the layer) on top, as a training run would.
    ``stores`` ({variant: {seed: full vector}}) instead gives every run a store of its own,
    e.g. what that run learned in its earlier layers (``oll.learner_study``'s batched
    layered runs); a finished study returns each run's new store in ``StudyResult.stores``.
    ``generations`` overrides the layers' budget (which must then agree across variants).
    After every epoch ``progress_fn(generation, {run: last row})`` is called (brax style).
    A finished study evaluates each run's stored mean once more on scenarios drawn from
    ``heldout_seed`` (the task's own evaluate: one measurement) as ``heldout_mean``.

    ``merge_evaluations``: evaluate all runs' candidates in one vmapped call (the point of a
    study on a GPU), or each run's population in its own call within the same program. Both
    give the same searches up to float32 rounding; only the second is bit-identical to
    training each run alone everywhere: on CPU, MJX's batched physics rounds its last bits
    differently at another batch size (measured on a kick fitness: 0.10171562 at batch 4,
    0.10171604 at batch 8), while the analytic benchmark is bit-identical either way.

    ``deadline`` (``oll.deadline.Deadline``) ends the call between epochs, right after an
    epoch's checkpoint (``StudyResult.stopped`` says why); the same call resumes.

    ``heldout=False`` leaves the held-out evaluation to a later call: once the generations
    are done the call ends at the last checkpoint with ``stopped == DEFERRED``, and the same
    call with ``heldout=True`` (on another machine, e.g. a CPU) evaluates from it. On a
    GPU the held-out evaluation is mostly a compile of its own (about 90 s for a kick
    behaviour), which costs less on a CPU than scarce device time. A study already
    finished returns its results either way.
    """
    if not curricula:
        raise StudyError("a study needs at least one variant")
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise StudyError(f"seeds must be distinct and not empty, got {seeds}")
    if int(checkpoint_every) < 1:
        raise StudyError(f"checkpoint_every must be an integer >= 1, got {checkpoint_every!r}")
    first = next(iter(curricula.values()))
    reg = first.registry
    for v, cur in curricula.items():
        if layer not in cur.layers:
            raise CurriculumError(f"variant {v!r}: unknown layer {layer!r}; layers: "
                                  f"{list(cur.order)}")
        if cur.registry.size != reg.size or cur.registry.names != reg.names:
            raise StudyError(f"variant {v!r} lays out another parameter vector than "
                             f"{next(iter(curricula))!r}; a study compares masks of one layout")
    budgets = {v: cur.layers[layer].budget.generations for v, cur in curricula.items()}
    if generations is None:
        if len(set(budgets.values())) != 1:
            raise StudyError(f"the variants give {layer} different budgets {budgets}; compare "
                             "on equal budgets (pass generations=N)")
        generations = next(iter(budgets.values()))
    generations = int(generations)
    if generations < 1:
        raise StudyError(f"generations must be >= 1, got {generations}")
    if stores is not None:
        if init_theta is not None:
            raise StudyError("give init_theta (one store) or stores (one per run), not both")
        stores = _check_stores(stores, curricula, seeds, reg)
        if any(cur.layers[layer].seam == "auto" for cur in curricula.values()):
            raise StudyError("seam: auto chooses on one store; it cannot run with per-run "
                             "stores")
    theta = np.array(reg.defaults if init_theta is None else reg.check(init_theta), np.float64)
    identity = _identity(curricula, layer, seeds, generations, optimizer, theta, heldout_seed,
                         stores)
    t0 = time.perf_counter()
    with RunFolder(run_dir) as folder:
        folder.check_identity(identity)
        ckpt = Checkpointer(os.path.join(run_dir, "checkpoints"), identity)
        try:
            curricula = _chosen_seams(curricula, layer, theta, run_dir, optimizer,
                                      checkpoint_every)
            study = _Study(curricula, layer, seeds, theta, optimizer, generations,
                           merge_evaluations, stores)
            result = study.run(run_dir, folder, ckpt, identity, checkpoint_every, heldout_seed,
                               progress_fn, stop_after_generations, files or {}, deadline,
                               heldout)
        finally:
            ckpt.close()
    result.overhead_s = time.perf_counter() - t0 - study.epochs_wall
    return result


def run_ancestors_then_study(curricula: Mapping[str, Curriculum], layer: str,
                             seeds: Sequence[int], run_dir: str,
                             init_theta: np.ndarray | None = None, train_ancestors: bool = True,
                             optimizer: dict | None = None, checkpoint_every: int = 10,
                             deadline: Deadline | None = None, **study_kw) -> StudyResult:
    """``run_study`` on top of the layers ``layer`` builds on, learned first, once (seed 0,
    the first variant's curriculum) in ``<run_dir>/ancestors`` (resumable like any run),
    as the article learned the approach and the kick before comparing paradigms on
    Kick_Fast_Behavior. With ``train_ancestors=False`` the store is ``init_theta`` alone."""
    from oll.runner import run_curriculum

    first = next(iter(curricula.values()))
    if layer not in first.layers:
        raise CurriculumError(f"unknown layer {layer!r}; layers: {list(first.order)}")
    ancestors = [n for n in first.order if n in first.info[layer].ancestors]
    if train_ancestors and ancestors:
        r = run_curriculum(first, os.path.join(run_dir, "ancestors"), seed=0, layers=ancestors,
                           init_theta=init_theta, progress=False, tensorboard=False,
                           optimizer=optimizer, checkpoint_every=checkpoint_every,
                           deadline=deadline)
        if r.stopped:
            return StudyResult({}, {}, {}, run_dir, stopped=r.stopped)
        init_theta = r.theta
    return run_study(curricula, layer, seeds, run_dir, init_theta=init_theta,
                     optimizer=optimizer, checkpoint_every=checkpoint_every,
                     deadline=deadline, **study_kw)


def _check_stores(stores, curricula, seeds, reg) -> dict:
    """``stores`` as {variant: {seed: float64 vector}}, one per run, each checked against
    the registry; a missing or extra variant or seed is a ``StudyError``."""
    if set(stores) != set(curricula):
        raise StudyError(f"stores: variants {sorted(stores)} differ from the study's "
                         f"{sorted(curricula)}")
    out = {}
    for v in curricula:
        per = {int(k): x for k, x in dict(stores[v]).items()}
        if set(per) != set(seeds):
            raise StudyError(f"stores[{v!r}]: seeds {sorted(per)} differ from {list(seeds)}")
        out[v] = {s: np.array(reg.check(per[s]), np.float64) for s in seeds}
    return out


def _identity(curricula, layer, seeds, generations, optimizer, theta, heldout_seed,
              stores=None):
    init = _digest(np.asarray(theta, np.float64).tobytes()) if stores is None else {
        v: {str(s): _digest(x.tobytes()) for s, x in per.items()} for v, per in stores.items()}
    return {
        "study": layer, "seeds": list(seeds), "generations": generations,
        "variants": {v: cur.fingerprint() for v, cur in curricula.items()},
        "tasks": {v: task_registry.resolved_config(cur.layers[layer].task,
                                                   **dict(cur.layers[layer].task_options))
                  for v, cur in curricula.items()},
        "defaults": task_registry.result_defaults(),
        "optimizer": {k: v for k, v in sorted((optimizer or {}).items()) if k != "devices"},
        "init": init,
        "heldout_seed": int(heldout_seed),
    }


def _chosen_seams(curricula, layer, theta, run_dir, optimizer, checkpoint_every):
    """Every variant whose layer has ``seam: auto`` with the seam ``oll.seams`` chooses on
    the study's store (in ``<run_dir>/seams/<variant>``; read back when resuming)."""
    from oll import seams

    out = {}
    for v, cur in curricula.items():
        lay = cur.layers[layer]
        if lay.seam == "auto":
            choice = seams.select_seam(cur, layer, theta, os.path.join(run_dir, "seams", v),
                                       optimizer=optimizer, checkpoint_every=checkpoint_every,
                                       **seams.options_of(lay))
            cur = seams.with_reopen(cur, layer, choice.reopen, tag=f"seam:{choice.winner}")
        out[v] = cur
    return out


def run_label(variant: str, seed: int) -> str:
    return f"{variant}/s{seed}"


class _Study:
    """The arms of a study, their shared evaluations and the jitted all-runs generation."""

    def __init__(self, curricula, layer, seeds, theta, optimizer, generations, merge=True,
                 stores=None):
        self.layer, self.seeds, self.generations = layer, list(seeds), generations
        self.merge = bool(merge)
        self.arms, self.evaluators, shared = [], [], {}
        for v, cur in curricula.items():
            lay = cur.layers[layer]
            resolved = task_registry.resolved_config(lay.task, **dict(lay.task_options))
            same = json.dumps([lay.task, resolved, lay.budget.scenarios], sort_keys=True,
                              default=str)
            task = None
            if same not in shared:  # one task (and one evaluation) per distinct task config
                task = task_registry.make(lay.task, cur, lay, **lay.task_options)
                shared[same] = len(self.evaluators)
                self.evaluators.append(task.evaluate)
            g = shared[same]
            if stores is None:
                opt, _ = layer_search(cur, layer, theta, 0, optimizer, self.evaluators[g])
                opts = (opt,) * len(self.seeds)
            else:
                opts = tuple(layer_search(cur, layer, stores[v][s], 0, optimizer,
                                          self.evaluators[g])[0] for s in self.seeds)
            self.arms.append(_Arm(v, cur, opts, self.seeds, g))
        self.compile_time = None
        self._step = None
        self.epochs_wall = 0.0  # seconds of generations run in this call

    # -- pure pieces ---------------------------------------------------------------------------
    def init(self, theta):
        """Every arm's seeds' initial states, ``((arm 0 seed 0, ...), ...)``, each
        initialised exactly as the runner initialises a single run of that seed. Kept as
        separate pytrees, not stacked: with one stacked pytree, whose slices the runs read,
        they drifted from runs alone in the last bits by the second generation (measured)."""
        states = []
        for arm in self.arms:
            one = [o.init(_key(arm.curriculum, self.layer, s))
                   for o, s in zip(arm.opts, self.seeds)]
            states.append(tuple(one))
        return tuple(states)

    def generation(self, states, _=None):
        # ask and tell run by run, not vmapped: vmapped, XLA rounds CMA-ES's matrix algebra
        # differently from a run of its own (measured), and the runs would no longer match
        # training them alone. The rollouts, where the time goes, are batched.
        props = [tuple(o.propose(s) for o, s in zip(arm.opts, st))
                 for arm, st in zip(self.arms, states)]
        outs = [None] * len(self.arms)
        if not self.merge:  # each run's population on its own, as a run alone evaluates it
            outs = [tuple(o.evaluate_population(pr.theta, pr.k_eval)
                          for o, pr in zip(arm.opts, prop))
                    for arm, prop in zip(self.arms, props)]
        for g, evaluate in enumerate(self.evaluators if self.merge else ()):
            members = [i for i, arm in enumerate(self.arms) if arm.group == g]
            thetas, keys, sizes = [], [], []
            for i in members:
                for prop in props[i]:
                    p = prop.theta.shape[0]
                    sizes.append((i, p))
                    thetas.append(prop.theta)
                    keys.append(jnp.broadcast_to(prop.k_eval, (p,) + prop.k_eval.shape))
            fit, met = jax.vmap(evaluate)(jnp.concatenate(thetas), jnp.concatenate(keys))
            start = 0
            for i, p in sizes:
                take = lambda x, a=start, p=p: x[a:a + p]
                outs[i] = (outs[i] or ()) + ((take(fit), jax.tree.map(take, met)),)
                start += p
        new, metrics = [], []
        for arm, st, prop, evaluated in zip(self.arms, states, props, outs):
            fit, met = [e[0] for e in evaluated], [e[1] for e in evaluated]
            out = [o.update(s, pr, f, mt)
                   for o, s, pr, f, mt in zip(arm.opts, st, prop, fit, met)]
            new.append(tuple(o[0] for o in out))
            metrics.append(tuple(o[1] for o in out))
        return tuple(new), tuple(metrics)

    def step_fn(self, states):
        """The compiled all-runs generation (compiled once; ``compile_time`` records it),
        called once per generation as ``LayerOptimizer.epoch_fn`` does."""
        if self._step is None:
            t0 = time.perf_counter()
            self._step = jax.jit(self.generation).lower(states).compile()
            self.compile_time = time.perf_counter() - t0
        return self._step

    def epoch(self, states, n):
        """``n`` generations; metrics stacked, generation axis first."""
        return run_steps(self.step_fn(states), states, n)

    def heldout(self, values_by_arm, seed):
        """Fitness of one parameter vector per run on scenarios from ``seed``, batched, and
        the task's metrics of each (``[arm][run] -> {name: value}``)."""
        key = jax.random.PRNGKey(seed)
        out, out_met = [None] * len(self.arms), [None] * len(self.arms)
        for g, evaluate in enumerate(self.evaluators):
            members = [i for i, arm in enumerate(self.arms) if arm.group == g]
            theta = np.concatenate([np.stack([_full(o.problem, v) for o, v in
                                              zip(self.arms[i].opts, values_by_arm[i])])
                                    for i in members])
            fit, met = jax.jit(jax.vmap(evaluate, in_axes=(0, None)))(
                jnp.asarray(theta, jnp.float32), key)
            fit = np.asarray(fit, np.float64).reshape(len(members), -1)
            met = {k: np.asarray(v, np.float64).reshape(len(members), -1)
                   for k, v in jax.device_get(met).items()}
            for r, (i, f) in enumerate(zip(members, fit)):
                out[i] = f
                out_met[i] = [{k: float(v[r, j]) for k, v in met.items()}
                              for j in range(f.size)]
        return out, out_met

    # -- host loop -----------------------------------------------------------------------------
    def run(self, run_dir, folder, ckpt, identity, checkpoint_every, heldout_seed,
            progress_fn, stop_after_generations, files, deadline=None, heldout=True):
        theta = self.arms[0].opt.problem.base  # only a template for the store's shape
        states = self.init(theta)
        labels = [[run_label(a.variant, s) for s in self.seeds] for a in self.arms]
        history = {lab: [] for row in labels for lab in row}
        step = ckpt.latest_step()
        if step is not None:
            meta = ckpt.read_meta(step)  # refuses another study's checkpoint
            if meta.get("search") != self._digests():
                raise CheckpointError(f"checkpoint {step} in {run_dir}: the study's searches "
                                      "(frozen base, masks, seeds) differ from the "
                                      "checkpointed ones; the checkpoint was left untouched")
            _, states, _ = ckpt.restore(step, {"theta": theta}, states)
            gen = _generation(states)
            history = {k: list(v)[:gen] for k, v in meta["history"].items()}
        folder.record_identity(identity)
        for rel, text in files.items():
            folder.write_text(rel, text)
        _write_metrics(run_dir, history)
        ran = 0
        while _generation(states) < self.generations and not expired(deadline):
            n = min(checkpoint_every, self.generations - _generation(states))
            self.step_fn(states)
            t0 = time.perf_counter()
            states, metrics = self.epoch(states, n)
            metrics = jax.device_get(metrics)
            wall = time.perf_counter() - t0
            self.epochs_wall += wall
            if deadline is not None:
                deadline.epoch_done(wall)
            for a, arm in enumerate(self.arms):
                for r, seed in enumerate(self.seeds):
                    check_search_finite(labels[a][r], states[a][r], arm.opts[r])
                    rows = _rows(metrics[a][r], n, wall, arm.opt.population)
                    history[labels[a][r]].extend(rows)
            _append_metrics(run_dir, history, n)
            ckpt.save(_generation(states), {"theta": np.asarray(theta)}, states,
                      {"history": history, "search": self._digests()})
            ran += n
            if progress_fn is not None:
                progress_fn(_generation(states), {k: v[-1] for k, v in history.items()})
            if stop_after_generations is not None and ran >= stop_after_generations:
                break
        done = _generation(states) >= self.generations
        results = {"runs": {}, "variants": {}}
        stopped = deadline.reason if deadline is not None and not done else None
        if done:  # a study finished in an earlier call keeps its results (no re-evaluation)
            results = (self._finished(run_dir, history) if ran == 0 else None)
            if results is None and not heldout:
                results, stopped = {"runs": {}, "variants": {}}, DEFERRED
            elif results is None:
                results = self._finish(run_dir, states, history, heldout_seed)
        return StudyResult(results["runs"], results["variants"], history, run_dir, stopped,
                           results.get("stores", {}))

    def _digests(self):
        """Each variant's search digest (frozen base, mask, config); a list, one per seed,
        where the seeds have stores of their own."""
        return {a.variant: search_digest(a.opt) if a.shared
                else [search_digest(o) for o in a.opts] for a in self.arms}

    def _finished(self, run_dir, history) -> dict | None:
        """The results a finished study wrote, with every run's store read back from its
        parameter file over the run's own start store (the file holds the open values, as
        exact reprs); None when a file is missing, unreadable or holds other runs (they are
        then recomputed)."""
        from oll.params import ParamError

        reg = self.arms[0].curriculum.registry
        try:
            with open(os.path.join(run_dir, "results.json")) as f:
                results = json.load(f)
            if set(results.get("runs", {})) != set(history):
                return None
            stores = {run_label(a.variant, s): reg.read_param_files(
                os.path.join(run_dir, "params", f"{a.variant}.s{s}.txt"), theta=o.problem.base)
                for a in self.arms for o, s in zip(a.opts, self.seeds)}
        except (OSError, ValueError, ParamError):
            return None
        return dict(results, stores=stores)

    def _finish(self, run_dir, states, history, heldout_seed):
        reg = self.arms[0].curriculum.registry
        means, bests = [], []
        for arm, st in zip(self.arms, states):
            H = arm.opt.problem.open_idx
            per = [jax.device_get(x) for x in st]
            means.append([in_bounds(reg, H, o.mean_values(s)) for o, s in zip(arm.opts, per)])
            bests.append([in_bounds(reg, H, s.best_values) for s in per])
        held, held_metrics = self.heldout(means, heldout_seed)
        runs, variants, stores = {}, {}, {}
        for a, arm in enumerate(self.arms):
            for r, seed in enumerate(self.seeds):
                lab = run_label(arm.variant, seed)
                rows = history[lab]
                runs[lab] = {
                    "variant": arm.variant, "seed": seed, "dim": arm.opt.problem.dim,
                    "population": arm.opt.population, "generations": len(rows),
                    "best_so_far": rows[-1]["best_so_far"], "final_mean": rows[-1]["mean"],
                    "heldout_mean": float(held[a][r]),
                    "heldout_metrics": held_metrics[a][r],
                    "search_digest": search_digest(arm.opts[r])}
                full = _full(arm.opts[r].problem, means[a][r])
                stores[lab] = full
                reg.write_param_file(
                    os.path.join(run_dir, "params", f"{arm.variant}.s{seed}.txt"), full,
                    [reg.names[i] for i in arm.opt.problem.open_idx],
                    header=f"study {self.layer}, variant {arm.variant}, seed {seed}: search "
                           f"mean after {len(rows)} generations")
            variants[arm.variant] = {m: mean_se([runs[run_label(arm.variant, s)][m]
                                                 for s in self.seeds]) for m in FINAL_METRICS}
            variants[arm.variant]["dim"] = arm.opt.problem.dim
        results = {"layer": self.layer, "seeds": self.seeds, "generations": self.generations,
                   "heldout_seed": heldout_seed, "compile_time": self.compile_time,
                   "runs": runs, "variants": variants}
        _write_json(os.path.join(run_dir, "results.json"), results)
        with open(os.path.join(run_dir, "study.md"), "w") as f:
            f.write(study_table(results))
        from oll.logging import plot_study

        plot_study(history, os.path.join(run_dir, "curves", "study.png"),
                   f"{self.layer}: mean +- s.e. over {len(self.seeds)} seeds")
        return dict(results, stores=stores)


def load_study(run_dir: str) -> tuple[dict, dict]:
    """(results, history) of a finished study folder: ``results.json`` and the per-run rows
    of ``metrics.jsonl`` as ``{"variant/s<seed>": [row, ...]}`` (what ``plot_study`` and
    ``oll.logging.study_curves`` take). A missing or malformed file is a ``StudyError``
    naming it."""
    paths = [os.path.join(run_dir, f) for f in ("results.json", "metrics.jsonl")]
    for p in paths:
        if not os.path.isfile(p):
            raise StudyError(f"{p}: not found (not a finished study folder?)")
    try:
        with open(paths[0]) as f:
            results = json.load(f)
        history: dict = {}
        with open(paths[1]) as f:
            for i, line in enumerate(f, 1):
                row = json.loads(line)
                history.setdefault(run_label(row.pop("variant"), int(row.pop("seed"))),
                                   []).append(row)
    except (ValueError, KeyError) as e:
        raise StudyError(f"{run_dir}: malformed study file ({type(e).__name__}: {e})") from e
    return results, history


def mean_se(values) -> dict:
    """Mean and standard error (sample standard deviation / sqrt(n); 0 for one value)."""
    v = np.asarray(values, np.float64)
    se = float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else 0.0
    return {"mean": float(v.mean()), "se": se, "n": int(v.size), "values": v.tolist()}


def study_table(results: Mapping) -> str:
    """A markdown table of the variants' final fitness (mean +- s.e. over seeds)."""
    title = (f"# Study: {results['layer']}, {len(results['seeds'])} seeds, "
             f"{results['generations']} generations\n")
    lines = [title,
             "| variant | open | best so far (mean +- s.e.) | held-out fitness of the mean |",
             "|---|---:|---:|---:|"]
    order = sorted(results["variants"].items(), key=lambda kv: -kv[1]["heldout_mean"]["mean"])
    for v, r in order:
        b, h = r["best_so_far"], r["heldout_mean"]
        lines.append(f"| {v} | {r['dim']} | {b['mean']:.4g} +- {b['se']:.2g} | "
                     f"{h['mean']:.4g} +- {h['se']:.2g} |")
    return "\n".join(lines) + "\n"


def _key(curriculum, layer, seed):
    """The search key of ``layer`` in a run of ``seed`` (as ``oll.runner.layer_search``)."""
    return jax.random.fold_in(jax.random.PRNGKey(seed), curriculum.order.index(layer))


def _full(problem, values):
    theta = np.array(problem.base, np.float64)
    theta[problem.open_idx] = values
    return theta


def _generation(states) -> int:
    return int(states[0][0].generation)


def _rows(metrics, n, wall, evaluations_per_generation):
    rows = []
    for j in range(n):
        row = {}
        for k, v in metrics.items():
            x = np.asarray(v)[j]
            row[k] = int(x) if np.issubdtype(x.dtype, np.integer) else float(x)
        row["wall_time"] = wall / n
        row["evaluations"] = row["generation"] * evaluations_per_generation
        rows.append(row)
    return rows


def _write_metrics(run_dir, history):
    with open(os.path.join(run_dir, "metrics.jsonl"), "w") as f:
        for lab, rows in history.items():
            variant, seed = lab.rsplit("/s", 1)
            for row in rows:
                f.write(json.dumps({"variant": variant, "seed": int(seed), **row}) + "\n")


def _append_metrics(run_dir, history, n):
    with open(os.path.join(run_dir, "metrics.jsonl"), "a") as f:
        for lab, rows in history.items():
            variant, seed = lab.rsplit("/s", 1)
            for row in rows[-n:]:
                f.write(json.dumps({"variant": variant, "seed": int(seed), **row}) + "\n")


def _write_json(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f, indent=1, default=float)
