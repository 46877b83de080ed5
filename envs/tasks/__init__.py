"""Training tasks of the OLL article (Appendix A), declared with ``oll.tasks``.

One module per task family, each task one declaration (a frozen config of typed defaults,
its builder, its fitness): ``getup`` (GetUp_Front/Back_Primitive), ``kick`` (the six kick
primitives), ``goto`` (Walk_GoToTarget, Walk_Sprint on a walk course), ``dribble``
(Walk_PositionToDribble), ``approach`` (Walk_ApproachToKick), ``kick_behavior`` (the four
kick behaviours: approach, then kick), ``getup_behavior`` (the two getup behaviours: get
up, then walk), ``kickoff`` (KickOff_Kick_Behavior: two robots, a touch, then the kick).
Shared: ``base`` (body type, physics options), ``starts`` (start samplers),
``measure`` (every trial measurement, also used by the MuJoCo C replays), ``fitness``
(Appendix A's formulas), ``common`` (world, policy, recorder, batched evaluation),
``course`` (the walk-course format and score), ``walking`` (the walking agent:
walk engine, walk-set switching, getups after a fall), ``blocks`` (real defaults, bounds and scales of the curriculum's skill and walk blocks).
"""
from envs.tasks import (  # noqa: F401  (registers tasks and providers)
    approach, blocks, dribble, getup, getup_behavior, goto, kick, kick_behavior, kickoff)
from oll.tasks import register_card, register_defaults


@register_defaults("envs.physics", legacy={"sole_spheres": False})
def physics_defaults():
    """The default physics options (envs.nao.model.BuildOptions) every task builds on.
    ``sole_spheres`` came later; runs recorded before it had the box soles (false)."""
    from envs.tasks.base import physics_defaults as defaults

    return defaults()


@register_card("envs.agent_card")
def agent_card_of_run(curriculum, run_dir, quick, overwrite):
    """The agent card of a completed run of the Nao's tasks (``envs.agent_card``)."""
    from envs.agent_card import write_run_card

    return write_run_card(curriculum, run_dir, quick, overwrite)
