"""Test configuration: must run before jax is imported anywhere.

Batched MJX can deadlock on small CPUs with XLA's concurrency-optimised scheduler, so it is
turned off; the persistent compilation cache keeps MJX compiles to once per machine.
"""
import os

_flags = os.environ.get("XLA_FLAGS", "")
if "xla_cpu_enable_concurrency_optimized_scheduler" not in _flags:
    os.environ["XLA_FLAGS"] = (_flags + " --xla_cpu_enable_concurrency_optimized_scheduler=false").strip()
os.environ.setdefault("JAX_PLATFORMS", "cpu")
os.environ.setdefault(
    "JAX_COMPILATION_CACHE_DIR", os.path.join(os.path.dirname(__file__), "..", ".jax_cache")
)
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")


import sys  # noqa: E402

import pytest  # noqa: E402


@pytest.fixture(scope="module")
def t1(t1_tasks):
    """The Booster T1's tasks registered for one test module (``t1_tasks``)."""


@pytest.fixture(scope="module")
def t1_tasks():
    """The Booster T1's tasks (``envs.booster.tasks``) registered for one test module, and
    the task registry as it was afterwards, so the Nao's registry tests (which count every
    declared task) see the registry they expect. The default task packages are imported
    first, so the restored registry keeps the Nao's tasks whatever imported them meanwhile."""
    from oll import tasks

    tasks.declarations()  # import the default packages now: their tasks are kept
    saved = (dict(tasks._DECLS), list(tasks._BLOCK_PROVIDERS), dict(tasks._packages))
    before = set(sys.modules)
    import envs.booster.tasks  # noqa: F401  (registers the T1 tasks and block providers)

    yield
    tasks._DECLS.clear()
    tasks._DECLS.update(saved[0])
    tasks._BLOCK_PROVIDERS[:] = saved[1]
    tasks._packages.clear()
    tasks._packages.update(saved[2])
    for name in set(sys.modules) - before:
        if name.startswith("envs.booster.tasks"):
            sys.modules.pop(name)
