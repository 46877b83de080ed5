"""Which learner, layered or all at once? (Cherubini et al.; ``../shared/papers/003``).

A learner study trains every *structure* (a curriculum: e.g. three layers learned one after
another, or the same parameters in one layer) with every *learner* (an optimiser config:
CMA-ES, evosax's GA, batched Nelder-Mead, Kohl-Stone policy gradient) and every seed, on
equal budgets counted in candidate evaluations, and scores each run's final store on the
final task's held-out scenarios (the task's own ``evaluate``: one measurement code path).

Budgets: either each curriculum's own, or Cherubini's rule ``evaluations_per_parameter``
(10 in the paper): every layer of the first structure gets ``10 k_i`` evaluations (rounded up
to whole generations) and every other structure the same total, spread over its layers in
proportion to their sizes. Structures whose totals differ are refused.

Each run is an ordinary training run folder (``run_dir/<structure>/<learner>/s<seed>``, so
it resumes). ``batched=True`` instead learns each layer of a structure for every learner and
seed at once, in one program (``oll.study.run_study`` with a store per run: each run's layer
starts from what that run learned before it), in study folders
``run_dir/<structure>/<layer>``: one compile per layer instead of one per layer and run,
and one batch of every run's candidates, which is how a GPU should run it. The runs are
the same searches (their keys, ask/tell code and stores); ``merge_evaluations=False``
makes them bit-identical to the one-by-one runs on CPU, merged they agree up to float32
rounding of the batched physics. The study writes ``results.json`` (per run, per
structure x learner mean and s.e., layered-vs-at-once gains), ``study.md`` and ``curves/learners.png`` (best fitness so far
against cumulative evaluations, mean over seeds: Cherubini's Figure 2).
"""
from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence

import jax
import numpy as np

from oll import tasks as task_registry
from oll.curriculum import Curriculum
from oll.study import DEFERRED, StudyError, mean_se


def _relayered(curriculum: Curriculum, edit) -> Curriculum:
    """The curriculum (its variants dropped) with every named layer's spec replaced by
    ``edit(layer spec)``."""
    spec = dict(curriculum.spec)
    spec["layers"] = [edit(dict(x)) if "name" in x else dict(x) for x in spec["layers"]]
    spec.pop("variants", None)
    return Curriculum.from_dict(spec, blocks=dict(curriculum.registry.blocks))


def budgeted(curriculum: Curriculum, generations: Mapping[str, int]) -> Curriculum:
    """The curriculum with ``generations`` ({layer: n}) set on its layers."""
    return _relayered(curriculum, lambda x: dict(x, generations=int(generations[x["name"]]))
                      if x["name"] in generations else x)


def evaluations(curriculum: Curriculum) -> int:
    """Candidate evaluations of a whole curriculum (generations x population, summed)."""
    return sum(l.budget.generations * l.budget.population for l in curriculum.layers.values())


def cherubini_budgets(structures: Mapping[str, Curriculum],
                      per_parameter: int = 10) -> dict[str, Curriculum]:
    """Every structure budgeted by Cherubini's rule (see the module docstring)."""
    first_name = next(iter(structures))
    out = {}
    total = None
    for name, cur in structures.items():
        dims = {n: cur.info[n].H.size for n in cur.order}
        pops = {n: cur.layers[n].budget.population for n in cur.order}
        if total is None:
            gens = {n: math.ceil(per_parameter * dims[n] / pops[n]) for n in cur.order}
            total = sum(gens[n] * pops[n] for n in cur.order)
        else:
            share = {n: total * dims[n] / sum(dims.values()) for n in cur.order}
            gens = {n: max(1, round(share[n] / pops[n])) for n in cur.order}
            # the rounding's remainder goes to the last layer, so the totals agree exactly
            last = cur.order[-1]
            rest = total - sum(gens[n] * pops[n] for n in cur.order if n != last)
            if rest <= 0 or rest % pops[last]:
                raise StudyError(f"structure {name!r}: cannot match {first_name!r}'s {total} "
                                 f"evaluations with populations {pops}")
            gens[last] = rest // pops[last]
        out[name] = budgeted(cur, gens)
    return out


def final_fitness(curriculum: Curriculum, layer: str, thetas: Sequence[np.ndarray],
                  seed: int) -> list[float]:
    """The final task's fitness of each of ``thetas`` on the scenarios drawn from ``seed``,
    in one batched evaluation (one compile), as ``oll.study`` scores its runs held out."""
    lay = curriculum.layers[layer]
    task = task_registry.make(lay.task, curriculum, lay, **lay.task_options)
    fit, _ = jax.jit(jax.vmap(task.evaluate, in_axes=(0, None)))(
        np.asarray(np.stack(thetas), np.float32), jax.random.PRNGKey(seed))
    return [float(f) for f in np.asarray(fit, np.float64)]


