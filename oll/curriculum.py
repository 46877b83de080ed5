"""A curriculum: parameter blocks plus a DAG of layers, validated, scheduled and classified.

A curriculum file (YAML, also usable as a hydra config group entry) holds::

    name: oll2014
    layer_defaults: {population: 150, scenarios: 1}   # layer budget defaults
    blocks:                                         # the registry, in layout order
      getup_front: {size: 9}                        # anonymous p0..p8, default 0, bounds +-1
      walk_goto: {names: [a, b], lower: .., upper: .., default: .., scale: ..}
      offsets: {params: {x: {default: 0, lower: -1, upper: 1, scale: 0.1}}}
      t1_kick: {}                                   # no size: a block provider's (real) block
    layers:
      - {name: A, task: t_a, open: [getup_front], generations: 200}
      - {name: B, task: t_b, open: [walk_goto], uses: [A],
         seeds: [{from: getup_front, to: walk_goto}], reopen: [getup_front.p0]}

An optional ``task_packages: [pkg, ...]`` names modules whose import declares the layers'
tasks and block providers, imported beside the config's ``task_packages``
(``oll.config.build_curriculum``), e.g. ``envs.booster.tasks`` for configs/curriculum/t1.yaml.

Edges of the DAG come from ``uses`` (frozen inputs of the task), ``seeds`` (source layers),
``after`` (pure ordering) and ``reopen`` (the layer that learned the parameter last).
``python -m oll.curriculum FILE --json`` prints the per-layer description; ``--figure PATH``
draws it like the article's Figure 3.
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
from typing import Any, Mapping

import numpy as np

from oll.layers import PARADIGMS, CurriculumError, Layer, classify, is_integer
from oll.params import ParamBlock, ParamError, Registry

_BLOCK_FIELDS = {"size", "names", "params", "default", "lower", "upper", "scale", "description"}


def block_from_spec(name: str, spec: Mapping[str, Any]) -> ParamBlock:
    """A ``ParamBlock`` from a curriculum ``blocks:`` entry (see module docstring)."""
    spec = dict(spec or {})
    unknown = set(spec) - _BLOCK_FIELDS
    if unknown:
        raise CurriculumError(f"block {name!r}: unknown field(s) {sorted(unknown)}")
    if "params" in spec:
        return ParamBlock.from_dict(name, spec["params"])
    if "names" in spec:
        names = tuple(spec["names"])
    elif "size" in spec:
        if not is_integer(spec["size"]) or spec["size"] < 1:
            raise CurriculumError(f"block {name!r}: size must be an integer >= 1, got "
                                  f"{spec['size']!r}")
        names = tuple(f"p{i}" for i in range(int(spec["size"])))
    elif not spec:
        raise CurriculumError(f"block {name!r} is declared without a size ({{}}: its task "
                              "package's block provider gives it) and no task package "
                              "provides it; give 'size', 'names' or 'params', or name the "
                              "package in task_packages")
    else:
        raise CurriculumError(f"block {name!r}: give 'size', 'names' or 'params'")
    n = len(names)
    if "size" in spec and int(spec["size"]) != n:
        raise CurriculumError(f"block {name!r}: size {spec['size']} but {n} names")
    col = lambda k, d: np.broadcast_to(np.asarray(spec.get(k, d), dtype=float), (n,))
    return ParamBlock(name, names, col("default", 0.0), col("lower", -1.0), col("upper", 1.0),
                      col("scale", 0.1))


def _check_shape(d):
    """Known top-level keys whose sections have the right kinds (else one line naming the
    section): an empty file, a list, a typo'd key or ``layers:`` as a mapping stop here."""
    if d is None:
        raise CurriculumError("empty curriculum: expected a mapping with 'blocks' and 'layers'")
    if not isinstance(d, Mapping):
        raise CurriculumError(f"a curriculum is a mapping (name, blocks, layers, ...), got a "
                              f"{type(d).__name__}")
    unknown = set(d) - {"name", "layer_defaults", "blocks", "layers", "description", "variants",
                        "task_packages"}
    if unknown:
        raise CurriculumError(f"curriculum: unknown top-level key(s) {sorted(unknown)}")
    pk = d.get("task_packages")
    if pk is not None and (isinstance(pk, str) or not isinstance(pk, (list, tuple))
                           or not all(isinstance(x, str) and x for x in pk)):
        raise CurriculumError(f"task_packages: expected a list of module names, got {pk!r}")
    layers = d.get("layers")
    if not layers:
        raise CurriculumError("curriculum has no layers")
    if not isinstance(layers, (list, tuple)):
        raise CurriculumError(f"layers: expected a list of layers, got a {type(layers).__name__}")
    for key in ("blocks", "layer_defaults", "variants"):
        if d.get(key) is not None and not isinstance(d[key], Mapping):
            raise CurriculumError(f"{key}: expected a mapping, got a {type(d[key]).__name__}")
    for bname, bspec in (d.get("blocks") or {}).items():
        if bspec is not None and not isinstance(bspec, Mapping):
            raise CurriculumError(f"block {bname!r}: expected a mapping (size, names, lower, "
                                  f"...), got {bspec!r}")


