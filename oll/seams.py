"""Automatic seam selection: which earlier parameters should a layer reopen?

The article leaves the seam (the subset of earlier layers' parameters an overlapping layer
re-optimises) to the designer. Here it is chosen in two measured steps:

1. **Sensitivity.** On the store the layer starts from (its seeds applied, its own new
   parameters at their initial values), every parameter of the *pool* (the earlier
   parameters the layer may reopen) is moved by ``+-delta`` of its scale, one at a time, and
   the layer's own task is evaluated on all ``2 m + 1`` points as one vmapped batch, on
   ``repeats`` scenario keys shared by every point (common random numbers, so differences
   are not buried in scenario noise). A parameter's *gain* is how much the better of its two
   moves improves on the unmoved store: where a seam is needed, the earlier optimum is no
   longer the new task's and one of the moves pays; elsewhere both moves cost.
2. **Race.** The candidate masks (the parameters with a positive gain, and the top ``s``
   for each ``s`` of ``sizes``) are learned side by side as one study (``oll.study``: one
   program, each with its own CMA-ES state, equal budgets) and the mask whose stored search
   mean scores best on held-out scenarios wins; a smaller mask within ``tolerance`` of the
   race's range (best minus worst) of the best counts as a tie and wins it.

Everything is written to ``<run_dir>/selection.json`` (pool, gains, candidates, race table,
winner, evaluations spent); a finished selection in the folder is read back, not redone, and
the race itself resumes like any study.
"""
from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from oll import tasks as task_registry
from oll.curriculum import Curriculum, CurriculumError

DEFAULT_SIZES = (1, 2, 4, 8)
SELECTION_FILE = "selection.json"


@dataclasses.dataclass(frozen=True)
class SeamChoice:
    layer: str
    winner: str  # the winning candidate's name
    reopen: list  # parameter names the layer reopens
    pool: list  # the names it could have reopened
    gains: dict  # name -> measured gain
    candidates: dict  # candidate name -> parameter names
    race: dict  # candidate name -> {heldout_mean, best_so_far} (mean over race seeds)
    evaluations: dict  # {"sensitivity": n, "race": n} candidate evaluations spent

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def reopen_pool(curriculum: Curriculum, layer: str) -> np.ndarray:
    """Indices the layer may reopen: its declared ``reopen`` entries, or, where it declares
    none, every parameter learned by the layers it ``uses``; never its own open ones."""
    lay, reg = curriculum.layers[layer], curriculum.registry
    if lay.reopen:
        pool = set(reg.indices(list(lay.reopen)).tolist())
    else:
        pool = set()
        for used in lay.uses:
            pool |= set(curriculum.info[used].H.tolist())
    own = set(reg.indices(list(lay.open)).tolist()) if lay.open else set()
    out = np.array(sorted(pool - own), np.int64)
    if out.size == 0:
        raise CurriculumError(f"layer {layer!r}: nothing to choose a seam from (it reopens "
                              "nothing and uses no layer that learned parameters)")
    return out


def with_reopen(curriculum: Curriculum, layer: str, names: Sequence[str],
                tag: str = "") -> Curriculum:
    """The same curriculum with ``layer`` reopening exactly ``names`` (and its own ``open``)."""
    spec = dict(curriculum.spec)
    spec["layers"] = [dict({k: v for k, v in x.items() if k not in ("seam", "seam_options")},
                           reopen=list(names)) if x.get("name") == layer else dict(x)
                      for x in spec["layers"]]
    spec.pop("variants", None)
    if tag:
        spec["name"] = f"{spec.get('name', 'curriculum')}[{tag}]"
    lay = curriculum.layers[layer]
    if not lay.open and not names:
        raise CurriculumError(f"layer {layer!r}: a seam of no parameters leaves nothing open")
    return Curriculum.from_dict(spec, blocks=dict(curriculum.registry.blocks))


def sensitivity(curriculum: Curriculum, layer: str, theta: np.ndarray, pool: np.ndarray,
                delta: float = 1.0, repeats: int = 4, seed: int = 0) -> dict:
    """Gain of moving each pool parameter by ``+-delta`` scales (see the module docstring).

    Returns ``{"gain": (m,), "base": float, "plus": (m,), "minus": (m,), "evaluations": n}``
    (mean fitness over ``repeats`` keys; evaluations count candidate evaluations, each of
    the layer's scenarios, as the optimiser's budgets do)."""
    from oll.runner import apply_seeds

    if not delta > 0 or int(repeats) < 1:
        raise ValueError(f"delta must be > 0 and repeats >= 1, got {delta!r}, {repeats!r}")
    reg, lay = curriculum.registry, curriculum.layers[layer]
    base = apply_seeds(curriculum, layer, np.asarray(theta, np.float64))
    m = pool.size
    step = delta * reg.scales[pool]
    points = np.repeat(base[None], 2 * m + 1, axis=0)
    points[1 + np.arange(m), pool] += step
    points[1 + m + np.arange(m), pool] -= step
    points = np.clip(points, reg.lower, reg.upper)
    task = task_registry.make(lay.task, curriculum, lay, **lay.task_options)
    keys = jax.random.split(jax.random.PRNGKey(seed), int(repeats))
    batch = jax.jit(jax.vmap(jax.vmap(task.evaluate, in_axes=(0, None)), in_axes=(None, 0)))
    fit, _ = batch(jnp.asarray(points, jnp.float32), keys)
    fit = np.asarray(fit, np.float64)
    if not np.all(np.isfinite(fit)):
        fit = np.where(np.isfinite(fit), fit, -np.inf)  # a diverged move is the worst move
    mean = fit.mean(axis=0)
    f0, plus, minus = mean[0], mean[1:m + 1], mean[m + 1:]
    return {"gain": np.maximum(plus, minus) - f0, "base": float(f0), "plus": plus,
            "minus": minus, "evaluations": int(points.shape[0] * int(repeats))}


