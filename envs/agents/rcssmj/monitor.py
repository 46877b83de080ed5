"""The monitor port: trainer commands in, the RSMP state stream out.

Commands (any play mode): ``(agent (unum n)(team T)(move x y z theta_deg))`` or ``(move3d x y z
qw qx qy qz)`` (placing also zeroes the robot's joints), ``(ball (pos x y z)[(vel ...)])``,
``(kickOff [Left|Right])``, ``(dropBall)``, ``(playMode <mode>)``.

The stream: ``((RSMP 1 0)((gt 1 0)<time>)((sg 1 0)full|diff <scene graph>)[(ge ...)](gs ...))``
every 2nd cycle. The scene graph nests one ``(nd ...)`` per body and geometry; a ``full``
graph labels the ball body ``DSC(ball)`` and each robot ``DSC(agent <team> <unum>)`` and gives
every transform; a ``diff`` graph has the same nesting without labels and sends a body's
``TRF(SLT m0..m15)`` only when it moved (by more than 0.005 in any element). Bodies under
the world are in world coordinates; ``SLT`` is column-major, translation at 12-14. So the
client finds the labelled nodes' positions in the tree from each full graph and reads them
from the same positions in the diffs. The server writes to this socket from its simulation
loop, so ``MonitorClient`` drains it in a background thread.
"""
from __future__ import annotations

import dataclasses
import math
import socket
import threading
import time
from typing import Self

from envs.agents.rcssmj import sexp
from envs.agents.rcssmj.effectors import _atom, _num
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.framing import close_socket, recv_message, send_message


def _nd(node: sexp.SExp) -> list[sexp.SExp]:
    return [c for c in node if isinstance(c, list) and sexp.head(c) == "nd"]


def _slt(node: sexp.SExp) -> tuple[float, ...] | None:
    c = sexp.child(node, "SLT")
    if c is None:
        return None
    if len(c) != 17:
        raise ProtocolError(f"SLT with {len(c) - 1} numbers, expected 16")
    try:
        return tuple(float(v) for v in c[1:])
    except ValueError:
        raise ProtocolError(f"non-number in {sexp.to_text(c)[:80]}") from None


@dataclasses.dataclass(frozen=True)
class Body:
    """A labelled body's last sent world pose: position (m) and up_z (world z of its z axis)."""

    pos: tuple[float, float, float]
    up_z: float


@dataclasses.dataclass
class MonitorState:
    time: float | None = None  # the stream's global time (s)
    messages: int = 0
    full_graphs: int = 0
    ball: Body | None = None
    agents: dict[tuple[str, int], Body] = dataclasses.field(default_factory=dict)
    play_mode: str | None = None
    play_modes: tuple[str, ...] = ()
    error: str | None = None  # the reader's last error (one line), if it stopped


def _section(msg: sexp.SExp, name: str) -> sexp.SExp | None:
    for c in msg:
        if isinstance(c, list) and c and isinstance(c[0], list) and sexp.head(c[0]) == name:
            return c
    return None


def _find_labels(node: sexp.SExp, path: tuple[int, ...], out: dict) -> None:
    """Paths (indices over nd children from the world node) of DSC-labelled bodies."""
    if "DSC" in node[:2]:
        for label in sexp.children(node):
            if sexp.head(label) == "ball":
                out["ball"] = path
            elif sexp.head(label) == "agent" and len(label) >= 3:
                try:
                    out[(label[1], int(label[2]))] = path
                except ValueError:
                    raise ProtocolError(f"agent label {sexp.to_text(label)}") from None
    for i, c in enumerate(_nd(node)):
        _find_labels(c, path + (i,), out)


def _at(world: sexp.SExp, path: tuple[int, ...]) -> sexp.SExp | None:
    node = world
    for i in path:
        kids = _nd(node)
        if i >= len(kids):
            return None
        node = kids[i]
    return node


class SceneTracker:
    """Feeds on RSMP messages; keeps the ball's and each robot's last world position."""

    def __init__(self):
        self.state = MonitorState()
        self._paths: dict | None = None

    def feed(self, message: str | bytes) -> None:
        exprs = sexp.parse(message)
        if len(exprs) != 1 or not exprs[0] or sexp.head(exprs[0][0]) != "RSMP":
            raise ProtocolError(f"not an RSMP message: {str(message)[:60]!r}")
        msg, st = exprs[0], self.state
        st.messages += 1
        gt = _section(msg, "gt")
        if gt is not None and len(gt) > 1:
            st.time = float(gt[1])
        ge = _section(msg, "ge")
        if ge is not None:
            pm = sexp.child(ge, "play_modes")
            if pm is not None:
                st.play_modes = tuple(pm[1:])
        gs = _section(msg, "gs")
        if gs is not None:
            pm = sexp.child(gs, "play_mode")
            if pm is not None and len(pm) > 1:
                i = int(pm[1])
                st.play_mode = st.play_modes[i] if i < len(st.play_modes) else pm[1]
        sg = _section(msg, "sg")
        if sg is None:
            return
        kind = sg[1] if len(sg) > 1 and isinstance(sg[1], str) else None
        worlds = _nd(sg)
        if kind not in ("full", "diff") or len(worlds) != 1:
            raise ProtocolError(f"scene graph neither full nor diff with one root ({kind!r})")
        world = worlds[0]
        if kind == "full":
            paths: dict = {}
            _find_labels(world, (), paths)
            self._paths = paths
            st.full_graphs += 1
            st.agents = {k: v for k, v in st.agents.items() if k in paths}
        if self._paths is None:
            return  # diffs before the first full graph cannot be placed
        for key, path in self._paths.items():
            label = _at(world, path)
            trf = _nd(label)[0] if label is not None and _nd(label) else None
            m = _slt(trf) if trf is not None else None
            if m is None:
                continue
            body = Body((m[12], m[13], m[14]), m[10])
            if key == "ball":
                st.ball = body
            else:
                st.agents[key] = body