@dataclasses.dataclass
class LayerInfo:
    """What the analysis knows of one layer (indices are flat ``theta`` indices)."""

    layer: Layer
    H: np.ndarray
    new: np.ndarray
    reopens_from: dict  # layer name -> indices reopened from it
    seeds_from: list  # [(layer name, Seed)]
    deps: set
    ancestors: set = dataclasses.field(default_factory=set)
    paradigms: list = dataclasses.field(default_factory=list)
    level: int = 0


class Curriculum:
    """A validated DAG of layers over one registry."""

    def __init__(self, layers, registry: Registry, name: str = "curriculum", spec=None):
        self.name = name
        self.registry = registry
        self.layers: dict[str, Layer] = {}
        for layer in layers:
            if layer.name in self.layers:
                raise CurriculumError(f"duplicate layer name {layer.name!r}")
            self.layers[layer.name] = layer
        self.spec = spec
        self.info: dict[str, LayerInfo] = {}
        self._analyse()

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Mapping[str, Any], blocks: Mapping[str, ParamBlock] | None = None,
                  variant: str | None = None):
        """Build from a curriculum mapping.

        ``blocks`` may replace spec blocks by real ones (same sizes). ``variant`` picks an
        entry of ``variants:``, a mapping ``{layer: {field: value}}`` that changes layers'
        masks or edges (open, reopen, uses, seeds, after, seam, seam_options) -- e.g. the
        same joint layer as SLL, CLL or PCLL for an equal-budget comparison.
        """
        _check_shape(d)
        d = dict(d)
        if variant is not None:
            variants = d.get("variants") or {}
            if variant not in variants:
                raise CurriculumError(f"curriculum {d.get('name')!r} has no variant {variant!r};"
                                      f" variants: {sorted(variants)}")
            changes = dict(variants[variant] or {})
            names = [x.get("name") for x in d["layers"]]
            for lname, fields in changes.items():
                if lname not in names:
                    raise CurriculumError(f"variant {variant!r}: unknown layer {lname!r}")
                bad = set(fields) - {"open", "reopen", "uses", "seeds", "after", "seam",
                                     "seam_options", "fresh"}
                if bad:
                    raise CurriculumError(f"variant {variant!r}: cannot change {sorted(bad)}")
            d["layers"] = [dict(x, **dict(changes.get(x.get("name")) or {})) for x in d["layers"]]
            d["name"] = f"{d.get('name', 'curriculum')}[{variant}]"
        blk = []
        for bname, bspec in (d.get("blocks") or {}).items():
            real, bspec = (blocks or {}).get(bname), dict(bspec or {})
            try:
                if real is not None:
                    want = bspec.get("size", len(bspec.get("names", bspec.get("params", ()))))
                    if want and int(want) != real.size:
                        raise CurriculumError(f"block {bname!r}: curriculum says {want} "
                                              f"parameters, its provider has {real.size}")
                blk.append(real if real is not None else block_from_spec(bname, bspec))
            except CurriculumError:
                raise
            except (TypeError, ValueError) as e:  # a size or bound that is not a number
                raise CurriculumError(f"block {bname!r}: {e}") from None
        try:
            registry = Registry(blk)
        except ParamError as e:
            raise CurriculumError(str(e)) from None
        defaults = dict(d.get("layer_defaults") or {})
        layers = [Layer.from_dict(x, defaults) for x in d["layers"]]
        return cls(layers, registry, name=str(d.get("name", "curriculum")), spec=d)

    @classmethod
    def from_yaml(cls, path, blocks=None, variant=None):
        """Build from a curriculum file; every error is one ``CurriculumError`` naming it."""
        import yaml

        try:
            with open(path, encoding="utf-8") as f:
                d = yaml.safe_load(f)
        except OSError as e:
            raise CurriculumError(f"{path}: cannot read the curriculum: {e.strerror}") from None
        except UnicodeDecodeError as e:
            raise CurriculumError(f"{path}: not UTF-8 text (byte {e.start})") from None
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
            problem = getattr(e, "problem", None) or str(e).splitlines()[0]
            raise CurriculumError(f"{where}: not valid YAML ({problem})") from None
        try:
            return cls.from_dict(d, blocks, variant)
        except CurriculumError as e:
            raise CurriculumError(f"{path}: {e}") from None

    def fingerprint(self) -> str:
        """Hash of the layout and the layers, used to refuse mismatched checkpoints.

        Layers' task options (physics, scenario settings) and own optimiser settings count
        too; they enter only where set, so curricula without them keep their old hash."""
        spec = {
            "names": self.registry.names,
            "layers": [(n, sorted(i.H.tolist()), l.task, dataclasses.astuple(l.budget))
                       for n, l in self.layers.items() for i in [self.info[n]]],
        }
        options = {n: {"task_options": dict(l.task_options), "optimizer": dict(l.optimizer)}
                   for n, l in self.layers.items() if l.task_options or l.optimizer}
        for n, l in self.layers.items():
            if l.seam is not None:
                options.setdefault(n, {}).update(seam=l.seam, seam_options=dict(l.seam_options))
            if l.fresh:
                options.setdefault(n, {}).update(fresh=list(l.fresh))
        if options:
            spec["options"] = options
        payload = json.dumps(spec, sort_keys=True, default=str)
        return hashlib.sha256(payload.encode()).hexdigest()[:16]

    # -- analysis ----------------------------------------------------------------------------
    def _sel(self, layer, items, what):
        try:
            return set(self.registry.indices(items).tolist()) if items else set()
        except ParamError as e:
            raise CurriculumError(f"layer {layer.name!r}: {what}: {e}") from None

    def _analyse(self):
        reg, L = self.registry, self.layers
        opened = {n: self._sel(l, l.open, "open") for n, l in L.items()}
        reopened = {n: self._sel(l, l.reopen, "reopen") for n, l in L.items()}
        edges = {n: set() for n in L}
        for n, l in L.items():
            for ref, kind in [(u, "uses") for u in l.uses] + [(a, "after") for a in l.after]:
                if ref not in L:
                    raise CurriculumError(f"layer {n!r}: {kind} unknown layer {ref!r}")
                edges[n].add(ref)
            for s in l.seeds:
                for b in (s.src, s.dst):
                    if b not in reg.blocks:
                        raise CurriculumError(f"layer {n!r}: seed block {b!r} does not exist")
                if s.layer is not None:
                    if s.layer not in L:
                        raise CurriculumError(f"layer {n!r}: seed layer {s.layer!r} unknown")
                    edges[n].add(s.layer)
        both = {n: opened[n] & reopened[n] for n in L}
        for n, x in both.items():
            if x:
                raise CurriculumError(f"layer {n!r}: {reg.names[min(x)]} is both open and reopen")
        learners = {}
        for n in L:
            for i in opened[n] | reopened[n]:
                learners.setdefault(i, set()).add(n)
        self._check_acyclic(edges)
        anc = self._ancestors(edges)

        def source(n, idx_set, what):
            """Latest ancestor layer (or the unique other layer) that learned these params."""
            cands = set().union(*(learners.get(i, set()) for i in idx_set)) - {n}
            cands = {c for c in cands if n not in anc[c]}
            if not cands:
                return None
            in_anc = {c for c in cands if c in anc[n]}
            # No ordered learner yet: the layer that first learned it ('open', not 'reopen').
            first = {c for c in cands if any(i in opened[c] for i in idx_set)}
            pool = in_anc or first or cands
            latest = {c for c in pool if not any(c in anc[o] for o in pool if o != c)}
            if len(latest) != 1:
                raise CurriculumError(f"layer {n!r}: {what} is learned by several unordered "
                                      f"layers {sorted(latest)}; add 'after' to order them")
            return latest.pop()

        reopen_src, seed_src = {n: {} for n in L}, {n: [] for n in L}
        for n, l in L.items():
            for i in sorted(reopened[n]):
                src = source(n, {i}, f"reopened {reg.names[i]}")
                if src is None:
                    raise CurriculumError(f"layer {n!r}: reopened parameter {reg.names[i]} "
                                          "was never learned by an earlier layer")
                reopen_src[n].setdefault(src, set()).add(i)
                edges[n].add(src)
            for s in l.seeds:
                src = s.layer or source(n, set(reg.indices(s.src).tolist()), f"seed {s.src}")
                if src is None:
                    raise CurriculumError(f"layer {n!r}: seed source block {s.src!r} is not "
                                          "learned by any layer")
                seed_src[n].append((src, s))
                edges[n].add(src)
        self._check_acyclic(edges)
        anc = self._ancestors(edges)
        for n in L:
            for i in sorted(opened[n]):
                prior = {o for o in learners[i] - {n} if n not in anc[o]}
                if prior:
                    raise CurriculumError(
                        f"layer {n!r}: opens {reg.names[i]}, already learned by "
                        f"{sorted(prior)}; list it under 'reopen' instead")
        for n, l in L.items():  # fresh starts are of parameters the layer searches
            outside = self._sel(l, l.fresh, "fresh") - opened[n] - reopened[n]
            if outside:
                raise CurriculumError(f"layer {n!r}: fresh {reg.names[min(outside)]} is not "
                                      "searched by the layer (not in open or reopen)")
        for n in L:  # a reopened parameter must have been learned before, not after
            for src in reopen_src[n]:
                if src not in anc[n]:
                    raise CurriculumError(f"layer {n!r} reopens parameters of {src!r}, which is "
                                          "not an earlier layer")
        H = {n: opened[n] | reopened[n] for n in L}
        new = {n: H[n] - set().union(*(H[a] for a in anc[n])) for n in L}
        frozen_in = {n: set(L[n].uses) for n in L}
        self.edges = edges
        order = self._topo(edges)
        for n in order:
            lvl = 1 + max((self.info[p].level for p in edges[n]), default=-1)
            self.info[n] = LayerInfo(
                layer=L[n], H=np.array(sorted(H[n]), dtype=np.int32),
                new=np.array(sorted(new[n]), dtype=np.int32),
                reopens_from={k: np.array(sorted(v)) for k, v in reopen_src[n].items()},
                seeds_from=seed_src[n], deps=set(edges[n]), ancestors=anc[n], level=lvl)
        for n in order:
            self.info[n].paradigms = classify(H, H, edges, anc, frozen_in, new, n)
        self.order = order

    @staticmethod
    def _check_acyclic(edges):
        state = {}

        def visit(n, path):
            if state.get(n) == 1:
                cyc = path[path.index(n):] + [n]
                raise CurriculumError(f"curriculum has a cycle: {' -> '.join(cyc)}")
            if state.get(n) == 2:
                return
            state[n] = 1
            for p in sorted(edges[n]):
                visit(p, path + [n])
            state[n] = 2

        for n in edges:
            visit(n, [])

    @staticmethod
    def _ancestors(edges):
        memo = {}

        def anc(n):
            if n not in memo:
                memo[n] = set()
                memo[n] = set(edges[n]).union(*(anc(p) for p in edges[n]))
            return memo[n]

        return {n: anc(n) for n in edges}

    def _topo(self, edges):
        """Deterministic topological order: by level, then by declaration order."""
        names = list(self.layers)
        done, order = set(), []
        while len(order) < len(names):
            ready = [n for n in names if n not in done and edges[n] <= done]
            order.extend(ready)
            done.update(ready)
        return order

    # -- views ---------------------------------------------------------------------------------
    def stages(self) -> list[list[str]]:
        """Layers grouped by level: layers within a stage are independent (parallel)."""
        out = {}
        for n in self.order:
            out.setdefault(self.info[n].level, []).append(n)
        return [out[k] for k in sorted(out)]

    def parallel(self, a: str, b: str) -> bool:
        """True if neither layer depends, even transitively, on the other."""
        return a != b and a not in self.info[b].ancestors and b not in self.info[a].ancestors

    @property
    def total_trials(self) -> int:
        return sum(layer.budget.trials for layer in self.layers.values())

    def describe(self) -> list[dict]:
        out = []
        for n in self.order:
            i, l = self.info[n], self.layers[n]
            out.append({
                "name": n, "id": l.id, "task": l.task, "open_count": int(i.H.size),
                "new_count": int(i.new.size), "paradigms": list(i.paradigms),
                "generations": l.budget.generations, "population": l.budget.population,
                "scenarios": l.budget.scenarios, "trials": l.budget.trials,
                "seeds_from": sorted({s for s, _ in i.seeds_from}),
                "reopens_from": sorted(i.reopens_from), "uses": list(l.uses),
                "level": i.level,
            })
        return out


