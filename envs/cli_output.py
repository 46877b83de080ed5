"""Output of the evaluation CLIs: one clean JSON object, or an aligned key/value table."""
import json


def print_result(result: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result))
        return
    for k, v in result.items():
        print(f"{k:>22}: {v}")


def headless_gl():
    """Render off screen without a display (OSMesa; apt: libosmesa6) unless ``MUJOCO_GL``
    says otherwise. Has an effect only before mujoco is imported (here: nothing imports it),
    so a command line calls it first when asked for a clip."""
    import os
    import sys

    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", "osmesa")
        if os.environ["MUJOCO_GL"] == "osmesa":
            os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
