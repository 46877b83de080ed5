"""Task registry: a layer names its training task by id; declarations build it on demand.

A task is anything with ``evaluate(theta, key) -> (fitness, metrics)`` for ONE full parameter
vector (all scenarios of one candidate inside, averaged), pure and jittable, so the optimiser
can ``vmap`` it over the population. Tasks live in *task packages* that register them when
imported: ``TASK_PACKAGES`` by default (the analytic benchmark ``oll.synthetic`` and the
robot's ``envs.tasks``; a default package that is not installed is skipped), or the list
given to ``set_task_packages`` (a training config's ``task_packages``, each one required).
``make`` imports them the first time an unknown id is asked for.

Two ways to register (the registry stays robot-free):

- ``declare(name, default_config, build, failure=...)``: the task is ONE declaration, a frozen
  dataclass of typed defaults (its time window, noise, start distribution, physics, ...) and
  ``build(curriculum, layer, config) -> Task``. A layer's ``task_options`` replace fields of
  the defaults: an unknown field, or a value of the wrong type, is a :class:`TaskOptionError`
  naming the task and its fields. ``resolved_config`` gives the resolved config (defaults
  included) as a flat, JSON-able dict without building anything, for a run's identity.
  ``failure`` is the fitness of a failed trial, which a policy that does nothing must score
  (``tests/test_task_null_policy.py`` checks every declared task).
- ``register(name)`` on a plain factory ``make(curriculum, layer, **options)`` (the analytic
  benchmark); its options are checked against the factory's signature.

A task package may also register a *card* (``register_card``): what a finished run's values
do, measured its own way (``envs``: the agent card, MuJoCo C replays of every behaviour),
written into the run folder by ``write_cards``.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import typing
from collections.abc import Callable, Mapping
from typing import Any

_FACTORIES: dict[str, Callable] = {}
_DECLS: dict[str, TaskDecl] = {}
_BLOCK_PROVIDERS: list[Callable] = []
_LEGACY: dict[str, dict] = {}  # provider -> {option: value before it existed}
_DEFAULTS: dict[str, Callable[[], dict]] = {}
_CARDS: dict[str, Callable] = {}

TASK_PACKAGES = ("oll.synthetic", "envs.tasks")
CARD_MODES = ("none", "quick", "full")
_packages: dict = {"names": TASK_PACKAGES, "required": False}


class TaskError(LookupError):
    """Unknown or unavailable task."""


class TaskOptionError(TaskError, ValueError):
    """A task option the task does not have, or of the wrong type."""


@dataclasses.dataclass(frozen=True)
class Task:
    name: str
    evaluate: Callable  # (theta, key) -> (fitness scalar, {metric: scalar})
    n_scenarios: int = 1
    info: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class TaskDecl:
    """A declared task: typed defaults, the builder, and the fitness of a failed trial."""

    name: str
    config: Any  # a frozen dataclass instance: the defaults
    build: Callable  # (curriculum, layer, config) -> Task
    failure: float | None = None


def declare(name: str, config, build: Callable, failure: float | None = None) -> TaskDecl:
    """Register task ``name``: ``config`` (frozen dataclass of defaults) and ``build``."""
    if not dataclasses.is_dataclass(config) or isinstance(config, type):
        raise TypeError(f"task {name!r}: config must be a dataclass instance")
    decl = TaskDecl(name, config, build, failure)
    old = _DECLS.get(name)
    if (old is not None and old.build is not build) or name in _FACTORIES:
        raise TaskError(f"task {name!r} registered twice")
    _DECLS[name] = decl
    return decl


def register(name: str):
    """Decorator: ``@register("walk_goto_target") def make(curriculum, layer, **options)``."""

    def deco(factory):
        if (name in _FACTORIES and _FACTORIES[name] is not factory) or name in _DECLS:
            raise TaskError(f"task {name!r} registered twice")
        _FACTORIES[name] = factory
        return factory

    return deco


def register_blocks(provider: Callable):
    """Decorator: ``provider(names, **options) -> {block name: ParamBlock}`` supplies real
    blocks (defaults, bounds, scales) for registry blocks a curriculum declares by size."""
    if provider not in _BLOCK_PROVIDERS:
        _BLOCK_PROVIDERS.append(provider)
    return provider


def register_defaults(name: str, legacy: dict | None = None):
    """Decorator: ``fn() -> dict`` (JSON-able) of defaults that results depend on without a
    curriculum saying so (e.g. the physics options of ``envs``). They join every run's
    checkpoint identity, so a run is never resumed under different defaults.

    ``legacy`` ({option: value}) names options added to ``fn``'s dict after runs had been
    recorded without them, each with the value that reproduces the behaviour from before it
    existed: a recorded identity that lacks such an option is read as holding that value
    (``with_legacy_defaults``), so those runs still resume, and only those."""

    def deco(fn):
        _DEFAULTS[name] = fn
        _LEGACY[name] = dict(legacy or {})
        return fn

    return deco


def with_legacy_defaults(identity: dict) -> dict:
    """A recorded run identity with every registered provider's ``legacy`` option values
    filled in where the identity records that provider's defaults but not the option."""
    _import_providers()
    recorded = identity.get("defaults") if isinstance(identity, dict) else None
    if not isinstance(recorded, dict):
        return identity
    filled = dict(recorded)
    for name, legacy in _LEGACY.items():
        if isinstance(filled.get(name), dict) and legacy:
            filled[name] = {**legacy, **filled[name]}
    return dict(identity, defaults=filled)


