"""Training tasks of the OLL article (Appendix A), registered with ``oll.tasks``.

Importing this package registers the getup and kick primitive tasks and the provider of
their parameter blocks (the skill library's ``$parameters``), so a curriculum such as
``configs/curriculum/oll2014.yaml`` gets real defaults, bounds and scales for them.
"""
from envs.tasks import skill_tasks  # noqa: F401  (registers the tasks)
from oll.tasks import register_blocks, register_defaults


@register_defaults("envs.physics")
def physics_defaults():
    """The default physics options (envs.nao.model.BuildOptions) every task builds on."""
    import dataclasses

    from envs.nao.model import BuildOptions

    return dataclasses.asdict(BuildOptions())

# registry block -> (library skill providing it, which part)
SKILL_BLOCKS = {
    "getup_front": "getup_front", "getup_back": "getup_back",
    "kickoff_touch": "kickoff_touch", "kickoff_kick": "kickoff_kick",
    "kick_fast": "kick_fast", "kick_long": "kick_long",
    "kick_high": "kick_long", "kick_low": "kick_long",  # seeded from the long kick
}


@register_blocks
def skill_blocks(names, body_type=0):
    """ParamBlocks for the registry block ``names`` that a library skill provides."""
    import dataclasses

    from envs.skills.compiler import library_files, load_skill

    out = {}
    for block, skill in SKILL_BLOCKS.items():
        if block not in names and f"{block}_pos" not in names:
            continue
        try:
            library_files(skill, body_type)
        except (FileNotFoundError, OSError, KeyError, ValueError):
            continue  # skill not written yet: the curriculum's generic block stays
        for b in load_skill(skill, body_type).to_blocks(skill):
            target = b.name.replace(skill, block, 1)
            if target in names:
                out[target] = dataclasses.replace(b, name=target)
    return out
