"""Model files of the Booster T1 and K1 as the league's server RCSSServerMJ ships them.

Two places hold them:

* the repository (`envs/booster/data/<robot>/`): the server's `robot.xml` unchanged, its
  LICENSE, and `hulls.npz` (K1 only: the convex hulls of the four meshes the K1 collides
  with, which is all MuJoCo uses of a collision mesh). `build_model` needs only these.
* a cache (`$OLL_CACHE/rcsssmj-0.2.1`, default `~/.cache/oll/rcsssmj-0.2.1`): the server's
  `resources/` folder (robots with all meshes, the soccer world) extracted from the
  `rcsssmj` 0.2.1 wheel, read as a zip: the package pins its own MuJoCo and is never
  installed beside the project. Only the server-model comparison (`server_model`) and
  `--hulls` need it.

    python -m envs.booster.assets --wheel PATH.whl   # extract from a wheel on disk
    python -m envs.booster.assets --download         # pip download --no-deps rcsssmj==0.2.1
    python -m envs.booster.assets --hulls            # recompute data/K1/hulls.npz from the cache

Nothing here touches the network unless `--download` is given.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np

ROBOTS = ("T1", "K1")
VERSION = "0.2.1"
DATA = pathlib.Path(__file__).resolve().parent / "data"
FETCH = "python -m envs.booster.assets --download   (or --wheel PATH.whl)"
# the K1's collision meshes (the T1 collides with primitives only)
HULL_MESHES = {"K1": ("Head_1.STL", "Head_2_ZED.STL", "Left_Arm_3.STL", "Left_Arm_4.STL")}


class MissingAsset(FileNotFoundError):
    """A model file is not where it should be; the message names it and the fix."""


def check_robot(robot: str) -> str:
    if robot not in ROBOTS:
        raise ValueError(f"unknown robot {robot!r}: expected one of {', '.join(ROBOTS)}")
    return robot


def cache_dir() -> pathlib.Path:
    base = os.environ.get("OLL_CACHE") or pathlib.Path.home() / ".cache" / "oll"
    return pathlib.Path(base) / f"rcsssmj-{VERSION}"


def _need(path: pathlib.Path, how: str = FETCH) -> pathlib.Path:
    if not path.is_file():
        raise MissingAsset(f"missing {path}: fetch it with {how}")
    return path


def robot_xml(robot: str) -> pathlib.Path:
    """The server's robot.xml as committed in the repository."""
    return _need(DATA / check_robot(robot) / "robot.xml", "git checkout envs/booster/data")


def hulls(robot: str) -> dict:
    """Convex-hull vertices (float64 (n, 3), mesh file frame) by mesh file name."""
    if not HULL_MESHES.get(check_robot(robot)):
        return {}
    path = _need(DATA / robot / "hulls.npz", "python -m envs.booster.assets --hulls")
    with np.load(path) as z:
        return {k: z[k].astype(np.float64) for k in z.files}


def cached_robot_dir(robot: str) -> pathlib.Path:
    """Cache folder of the server's robot (robot.xml + meshes/); MissingAsset if absent."""
    d = cache_dir() / "robots" / check_robot(robot)
    _need(d / "robot.xml")
    return d


def cached_world_xml() -> pathlib.Path:
    return _need(cache_dir() / "environments" / "soccer" / "world.xml")


def extract(wheel, dest: pathlib.Path | None = None) -> pathlib.Path:
    """Unpack `rcsssmj/resources/` (and the package's MIT LICENSE) of the wheel into the
    cache. Returns the cache folder.

    The files are unpacked into a private folder first and then moved in (the folder in one
    rename when the cache is new, else file by file with atomic replaces), so a reader never
    sees a half-written cache, e.g. two test workers filling it at once."""
    dest = pathlib.Path(dest) if dest is not None else cache_dir()
    wheel = _need(pathlib.Path(wheel), "pip download --no-deps rcsssmj==0.2.1 -d DIR")
    prefix = "rcsssmj/resources/"
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix=f".{dest.name}.", dir=dest.parent))
    try:
        with zipfile.ZipFile(wheel) as z:
            names = [n for n in z.namelist()
                     if n.startswith(prefix) and not n.endswith((".py", "/"))]
            if not names:
                raise MissingAsset(f"{wheel} holds no {prefix}: is it the rcsssmj {VERSION} wheel?")
            for n in names:
                out = tmp / n[len(prefix):]
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_bytes(z.read(n))
            for n in z.namelist():
                if n.endswith(".dist-info/licenses/LICENSE"):
                    (tmp / "LICENSE.rcsssmj").write_bytes(z.read(n))
        try:
            tmp.rename(dest)
        except OSError:  # the cache exists: replace its files one by one
            for f in sorted(p for p in tmp.rglob("*") if p.is_file()):
                out = dest / f.relative_to(tmp)
                out.parent.mkdir(parents=True, exist_ok=True)
                os.replace(f, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return dest


def download(dest: pathlib.Path | None = None) -> pathlib.Path:
    """pip download the wheel (no dependencies, nothing installed) and extract it."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "pip", "download", "--no-deps",
                        f"rcsssmj=={VERSION}", "-d", tmp], check=True)
        (wheel,) = pathlib.Path(tmp).glob("rcsssmj-*.whl")
        return extract(wheel, dest)


def read_stl(path) -> np.ndarray:
    """Vertices (3 per triangle, float64 (3n, 3)) of a binary STL file."""
    raw = pathlib.Path(path).read_bytes()
    n = int(np.frombuffer(raw, np.uint32, 1, 80)[0])
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    if len(raw) != 84 + n * rec.itemsize:
        raise ValueError(f"{path}: not a binary STL")
    return np.frombuffer(raw, rec, n, 84)["v"].reshape(-1, 3).astype(np.float64)


def write_hulls(robot: str = "K1") -> pathlib.Path:
    """Convex hulls of the robot's collision meshes (from the cache) -> data/<robot>/hulls.npz."""
    from scipy.spatial import ConvexHull

    meshes = cached_robot_dir(robot) / "meshes"
    out = {}
    for name in HULL_MESHES[robot]:
        v = read_stl(_need(meshes / name))
        out[name] = v[ConvexHull(v).vertices].astype(np.float32)
    path = DATA / robot / "hulls.npz"
    np.savez_compressed(path, **out)
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m envs.booster.assets", description=__doc__.split("\n")[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--wheel", help="path of rcsssmj-0.2.1-py3-none-any.whl")
    g.add_argument("--download", action="store_true", help="pip download the wheel first")
    g.add_argument("--hulls", action="store_true", help="rewrite data/K1/hulls.npz from the cache")
    p.add_argument("--dest", help=f"cache folder (default {cache_dir()})")
    a = p.parse_args(argv)
    try:
        if a.hulls:
            print(write_hulls("K1"))
        else:
            print(extract(a.wheel, a.dest) if a.wheel else download(a.dest))
    except (MissingAsset, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
