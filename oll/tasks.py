"""Task registry: a layer names its training task by id; factories build it on demand.

A task is anything with ``evaluate(theta, key) -> (fitness, metrics)`` for ONE full parameter
vector (all scenarios of one candidate inside, averaged), pure and jittable, so the optimiser
can ``vmap`` it over the population. Robot tasks live in ``envs.tasks`` and register
themselves when that package is imported; ``make`` imports it the first time an unknown id
is asked for.
"""
from __future__ import annotations

import dataclasses
import importlib
from typing import Any, Callable

_FACTORIES: dict[str, Callable] = {}
_BLOCK_PROVIDERS: list[Callable] = []
_DEFAULTS: dict[str, Callable[[], dict]] = {}


class TaskError(LookupError):
    """Unknown or unavailable task."""


@dataclasses.dataclass(frozen=True)
class Task:
    name: str
    evaluate: Callable  # (theta, key) -> (fitness scalar, {metric: scalar})
    n_scenarios: int = 1
    info: dict = dataclasses.field(default_factory=dict)


def register(name: str):
    """Decorator: ``@register("walk_goto_target") def make(curriculum, layer, **options)``."""

    def deco(factory):
        if name in _FACTORIES and _FACTORIES[name] is not factory:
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


def register_defaults(name: str):
    """Decorator: ``fn() -> dict`` (JSON-able) of defaults that results depend on without a
    curriculum saying so (e.g. the physics options of ``envs``). They join every run's
    checkpoint identity, so a run is never resumed under different defaults."""

    def deco(fn):
        _DEFAULTS[name] = fn
        return fn

    return deco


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
    return sorted(_FACTORIES)


def _import_providers():
    for mod in ("oll.synthetic", "envs.tasks"):
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as e:
            if e.name not in (mod, mod.split(".")[0]):
                raise


def make(name: str, curriculum: Any, layer: Any, **options) -> Task:
    """Build the task a layer names; unknown ids raise with the list of known ones."""
    if name not in _FACTORIES:
        _import_providers()
    if name not in _FACTORIES:
        raise TaskError(f"task {name!r} (layer {getattr(layer, 'name', '?')!r}) is not "
                        f"implemented; available tasks: {sorted(_FACTORIES)}")
    try:
        return _FACTORIES[name](curriculum, layer, **options)
    except TypeError as e:  # a task_options key the task does not take
        if "unexpected keyword" not in str(e):
            raise
        raise TaskError(f"task {name!r} (layer {getattr(layer, 'name', '?')!r}): {e}; "
                        "check task_options") from e
