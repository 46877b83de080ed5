"""Test helper (not a test): train the resume-test curriculum and SIGKILL this process at a
chosen checkpoint and moment of its writing.

    python tests/resume_driver.py RUN_DIR STEP MOMENT     # MOMENT: see KILL_MOMENTS
    python tests/resume_driver.py RUN_DIR                 # run to the end

The kill is a real ``SIGKILL`` from inside the process (no cleanup, no ``finally``), at a
moment of the save of cumulative generation ``STEP``:
``export`` (a finished layer's parameter files half written), ``items`` (orbax has begun
the step's items; the meta item is not written), ``finalize`` (every item written to the
temporary folder, not yet renamed), ``after`` (the checkpoint is complete).
"""
import os
import signal
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

KILL_MOMENTS = ("export", "items", "finalize", "after")


def _die():
    os.kill(os.getpid(), signal.SIGKILL)


def arm(step: int, moment: str):
    """Patch the writers so the save of ``step`` dies at ``moment``."""
    import orbax.checkpoint as ocp
    from orbax.checkpoint._src.path import atomicity

    from oll import runner
    from oll.checkpoint import Checkpointer

    current = {"step": None}
    real_save = Checkpointer.save

    def save(self, s, *a, **kw):
        current["step"] = s
        out = real_save(self, s, *a, **kw)
        if moment == "after" and s == step:
            _die()
        return out

    Checkpointer.save = save
    if moment == "export":  # a finished layer's export runs after its last rows are logged
        real_log, real_export = runner.MetricsLogger.log, runner._export

        def log(self, layer, rows):
            real_log(self, layer, rows)
            current["logged"] = self._step  # cumulative generations, the coming save's step

        def export(run_dir, curriculum, name, *a, **kw):
            if current.get("logged") == step:
                path = os.path.join(run_dir, "params", f"{name}.txt")
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "w") as f:
                    f.write("# half writ")
                _die()
            return real_export(run_dir, curriculum, name, *a, **kw)

        runner.MetricsLogger.log, runner._export = log, export
    elif moment == "items":
        real_json = ocp.handlers.JsonCheckpointHandler.async_save

        async def json_save(self, *a, **kw):
            if current["step"] == step:
                _die()
            return await real_json(self, *a, **kw)

        ocp.handlers.JsonCheckpointHandler.async_save = json_save
    elif moment == "finalize":
        real_finalize = atomicity.AtomicRenameTemporaryPath.finalize

        async def finalize(self, *a, **kw):
            if current["step"] == step:
                _die()
            return await real_finalize(self, *a, **kw)

        atomicity.AtomicRenameTemporaryPath.finalize = finalize
    elif moment != "after":
        raise SystemExit(f"unknown moment {moment!r}; one of {KILL_MOMENTS}")


def main(argv):
    run_dir = argv[0]
    if len(argv) == 3:
        arm(int(argv[1]), argv[2])
    from resume_cases import run, seeded_curriculum

    run(seeded_curriculum(), run_dir)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    main(sys.argv[1:])
