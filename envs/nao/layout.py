"""Index layout of a built world: where each robot's joints, actuators and bodies live.

Works on a `mujoco.MjModel` or an `mjx.Model` (both carry the static name tables and integer
address arrays), so the rollout can derive every index from the model it is given. All
fields are numpy index arrays (static under jit); float data (ranges, speeds) are read from
the model with `joint_ranges` / `max_speeds`.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from envs.nao import constants as C


def _names(m, adr_field):
    raw = bytes(m.names)
    out = []
    for a in np.asarray(getattr(m, adr_field)):
        end = raw.index(b"\0", int(a))
        out.append(raw[int(a):end].decode())
    return out


@dataclasses.dataclass(frozen=True)
class Layout:
    n_robots: int
    n_hinges: int  # per robot (22, or 24 with toes; all robots of a world must agree)
    prefixes: tuple
    qadr: np.ndarray  # (n_robots, n_hinges) qpos address of each hinge, JOINT order
    dadr: np.ndarray  # (n_robots, n_hinges) dof address of each hinge
    act: np.ndarray  # (n_robots, n_hinges) actuator id of each hinge
    root_qadr: np.ndarray  # (n_robots,) qpos address of the torso free joint (7 entries)
    root_dadr: np.ndarray  # (n_robots,) dof address of the torso free joint (6 entries)
    torso_body: np.ndarray  # (n_robots,)
    foot_geoms: np.ndarray  # (n_robots, 2) left, right foot geom (type 4: foot box)
    toe_geoms: np.ndarray  # (n_robots, 2) or -1
    # (n_robots, 2, SOLE_GEOMS) every geom of a foot that can touch the floor (foot box, toe
    # box and their sole spheres, BuildOptions.sole_spheres), padded with -1: the foot
    # sensors' set
    sole_geoms: np.ndarray
    floor_geom: int
    ball_qadr: int  # -1 without ball
    ball_dadr: int
    ball_body: int
    jnt: np.ndarray  # (n_robots, n_hinges) joint id of each hinge

    @property
    def has_ball(self) -> bool:
        return self.ball_qadr >= 0


SOLE_GEOMS = 14  # per foot: foot box + 8 spheres, toe box + 4 spheres (type 4)


def _sole_geoms(gidx, side_prefix) -> list:
    """The floor geoms of one foot (``side_prefix`` e.g. ``r1_l_``): foot and toe boxes and
    their sole spheres where the model has them, padded to ``SOLE_GEOMS`` with -1."""
    ids = []
    for box in ("foot", "toe"):
        name = side_prefix + box
        ids += [gidx[name]] if name in gidx else []
        ids += [i for n, i in gidx.items() if n.rpartition("_sole")[0] == name]
    return ids + [-1] * (SOLE_GEOMS - len(ids))


def _layout_key(m):
    return (bytes(m.names), int(m.njnt), int(m.ngeom), int(m.nu))


_CACHE: dict = {}


def layout(m) -> Layout:
    """Layout of a model built by `envs.nao.build_model` (cached per model structure)."""
    key = _layout_key(m)
    if key in _CACHE:
        return _CACHE[key]
    jnames = _names(m, "name_jntadr")
    bnames = _names(m, "name_bodyadr")
    gnames = _names(m, "name_geomadr")
    anames = _names(m, "name_actuatoradr")
    jidx = {n: i for i, n in enumerate(jnames)}
    bidx = {n: i for i, n in enumerate(bnames)}
    gidx = {n: i for i, n in enumerate(gnames)}
    aidx = {n: i for i, n in enumerate(anames)}
    roots = [n for n in jnames if n == "root" or n.endswith("_root") and n != "ball_root"]
    prefixes = tuple(n[: -len("root")] for n in roots)
    n_robots = len(prefixes)
    has_toes = [(p + "llj7") in jidx for p in prefixes]
    if len(set(has_toes)) > 1:
        raise ValueError("all robots of one world must have the same hinge count")
    names = C.JOINT_NAMES_TOES if has_toes[0] else C.JOINT_NAMES
    jnt_qposadr = np.asarray(m.jnt_qposadr)
    jnt_dofadr = np.asarray(m.jnt_dofadr)
    q = np.array([[jnt_qposadr[jidx[p + n]] for n in names] for p in prefixes])
    dv = np.array([[jnt_dofadr[jidx[p + n]] for n in names] for p in prefixes])
    act = np.array([[aidx[p + n] for n in names] for p in prefixes])
    jid = np.array([[jidx[p + n] for n in names] for p in prefixes])
    has_ball = "ball_root" in jidx
    out = Layout(
        n_robots=n_robots, n_hinges=len(names), prefixes=prefixes, qadr=q, dadr=dv, act=act,
        root_qadr=np.array([jnt_qposadr[jidx[p + "root"]] for p in prefixes]),
        root_dadr=np.array([jnt_dofadr[jidx[p + "root"]] for p in prefixes]),
        torso_body=np.array([bidx[p + "torso"] for p in prefixes]),
        foot_geoms=np.array([[gidx[p + "l_foot"], gidx[p + "r_foot"]] for p in prefixes]),
        toe_geoms=np.array([[gidx.get(p + "l_toe", -1), gidx.get(p + "r_toe", -1)]
                            for p in prefixes]),
        sole_geoms=np.array([[_sole_geoms(gidx, p + side) for side in ("l_", "r_")]
                             for p in prefixes]),
        floor_geom=gidx["floor"],
        ball_qadr=int(jnt_qposadr[jidx["ball_root"]]) if has_ball else -1,
        ball_dadr=int(jnt_dofadr[jidx["ball_root"]]) if has_ball else -1,
        ball_body=bidx["ball"] if has_ball else -1,
        jnt=jid,
    )
    _CACHE[key] = out
    return out


def joint_ranges(m, L: Layout):
    """(n_robots, n_hinges, 2) joint ranges (rad); numpy for MjModel, jax for mjx.Model."""
    return m.jnt_range[L.jnt]


def max_speeds(m, L: Layout):
    """(n_robots, n_hinges) max joint speeds (rad/s): the servo actuators' ctrlrange."""
    return m.actuator_ctrlrange[L.act, 1]