def register_card(name: str):
    """Decorator: ``fn(curriculum, run_dir, quick: bool, overwrite: bool) -> [paths]``
    writes a card of a completed run into its folder and returns the files it wrote (``[]``
    where the curriculum is none of its package's, or its files exist and ``overwrite`` is
    false)."""

    def deco(fn):
        _CARDS[name] = fn
        return fn

    return deco


def write_cards(curriculum: Any, run_dir: str, mode: str = "quick",
                overwrite: bool = True) -> list[str]:
    """Every registered card of a completed run (``mode``: ``quick``, ``full`` or ``none``);
    the files written."""
    if mode not in CARD_MODES:
        raise ValueError(f"card mode must be one of {CARD_MODES}, got {mode!r}")
    if mode == "none":
        return []
    _import_providers()
    out = []
    for _, fn in sorted(_CARDS.items()):
        out += list(fn(curriculum, run_dir, mode == "quick", overwrite))
    return out


def missing_packages(names) -> list[str]:
    """The names in ``names`` that are no importable module (nothing is imported)."""
    import importlib.util

    out = []
    for name in names:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):  # a missing parent package, or an empty name
            found = False
        if not found:
            out.append(name)
    return out


def set_task_packages(names) -> None:
    """Look tasks, block providers, defaults and cards up in the packages ``names`` (each
    one must be importable) instead of ``TASK_PACKAGES``; ``None`` restores the default.
    Packages imported earlier stay registered: the list says what is imported, not what is
    forgotten."""
    if names is None:
        _packages.update(names=TASK_PACKAGES, required=False)
        return
    if isinstance(names, str) or not all(isinstance(n, str) and n for n in names):
        raise TaskError(f"task packages must be a list of module names, got {names!r}")
    missing = missing_packages(names)
    if missing:
        raise TaskError(f"task package(s) {missing} cannot be imported (no such module)")
    _packages.update(names=tuple(names), required=True)


def task_packages() -> tuple[str, ...]:
    """The packages tasks are looked up in."""
    return _packages["names"]


def result_defaults() -> dict:
    """Every registered provider's defaults, by provider name."""
    _import_providers()
    return {name: fn() for name, fn in sorted(_DEFAULTS.items())}


def provided_blocks(names, **options) -> dict:
    """Real blocks for the given block names from every registered provider."""
    _import_providers()
    out = {}
    for provider in _BLOCK_PROVIDERS:
        out.update(provider(set(names), **options))
    return out


def available() -> list[str]:
    _import_providers()
    return sorted(set(_FACTORIES) | set(_DECLS))


def declaration(name: str) -> TaskDecl:
    """The declaration of task ``name`` (``TaskError`` if it has none)."""
    _lookup(name)
    if name not in _DECLS:
        raise TaskError(f"task {name!r} is a plain factory, not a declaration")
    return _DECLS[name]


def declarations() -> dict[str, TaskDecl]:
    _import_providers()
    return dict(sorted(_DECLS.items()))


def _import_providers():
    for mod in _packages["names"]:
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as e:
            if _packages["required"] or e.name not in (mod, mod.split(".")[0]):
                raise


def _lookup(name, layer=None):
    if name not in _FACTORIES and name not in _DECLS:
        _import_providers()
    if name not in _FACTORIES and name not in _DECLS:
        where = f" (layer {getattr(layer, 'name', '?')!r})" if layer is not None else ""
        raise TaskError(f"task {name!r}{where} is not implemented; available tasks: "
                        f"{available()}")


def _where(name, layer):
    return f"task {name!r}" + (f" (layer {layer.name!r})" if getattr(layer, "name", None)
                               else "")


