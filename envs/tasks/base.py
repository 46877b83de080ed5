"""The config every robot task declaration extends: body type and physics options.

A task's config is a frozen dataclass of typed defaults (``oll.tasks.declare``); a layer's
``task_options`` replace its fields. ``resolve()`` fills in what the defaults imply, so the
resolved config (``oll.tasks.resolved_config``) says everything a result depends on: here
the complete physics options (``envs.nao.model.BuildOptions`` with the layer's overrides).
"""
from __future__ import annotations

import dataclasses


def physics_defaults() -> dict:
    """The complete default physics options of a task's MJX world (``BuildOptions``')."""
    from envs.nao.model import BuildOptions

    return dataclasses.asdict(BuildOptions())


def resolve_physics(physics) -> dict:
    """The complete physics options: the tasks' defaults (``physics_defaults``) with
    ``physics`` over them; an unknown option is a ``ValueError`` naming the known ones."""
    physics = dict(physics or {})
    defaults = physics_defaults()
    unknown = sorted(set(physics) - set(defaults))
    if unknown:
        raise ValueError(f"unknown physics option(s) {unknown}; known: {sorted(defaults)}")
    for key, value in physics.items():
        check_option_type(key, value, defaults[key])
    return {**defaults, **physics}


def check_option_type(key, value, default):
    """A physics option must have its default's type (a float option takes an int too; a
    default of None takes anything): the string "false" for a bool option would read as
    true. A ``ValueError`` naming the option otherwise."""
    if default is None:
        return
    want = type(default)
    accepted = {bool: (bool,), int: (int,), float: (int, float), list: (list, tuple),
                tuple: (list, tuple)}.get(want, (want,))
    ok = isinstance(value, accepted) and (want is bool or not isinstance(value, bool))
    if not ok:
        raise ValueError(f"physics option {key}={value!r} must be {want.__name__} "
                         f"(default {default!r})")


@dataclasses.dataclass(frozen=True)
class RobotTaskConfig:
    body_type: int = 0  # SimSpark Nao type 0-4
    physics: dict = dataclasses.field(default_factory=dict)  # BuildOptions overrides

    def resolve(self):
        if self.body_type not in range(5):
            raise ValueError(f"body_type must be 0-4, got {self.body_type}")
        return dataclasses.replace(self, physics=resolve_physics(self.physics))