def run_learner_study(structures: Mapping[str, Curriculum], learners: Mapping[str, Mapping],
                      seeds: Sequence[int], run_dir: str, layered: str | None = None,
                      at_once: str | None = None, heldout_seed: int = 1,
                      checkpoint_every: int = 10, progress: bool = False,
                      batched: bool = False, merge_evaluations: bool = True,
                      deadline=None, heldout: bool = True,
                      first: str | None = None) -> dict | None:
    """Run every structure x learner x seed (see the module docstring) and summarise.

    ``layered`` / ``at_once`` name the two structures whose gain is reported (default: the
    first and the second). ``batched``: every layer's runs in one program (module
    docstring). ``deadline`` (``oll.deadline.Deadline``) stops the call between epochs, each
    checkpointed; it then returns None, and the same call resumes. ``heldout=False``
    (batched only) trains every structure as far as it goes without a held-out evaluation:
    a structure stops at the first layer study whose generations are done
    (``run_study(heldout=False)``), the call returns None, and the same call with
    ``heldout=True``, e.g. on a CPU, evaluates and goes on. Otherwise returns the results
    dict also written to ``results.json``. ``first`` names a structure to train before the
    others (e.g. the one whose compile a warm machine's cache should hold for the next
    call); the results do not depend on the order."""
    if not structures or not learners or not seeds:
        raise StudyError("a learner study needs structures, learners and seeds")
    if not heldout and not batched:
        raise StudyError("heldout=False defers the layer studies' held-out evaluations; "
                         "it needs batched=True")
    totals = {n: evaluations(c) for n, c in structures.items()}
    if len(set(totals.values())) != 1:
        raise StudyError(f"structures must have equal budgets in evaluations, got {totals}")
    finals = {n: c.order[-1] for n, c in structures.items()}
    if first is not None and first not in structures:
        raise StudyError(f"first: unknown structure {first!r}; structures: {list(structures)}")
    runs, curves, deferred = {}, {}, False
    for sname in sorted(structures, key=lambda n: n != first):  # stable: first, then as given
        cur = structures[sname]
        if batched:
            out = _train_batched(cur, learners, seeds, os.path.join(run_dir, sname),
                                 checkpoint_every, progress, merge_evaluations, heldout_seed,
                                 deadline, heldout)
        else:
            out = _train_one_by_one(cur, learners, seeds, os.path.join(run_dir, sname),
                                    checkpoint_every, progress, deadline)
        if out is None:  # stopped by the deadline
            return None
        if out is DEFERRED:  # the other structures go on as far as they can
            deferred = True
            continue
        if batched:  # the final layer study's held-out fitness of each run's store
            scores = {run: v[2] for run, v in out.items()}
        else:
            scores = dict(zip(out, final_fitness(cur, finals[sname],
                                                 [v[0] for v in out.values()], heldout_seed)))
        for (lname, seed), (_, histories, *_) in out.items():
            label = f"{sname}/{lname}/s{seed}"
            evals, best, offset = [], [], 0
            for layer in cur.order:
                rows = histories[layer]
                evals += [offset + row["evaluations"] for row in rows]
                best += [row["best_so_far"] for row in rows]
                offset = evals[-1]
            curves[label] = {"evaluations": evals, "best_so_far": best}
            runs[label] = {"structure": sname, "learner": lname, "seed": int(seed),
                           "evaluations": offset,
                           "heldout": scores[(lname, seed)],
                           "final_best_so_far": histories[finals[sname]][-1]["best_so_far"]}
    if deferred:
        return None
    names = list(structures)
    layered = layered or names[0]
    at_once = at_once or (names[1] if len(names) > 1 else None)
    table = {}
    for lname in learners:
        row = {s: mean_se([runs[f"{s}/{lname}/s{x}"]["heldout"] for x in seeds])
               for s in structures}
        if at_once is not None:
            a, b = row[layered]["mean"], row[at_once]["mean"]
            row["gain_percent"] = 100.0 * (a - b) / abs(b) if b else float("nan")
        table[lname] = row
    results = {"structures": {n: {"final_layer": finals[n], "evaluations": totals[n],
                                  "layers": {k: structures[n].layers[k].budget.generations
                                             for k in structures[n].order}}
                              for n in structures},
               "learners": {k: dict(v) for k, v in learners.items()}, "seeds": list(seeds),
               "heldout_seed": heldout_seed, "layered": layered, "at_once": at_once,
               "table": table, "runs": runs}
    os.makedirs(run_dir, exist_ok=True)
    with open(os.path.join(run_dir, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    with open(os.path.join(run_dir, "study.md"), "w") as f:
        f.write(learner_table(results))
    plot_learners(curves, os.path.join(run_dir, "curves", "learners.png"), list(structures),
                  list(learners))
    return results


def _train_one_by_one(cur, learners, seeds, run_dir, checkpoint_every, progress, deadline):
    """{(learner, seed): (final store, {layer: rows})}, each run an ordinary training run in
    ``run_dir/<learner>/s<seed>``; None if the deadline stopped one."""
    from oll.runner import run_curriculum

    out = {}
    for lname, opt in learners.items():
        for seed in seeds:
            r = run_curriculum(cur, os.path.join(run_dir, lname, f"s{seed}"), seed=int(seed),
                               checkpoint_every=checkpoint_every, progress=progress,
                               tensorboard=False, optimizer=dict(opt), deadline=deadline)
            if r.stopped:
                return None
            out[(lname, int(seed))] = (r.theta, {k: list(v) for k, v in r.history.items()})
    return out


def with_optimizer(curriculum: Curriculum, optimizer: Mapping) -> Curriculum:
    """The curriculum with ``optimizer`` as every layer's optimiser config under the layer's
    own entries (what ``run_curriculum(optimizer=...)`` gives each layer)."""
    return _relayered(curriculum, lambda x: dict(
        x, optimizer={**dict(optimizer), **dict(x.get("optimizer") or {})}))


def _train_batched(cur, learners, seeds, run_dir, checkpoint_every, progress, merge,
                   heldout_seed, deadline, heldout=True):
    """The same runs as ``_train_one_by_one``, layer by layer: one study per layer
    (``run_dir/<layer>``), every learner a variant and every run on its own store. Each run's
    held-out fitness is the final layer's study's (``heldout_mean``: the same batched
    evaluation of the final stores as ``final_fitness``, so no further compile):
    {(learner, seed): (final store, {layer: rows}, held-out fitness)}.

    With a ``deadline``, a layer study starts only if the time left holds the longest
    overhead (build, compile, held-out evaluation) of the layer studies this call has run,
    plus its longest epoch: a compile is not foreseen by the epochs alone. The first
    layer study of a call always starts (a finished one costs little). ``heldout=False``:
    ``DEFERRED`` once a layer study's generations are done without its held-out
    evaluation (later layers need its stores)."""
    from oll.study import run_study

    variants = {lname: with_optimizer(cur, opt) for lname, opt in learners.items()}
    defaults = np.array(cur.registry.defaults, np.float64)
    stores = {lname: {int(s): defaults for s in seeds} for lname in learners}
    histories = {(lname, int(s)): {} for lname in learners for s in seeds}
    overhead = 0.0
    for layer in cur.order:
        if overhead and deadline is not None and not deadline.holds(overhead):
            return None
        report = (lambda g, rows, layer=layer: print(
            f"{layer} generation {g}: best so far "
            + ", ".join(f"{k} {v['best_so_far']:.4g}" for k, v in rows.items()),
            flush=True)) if progress else None
        r = run_study(variants, layer, seeds, os.path.join(run_dir, layer),
                      checkpoint_every=checkpoint_every, heldout_seed=heldout_seed,
                      merge_evaluations=merge, deadline=deadline, stores=stores,
                      progress_fn=report, heldout=heldout)
        if r.stopped == DEFERRED:
            return DEFERRED
        if r.stopped:
            return None
        overhead = max(overhead, r.overhead_s)
        stores = {lname: {int(s): r.stores[f"{lname}/s{s}"] for s in seeds}
                  for lname in learners}
        for (lname, s), h in histories.items():
            h[layer] = r.history[f"{lname}/s{s}"]
    return {(lname, s): (stores[lname][s], histories[(lname, s)],
                         r.runs[f"{lname}/s{s}"]["heldout_mean"]) for lname, s in histories}


def learner_table(results: Mapping) -> str:
    """Markdown: held-out final fitness per learner and structure (mean +- s.e.), gain."""
    structs = list(results["structures"])
    head = "| learner | " + " | ".join(structs) + (
        " | layered vs all at once |" if results.get("at_once") else " |")
    lines = [head, "|" + "---|" * (len(structs) + 1 + bool(results.get("at_once")))]
    for lname, row in results["table"].items():
        cells = [f"{row[s]['mean']:.4g} +- {row[s]['se']:.2g}" for s in structs]
        if results.get("at_once"):
            cells.append(f"{row['gain_percent']:+.1f} %")
        lines.append(f"| {lname} | " + " | ".join(cells) + " |")
    n, budget = len(results["seeds"]), next(iter(results["structures"].values()))
    return "\n".join(lines) + (
        f"\n\nHeld-out fitness of the final store on the final task (seed "
        f"{results['heldout_seed']}), mean +- s.e. over {n} seeds; every run "
        f"{budget['evaluations']} candidate evaluations.\n")


def plot_learners(curves: Mapping, path: str, structures: Sequence[str],
                  learners: Sequence[str]):
    """Best fitness so far against cumulative evaluations, one panel per structure, one line
    per learner (mean over seeds)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(structures), figsize=(5 * len(structures), 3.4),
                             squeeze=False, sharey=True)
    for ax, s in zip(axes[0], structures):
        for lname in learners:
            mine = [c for k, c in curves.items() if k.startswith(f"{s}/{lname}/")]
            x = np.asarray(mine[0]["evaluations"])
            y = np.mean([c["best_so_far"] for c in mine], axis=0)
            ax.plot(x, y, label=lname)
        ax.set_title(s)
        ax.set_xlabel("evaluations")
        ax.set_yscale("symlog")
    axes[0][0].set_ylabel("best fitness so far (layer's task)")
    axes[0][-1].legend(fontsize=8)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


STUDY_KEYS = {"structures", "learners", "seeds", "evaluations_per_parameter", "population",
              "scenarios", "heldout_seed", "batched"}


def load_spec(config_dir: str, name: str) -> dict:
    """A learner study's definition ``configs/studies/<name>.yaml``, resolved: structures as
    budgeted Curricula, learners as optimiser configs, seeds. Every problem is one
    ``StudyError`` naming the file and the key."""
    import yaml

    from oll.config import build_curriculum
    from oll.curriculum import CurriculumError

    path = os.path.join(config_dir, "studies", f"{name}.yaml")
    if not os.path.isfile(path):
        known = sorted(f[:-5] for f in os.listdir(os.path.join(config_dir, "studies"))
                       if f.endswith(".yaml"))
        raise StudyError(f"no study {name!r} ({path} missing); studies: {known}")
    with open(path, encoding="utf-8") as f:
        spec = yaml.safe_load(f) or {}
    bad = set(spec) - STUDY_KEYS
    if bad:
        raise StudyError(f"{path}: unknown key(s) {sorted(bad)}; allowed: {sorted(STUDY_KEYS)}")
    for key in ("structures", "learners", "seeds"):
        if not spec.get(key):
            raise StudyError(f"{path}: {key} must be given and not empty")
    budget = {"population": spec.get("population"), "scenarios": spec.get("scenarios")}

    def read(group, file, what):
        p = os.path.join(config_dir, group, f"{file}.yaml")
        if not os.path.isfile(p):
            raise StudyError(f"{path}: {what} {file!r}: {p} does not exist")
        with open(p, encoding="utf-8") as f:
            return yaml.safe_load(f) or {}

    structures = {}
    for sname, file in dict(spec["structures"]).items():
        try:
            structures[sname] = build_curriculum(read("curriculum", file, "structure"), budget)
        except CurriculumError as e:
            raise StudyError(f"{path}: structure {sname!r}: {e}") from None
    learners = {ln: read("optimizer", ln, "learner") for ln in spec["learners"]}
    per = spec.get("evaluations_per_parameter")
    if per is not None:
        if not isinstance(per, int) or isinstance(per, bool) or per < 1:
            raise StudyError(f"{path}: evaluations_per_parameter must be an integer >= 1 or "
                             f"null, got {per!r}")
        structures = cherubini_budgets(structures, per)
    seeds = spec["seeds"]
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise StudyError(f"{path}: seeds must be distinct integers, got {seeds!r}")
    batched = spec.get("batched", False)
    if not isinstance(batched, bool):
        raise StudyError(f"{path}: batched must be true or false, got {batched!r}")
    return {"structures": structures, "learners": learners, "seeds": list(seeds),
            "heldout_seed": int(spec.get("heldout_seed", 1)), "batched": batched,
            "path": path}
