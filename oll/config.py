"""Checks of a training config (``scripts/train.py``'s, or a notebook's) before anything runs.

``check_config(cfg, schema)`` takes the composed config as a plain mapping and raises one
``ConfigError`` for the first problem, naming the key and what is allowed:

- keys that no config file declares (``+foo=1``: hydra's struct mode lets a ``+`` override
  add any key, which would otherwise be ignored silently). The schema comes from the config
  directory itself (``config_schema``): ``config.yaml`` and every option of its groups;
- values outside their range (``budget.scenarios=0`` ran on NaN fitness and exited 0,
  ``checkpoint_every=0`` crashed deep in JAX, ``optimizer.std_init=-1`` or
  ``budget.population=1`` ran to a NaN checkpoint).

Nothing here touches the run folder or JAX, so a bad config fails before any compile.
"""
from __future__ import annotations

import difflib
import math
import numbers
import os
from collections.abc import Mapping


class ConfigError(ValueError):
    """A training config key or value that is not allowed (one line naming the key)."""


# -- schema ----------------------------------------------------------------------------------
def _shape(value):
    """The schema of one config value: nested keys of a non-empty mapping, else None (free)."""
    if isinstance(value, Mapping) and value:
        return {k: _shape(v) for k, v in value.items()}
    return None


def _merge(into: dict, other: dict):
    for k, v in other.items():
        if isinstance(into.get(k), dict) and isinstance(v, dict):
            _merge(into[k], v)
        elif k not in into or into[k] is None and v is not None:
            into[k] = v


def _read_yaml(path):
    import yaml

    with open(path, encoding="utf-8") as f:
        text = f.read()
    return text, yaml.safe_load(text) or {}


def config_schema(config_dir: str, extra: Mapping | None = None,
                  primary: str = "config.yaml") -> dict:
    """Known keys of the configs under ``config_dir``: ``{key: sub-schema or None}``.

    ``config.yaml``'s keys, with its non-empty mappings (``budget``, ``distributed``) checked
    one level down and its empty ones (``task_options: {}``) free; each group of its
    ``defaults`` adds the union of its options' top-level keys under the group's name (an
    option packaged ``_global_``, like the presets, adds its keys at the top). ``extra``
    merges further keys in (those a library accepts that no file spells out). ``primary`` is
    the primary config file (``study.yaml`` for ``scripts/study.py``)."""
    _, top = _read_yaml(os.path.join(config_dir, primary))
    top = dict(top)
    defaults = top.pop("defaults", None) or []
    schema = {k: _shape(v) for k, v in top.items()}
    schema["hydra"] = None  # hydra's own section, when the caller kept it
    for entry in defaults:
        if not isinstance(entry, Mapping):
            continue  # _self_
        for group in entry:
            group = str(group).split("@")[0].lstrip("+~")
            folder = os.path.join(config_dir, group)
            keys, local = {}, False
            for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else ():
                if not name.endswith((".yaml", ".yml")):
                    continue
                text, body = _read_yaml(os.path.join(folder, name))
                if not isinstance(body, Mapping):
                    continue
                if "@package _global_" in text.split("\n", 1)[0]:
                    _merge(schema, {k: _shape(v) for k, v in body.items()})
                else:
                    local = True
                    _merge(keys, {k: None for k in body})
            if local:
                _merge(schema, {group: keys or None})
    _merge(schema, _schema_of(extra or {}))
    return schema


def _schema_of(m):
    return {k: _schema_of(v) if isinstance(v, Mapping) else None for k, v in m.items()}


def train_schema(config_dir: str, name: str = "config.yaml") -> dict:
    """``config_schema`` of the training configs (or of ``study.yaml``), with every optimiser
    option ``LayerOptimizer`` accepts (``std_min``, ``std_max``) even where no file sets it;
    ``devices`` and ``checkpoint_every`` are top-level keys of the config."""
    from oll.optimize import _OPTIMIZER_KEYS

    options = {k: None for k in _OPTIMIZER_KEYS - {"devices", "checkpoint_every"}}
    return config_schema(config_dir, extra={"optimizer": options}, primary=name)


def unknown_keys(cfg: Mapping, schema: Mapping, prefix: str = "") -> list[str]:
    """Dotted keys of ``cfg`` that ``schema`` does not know, in config order."""
    out = []
    for k, v in cfg.items():
        if k not in schema:
            out.append(f"{prefix}{k}")
        elif isinstance(schema[k], Mapping) and isinstance(v, Mapping):
            out += unknown_keys(v, schema[k], f"{prefix}{k}.")
    return out


def check_keys(cfg: Mapping, schema: Mapping):
    """Raise ``ConfigError`` naming the keys no config file declares (closest known ones)."""
    bad = unknown_keys(cfg, schema)
    if not bad:
        return
    known = _dotted(schema)
    hints = [f"{k} (closest: {', '.join(c)})" if c else k
             for k in bad for c in [difflib.get_close_matches(k, known, n=2)]]
    raise ConfigError(f"unknown config key(s) {', '.join(hints)}: no config file declares "
                      "them ('+key=value' overrides cannot add keys)")