# -- figure ----------------------------------------------------------------------------------
def draw(curriculum: Curriculum, path: str):
    """Draw the curriculum like the article's Figure 3 to ``path`` (see ``oll.figure``)."""
    from oll.figure import draw as draw_figure

    draw_figure(curriculum, path)


def _from_file(path):
    """The curriculum of a file; one that names its own ``task_packages`` is built with their
    block providers (``oll.config.build_curriculum``: its blocks declared without a size get
    their real ones), any other as ``Curriculum.from_yaml``."""
    import yaml

    cur = None
    try:
        with open(path, encoding="utf-8") as f:
            spec = yaml.safe_load(f)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        spec = None  # from_yaml says what is wrong
    if isinstance(spec, Mapping) and spec.get("task_packages"):
        from oll.config import build_curriculum

        try:
            cur = build_curriculum(dict(spec))
        except CurriculumError as e:
            raise CurriculumError(f"{path}: {e}") from None
    return cur if cur is not None else Curriculum.from_yaml(path)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m oll.curriculum", description=__doc__.split("\n")[0])
    p.add_argument("path", help="curriculum YAML file")
    p.add_argument("--json", action="store_true", help="print the layers as JSON")
    p.add_argument("--figure", help="draw the curriculum to this PNG/SVG path")
    a = p.parse_args(argv)
    try:
        cur = _from_file(a.path)
    except (CurriculumError, ParamError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.figure:
        draw(cur, a.figure)
    if a.json:
        # A list of layers (one object each); every entry also carries the curriculum's
        # total number of trials so the list stands on its own.
        layers = cur.describe()
        for d in layers:
            d["total_trials"] = cur.total_trials
        print(json.dumps(layers, indent=1))
    else:
        for d in cur.describe():
            print(f"{d['name']:<28} open={d['open_count']:<4} {','.join(d['paradigms']):<10} "
                  f"gens={d['generations']:<4} pop={d['population']:<4} "
                  f"seeds={d['seeds_from']} reopens={d['reopens_from']}")
        print(f"total trials: {cur.total_trials:,}")
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["Curriculum", "CurriculumError", "PARADIGMS", "block_from_spec", "draw"]
