"""Joint tables: what a skill file's effector names mean on one robot.

A :class:`JointTable` is everything the language, compiler and engine need to know about a
robot: its effector names in the engine's joint order (so ``index[name]`` is the column of a
keyframe table), the joint limits targets are clipped to, the limb groups ``reset`` knows
and the pose it returns them to, and which effectors swap and change sign under
``REFLECTSKILL``. The same parser, compiler and engine then serve every robot.

- ``NAO`` (the default everywhere): effectors ``EFF_H1 .. EFF_RL7`` in the order of
  envs.nao.constants.JOINT_NAMES_TOES, limits from envs.nao.constants, the 2014 release's
  reset pose. Its numbers are the ones the compiler and engine always used.
- ``booster_table("T1" | "K1")``: the effector names are the server's actuator names
  (``he1 he2 lae1-4 rae1-4 [te1] lle1-6 rle1-6``, the names an agent sends on the wire) in
  the server's actuator order, limits from envs.booster.constants.joint_ranges, ``reset``
  returns to our stand pose (envs.booster.constants.stand_pose). Groups: HEAD, ARM_LEFT,
  ARM_RIGHT, LEG_LEFT, LEG_RIGHT and, on the T1, WAIST. Mirroring swaps the leading l/r
  and negates the joints whose hinge axis is not a mirror image of its partner's: yaw and
  roll joints (he1, te1, *ae2, *ae4, *le2, *le3, *le6); tests/test_booster_skills.py checks
  that rule against the models' axes.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class JointTable:
    name: str
    effectors: tuple  # effector names, engine joint order
    joints: tuple  # model / perceptor joint names, same order
    lower: tuple  # rad, same order
    upper: tuple
    groups: dict  # limb group -> effector names
    mirror: dict  # effector -> its mirror image (itself where it has none)
    negated: frozenset  # effectors whose value changes sign on mirroring
    initial_deg: dict  # the pose `reset` returns a group to, degrees
    n_default: int  # joints the engine drives when not told (the Nao's 22 hinges)
    hint: str  # how an error message names the effectors
    index: dict = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "index", {e: i for i, e in enumerate(self.effectors)})

    @property
    def n(self) -> int:
        return len(self.effectors)

    def limits(self, n: int | None = None):
        """(lower, upper) rad as float64 arrays of the first n joints (all if None)."""
        n = self.n if n is None else n
        return np.asarray(self.lower[:n], np.float64), np.asarray(self.upper[:n], np.float64)

    def initial_pose(self) -> np.ndarray:
        """The reset pose in rad, engine order."""
        return np.array([self.initial_deg[e] for e in self.effectors]) * (math.pi / 180.0)


# ----------------------------------------------------------------------------------------
# The Nao (every body type shares names and ranges; types 0-3 use the first 22 joints)
# ----------------------------------------------------------------------------------------

_NAO_ORDER = tuple(
    ["EFF_H1", "EFF_H2"]
    + [f"EFF_LA{i}" for i in range(1, 5)]
    + [f"EFF_RA{i}" for i in range(1, 5)]
    + [f"EFF_LL{i}" for i in range(1, 7)]
    + [f"EFF_RL{i}" for i in range(1, 7)]
    + ["EFF_LL7", "EFF_RL7"]
)
# effector -> perceptor / model joint name
NAO_JOINT_OF = {
    "EFF_H1": "hj1", "EFF_H2": "hj2",
    **{f"EFF_LA{i}": f"laj{i}" for i in range(1, 5)},
    **{f"EFF_RA{i}": f"raj{i}" for i in range(1, 5)},
    **{f"EFF_LL{i}": f"llj{i}" for i in range(1, 8)},
    **{f"EFF_RL{i}": f"rlj{i}" for i in range(1, 8)},
}
NAO_GROUPS = {
    "HEAD": ("EFF_H1", "EFF_H2"),
    "ARM_LEFT": tuple(f"EFF_LA{i}" for i in range(1, 5)),
    "ARM_RIGHT": tuple(f"EFF_RA{i}" for i in range(1, 5)),
    "LEG_LEFT": tuple(f"EFF_LL{i}" for i in range(1, 8)),
    "LEG_RIGHT": tuple(f"EFF_RL{i}" for i in range(1, 8)),
}
# Mirroring: left <-> right, and these joints change sign (shoulder roll, elbow yaw and
# roll, hip roll, ankle roll), as in the original release. Hip yaw-pitch keeps its sign: the
# two hip axes are already mirror images in the model. Head joints are left as they are.
NAO_NEGATED = frozenset(
    {f"EFF_{s}{i}" for s in ("LA", "RA") for i in (2, 3, 4)}
    | {f"EFF_{s}{i}" for s in ("LL", "RL") for i in (2, 6)}
)
# The pose `reset` returns a limb group to (degrees): the release's documented reset pose.
NAO_INITIAL_DEG = {
    "EFF_H1": 0.0, "EFF_H2": -45.0,
    "EFF_LA1": -50.0, "EFF_LA2": 30.0, "EFF_LA3": 0.0, "EFF_LA4": -50.0,
    "EFF_RA1": -50.0, "EFF_RA2": -30.0, "EFF_RA3": 0.0, "EFF_RA4": 50.0,
    "EFF_LL1": 0.0, "EFF_LL2": 6.0, "EFF_LL3": 18.0, "EFF_LL4": -30.0, "EFF_LL5": 18.0,
    "EFF_LL6": -6.0,
    "EFF_RL1": 0.0, "EFF_RL2": -6.0, "EFF_RL3": 18.0, "EFF_RL4": -30.0, "EFF_RL5": 18.0,
    "EFF_RL6": 6.0,
    "EFF_LL7": 0.0, "EFF_RL7": 0.0,
}


def _side_mirror(names, left: str, right: str) -> dict:
    """name -> name with a leading `left` prefix swapped for `right` and back."""
    out = {}
    for e in names:
        if e.startswith(left):
            out[e] = right + e[len(left):]
        elif e.startswith(right):
            out[e] = left + e[len(right):]
        else:
            out[e] = e
    return out


def _nao() -> JointTable:
    from envs.nao.constants import JOINT_RANGES_DEG

    joints = tuple(NAO_JOINT_OF[e] for e in _NAO_ORDER)
    rng = np.deg2rad(np.array([JOINT_RANGES_DEG[j] for j in joints], np.float64))
    return JointTable(
        name="NAO", effectors=_NAO_ORDER, joints=joints,
        lower=tuple(rng[:, 0]), upper=tuple(rng[:, 1]), groups=NAO_GROUPS,
        mirror=_side_mirror(_NAO_ORDER, "EFF_L", "EFF_R"), negated=NAO_NEGATED,
        initial_deg=NAO_INITIAL_DEG, n_default=22, hint="EFF_H1, EFF_LA1 ... EFF_RL7",
    )


NAO = _nao()

# ----------------------------------------------------------------------------------------
# The Booster T1 and K1 of the league's MuJoCo server
# ----------------------------------------------------------------------------------------

# side-free actuator names whose value changes sign on mirroring: yaw and roll axes
BOOSTER_NEGATED = ("he1", "te1", "ae2", "ae4", "le2", "le3", "le6")


@functools.cache
def booster_table(robot: str) -> JointTable:
    """The joint table of the Booster T1 or K1 (see the module docstring)."""
    from envs.booster import constants as BC

    acts = BC.actuators(robot)
    rng = BC.joint_ranges(robot)
    stand = np.degrees(BC.stand_pose(robot))
    groups = {"HEAD": BC.HEAD, "ARM_LEFT": BC.LEFT_ARM, "ARM_RIGHT": BC.RIGHT_ARM,
              "LEG_LEFT": BC.LEFT_LEG, "LEG_RIGHT": BC.RIGHT_LEG}
    if "te1" in acts:
        groups["WAIST"] = BC.WAIST
    negated = frozenset(a for a in acts if a in BOOSTER_NEGATED or a[1:] in BOOSTER_NEGATED)
    return JointTable(
        name=robot, effectors=acts, joints=BC.joints(robot),
        lower=tuple(rng[:, 0]), upper=tuple(rng[:, 1]), groups=groups,
        mirror=_side_mirror(acts, "l", "r"), negated=negated,
        initial_deg=dict(zip(acts, stand.tolist())), n_default=len(acts),
        hint=f"{acts[0]}, {acts[1]}, lae1 ... rle6 of the {robot}",
    )


def table_for(robot: str | None) -> JointTable:
    """NAO for None or "NAO", else the Booster table of that robot."""
    if robot is None or robot.upper() == "NAO":
        return NAO
    return booster_table(robot.upper())
