"""Robot tables for the client: actuator names, their joint sensors, stand pose, PD gains.

The protocol layer (framing, sexp, perception, effectors, client, monitor) knows no robot;
everything robot-specific is a ``RobotSpec``. Names and limits are read from the server's
own models (rcsssmj 0.2.1, ``resources/robots/{T1,K1}/robot.xml``): actuator ``<p>e<i>``
drives the joint whose angle arrives as ``q_<p>j<i>``. When ``envs.booster`` (the project's
T1/K1 models) provides these constants, ``robot_spec`` takes names and stand pose from it.

The stand pose and gains below are this client's own (not from the server): a slight knee
bend with level feet, arms hanging (shoulder roll -/+1.3 rad); gains scaled to each joint's
force limit. The live test (tests/test_rcssmj_live.py) checks that T1 stands with them.
"""
from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping

_ACT = re.compile(r"^([a-z]+)e(\d+)$")


def sensor_of(actuator: str) -> str:
    """The perception joint name of an actuator: ``lle4`` -> ``q_llj4``."""
    m = _ACT.match(actuator)
    if not m:
        raise ValueError(f"actuator name {actuator!r} does not follow the '<part>e<i>' pattern")
    return f"q_{m.group(1)}j{m.group(2)}"


@dataclasses.dataclass(frozen=True)
class RobotSpec:
    model: str  # the name sent in (init <model> <team> <unum>)
    actuators: tuple[str, ...]  # server order
    stand: Mapping[str, float]  # rad, one per actuator
    kp: Mapping[str, float]  # Nm/rad
    kd: Mapping[str, float]  # Nm s/rad
    force_limit: Mapping[str, float]  # Nm (the server clamps to it)
    lying_height: float  # torso origin below this (m) counts as lying
    stand_height: float  # torso origin height when standing in ``stand`` (m, measured)

    def __post_init__(self):
        for what in ("stand", "kp", "kd", "force_limit"):
            table = getattr(self, what)
            missing = [a for a in self.actuators if a not in table]
            extra = [k for k in table if k not in self.actuators]
            if missing or extra:
                raise ValueError(f"{self.model} {what}: missing {missing}, unknown {extra}")

    @property
    def sensors(self) -> dict[str, str]:
        """actuator -> perception joint name."""
        return {a: sensor_of(a) for a in self.actuators}

    def joint_angles(self, perception) -> dict[str, float]:
        """The perceived joint angles (rad) keyed by actuator name."""
        sens = self.sensors
        missing = [a for a in self.actuators if sens[a] not in perception.joint_pos]
        if missing:
            raise ValueError(f"perception lacks joints of {self.model}: "
                             f"{', '.join(sens[a] for a in missing)}")
        return {a: perception.joint_pos[sens[a]] for a in self.actuators}


def _limb(prefix: str, values) -> dict[str, float]:
    return {f"{prefix}{i + 1}": float(v) for i, v in enumerate(values)}


# T1 (23 actuators): head yaw/pitch; arms: shoulder pitch, shoulder roll, elbow pitch, elbow
# yaw; waist; legs: hip pitch, hip roll, hip yaw, knee, ankle pitch, ankle roll.
_T1_ORDER = (["he1", "he2"] + [f"lae{i}" for i in range(1, 5)] + [f"rae{i}" for i in range(1, 5)]
             + ["te1"] + [f"lle{i}" for i in range(1, 7)] + [f"rle{i}" for i in range(1, 7)])
_LEG_STAND = (-0.2, 0.0, 0.0, 0.4, -0.2, 0.0)


def _t1() -> RobotSpec:
    stand = {**_limb("he", (0.0, 0.0)), **_limb("lae", (0.2, -1.3, 0.0, -0.3)),
             **_limb("rae", (0.2, 1.3, 0.0, 0.3)), "te1": 0.0,
             **_limb("lle", _LEG_STAND), **_limb("rle", _LEG_STAND)}
    limit = {**_limb("he", (7, 7)), **_limb("lae", (18,) * 4), **_limb("rae", (18,) * 4),
             "te1": 30.0, **_limb("lle", (45, 30, 30, 60, 20, 15)),
             **_limb("rle", (45, 30, 30, 60, 20, 15))}
    kp = {**_limb("he", (10, 10)), **_limb("lae", (40,) * 4), **_limb("rae", (40,) * 4),
          "te1": 100.0, **_limb("lle", (200, 200, 100, 200, 200, 100)),
          **_limb("rle", (200, 200, 100, 200, 200, 100))}
    kd = {a: max(0.5, round(math.sqrt(kp[a]) / 3.0, 2)) for a in _T1_ORDER}
    return RobotSpec("T1", tuple(_T1_ORDER), stand, kp, kd, limit,
                     lying_height=0.3, stand_height=0.66)


# K1 (22 actuators): as T1 without the waist. Names and limits from the server's K1 model;
# its stand pose is T1's leg pose, not yet checked live.
_K1_ORDER = tuple(a for a in _T1_ORDER if a != "te1")


def _k1() -> RobotSpec:
    t1 = _t1()
    limit = {**_limb("he", (6, 6)), **_limb("lae", (14,) * 4), **_limb("rae", (14,) * 4),
             **_limb("lle", (30, 35, 20, 40, 20, 20)), **_limb("rle", (30, 35, 20, 40, 20, 20))}
    pick = {k: {a: getattr(t1, k)[a] for a in _K1_ORDER} for k in ("stand", "kp", "kd")}
    kp = {a: min(pick["kp"][a], 5.0 * limit[a]) for a in _K1_ORDER}
    return RobotSpec("K1", _K1_ORDER, pick["stand"], kp, pick["kd"], limit,
                     lying_height=0.25, stand_height=float("nan"))


ROBOTS = {"T1": _t1, "K1": _k1}


def robot_spec(model: str) -> RobotSpec:
    if model not in ROBOTS:
        raise ValueError(f"unknown robot {model!r}; known: {', '.join(ROBOTS)}")
    return ROBOTS[model]()
