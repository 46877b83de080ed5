"""The config every robot task declaration extends: body type and physics options.

A task's config is a frozen dataclass of typed defaults (``oll.tasks.declare``); a layer's
``task_options`` replace its fields. ``resolve()`` fills in what the defaults imply, so the
resolved config (``oll.tasks.resolved_config``) says everything a result depends on: here
the complete physics options (``envs.nao.model.BuildOptions`` with the layer's overrides).
"""
from __future__ import annotations

import dataclasses


def resolve_physics(physics) -> dict:
    """The complete physics options: ``BuildOptions`` defaults with ``physics`` over them;
    an unknown option is a ``ValueError`` naming the known ones."""
    from envs.nao.model import BuildOptions

    physics = dict(physics or {})
    known = {f.name for f in dataclasses.fields(BuildOptions)}
    unknown = sorted(set(physics) - known)
    if unknown:
        raise ValueError(f"unknown physics option(s) {unknown}; known: {sorted(known)}")
    return {**dataclasses.asdict(BuildOptions()), **physics}


@dataclasses.dataclass(frozen=True)
class RobotTaskConfig:
    body_type: int = 0  # SimSpark Nao type 0-4
    physics: dict = dataclasses.field(default_factory=dict)  # BuildOptions overrides

    def resolve(self):
        if self.body_type not in range(5):
            raise ValueError(f"body_type must be 0-4, got {self.body_type}")
        return dataclasses.replace(self, physics=resolve_physics(self.physics))