def candidate_masks(names: Sequence[str], gain: np.ndarray,
                    sizes: Sequence[int] = DEFAULT_SIZES) -> dict:
    """``{"positive": [...], "top1": [...], ...}``: the parameters with a positive gain and
    the ``s`` largest gains for each size ``s`` (capped at the pool), duplicates dropped."""
    order = np.argsort(-np.asarray(gain), kind="stable")
    ranked = [names[i] for i in order]
    out, seen = {}, set()
    positive = [names[i] for i in order if gain[i] > 0]
    for label, mask in [("positive", positive)] + [(f"top{s}", ranked[:s]) for s in sizes
                                                   if 0 < s <= len(names)]:
        key = tuple(sorted(mask))
        if mask and key not in seen:
            seen.add(key)
            out[label] = mask
    if not out:  # no size fits and nothing gains: the best single move is still a candidate
        out["top1"] = ranked[:1]
    return out


def pick_winner(race: Mapping, masks: Mapping, tolerance: float = 0.01) -> str:
    """The smallest mask whose held-out mean is within ``tolerance`` x (best - worst) of the
    best candidate's (ties by size go to the better score)."""
    score = {lab: race[lab]["heldout_mean"] for lab in masks}
    best, worst = max(score.values()), min(score.values())
    near = [lab for lab in masks if score[lab] >= best - tolerance * (best - worst)]
    return min(near, key=lambda lab: (len(masks[lab]), -score[lab]))


def options_of(layer) -> dict:
    """``select_seam`` keywords from a layer's ``seam_options`` (lists made tuples)."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in
            dict(layer.seam_options).items()}


def select_seam(curriculum: Curriculum, layer: str, theta: np.ndarray, run_dir: str,
                sizes: Sequence[int] = DEFAULT_SIZES, generations: int | None = None,
                seeds: Sequence[int] = (0,), delta: float = 1.0, repeats: int = 4,
                tolerance: float = 0.01, optimizer: Mapping | None = None,
                checkpoint_every: int = 10, heldout_seed: int = 1,
                merge_evaluations: bool = True) -> SeamChoice:
    """Measure sensitivities, race the candidate masks, and return (and record) the winner.

    ``generations`` is each candidate's race budget (default: a quarter of the layer's
    own, at least one generation).
    A finished selection in ``run_dir`` is returned as recorded if it was made for the
    same layer, pool and store; any other refuses the folder untouched."""
    from oll.runner import _digest
    from oll.study import run_study

    if layer not in curriculum.layers:
        raise CurriculumError(f"unknown layer {layer!r}; layers: {list(curriculum.order)}")
    reg = curriculum.registry
    pool = reopen_pool(curriculum, layer)
    names = [reg.names[i] for i in pool]
    store = _digest(np.asarray(theta, np.float64).tobytes())
    path = os.path.join(run_dir, SELECTION_FILE)
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            done = json.load(f)
        if done.get("layer") != layer or done.get("pool") != names \
                or done.get("store") != store:
            raise CurriculumError(f"{path}: a seam selection for another layer, pool or store "
                                  "(left untouched); choose another folder")
        done.pop("store")
        return SeamChoice(**done)
    sens = sensitivity(curriculum, layer, theta, pool, delta, repeats)
    masks = candidate_masks(names, sens["gain"], sizes)
    curricula = {label: with_reopen(curriculum, layer, mask, tag=f"seam:{label}")
                 for label, mask in masks.items()}
    if generations is None:
        generations = max(1, curriculum.layers[layer].budget.generations // 4)
    study = run_study(curricula, layer, list(seeds), os.path.join(run_dir, "race"),
                      init_theta=theta, generations=generations,
                      checkpoint_every=checkpoint_every, optimizer=dict(optimizer or {}),
                      heldout_seed=heldout_seed, merge_evaluations=merge_evaluations)
    race = {label: {m: study.variants[label][m]["mean"] for m in ("heldout_mean", "best_so_far")}
            for label in masks}
    winner = pick_winner(race, masks, tolerance)
    spent = sum(r["population"] * r["generations"] for r in study.runs.values())
    choice = SeamChoice(
        layer=layer, winner=winner, reopen=list(masks[winner]), pool=names,
        gains={n: float(g) for n, g in zip(names, sens["gain"])}, candidates=masks,
        race=race, evaluations={"sensitivity": sens["evaluations"], "race": int(spent)})
    os.makedirs(run_dir, exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(dict(choice.to_json(), store=store), f, indent=1)
    os.replace(tmp, path)
    return choice
