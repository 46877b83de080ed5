"""Block providers: real defaults, bounds and scales for the registry blocks a curriculum
declares only by size (``configs/curriculum/oll2014.yaml``).

- skill blocks: every declared task names the blocks it opens and the library skill that
  provides them (``config.blocks()``); the skill's ``$parameters`` give the values. A kick's
  ``x_offset`` upper bound is capped at ``kick.MAX_X_OFFSET`` (a nominal start any closer
  would overlap the ball; beam noise is handled by the start sampler's push-back).
- walk blocks: the curriculum's walk parameter sets get ``envs.walk``'s hand-tuned values,
  bounds and scales (27 parameters, the article's count for every body type);
- the ``approach`` block: the approach controller's 7 parameters (``APPROACH_SPEC``).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from oll.tasks import declarations, register_blocks

# curriculum walk block -> walk parameter set of envs/walk_params
WALK_BLOCKS = {"walk_goto": "default", "walk_sprint": "sprint",
               "walk_dribble": "positioning", "walk_approach": "approach"}


def skill_blocks_of_tasks() -> dict:
    """{registry block: library skill} over every declared task."""
    out = {}
    for decl in declarations().values():
        cfg = decl.config
        if hasattr(cfg, "blocks"):
            out.update(cfg.resolve().blocks())
    return out


@register_blocks
def skill_blocks(names, body_type=0):
    """ParamBlocks for the registry block ``names`` that a library skill provides."""
    from envs.skills.compiler import library_files, load_skill
    from envs.tasks.kick import MAX_X_OFFSET

    out = {}
    for block, skill in skill_blocks_of_tasks().items():
        if block not in names:
            continue
        try:
            library_files(skill, body_type)
        except (FileNotFoundError, OSError, KeyError, ValueError):
            continue  # skill not written yet: the curriculum's generic block stays
        base = block.removesuffix("_pos")
        for b in load_skill(skill, body_type).to_blocks(skill):
            target = b.name.replace(skill, base, 1)
            if target != block:
                continue
            if target.endswith("_pos") and "x_offset" in b.names:
                upper = np.array(b.upper, np.float64)
                i = b.names.index("x_offset")
                upper[i] = min(upper[i], MAX_X_OFFSET)
                b = dataclasses.replace(b, upper=upper)
            out[target] = dataclasses.replace(b, name=target)
    return out


@register_blocks
def walk_blocks(names, body_type=0):
    """ParamBlocks of the curriculum's walk sets (``WALK_BLOCKS``) from ``envs.walk``."""
    from envs import walk
    from oll.params import ParamBlock

    out = {}
    for block, which in WALK_BLOCKS.items():
        if block in names:
            spec = walk.walk_param_spec(body_type, which)
            out[block] = ParamBlock.from_dict(block, {k: spec[k] for k in walk.WALK_PARAM_NAMES})
    return out


# The approach behaviour's parameters (facts 1.4: the release's defaults; bounds are ours,
# wide enough for its learned type-0 values). name: (default, lower, upper, scale)
APPROACH_SPEC = {
    "turn_dist": (0.25, 0.0, 1.0, 0.05),
    "buff": (0.05, 0.0, 0.2, 0.01),
    "est_vel_correction": (0.05, -0.5, 0.5, 0.03),
    "nav_ball_collision": (0.25, 0.1, 0.6, 0.03),
    "nav_ball_angle": (40.0, 5.0, 90.0, 5.0),  # deg
    "max_decel_x": (0.5, 0.05, 3.0, 0.1),
    "max_decel_y": (0.5, 0.05, 3.0, 0.1),
}


@register_blocks
def approach_block(names, body_type=0):
    """The curriculum's ``approach`` block: the approach controller's 7 parameters
    (``envs.tasks.walking.approach_command``) with real defaults, bounds and scales."""
    from envs.tasks.walking import APPROACH_PARAMS
    from oll.params import ParamBlock

    if "approach" not in names:
        return {}
    spec = {k: dict(zip(("default", "lower", "upper", "scale"), APPROACH_SPEC[k]))
            for k in APPROACH_PARAMS}
    return {"approach": ParamBlock.from_dict("approach", spec)}
