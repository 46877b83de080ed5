"""Names of a Nao's collider geoms, per contact set, and of robots in a multi-robot world.

Shared by the robot (``envs.nao.model``, which names its geoms) and the world
(``envs.field``, which pairs them with the floor, the ball and each other); a module of its
own so neither of those has to import the other for them.
"""
from __future__ import annotations

# Names of the collider geoms of one robot (without prefix), per contact set.
COLLIDERS_FULL = (
    "torso", "neck", "head", "l_upperarm", "l_lowerarm", "r_upperarm", "r_lowerarm",
    "l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank", "r_foot",
)
COLLIDERS_LEGS = ("torso", "head", "l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank", "r_foot")
COLLIDERS_FEET = ("l_foot", "r_foot")
BALL_LEGS = ("l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank", "r_foot")


# The sole boxes; with BuildOptions.sole_spheres each touches the floor by its spheres.
SOLE_BOXES = ("l_foot", "r_foot", "l_toe", "r_toe")


def sole_sphere_names(tree) -> dict:
    """{sole box geom name: [its sphere geom names]} of the ``<box>_sole<i>`` geoms found in
    an MJCF element ``tree`` (envs.nao.model adds them with ``sole_spheres``)."""
    out: dict = {}
    for g in tree.iter("geom"):
        box, sep, i = g.get("name", "").rpartition("_sole")
        if sep and i.isdigit():
            out.setdefault(box, []).append(g.get("name"))
    return out


def robot_colliders(body_type: int, which: str) -> tuple:
    """The collider geoms of contact set ``which`` (``full``, ``legs``, ``feet``,
    ``ball_legs``) of a robot of ``body_type`` (type 4 adds its toes)."""
    base = {"full": COLLIDERS_FULL, "legs": COLLIDERS_LEGS, "feet": COLLIDERS_FEET,
            "ball_legs": BALL_LEGS}[which]
    if body_type == 4:
        base = base + ("l_toe", "r_toe")
    return base


def robot_prefix(i: int, n_robots: int) -> str:
    """Name prefix of robot i: '' for a single robot, 'r{i}_' otherwise."""
    return "" if n_robots == 1 else f"r{i}_"
