"""Length-prefixed framing: a 4-byte big-endian length, then that many bytes of UTF-8.

Both directions of the agent and monitor ports use it. ``FrameDecoder`` reassembles
messages from arbitrary chunks (TCP may split or join them); ``send_message`` /
``recv_message`` do the same over a blocking socket.
"""
from __future__ import annotations

import socket
import struct

from envs.agents.rcssmj.errors import ProtocolError

HEADER = struct.Struct(">I")
# the largest message accepted: a full monitor scene graph with 14 robots is about 0.3 MB
MAX_MESSAGE = 16 * 1024 * 1024


def encode(payload: str | bytes) -> bytes:
    """One framed message: the 4-byte big-endian length of the UTF-8 payload, then it."""
    data = payload.encode("utf-8") if isinstance(payload, str) else bytes(payload)
    if len(data) > MAX_MESSAGE:
        raise ProtocolError(f"message of {len(data)} bytes exceeds the {MAX_MESSAGE}-byte limit")
    return HEADER.pack(len(data)) + data


class FrameDecoder:
    """Feed it received bytes; it returns every message completed so far (as bytes)."""

    def __init__(self, max_message: int = MAX_MESSAGE):
        self._buf = bytearray()
        self.max_message = max_message

    def feed(self, chunk: bytes) -> list[bytes]:
        self._buf += chunk
        out = []
        while len(self._buf) >= HEADER.size:
            (n,) = HEADER.unpack_from(self._buf)
            if n > self.max_message:
                raise ProtocolError(
                    f"length prefix announces {n} bytes, over the {self.max_message}-byte limit "
                    f"(prefix bytes {bytes(self._buf[:4]).hex()}): not a framed stream?")
            if len(self._buf) < HEADER.size + n:
                break
            out.append(bytes(self._buf[HEADER.size:HEADER.size + n]))
            del self._buf[:HEADER.size + n]
        return out

    @property
    def pending(self) -> int:
        """Bytes received but not yet part of a complete message."""
        return len(self._buf)


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = bytearray()
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            what = "a message" if not buf else f"{n} bytes (got {len(buf)})"
            raise ConnectionError(f"connection closed by the server while reading {what}")
        buf += chunk
    return bytes(buf)


def recv_message(sock: socket.socket, max_message: int = MAX_MESSAGE) -> bytes:
    """Block for one whole message on ``sock``; ConnectionError when the peer closes."""
    (n,) = HEADER.unpack(_recv_exact(sock, HEADER.size))
    if n > max_message:
        raise ProtocolError(f"length prefix announces {n} bytes, over the {max_message}-byte limit")
    return _recv_exact(sock, n)


def send_message(sock: socket.socket, payload: str | bytes) -> None:
    sock.sendall(encode(payload))


def close_socket(sock: socket.socket) -> None:
    """Shut a connection down both ways (ignoring a peer that already went) and close it."""
    try:
        sock.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass
    sock.close()
