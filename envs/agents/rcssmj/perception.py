"""One perception message of the agent port, parsed into a typed ``Perception``.

Units on the wire: angles in degrees, angular rates in deg/s. Here everything is SI:
joint angles in rad, joint and gyro rates in rad/s, vision azimuth / elevation in rad,
distances in m, acceleration in m/s^2 (gravity included: about +9.81 on z at rest).
Joint keys are the server's sensor names (``q_hj1``, ``q_llj4``, ...); a robot table maps
them to actuator names (``envs.agents.rcssmj.robots``).
"""
from __future__ import annotations

import dataclasses
import math

from envs.agents.rcssmj import sexp
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.sexp import head

_D2R = math.pi / 180.0


@dataclasses.dataclass(frozen=True)
class Polar:
    """A seen point from the head camera: distance (m), azimuth and elevation (rad)."""

    distance: float
    azimuth: float
    elevation: float


@dataclasses.dataclass(frozen=True)
class SeenPlayer:
    team: str
    unum: int
    parts: dict[str, Polar]  # e.g. head, lfoot, rfoot markers


@dataclasses.dataclass(frozen=True)
class Perception:
    time: float  # server simulation time (s), ``(time (now t))``
    game_time: float | None = None  # ``(GS (t ...))``
    play_mode: str | None = None
    team_left: str | None = None
    team_right: str | None = None
    score_left: int | None = None
    score_right: int | None = None
    torso_pos: tuple[float, float, float] | None = None  # ground truth, field frame (m)
    torso_quat: tuple[float, float, float, float] | None = None  # (w, x, y, z)
    gyro: tuple[float, float, float] | None = None  # rad/s
    acc: tuple[float, float, float] | None = None  # m/s^2
    joint_pos: dict[str, float] = dataclasses.field(default_factory=dict)  # rad
    joint_vel: dict[str, float] = dataclasses.field(default_factory=dict)  # rad/s
    seen: dict[str, Polar] | None = None  # None: no vision this cycle (every 2nd cycle)
    players: tuple[SeenPlayer, ...] = ()
    heard: tuple[tuple[str, ...], ...] = ()  # raw MIC entries
    unknown: tuple[str, ...] = ()  # tags this parser does not know (kept, not fatal)

    @property
    def torso_height(self) -> float | None:
        return None if self.torso_pos is None else self.torso_pos[2]

    @property
    def up_z(self) -> float | None:
        """World-z component of the torso's z axis: 1 upright, 0 on its side, -1 upside down."""
        if self.torso_quat is None:
            return None
        _, x, y, _ = self.torso_quat
        return 1.0 - 2.0 * (x * x + y * y)


def is_lying(p: Perception, min_up: float = 0.5, min_height: float | None = None) -> bool:
    """True when the torso is tilted more than acos(min_up) (60 deg by default) from vertical,
    or, if ``min_height`` is given, its origin is lower than that (m)."""
    if p.up_z is None:
        raise ProtocolError("perception has no torso orientation (quat): cannot tell lying")
    if p.up_z < min_up:
        return True
    return min_height is not None and p.torso_height is not None and p.torso_height < min_height


def _floats(node: sexp.SExp, start: int, n: int, what: str) -> tuple[float, ...]:
    vals = node[start:start + n]
    if len(vals) != n or not all(isinstance(v, str) for v in vals):
        raise ProtocolError(f"expected {n} numbers in {sexp.to_text(node)[:80]} ({what})")
    try:
        out = tuple(float(v) for v in vals)
    except ValueError:
        raise ProtocolError(f"not a number in {sexp.to_text(node)[:80]} ({what})") from None
    if not all(math.isfinite(v) for v in out):
        raise ProtocolError(f"non-finite number in {sexp.to_text(node)[:80]} ({what})")
    return out


def _sub(node: sexp.SExp, tag: str, n: int) -> tuple[float, ...]:
    c = sexp.child(node, tag)
    if c is None:
        raise ProtocolError(f"({tag} ...) missing in {sexp.to_text(node)[:80]}")
    return _floats(c, 1, n, f"{head(node)} {tag}")


