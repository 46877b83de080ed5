"""Robot tables for the client: actuator names, their joint sensors, stand pose, PD gains.

The protocol layer (framing, sexp, perception, effectors, client, monitor) knows no robot;
everything robot-specific is a ``RobotSpec``, built here from ``envs.booster.constants``
(the project's T1/K1 facts, read from the server's robot.xml). Actuator ``<p>e<i>`` drives
the joint whose angle arrives as ``q_<p>j<i>`` (rcsssmj 0.2.1's sensor names).
"""
from __future__ import annotations

import dataclasses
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


# The robot facts come from envs.booster (the project's T1/K1 models, read from the server's
# robot.xml and tested against it): actuator order, force limits, and its stand pose and
# gains (tests/test_rcssmj_live.py shows T1 standing with them on the live server).
# lying_height / stand_height are this client's: the torso origin (the server's torso_pos)
# lies at about 0.01-0.14 m on the ground and stands at 0.656 m (T1) and 0.542 m (K1), both
# measured live.
_HEIGHTS = {"T1": (0.3, 0.656), "K1": (0.25, 0.542)}


def _from_booster(model: str) -> RobotSpec:
    from envs.booster import constants as c

    acts = tuple(c.actuators(model))
    kp, kd = c.stand_gains(model)

    def table(values):
        return {a: float(v) for a, v in zip(acts, values, strict=True)}

    lying, standing = _HEIGHTS[model]
    return RobotSpec(model, acts, table(c.stand_pose(model)), table(kp), table(kd),
                     table(c.force_limits(model)), lying_height=lying, stand_height=standing)


ROBOTS = ("T1", "K1")


def robot_spec(model: str) -> RobotSpec:
    if model not in ROBOTS:
        raise ValueError(f"unknown robot {model!r}; known: {', '.join(ROBOTS)}")
    return _from_booster(model)
