"""S-expressions as the server writes them: ``(name atom (child ...) ...)``, atoms as strings.

``parse`` turns a message (a run of top-level expressions) into nested Python lists;
malformed text raises ``ProtocolError`` with the character position.
"""
from __future__ import annotations

import re

from envs.agents.rcssmj.errors import ProtocolError

_TOKEN = re.compile(r"\(|\)|[^\s()]+")

SExp = list  # list[str | SExp]


def _snippet(text: str, at: int) -> str:
    return repr(text[max(0, at - 20):at + 20])


def parse(text: str | bytes) -> list[SExp]:
    """The top-level expressions of ``text`` as nested lists of strings."""
    if isinstance(text, (bytes, bytearray)):
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as e:
            raise ProtocolError(f"message is not UTF-8 (byte 0x{text[e.start]:02x} at {e.start})"
                                ) from None
    top: list[SExp] = []
    stack: list[tuple[SExp, int]] = []
    for m in _TOKEN.finditer(text):
        tok, at = m.group(), m.start()
        if tok == "(":
            node: SExp = []
            (stack[-1][0] if stack else top).append(node)
            stack.append((node, at))
        elif tok == ")":
            if not stack:
                raise ProtocolError(f"unexpected ')' at char {at} near {_snippet(text, at)}")
            stack.pop()
        elif not stack:
            raise ProtocolError(f"atom {tok[:30]!r} outside any expression at char {at}")
        else:
            stack[-1][0].append(tok)
    if stack:
        at = stack[-1][1]
        raise ProtocolError(f"'(' at char {at} is never closed near {_snippet(text, at)} "
                            f"(message of {len(text)} chars)")
    return top


def head(node: SExp) -> str | None:
    """The first atom of an expression (its tag), or None."""
    return node[0] if node and isinstance(node[0], str) else None


def children(node: SExp, tag: str | None = None) -> list[SExp]:
    """The sub-expressions of ``node`` (those tagged ``tag`` if given)."""
    return [c for c in node if isinstance(c, list) and (tag is None or head(c) == tag)]


def child(node: SExp, tag: str) -> SExp | None:
    for c in node:
        if isinstance(c, list) and head(c) == tag:
            return c
    return None


def to_text(node: SExp | str) -> str:
    """Back to text (for messages and error context)."""
    if isinstance(node, str):
        return node
    return "(" + " ".join(to_text(c) for c in node) + ")"
