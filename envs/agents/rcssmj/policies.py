"""What the client can play today: hold a pose (the stand), optionally from a param file.

No T1/K1 walk, getup or kick exists in this repository yet (the learned skills are the
SimSpark Nao's), so the only skill is ``stand``. A learned stand is a parameter file
``<params>/<model>_stand.txt`` in the project's ``name<TAB>value`` format (``oll.params``):
``<actuator>`` lines set stand angles (rad), ``kp.<actuator>`` / ``kd.<actuator>`` gains.
"""
from __future__ import annotations

import dataclasses
import os

from envs.agents.rcssmj.effectors import JointCommand
from envs.agents.rcssmj.robots import RobotSpec

SKILLS = ("stand",)


@dataclasses.dataclass(frozen=True)
class HoldPose:
    """Policy: the same joint command every cycle."""

    commands: dict[str, JointCommand]
    source: str

    def __call__(self, perception) -> dict[str, JointCommand]:
        return self.commands


def stand_policy(robot: RobotSpec) -> HoldPose:
    return HoldPose({a: JointCommand(robot.stand[a], robot.kp[a], robot.kd[a])
                     for a in robot.actuators}, source=f"built-in {robot.model} stand pose")


def stand_from_file(robot: RobotSpec, path: str) -> HoldPose:
    from oll.params import ParamError, read_param_lines  # the one reader of the format

    q, kp, kd = dict(robot.stand), dict(robot.kp), dict(robot.kd)
    tables = {"": q, "kp.": kp, "kd.": kd}
    for line in read_param_lines(path):
        prefix, _, act = line.name.rpartition(".")
        table = tables.get(prefix + "." if prefix else "")
        if table is None or act not in robot.actuators:
            raise ParamError(f"{line.name!r} is not '<actuator>', 'kp.<actuator>' or "
                             f"'kd.<actuator>' of {robot.model}", line.file, line.line, line.col)
        table[act] = line.value
    return HoldPose({a: JointCommand(q[a], kp[a], kd[a]) for a in robot.actuators},
                    source=path)


def load_policy(robot: RobotSpec, params_dir: str | None) -> HoldPose:
    """The learned stand if ``params_dir`` holds ``<model>_stand.txt``, else the built-in."""
    if params_dir:
        if not os.path.isdir(params_dir):
            raise FileNotFoundError(f"--params {params_dir!r} is not a directory")
        path = os.path.join(params_dir, f"{robot.model}_stand.txt")
        if os.path.exists(path):
            return stand_from_file(robot, path)
    return stand_policy(robot)
