"""Block providers of the T1 curriculum (configs/curriculum/t1.yaml): real defaults, bounds
and scales for the blocks it declares by size.

- skill blocks: every declared T1 task names the blocks it opens and the library skill that
  provides them (``config.skill_blocks()``); the skill's ``PARAM`` lines and ``.params``
  file give names, defaults, bounds and scales, read when the curriculum is built (so a
  changed skill file shows as a size mismatch against the curriculum, not a silent drift);
- the walk block ``t1_walk``: the 27 values of ``envs/walk_params/t1.txt``
  (``envs.walk.walk_param_dict("T1")``) with the Nao's bounds and scales
  (``envs.walk.BOUNDS``) where they are angles, fractions or gains, and twice them where
  they are lengths (mm): the T1's leg (0.558 m hip pitch to sole) is about twice the Nao's,
  and its walk_height of 500 mm lies above the Nao's upper bound of 300.
"""
from __future__ import annotations

import dataclasses

from oll.tasks import declarations, register_blocks

WALK_BLOCKS = ("t1_walk",)
# walk parameters in mm: their Nao bounds and scales are doubled for the T1
LENGTH_PARAMS = ("max_step_size_x", "max_step_size_y", "shift_amount", "walk_height",
                 "step_height", "default_com_pos_x", "max_normal_com_error",
                 "max_acceptable_com_error", "fwd_offset")
LENGTH_FACTOR = 2.0


def skill_blocks_of_tasks() -> dict:
    """{registry block: library skill} over every declared T1 task."""
    out = {}
    for decl in declarations().values():
        cfg = decl.config
        if hasattr(cfg, "skill_blocks"):
            out.update(cfg.skill_blocks())
    return out


@register_blocks
def t1_skill_blocks(names, body_type=0):
    """ParamBlocks for the registry blocks ``names`` that a T1 library skill provides."""
    from envs.skills.compiler import load_skill

    out = {}
    for block, skill in skill_blocks_of_tasks().items():
        if block not in names:
            continue
        sk = load_skill(skill, robot="T1")
        for b in sk.to_blocks(skill):
            target = b.name.replace(skill, block.removesuffix("_pos"), 1)
            if target == block:
                out[block] = dataclasses.replace(b, name=block)
    return out


def walk_spec() -> dict:
    """{name: {default, lower, upper, scale}} of the T1's walk set."""
    from envs import walk

    values = walk.walk_param_dict("T1")
    out = {}
    for k in walk.WALK_PARAM_NAMES:
        lo, hi, sc = walk.BOUNDS[k]
        f = LENGTH_FACTOR if k in LENGTH_PARAMS else 1.0
        out[k] = dict(default=values[k], lower=lo * f, upper=hi * f, scale=sc * f)
    return out


@register_blocks
def t1_walk_blocks(names, body_type=0):
    """The T1's walk block(s) (``WALK_BLOCKS``) from envs/walk_params/t1.txt."""
    from oll.params import ParamBlock

    return {b: ParamBlock.from_dict(b, walk_spec()) for b in WALK_BLOCKS if b in names}