def _name(node: sexp.SExp) -> str:
    c = sexp.child(node, "n")
    if c is None or len(c) < 2 or not isinstance(c[1], str):
        raise ProtocolError(f"(n <name>) missing in {sexp.to_text(node)[:80]}")
    return c[1]


def _polar(node: sexp.SExp) -> Polar:
    d, az, el = _sub(node, "pol", 3)
    return Polar(d, az * _D2R, el * _D2R)


def _vision(node: sexp.SExp) -> tuple[dict[str, Polar], tuple[SeenPlayer, ...]]:
    seen, players = {}, []
    for obj in sexp.children(node):
        tag = head(obj)
        if tag is None:
            raise ProtocolError(f"untagged object in (See ...): {sexp.to_text(obj)[:80]}")
        if tag == "P":
            team = sexp.child(obj, "team")
            unum = sexp.child(obj, "id")
            if team is None or unum is None or len(team) < 2 or len(unum) < 2:
                raise ProtocolError(f"seen player without team/id: {sexp.to_text(obj)[:80]}")
            try:
                num = int(unum[1])
            except ValueError:
                raise ProtocolError(f"seen player id {unum[1]!r} is not an integer") from None
            parts = {head(c): _polar(c) for c in sexp.children(obj)
                     if head(c) not in ("team", "id")}
            players.append(SeenPlayer(team[1], num, parts))
        else:
            seen[tag] = _polar(obj)
    return seen, tuple(players)


def parse_perception(message: str | bytes) -> Perception:
    """Parse one agent-port message; malformed content raises a one-line ``ProtocolError``."""
    exprs = sexp.parse(message)
    if not exprs:
        raise ProtocolError("empty perception message")
    f: dict = {"joint_pos": {}, "joint_vel": {}}
    unknown, heard = [], []
    for e in exprs:
        tag = head(e)
        if tag == "time":
            f["time"] = _sub(e, "now", 1)[0]
        elif tag == "GS":
            for c in sexp.children(e):
                key, val = head(c), (c[1] if len(c) > 1 and isinstance(c[1], str) else None)
                if val is None:
                    continue
                if key == "t":
                    f["game_time"] = _floats(c, 1, 1, "GS t")[0]
                elif key == "pm":
                    f["play_mode"] = val
                elif key == "tl":
                    f["team_left"] = val
                elif key == "tr":
                    f["team_right"] = val
                elif key in ("sl", "sr"):
                    try:
                        f["score_left" if key == "sl" else "score_right"] = int(val)
                    except ValueError:
                        raise ProtocolError(f"score {val!r} in (GS ...) is not an integer"
                                            ) from None
        elif tag == "quat":
            f["torso_quat"] = _sub(e, "q", 4)
        elif tag == "pos":
            f["torso_pos"] = _sub(e, "p", 3)
        elif tag == "GYR":
            f["gyro"] = tuple(v * _D2R for v in _sub(e, "rt", 3))
        elif tag == "ACC":
            f["acc"] = _sub(e, "a", 3)
        elif tag == "HJ":
            name = _name(e)
            f["joint_pos"][name] = _sub(e, "ax", 1)[0] * _D2R
            f["joint_vel"][name] = _sub(e, "vx", 1)[0] * _D2R
        elif tag == "See":
            f["seen"], f["players"] = _vision(e)
        elif tag == "MIC":
            heard.append(tuple(sexp.to_text(c) for c in e[1:]))
        elif tag == "error":
            raise ProtocolError("the server sent (error): it failed to encode this perception")
        elif tag is None:
            raise ProtocolError(f"untagged expression {sexp.to_text(e)[:80]}")
        else:
            unknown.append(tag)
    if "time" not in f:
        raise ProtocolError(f"perception without (time (now t)): {str(message)[:80]!r}")
    return Perception(heard=tuple(heard), unknown=tuple(unknown), **f)
