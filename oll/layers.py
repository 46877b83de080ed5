"""A layer of learning: a task, a mask over ``theta``, seeds, frozen inputs and a budget.

A layer never touches behaviour code. It says which coordinates of the one parameter vector
are open (new parameters in ``open``, previously learned ones in ``reopen``), which learned
blocks initialise which new blocks (``seeds``, the article's h --> H), which earlier layers'
learned behaviours are frozen parts of its training task (``uses``), and how much CMA-ES it
gets. Everything else in ``theta`` comes from the store of values learned so far.
"""
from __future__ import annotations

import dataclasses
import numbers
from typing import Any, Mapping

PARADIGMS = ("SLL", "CLL", "CILB", "PCLL", "PLLR")


class CurriculumError(ValueError):
    """An invalid layer or curriculum (unknown field, cycle, unlearned reopen, ...)."""


@dataclasses.dataclass(frozen=True)
class Seed:
    """Copy the learned values of block ``src`` into block ``dst`` as initial values.

    Parameters are matched by name (``src.x`` -> ``dst.x``); ``dst`` parameters without a
    namesake keep their defaults (e.g. a long kick's extra speed-up parameters).
    ``layer`` names the layer whose learned values are copied; if omitted, the latest layer
    that learned ``src`` among this layer's ancestors (or the only one) is used.
    """

    src: str
    dst: str
    layer: str | None = None


@dataclasses.dataclass(frozen=True)
class Budget:
    generations: int
    population: int
    scenarios: int = 1

    @property
    def trials(self) -> int:
        """Candidate evaluations (the article counts one per candidate per generation)."""
        return self.generations * self.population


_LAYER_FIELDS = {"name", "id", "task", "open", "reopen", "seeds", "uses", "after",
                 "generations", "population", "scenarios", "optimizer", "description",
                 "task_options", "seam", "seam_options", "fresh"}
# What ``seam_options`` may set (``oll.seams.select_seam``'s keywords).
SEAM_OPTIONS = {"sizes", "generations", "seeds", "delta", "repeats", "tolerance"}


@dataclasses.dataclass(frozen=True)
class Layer:
    """One layer of learning. See the module docstring."""

    name: str
    task: str
    open: tuple = ()
    reopen: tuple = ()
    seeds: tuple = ()
    uses: tuple = ()
    after: tuple = ()
    budget: Budget = Budget(100, 150, 1)
    optimizer: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    id: str = ""
    description: str = ""
    task_options: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    # ``"auto"``: the runner chooses which of ``reopen`` (or, if empty, of the used layers'
    # parameters) to reopen, by measured sensitivity and a race (``oll.seams``).
    seam: str | None = None
    seam_options: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    # parameters (of ``open`` / ``reopen``) the search starts from their registry defaults
    # instead of the store's learned values, after ``seeds``: learning them from scratch,
    # with no transfer from the layers that learned them (Leottau et al.'s baseline)
    fresh: tuple = ()

    @property
    def selection(self) -> tuple:
        """Everything this layer searches over (its H)."""
        return tuple(self.open) + tuple(self.reopen)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], defaults: Mapping[str, Any] | None = None):
        """Build from a config mapping; unknown fields raise (no silent typos)."""
        if not isinstance(d, Mapping):
            raise CurriculumError(f"a layer must be a mapping of fields (name, task, open, ...), "
                                  f"got {type(d).__name__} {d!r}")
        d = dict(d)
        unknown = set(d) - _LAYER_FIELDS
        where = f"layer {d.get('name', '?')!r}"
        if unknown:
            raise CurriculumError(f"{where}: unknown field(s) {sorted(unknown)}; "
                                  f"allowed: {sorted(_LAYER_FIELDS)}")
        for req in ("name", "task"):
            if not d.get(req):
                raise CurriculumError(f"{where}: missing required field {req!r}")
        seam = d.get("seam")
        if seam not in (None, "auto"):
            raise CurriculumError(f"{where}: seam must be 'auto' (or absent), got {seam!r}")
        seam_options = d.get("seam_options") or {}
        if not isinstance(seam_options, Mapping) or set(seam_options) - SEAM_OPTIONS:
            raise CurriculumError(f"{where}: seam_options must be a mapping of "
                                  f"{sorted(SEAM_OPTIONS)}, got {seam_options!r}")
        if seam_options and seam is None:
            raise CurriculumError(f"{where}: seam_options without seam: auto")
        if seam == "auto" and not d.get("reopen") and not d.get("uses"):
            raise CurriculumError(f"{where}: seam: auto needs 'reopen' (the parameters it may "
                                  "reopen) or 'uses' (whose parameters it may reopen)")
        if not d.get("open") and not d.get("reopen"):
            raise CurriculumError(f"{where}: opens no parameters (give 'open' and/or 'reopen')")
        defaults = dict(defaults or {})
        seeds = []
        if not isinstance(d.get("seeds") or [], (list, tuple)):
            raise CurriculumError(f"{where}: seeds must be a list of {{from, to}}, got "
                                  f"{d['seeds']!r}")
        for s in d.get("seeds") or ():
            if not isinstance(s, Mapping):
                raise CurriculumError(f"{where}: a seed needs 'from' and 'to', got {s!r}")
            s = dict(s)
            extra = set(s) - {"from", "to", "layer"}
            if extra or "from" not in s or "to" not in s:
                raise CurriculumError(f"{where}: a seed needs 'from' and 'to' (and optional "
                                      f"'layer'), got {sorted(s)}")
            seeds.append(Seed(str(s["from"]), str(s["to"]), s.get("layer")))

        def _int(key, least=1, fallback=None):
            v = d.get(key, defaults.get(key, fallback))
            if v is None:
                raise CurriculumError(f"{where}: no {key!r} given and no curriculum default")
            if not is_integer(v) or v < least:
                raise CurriculumError(f"{where}: {key} must be an integer >= {least}, got {v!r}")
            return int(v)

        def tup(key):  # a list of names (a bare string would be split into letters)
            v = d.get(key) or ()
            if not isinstance(v, (list, tuple)):
                raise CurriculumError(f"{where}: {key} must be a list of names, got {v!r}")
            return tuple(str(x) for x in v)

        for key in ("optimizer", "task_options"):
            if not isinstance(d.get(key) or {}, Mapping):
                raise CurriculumError(f"{where}: {key} must be a mapping, got {d[key]!r}")
        return cls(
            name=str(d["name"]), task=str(d["task"]), open=tup("open"), reopen=tup("reopen"),
            seeds=tuple(seeds), uses=tup("uses"), after=tup("after"),
            # a population ranks candidates against each other: every strategy needs two
            budget=Budget(_int("generations"), _int("population", least=2),
                          _int("scenarios", fallback=1)),
            optimizer=dict(d.get("optimizer") or {}), id=str(d.get("id", "")),
            description=str(d.get("description", "")),
            task_options=dict(d.get("task_options") or {}),
            seam=seam, seam_options=dict(seam_options), fresh=tup("fresh"),
        )