def configure(name: str, layer=None, **options):
    """The resolved config of declared task ``name``: its defaults with ``options`` replaced
    (types checked and coerced, e.g. ``seconds: 3`` -> 3.0), then the config's own
    ``resolve()`` (if it has one: derived defaults such as the full physics options)."""
    decl = declaration(name)
    cfg = decl.config
    hints = typing.get_type_hints(type(cfg))
    known = [f.name for f in dataclasses.fields(cfg)]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise TaskOptionError(f"{_where(name, layer)}: unknown task option(s) {unknown}; "
                              f"known options: {known} (check task_options)")
    values = {k: _coerce(name, layer, k, hints.get(k, Any), v) for k, v in options.items()}
    cfg = dataclasses.replace(cfg, **values)
    if hasattr(cfg, "resolve"):
        try:
            cfg = cfg.resolve()
        except (ValueError, TypeError, KeyError) as e:
            raise TaskOptionError(f"{_where(name, layer)}: {e}") from e
    return cfg


def _coerce(name, layer, field, typ, v):
    """``v`` as the field's declared type (float, int, bool, str, tuple, dict)."""
    origin = typing.get_origin(typ) or typ
    if origin is typing.Union or type(typ).__name__ == "UnionType":
        return v  # optional / union fields are the config's own business (resolve())
    ok = True
    if typ is float:
        ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        v = float(v) if ok else v
    elif typ is int:
        ok = (isinstance(v, int) and not isinstance(v, bool)) or (
            isinstance(v, float) and v.is_integer())
        v = int(v) if ok else v
    elif typ is bool:
        ok = isinstance(v, bool)
    elif typ is str:
        ok = isinstance(v, str)
    elif origin is tuple:
        ok = isinstance(v, (list, tuple))
        args = typing.get_args(typ)
        if ok and args and args[-1] is not Ellipsis and len(args) != len(v):
            ok = False
        if ok:
            el = [args[0]] * len(v) if len(args) == 2 and args[1] is Ellipsis else list(args)
            v = tuple(_coerce(name, layer, field, t, x) if t is not Any else x
                      for t, x in zip(el or [Any] * len(v), v))
    elif origin in (dict, Mapping):
        ok = isinstance(v, Mapping)
        v = dict(v) if ok else v
    if not ok:
        raise TaskOptionError(f"{_where(name, layer)}: task option {field!r} must be "
                              f"{getattr(typ, '__name__', typ)}, got {v!r}")
    return v


def resolved_config(task_id: str, **options) -> dict:
    """The task's resolved config as a flat, JSON-able dict (defaults included; nested
    mappings flattened to dotted keys such as ``physics.iterations``), cheap: nothing is
    built. For a checkpoint identity: a changed default shows as a changed key. A plain
    factory task (no declaration) gives its explicit options only.

    A config class may name options added after runs were recorded without them in a
    ``LEGACY_OPTIONS`` class attribute ({option: the value that reproduces the behaviour
    from before it existed}); such an option enters only where it differs from that value,
    so those runs still resume, and a run that set it resumes only with it set."""
    _lookup(task_id)
    if task_id in _DECLS:
        cfg = configure(task_id, **options)
        legacy = getattr(type(cfg), "LEGACY_OPTIONS", {})
        tree = {f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)
                if not (f.name in legacy and getattr(cfg, f.name) == legacy[f.name])}
    else:
        _bind(task_id, None, options)
        tree = dict(options)
    return _flat(tree)


def _flat(tree: Mapping, prefix: str = "") -> dict:
    out = {}
    for k, v in sorted(tree.items()):
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flat(v, key + "."))
        else:
            out[key] = _jsonable(v)
    return out


def _jsonable(v):
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return str(getattr(v, "name", v))  # e.g. a CompiledSkill given directly: its name


def _bind(name, layer, options):
    sig = inspect.signature(_FACTORIES[name])
    params = list(sig.parameters.values())[2:]
    known = [p.name for p in params if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]
    unknown = sorted(set(options) - set(known))
    if any(p.kind == p.VAR_KEYWORD for p in params):
        unknown = []
    try:
        if unknown:
            raise TypeError(f"unknown task option(s) {unknown}")
        sig.bind(None, None, **options)
    except TypeError as e:
        raise TaskOptionError(f"{_where(name, layer)}: {e}; known options: {known} "
                              "(check task_options)") from None


def make(name: str, curriculum: Any, layer: Any, **options) -> Task:
    """Build the task a layer names; unknown ids raise with the list of known ones, unknown
    options with the task's known options."""
    _lookup(name, layer)
    if name in _DECLS:
        cfg = configure(name, layer, **options)
        task = _DECLS[name].build(curriculum, layer, cfg)
        info = dict(task.info)
        info.setdefault("config", resolved_config(name, **options))
        return dataclasses.replace(task, info=info)
    _bind(name, layer, options)
    return _FACTORIES[name](curriculum, layer, **options)
