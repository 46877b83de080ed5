"""Agent-port messages the client sends, built from SI values and checked before sending.

Joint effector: ``(<actuator> <q_deg> <dq_deg/s> <kp> <kd> <tau>)``; the server applies
``kp (q - q_cur) + kd (dq - dq_cur) + tau`` (kp in Nm/rad, kd in Nm s/rad) every 5 ms
substep. An unknown actuator name crashes rcsssmj 0.2.1 (KeyError in its simulation
loop), so every name is checked against the robot's list here and refused with ValueError.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import re
from collections.abc import Collection, Mapping

_R2D = 180.0 / math.pi
_ATOM = re.compile(r"^[^\s()]+$")
SYN = "(syn)"


@dataclasses.dataclass(frozen=True)
class JointCommand:
    q: float  # target angle, rad
    kp: float  # Nm/rad
    kd: float  # Nm s/rad
    dq: float = 0.0  # target velocity, rad/s
    tau: float = 0.0  # feed-forward torque, Nm


def _num(x: float) -> str:
    s = f"{x:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def check_actuator(name: str, actuators: Collection[str]) -> None:
    if name not in actuators:
        close = difflib.get_close_matches(str(name), list(actuators), n=3, cutoff=0.5)
        hint = f"; closest: {', '.join(close)}" if close else ""
        raise ValueError(f"unknown actuator {name!r} (the server would crash on it){hint}")


def joint_effector(name: str, cmd: JointCommand, actuators: Collection[str]) -> str:
    check_actuator(name, actuators)
    for k in ("q", "dq", "kp", "kd", "tau"):
        v = getattr(cmd, k)
        try:
            ok = not isinstance(v, (str, bytes)) and math.isfinite(float(v))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"actuator {name}: {k}={v!r} is not a finite number")
    if cmd.kp < 0 or cmd.kd < 0:
        raise ValueError(f"actuator {name}: gains must be >= 0 (kp={cmd.kp}, kd={cmd.kd})")
    return (f"({name} {_num(cmd.q * _R2D)} {_num(cmd.dq * _R2D)} {_num(cmd.kp)} "
            f"{_num(cmd.kd)} {_num(cmd.tau)})")


def effector_message(commands: Mapping[str, JointCommand], actuators: Collection[str],
                     require_all: bool = True) -> str:
    """All joint effectors of one cycle in one message (``actuators`` order when a sequence).

    Every name must be one of ``actuators``; with ``require_all`` every actuator must have a
    command (the server resets gains when agents join or leave, so the full set goes out
    every cycle)."""
    for name in commands:
        check_actuator(name, actuators)
    if require_all:
        missing = [a for a in actuators if a not in commands]
        if missing:
            raise ValueError(f"no command for actuators {', '.join(missing)} "
                             "(the full set is sent every cycle)")
    order = [a for a in actuators if a in commands]
    return "".join(joint_effector(a, commands[a], actuators) for a in order)


def _atom(what: str, value: str) -> str:
    if not isinstance(value, str) or not _ATOM.match(value):
        raise ValueError(f"{what} {value!r} must be one word without spaces or parentheses")
    return value


def init_message(model: str, team: str, unum: int) -> str:
    """``(init <model> <team> <unum>)``, the first message of an agent connection."""
    if isinstance(unum, bool) or not isinstance(unum, int) or not 1 <= unum <= 99:
        raise ValueError(f"player number {unum!r} must be an integer 1-99")
    return f"(init {_atom('robot model', model)} {_atom('team name', team)} {unum})"


def beam_message(x: float, y: float, yaw: float) -> str:
    """``(beam x y theta_deg)``: only honoured before kick-off and after goals."""
    for k, v in (("x", x), ("y", y), ("yaw", yaw)):
        if not math.isfinite(v):
            raise ValueError(f"beam {k}={v!r} is not finite")
    return f"(beam {_num(x)} {_num(y)} {_num(yaw * _R2D)})"