def _dotted(schema: Mapping, prefix: str = "") -> list[str]:
    out = []
    for k, v in schema.items():
        out.append(prefix + k)
        if isinstance(v, Mapping):
            out += _dotted(v, f"{prefix}{k}.")
    return out


# -- values ----------------------------------------------------------------------------------
def _get(cfg: Mapping, key: str):
    node = cfg
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return _MISSING
        node = node[part]
    return node


_MISSING = object()


def is_integer(v) -> bool:
    """A config integer: ``3``, not ``3.0``, ``True`` or ``"3"`` (the runner uses it as is)."""
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _int_at_least(n, null_ok=False):
    def ok(v):
        return (null_ok and v is None) or (is_integer(v) and v >= n)
    return ok, f"an integer >= {n}" + (" (or null: the curriculum's own)" if null_ok else "")


def _real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def _is_bool(v) -> bool:
    return isinstance(v, bool)


def _names(v) -> bool:
    return isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v)


# key -> (test, what is allowed). The population needs 2: every strategy ranks candidates
# against each other (CMA-ES's recombination weights are NaN with one). Seeds: JAX keys keep
# 32 bits (2**32 is seed 0 again, negative seeds alias large ones).
VALUE_CHECKS = {
    "seed": (lambda v: is_integer(v) and 0 <= v < 2 ** 32, "an integer in [0, 2**32)"),
    "checkpoint_every": _int_at_least(1),
    "select": (lambda v: v in ("mean", "best"), "'mean' or 'best'"),
    "devices": (lambda v: v == "all" or (is_integer(v) and v >= 1), "an integer >= 1 or 'all'"),
    "budget.generations": _int_at_least(1, null_ok=True),
    "budget.population": _int_at_least(2, null_ok=True),
    "budget.scenarios": _int_at_least(1, null_ok=True),
    "optimizer.strategy": (lambda v: isinstance(v, str) and v != "", "an evosax strategy name"),
    "optimizer.std_init": (lambda v: _real(v) and v > 0, "a finite number > 0"),
    "optimizer.bound_penalty": (lambda v: _real(v) and v >= 0, "a finite number >= 0"),
    "resume": (_is_bool, "true or false"),
    "concurrent_layers": (_is_bool, "true or false"),
    "progress": (_is_bool, "true or false"),
    "tensorboard": (_is_bool, "true or false"),
    "distributed.enabled": (_is_bool, "true or false"),
    "variant": (lambda v: v is None or isinstance(v, str), "null or a variant's name"),
    "layers": (lambda v: v is None or (_names(v) and len(v) > 0),
               "null (all) or a non-empty list of layer names"),
    "init_params": (_names, "a list of parameter file paths"),
    "task_options": (lambda v: isinstance(v, Mapping), "a mapping of task options"),
    "task_packages": (lambda v: _names(v) and len(v) > 0 and all(v),
                      "a non-empty list of module names (packages that register tasks)"),
    "agent_card": (lambda v: v in ("none", "quick", "full"), "'none', 'quick' or 'full'"),
    "time_limit_s": (lambda v: v is None or (_real(v) and v > 0),
                     "null (no limit) or a number of seconds > 0"),
}


def _distinct_seeds(v) -> bool:
    return (isinstance(v, (list, tuple)) and len(v) > 0 and len(set(v)) == len(v)
            and all(VALUE_CHECKS["seed"][0](x) for x in v))


# the keys of ``study.yaml`` (``scripts/study.py``) beyond the training config's
STUDY_CHECKS = {
    "layer": (lambda v: isinstance(v, str) and v != "", "a layer's name"),
    "variants": (lambda v: v is None or (_names(v) and len(v) > 0 and len(set(v)) == len(v)),
                 "null (the curriculum's default masks) or a list of distinct variant names"),
    "seeds": (_distinct_seeds, "a non-empty list of distinct seeds in [0, 2**32)"),
    "generations": _int_at_least(1, null_ok=True),
    "heldout_seed": VALUE_CHECKS["seed"],
    "train_ancestors": (_is_bool, "true or false"),
    "heldout": (_is_bool, "true or false"),
}


def check_values(cfg: Mapping, checks: Mapping | None = None):
    """Raise ``ConfigError`` for the first value of ``VALUE_CHECKS`` (and ``checks``) out of
    its range."""
    for key, (ok, allowed) in {**VALUE_CHECKS, **(checks or {})}.items():
        v = _get(cfg, key)
        if v is not _MISSING and not ok(v):
            raise ConfigError(f"{key} must be {allowed}, got {v!r}")
    packages = _get(cfg, "task_packages")
    if packages is not _MISSING:
        from oll.tasks import missing_packages

        missing = missing_packages(packages)
        if missing:
            raise ConfigError(f"task_packages: no importable module {missing[0]!r} "
                              f"(task_packages is {list(packages)})")
    strategy = _get(cfg, "optimizer.strategy")
    if isinstance(strategy, str):
        from evosax.algorithms import algorithms

        if strategy not in algorithms:
            close = difflib.get_close_matches(strategy, list(algorithms), n=3)
            raise ConfigError(f"optimizer.strategy {strategy!r} is no evosax strategy"
                              + (f"; closest: {', '.join(close)}" if close else
                                 f"; known: {', '.join(sorted(algorithms))}"))


