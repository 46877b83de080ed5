"""Starting rcssservermj for tests and local play: its own venv, free ports, clean stop.

rcsssmj 0.2.1 pins mujoco==3.5.0 while this project pins another MuJoCo, so the server
lives in a separate virtual environment (``ensure_server_venv``), never beside the
project's packages.
"""
from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from typing import Self

from envs.agents.rcssmj.framing import recv_message

RCSSSMJ = "rcsssmj==0.2.1"


def _exe(venv: str) -> str:
    return os.path.join(venv, "bin", "rcssservermj")


@contextlib.contextmanager
def _locked(path: str):
    import fcntl

    with open(path, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def ensure_server_venv(venv: str, requirement: str = RCSSSMJ, python: str = sys.executable,
                       timeout: float = 900.0) -> str:
    """``venv/bin/rcssservermj``, creating the venv and pip-installing ``requirement`` first
    if it is not there (under a file lock, so parallel test workers build it once)."""
    os.makedirs(os.path.dirname(os.path.abspath(venv)) or ".", exist_ok=True)
    with _locked(os.path.abspath(venv) + ".lock"):
        exe = _exe(venv)
        if os.path.exists(exe):
            return exe
        for cmd in ([python, "-m", "venv", venv],
                    [os.path.join(venv, "bin", "python"), "-m", "pip", "install", "-q",
                     requirement]):
            r = subprocess.run(cmd, check=False, capture_output=True, text=True,
                               timeout=timeout)
            if r.returncode != 0:
                tail = (r.stderr or r.stdout).strip().splitlines()[-1:] or ["(no output)"]
                raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {tail[0]}")
        if not os.path.exists(exe):
            raise RuntimeError(f"{requirement} installed but {exe} is missing")
        return exe


def free_ports(n: int = 2) -> list[int]:
    socks = []
    try:
        for _ in range(n):
            s = socket.socket()
            s.bind(("127.0.0.1", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


class ServerProcess:
    """``rcssservermj --host H --aport A --mport M --no-render <mode>`` as a child process."""

    def __init__(self, exe: str, host: str = "127.0.0.1", aport: int | None = None,
                 mport: int | None = None, mode: str = "--sequential", extra=(),
                 cwd: str | None = None):
        if aport is None or mport is None:
            aport, mport = free_ports(2)
        self.exe, self.host, self.aport, self.mport = exe, host, aport, mport
        self.args = [exe, "--host", host, "--aport", str(aport), "--mport", str(mport),
                     "--no-render", *([mode] if mode else []), *extra]
        # The server writes console.log into its working directory: keep it out of the
        # caller's (a repository checkout, a notebook folder) in a fresh temporary folder.
        self.cwd = cwd or tempfile.mkdtemp(prefix="rcssservermj-")
        self.proc: subprocess.Popen | None = None
        self.lines: list[str] = []
        self._ready = threading.Event()

    def _pump(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))
            if "Starting server... DONE" in line:
                self._ready.set()
        self._ready.set()

    def start(self, timeout: float = 60.0) -> ServerProcess:
        """Start it and return once it has simulated a step (its first monitor frame).

        rcsssmj 0.2.1 in parallel mode (real-time or ``--sync``) activates agents before its
        first step, and an agent joining then crashes its simulation thread (ValueError in
        ``audio_engine.a_forward``: the audio origins are still (0, 3)); the first frame
        on the monitor port comes after a step, so agents connecting after it are safe."""
        self.proc = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, bufsize=1, cwd=self.cwd)
        threading.Thread(target=self._pump, daemon=True).start()
        end = time.monotonic() + timeout
        if not self._ready.wait(timeout) or self.proc.poll() is not None:
            self.stop()
            raise RuntimeError(f"rcssservermj did not start in {timeout} s: "
                               f"{' | '.join(self.lines[-5:]) or 'no output'}")
        try:
            with socket.create_connection((self.host, self.mport), timeout=10) as mon:
                mon.settimeout(max(1.0, end - time.monotonic()))
                recv_message(mon)
        except (OSError, ConnectionError) as e:
            self.stop()
            raise RuntimeError(f"rcssservermj started but sent no monitor frame ({e}): "
                               f"{' | '.join(self.lines[-5:])}") from None
        return self

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stop(self, timeout: float = 10.0) -> None:
        if self.proc is None or self.proc.poll() is not None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout)

    def log(self, n: int = 20) -> str:
        return "\n".join(self.lines[-n:])

    def __enter__(self) -> Self:
        return self.start() if self.proc is None else self

    def __exit__(self, *exc) -> None:
        self.stop()

