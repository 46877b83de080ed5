"""Orbax checkpoints of a run: optimiser state, RNG, the store of learned values, metrics.

One checkpoint per saved epoch, keyed by the run's cumulative generation count. Each holds two
array trees (``store``: the learned ``theta``; ``opt``: the current layer's ``OptState``
including its RNG key) and a JSON ``meta`` item (curriculum fingerprint, seed, completed
layers, per-layer metric history). Orbax writes to a temporary folder and renames it when
complete, so a run killed mid-save leaves the previous checkpoint intact.

A checkpoint that does not belong to the run (other curriculum, layout, budgets or seed) or
cannot be read raises ``CheckpointError``; nothing is overwritten or deleted silently.
"""
from __future__ import annotations

import json
import logging
import os

import jax
import numpy as np
import orbax.checkpoint as ocp

logging.getLogger("absl").setLevel(logging.WARNING)  # orbax logs every save at INFO


# Identity entries added after checkpoints were first written: a checkpoint without one is
# accepted (with a warning) instead of refused, so older runs can still be resumed.
LATER_IDENTITY_KEYS = ("optimizer", "init")


class CheckpointError(RuntimeError):
    """A checkpoint that is corrupt or belongs to another run."""


def _abstract(tree):
    return jax.tree.map(ocp.utils.to_shape_dtype_struct, tree)


class Checkpointer:
    """Save/restore run checkpoints under ``directory`` for one run identity."""

    def __init__(self, directory: str, identity: dict, max_to_keep: int = 3):
        self.directory = os.path.abspath(directory)
        self.identity = dict(identity)
        self._warned = set()
        opts = ocp.CheckpointManagerOptions(max_to_keep=max_to_keep, create=True,
                                            enable_async_checkpointing=False)
        self._mgr = ocp.CheckpointManager(self.directory, options=opts)

    def latest_step(self):
        return self._mgr.latest_step()

    def read_meta(self, step: int) -> dict:
        """The JSON part of a checkpoint, after checking it belongs to this run."""
        try:
            meta = self._mgr.restore(step, args=ocp.args.Composite(meta=ocp.args.JsonRestore()))
            meta = dict(meta["meta"])
        except Exception as e:  # orbax raises many types for unreadable data
            raise CheckpointError(
                f"checkpoint {step} in {self.directory} is unreadable ({type(e).__name__}: "
                f"{e}). It was left untouched: move it away to fall back to an earlier one, "
                "or start a new run directory.") from e
        from oll.tasks import with_legacy_defaults

        saved = with_legacy_defaults(meta.get("identity", {}))
        for k, want in self.identity.items():
            if k in LATER_IDENTITY_KEYS and k not in saved:
                if (step, k) in self._warned:
                    continue
                self._warned.add((step, k))
                logging.getLogger(__name__).warning(
                    "checkpoint %s in %s records no %r (written before it was part of a run's "
                    "identity); resuming with this run's %r = %r", step, self.directory, k, k,
                    want)
                continue
            if k not in saved:
                raise CheckpointError(
                    f"checkpoint {step} in {self.directory} records no {k!r}: it was written "
                    f"by an older version, whose {k} may differ from this run's ({want!r}; "
                    "docs/oll.md says what changed). It cannot be resumed safely; the "
                    "checkpoint was not touched (scripts/export_run.py still exports it).")
            got = _plain(saved.get(k))
            if got != _plain(want):
                where, there, here = first_difference(got, _plain(want), k)
                raise CheckpointError(
                    f"checkpoint {step} in {self.directory} belongs to another run: {where} is "
                    f"{there!r} there and {here!r} here. Use a new run directory (or the "
                    "original configuration); the checkpoint was not touched.")
        return meta

    def restore(self, step: int, store_template, opt_template=None):
        """Restore ``(store, opt_state_or_None, meta)``; shapes must match the templates."""
        meta = self.read_meta(step)
        items = {"store": ocp.args.StandardRestore(_abstract(store_template))}
        if opt_template is not None:
            items["opt"] = ocp.args.StandardRestore(_abstract(opt_template))
        try:
            out = self._mgr.restore(step, args=ocp.args.Composite(**items))
        except Exception as e:
            raise CheckpointError(
                f"checkpoint {step} in {self.directory} does not match this run's shapes or is "
                f"corrupt ({type(e).__name__}: {str(e)[:300]}). It was left untouched.") from e
        return out["store"], out.get("opt") if opt_template is not None else None, meta

    def save(self, step: int, store, opt_state, meta: dict):
        meta = dict(meta, identity=self.identity)
        ok = self._mgr.save(step, args=ocp.args.Composite(
            store=ocp.args.StandardSave(store), opt=ocp.args.StandardSave(opt_state),
            meta=ocp.args.JsonSave(_jsonable(meta))), force=True)
        self._mgr.wait_until_finished()
        if not ok:
            raise CheckpointError(f"orbax refused to save step {step} in {self.directory}")

    def close(self):
        self._mgr.close()


def first_difference(a, b, path: str):
    """``(dotted key, value in a, value in b)`` of the first place two identities differ, so a
    refusal names the changed field (``tasks.Kick_Fast_Primitive.settle``), not two dicts."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k, _MISSING) != b.get(k, _MISSING):
                return first_difference(a.get(k, _MISSING), b.get(k, _MISSING), f"{path}.{k}")
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            if x != y:
                return first_difference(x, y, f"{path}[{i}]")
    return path, a, b


class _Missing:
    def __repr__(self):
        return "<absent>"


_MISSING = _Missing()


def _plain(x):
    """JSON round trip: tuples become lists, as they read back from a checkpoint."""
    return json.loads(json.dumps(_jsonable(x)))


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return str(x)  # JSON has no inf/nan; restored as strings by design
    return x
