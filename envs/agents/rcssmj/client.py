"""The agent client: connect, init, then one full command set per perception (50 Hz).

The server sends a perception every 20 ms cycle (sim time) and, in ``--sync`` /
``--sequential`` mode, waits for one message from each agent before stepping; this loop
answers every perception with every actuator's command, so it runs at 50 Hz of simulated
time in any mode (as fast as the server steps in sequential mode).
"""
from __future__ import annotations

import dataclasses
import socket
import time
from collections.abc import Callable, Mapping
from typing import Self

from envs.agents.rcssmj.effectors import (
    SYN,
    JointCommand,
    check_actuator,
    effector_message,
    init_message,
)
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.framing import close_socket, recv_message, send_message
from envs.agents.rcssmj.perception import Perception, parse_perception
from envs.agents.rcssmj.robots import RobotSpec

# a policy maps a perception to joint targets: actuator -> angle (rad) or JointCommand
Targets = Mapping[str, "float | JointCommand"]
Policy = Callable[[Perception], Targets]


@dataclasses.dataclass
class RunStats:
    cycles: int = 0
    wall_s: float = 0.0
    sim_start: float | None = None
    sim_end: float | None = None

    @property
    def cycles_per_s(self) -> float:
        return self.cycles / self.wall_s if self.wall_s > 0 else float("nan")


class AgentClient:
    """One robot on the agent port. ``targets`` not naming an actuator hold its stand angle."""

    def __init__(self, robot: RobotSpec, host: str = "127.0.0.1", port: int = 60000,
                 team: str = "oll", unum: int = 1, timeout: float = 10.0):
        self.robot, self.host, self.port = robot, host, port
        self.team, self.unum, self.timeout = team, unum, timeout
        self._init = init_message(robot.model, team, unum)  # validates before connecting
        self.sock: socket.socket | None = None
        self.last: Perception | None = None
        self.sent: str | None = None  # the last effector message

    # -- connection -------------------------------------------------------------------
    def connect(self) -> AgentClient:
        try:
            self.sock = socket.create_connection((self.host, self.port), timeout=self.timeout)
        except OSError as e:
            raise ConnectionError(f"cannot connect to the agent port {self.host}:{self.port} "
                                  f"({e.strerror or e}): is rcssservermj running?") from None
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        send_message(self.sock, self._init)
        return self

    def close(self) -> None:
        if self.sock is not None:
            close_socket(self.sock)
            self.sock = None

    def __enter__(self) -> Self:
        return self.connect() if self.sock is None else self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- one cycle ----------------------------------------------------------------------
    def receive(self) -> Perception:
        if self.sock is None:
            raise ConnectionError("not connected")
        try:
            msg = recv_message(self.sock)
        except TimeoutError:
            raise TimeoutError(f"no perception within {self.timeout} s from "
                               f"{self.host}:{self.port}") from None
        self.last = parse_perception(msg)
        return self.last

    def wait_first_perception(self, timeout: float = 60.0) -> Perception:
        """The first perception after init (the server ignores effectors sent before it).

        The server recompiles its world when a robot joins (measured on the loaded 2-core
        machine: 1.8 s for a T1, 7.2 s for a K1 with its meshes), hence the longer
        ``timeout`` here. A server that refused the init (unknown model, full team) closes
        the connection."""
        self.sock.settimeout(timeout)
        try:
            return self.receive()
        except TimeoutError:
            raise TimeoutError(f"no first perception within {timeout} s after {self._init} "
                               f"from {self.host}:{self.port}") from None
        except ConnectionError as e:
            raise ConnectionError(f"server closed the connection after {self._init}: "
                                  f"{e} (unknown robot model or team full?)") from None
        finally:
            if self.sock is not None:
                self.sock.settimeout(self.timeout)

    def commands(self, targets: Targets) -> dict[str, JointCommand]:
        """The full command set: ``targets`` plus the stand angle for actuators it omits."""
        r = self.robot
        for name in targets or {}:
            check_actuator(name, r.actuators)
        out = {}
        for a in r.actuators:
            t = targets.get(a, r.stand[a]) if targets is not None else r.stand[a]
            out[a] = t if isinstance(t, JointCommand) else JointCommand(float(t), r.kp[a], r.kd[a])
        return out

    def send_targets(self, targets: Targets) -> str:
        msg = effector_message(self.commands(targets), self.robot.actuators)
        send_message(self.sock, msg)
        self.sent = msg
        return msg

    def send_syn(self) -> None:
        send_message(self.sock, SYN)

    def step(self, targets: Targets) -> Perception:
        self.send_targets(targets)
        return self.receive()

    # -- the loop -----------------------------------------------------------------------
    def run(self, policy: Policy, cycles: int | None = None,
            on_cycle: Callable[[int, Perception], bool | None] | None = None) -> RunStats:
        """Answer perceptions with ``policy`` for ``cycles`` cycles (None: until the server
        closes). ``on_cycle(k, perception)`` returning True stops the loop early."""
        p = self.last if self.last is not None else self.wait_first_perception()
        st = RunStats(sim_start=p.time, sim_end=p.time)
        t0 = time.perf_counter()
        k = 0
        try:
            while cycles is None or k < cycles:
                p = self.step(policy(p))
                k += 1
                st.sim_end = p.time
                if on_cycle is not None and on_cycle(k, p):
                    break
        except ConnectionError:
            if cycles is not None:
                raise
        finally:
            st.cycles, st.wall_s = k, time.perf_counter() - t0
        return st


__all__ = ["AgentClient", "Policy", "ProtocolError", "RunStats", "Targets"]
