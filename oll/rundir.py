"""A run folder held by one process, and checked before anything in it is written.

``RunFolder`` takes an exclusive ``flock`` on the folder itself (no lock file: the lock goes
with the process, also when it is killed), so a second process on the same folder stops at
once instead of interleaving checkpoints and metrics. ``run.json`` records the run's identity
(the same dict its checkpoints carry) the first time the run writes anything; a later start
compares against it before touching a file, which also covers a run killed before its first
checkpoint. A folder that already holds a run's outputs but no ``run.json`` (another tool's,
or a run of an older version whose checkpoints were removed) is refused rather than
overwritten. Writes are atomic (temporary file, then rename).
"""
from __future__ import annotations

import errno
import fcntl
import json
import os

from oll.checkpoint import CheckpointError, first_difference

IDENTITY_FILE = "run.json"
# what a run writes; a folder holding any of these is a run's folder
RUN_OUTPUTS = ("checkpoints", "metrics.jsonl", "params", "results.json", "curriculum.json",
               "config_resolved.yaml", "curves", "tb")


class RunLockedError(CheckpointError):
    """The run folder is in use by another process."""


class RunFolder:
    """Context manager: lock ``path`` (created if missing) for this process."""

    def __init__(self, path: str):
        self.path = os.path.abspath(path)
        self._fd = None

    def __enter__(self):
        if os.path.exists(self.path) and not os.path.isdir(self.path):
            raise CheckpointError(f"run_dir {self.path} exists and is not a folder")
        os.makedirs(self.path, exist_ok=True)
        self._fd = os.open(self.path, os.O_RDONLY)
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            os.close(self._fd)
            self._fd = None
            if e.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise RunLockedError(
                    f"run folder {self.path} is in use by another training process; wait for "
                    "it to finish or use another run_dir") from None
            raise
        return self

    def __exit__(self, *exc):
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None
        return False

    # -- identity ------------------------------------------------------------------------------
    def recorded_identity(self) -> dict | None:
        path = os.path.join(self.path, IDENTITY_FILE)
        if not os.path.exists(path):
            return None
        try:
            with open(path, encoding="utf-8") as f:
                return json.load(f)["identity"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise CheckpointError(f"{path} is unreadable ({type(e).__name__}: {e}); it was "
                                  "left untouched: use a new run directory") from e

    def check_identity(self, identity: dict):
        """Refuse a folder that belongs to another run; writes nothing."""
        saved = self.recorded_identity()
        if saved is None:
            present = [n for n in RUN_OUTPUTS if n != "checkpoints"
                       and os.path.exists(os.path.join(self.path, n))]
            if present and not _has_checkpoints(self.path):
                raise CheckpointError(
                    f"run folder {self.path} holds a run's files ({', '.join(present)}) but "
                    f"no {IDENTITY_FILE} or checkpoint saying which run; nothing was written: "
                    "use a new run directory")
            return  # a fresh folder, or an older run whose checkpoints carry its identity
        from oll.tasks import with_legacy_defaults

        saved = with_legacy_defaults(saved)  # options added since: their old behaviour
        wanted = json.loads(json.dumps(identity, default=float))
        for key in sorted(set(saved) | set(wanted)):
            if saved.get(key) != wanted.get(key):
                where, there, here = first_difference(saved.get(key), wanted.get(key), key)
                raise CheckpointError(
                    f"run folder {self.path} belongs to another run: {where} is "
                    f"{_short(there)} there and {_short(here)} here ({IDENTITY_FILE}); nothing "
                    "was written: use a new run directory (or the original configuration)")

    def record_identity(self, identity: dict):
        """Write ``run.json`` (once the identity has been checked)."""
        self.write_text(IDENTITY_FILE, json.dumps({"identity": identity}, indent=1,
                                                  sort_keys=True, default=float))

    def write_text(self, rel: str, text: str):
        """Atomically write ``text`` to ``rel`` inside the folder (never outside it)."""
        path = os.path.abspath(os.path.join(self.path, rel))
        if os.path.commonpath([path, self.path]) != self.path:
            raise CheckpointError(f"{rel!r} is outside the run folder {self.path}")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.tmp{os.getpid()}"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)


def _has_checkpoints(path: str) -> bool:
    ck = os.path.join(path, "checkpoints")
    return os.path.isdir(ck) and any(n.isdigit() for n in os.listdir(ck))


def _short(value, limit: int = 160) -> str:
    text = json.dumps(value, sort_keys=True, default=repr)
    return text if len(text) <= limit else text[:limit] + "..."