def check_config(cfg: Mapping, schema: Mapping | None = None, checks: Mapping | None = None):
    """Every key known to ``schema`` (when given) and every value in range (``VALUE_CHECKS``
    and ``checks``); else one ``ConfigError`` naming the key. ``cfg`` is the composed config
    as plain containers (``OmegaConf.to_container(cfg, resolve=True)``)."""
    if schema is not None:
        check_keys(cfg, schema)
    check_values(cfg, checks)


def check_layers(layers, known) -> None:
    """``layers`` (a config's ``layers:``) names only layers in ``known`` (closest named)."""
    for name in layers or ():
        if name not in known:
            close = difflib.get_close_matches(name, list(known), n=3)
            raise ConfigError(f"layers: unknown layer {name!r}"
                              + (f"; closest: {', '.join(close)}" if close else "")
                              + f"; layers: {', '.join(known)}")


# -- building ----------------------------------------------------------------------------------

def build_curriculum(spec, budget: Mapping | None = None, task_options: Mapping | None = None,
                     variant: str | None = None):
    """The ``Curriculum`` a config describes (``spec``: the ``curriculum:`` node as plain
    containers), with every non-null ``budget`` entry (generations, population, scenarios)
    set on every layer and ``task_options`` given to every layer's task (a layer's own
    options win). The registry's blocks come from the task packages' block providers
    (``oll.tasks.provided_blocks``; ``task_options.body_type`` picks the robot), after the
    curriculum's own ``task_packages`` (if any) join the task packages. One way to
    build a curriculum, for ``scripts/train.py``, ``scripts/study.py`` and notebooks alike;
    a malformed spec raises ``CurriculumError``."""
    import copy

    from oll.curriculum import Curriculum, CurriculumError
    from oll.tasks import TaskError, provided_blocks

    spec = copy.deepcopy(spec)
    extra = dict(task_options or {})
    blocks = None
    if isinstance(spec, dict) and isinstance(spec.get("layers"), list):
        layers = [x for x in spec["layers"] if isinstance(x, dict)]
        for layer in layers:
            own = layer.get("task_options") or {}
            layer["task_options"] = {**extra, **own} if isinstance(own, dict) else own
        for key, value in (budget or {}).items():
            if value is None:
                continue
            if isinstance(spec.setdefault("layer_defaults", {}), dict):
                spec["layer_defaults"][key] = value
            for layer in layers:
                layer[key] = value
        extra_packages = spec.get("task_packages")
        if isinstance(extra_packages, list) and extra_packages:
            from oll.tasks import set_task_packages, task_packages

            try:  # the curriculum's own task packages, beside the config's
                set_task_packages(list(dict.fromkeys([*task_packages(), *extra_packages])))
            except TaskError as e:
                raise CurriculumError(f"task_packages: {e}") from None
        if isinstance(spec.get("blocks"), dict):
            blocks = provided_blocks(list(spec["blocks"]), body_type=extra.get("body_type", 0))
    return Curriculum.from_dict(spec, blocks=blocks, variant=variant)


RUN_CONFIG = "config_resolved.yaml"


def run_config(run_dir: str) -> dict:
    """The resolved config a ``scripts/train.py`` run wrote into its folder, as plain
    containers; a missing or malformed file raises ``ConfigError`` naming it."""
    import yaml

    path = os.path.join(run_dir, RUN_CONFIG)
    if not os.path.isfile(path):
        raise ConfigError(f"{path} not found (not a run folder of scripts/train.py?)")
    try:
        _, cfg = _read_yaml(path)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ConfigError(f"{path}: unreadable ({type(e).__name__})") from None
    missing = [k for k in ("curriculum", "budget", "task_options", "variant")
               if not isinstance(cfg, dict) or k not in cfg]
    if missing:
        raise ConfigError(f"{path}: no {', '.join(missing)} (not a train.py config)")
    return cfg


def run_curriculum(run_dir: str):
    """(config, Curriculum) of a run folder: the curriculum built from the run's own
    ``config_resolved.yaml`` exactly as ``scripts/train.py`` built it (its task packages,
    budget overrides, task options and variant), so a tool reading a run afterwards (export,
    agent card) measures the layers the run trained. Errors: ``ConfigError`` (the file),
    ``CurriculumError`` (its curriculum), both naming the file."""
    from oll.curriculum import CurriculumError
    from oll.tasks import TaskError, set_task_packages

    cfg = run_config(run_dir)
    path = os.path.join(run_dir, RUN_CONFIG)
    try:
        if cfg.get("task_packages"):
            set_task_packages(list(cfg["task_packages"]))
        cur = build_curriculum(cfg["curriculum"], cfg["budget"], cfg["task_options"],
                               cfg["variant"])
    except (CurriculumError, TaskError) as e:
        raise CurriculumError(f"{path}: {e}") from None
    return cfg, cur