class MonitorClient:
    """Connects to the monitor port, sends trainer commands, tracks the state stream."""

    def __init__(self, host: str = "127.0.0.1", port: int = 60001, timeout: float = 10.0):
        self.host, self.port, self.timeout = host, port, timeout
        self.sock: socket.socket | None = None
        self._tracker = SceneTracker()
        self._lock = threading.Condition()
        self._thread: threading.Thread | None = None
        self._closing = False

    def connect(self) -> MonitorClient:
        self.sock = socket.create_connection((self.host, self.port), timeout=self.timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock.settimeout(None)
        self._thread = threading.Thread(target=self._read, name="rcssmj-monitor", daemon=True)
        self._thread.start()
        return self

    def _read(self) -> None:
        try:
            while not self._closing:
                msg = recv_message(self.sock)
                with self._lock:
                    self._tracker.feed(msg)
                    self._lock.notify_all()
        except (OSError, ConnectionError, ProtocolError) as e:
            with self._lock:
                if not self._closing:
                    self._tracker.state.error = " ".join(str(e).split()) or type(e).__name__
                self._lock.notify_all()

    @property
    def state(self) -> MonitorState:
        with self._lock:
            return dataclasses.replace(self._tracker.state,
                                       agents=dict(self._tracker.state.agents))

    def wait_for(self, predicate, timeout: float = 10.0) -> MonitorState:
        """Block until ``predicate(state)`` holds; TimeoutError (with the state) if not."""
        end = time.monotonic() + timeout
        with self._lock:
            while True:
                st = self._tracker.state
                if predicate(st):
                    return self.state
                if st.error is not None:
                    raise ConnectionError(f"monitor stream stopped: {st.error}")
                left = end - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"monitor condition not met in {timeout} s "
                                       f"(ball {st.ball}, agents {st.agents})")
                self._lock.wait(left)

    def send(self, command: str) -> None:
        sexp.parse(command)  # refuse malformed text before the server sees it
        send_message(self.sock, command)

    def move_agent(self, unum: int, team: str, x: float, y: float, z: float,
                   yaw: float = 0.0, quat: tuple[float, float, float, float] | None = None
                   ) -> None:
        """Place robot ``unum`` of ``team`` (a team name, or Left / Right) with its torso at
        (x, y, z), heading ``yaw`` (rad) or full orientation ``quat`` (w, x, y, z)."""
        vals = (x, y, z, yaw) + (tuple(quat) if quat is not None else ())
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"non-finite placement {vals}")
        where = (f"(move3d {' '.join(_num(v) for v in (x, y, z, *quat))})" if quat is not None
                 else f"(move {_num(x)} {_num(y)} {_num(z)} {_num(math.degrees(yaw))})")
        self.send(f"(agent (unum {int(unum)})(team {_atom('team', team)}){where})")

    def place_ball(self, x: float, y: float, z: float,
                   vel: tuple[float, float, float] | None = None) -> None:
        vals = (x, y, z) + (tuple(vel) if vel is not None else ())
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"non-finite ball placement {vals}")
        v = "" if vel is None else f"(vel {' '.join(_num(c) for c in vel)})"
        self.send(f"(ball (pos {_num(x)} {_num(y)} {_num(z)}){v})")

    def kick_off(self, side: str | None = None) -> None:
        if side not in (None, "Left", "Right"):
            raise ValueError(f"kick-off side {side!r} must be Left, Right or None (random)")
        self.send("(kickOff)" if side is None else f"(kickOff {side})")

    def drop_ball(self) -> None:
        self.send("(dropBall)")

    def close(self) -> None:
        self._closing = True
        if self.sock is not None:
            close_socket(self.sock)
        if self._thread is not None:
            self._thread.join(timeout=5)

    def __enter__(self) -> Self:
        return self.connect() if self.sock is None else self

    def __exit__(self, *exc) -> None:
        self.close()