def is_integer(v) -> bool:
    """An integer value (``3`` or ``3.0``), not a bool, a string or a fraction."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and float(v).is_integer()


def classify(H: Mapping[str, set], learned: Mapping[str, set], deps: Mapping[str, set],
             ancestors: Mapping[str, set], frozen_in: Mapping[str, set], new: Mapping[str, set],
             layer: str) -> list[str]:
    """Paradigm labels of one layer from its masks and the dependency graph alone.

    Args (all keyed by layer name; sets are of flat parameter indices or layer names):
      H: parameters each layer searches over.
      learned: for each earlier layer i, the parameters whose learned values this layer takes
        from i (H_i as it reaches this layer).
      deps: the layers whose learned values this layer uses (frozen, reopened or seeded).
      ancestors: all transitive predecessors of each layer.
      frozen_in: for each layer k, the earlier layers whose values are frozen inputs of T_k.
      new: parameters of each layer that no earlier layer learned.

    Definitions (OLL article, Section 3), with H'_i = H_i ∩ H_j the reopened part of i:
      SLL: nothing learned earlier is reopened (every earlier layer is frozen).
      CLL: some dependency is reopened whole (H_i ⊆ H_j) while new parameters are learned
        alongside it (concurrent layered learning).
      CILB: two independently learned layers (neither an ancestor of the other) both feed
        this layer and a non-empty part of their union is reopened.
      PCLL: for some dependency, H'_i is a non-empty proper subset of H_i and a proper subset
        of H_j (part of the previous layer is reopened with new parameters).
      PLLR: some reopened H'_i was frozen in an intermediate layer k (i before k before j,
        i a frozen input of T_k with H'_i ∩ H_k empty) and is now unfrozen.
    """
    Hj = H[layer]
    reopened = {i: learned[i] & Hj for i in deps[layer] if learned.get(i)}
    reopened = {i: r for i, r in reopened.items() if r}
    labels = []
    if not reopened:
        labels.append("SLL")
    if any(learned[i] <= Hj for i in reopened) and new[layer]:
        labels.append("CLL")
    feeders = [i for i in deps[layer] if learned.get(i)]
    for a in feeders:
        for b in feeders:
            if a < b and a not in ancestors[b] and b not in ancestors[a]:
                if (learned[a] | learned[b]) & Hj:
                    labels.append("CILB")
                    break
        if "CILB" in labels:
            break
    if any(r < learned[i] and r < Hj for i, r in reopened.items()):
        labels.append("PCLL")
    for i, r in reopened.items():
        between = [k for k in ancestors[layer] if i in ancestors[k] and i in frozen_in[k]]
        if any(not (r & H[k]) for k in between):
            labels.append("PLLR")
            break
    return labels
