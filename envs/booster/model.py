"""MuJoCo models of the Booster T1 / K1 on a floor, built from the server's own robot.xml.

`build_model(robot, with_ball, mjx)` edits the server's MJCF (envs/booster/data, via MjSpec;
no hand-copied XML) into a world like the server's soccer world: a floor plane (the
server's pitch: MuJoCo's default friction, the robot's priority-1 colliders decide the
contact), the server's options (5 ms step; density 1.2 and viscosity 2e-5 for MuJoCo C),
optionally the server's ball. Common to both variants:

* visual meshes are removed (contype = conaffinity = 0, density 0, and every body has an
  explicit inertial: they carry no physics), so no mesh file is needed;
* the server's three actuators per joint (`<name>_tau` motor, `_pos` position, `_vel`
  velocity, whose gains it rewrites per command) become one `motor` per joint named like the
  server's effector (`he1`, ...), ctrlrange = the joint's force limit; its ctrl is the PD
  torque of envs.booster.servo, the same force the server's three actuators sum to;
* a keyframe "stand": our stand pose with the soles on the floor.

mjx=False keeps the server's contacts exactly (every collider against everything, the
T1's excludes); the K1's six mesh colliders use the convex hulls of their meshes
(data/K1/hulls.npz), which is all MuJoCo collides with. mjx=True (for MJX): the K1's mesh
colliders become boxes of the hulls' bounding boxes; all contacts become explicit pairs
robot collider - floor (`floor_contacts`: "all" or "feet") and robot collider - ball, plus
ball - floor; no self-collision unless `self_collision=True` (then every pair of robot
colliders MuJoCo C would collide, `self_collision_pairs`: the T1 getup and kick tasks turn
it on);
no fluid forces unless `fluid=True` (MJX computes them as C does; the T1 kick and getup
tasks turn them on). `mjx_max_contacts=N` keeps only the N deepest contacts of each
contact dimension (MJX's `max_contact_points`: MJX computes and solves every pair's contact
slots, touching or not; the T1 getup tasks' 120 slots cost twice a step's time).
docs/league.md lists what this changes. `self_collision=False` on the MuJoCo C model
removes the robot's self-collision there too (a diagnostic: what MJX without it misses).

Foot soles in MJX (`mjx_soles`): MJX collides a box with a plane through a contact manifold
that keeps only the corners within 1 mm of the deepest one, where MuJoCo C keeps every
penetrating corner; with the soft floor contact a standing sole sinks 7-10 mm and tilts by
more than that across its length, so MJX holds a foot by one or two corners and it pivots
(the T1's walk falls in MJX and walks in C). With "corners" (the default) each foot box
touches the floor through four small spheres (`SOLE_SPHERE` radius, inside the box, flush
with its sole: MJX collides a sphere with a plane exactly), the box itself keeps its ball
contact; "box" keeps MJX's own box-plane contact.
"""
from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from envs.booster import assets
from envs.booster import constants as C

FLOOR = "floor"
BALL = "ball"
TORSO = "torso"
FEET = {"T1": ("left_foot_link", "right_foot_link"), "K1": ("left_foot_link", "right_foot_link")}


@dataclasses.dataclass(frozen=True)
class BuildOptions:
    """Physics options. The MuJoCo C defaults are the server's (MuJoCo's defaults: Newton,
    100 iterations, 50 line-search iterations, pyramidal cone, Euler)."""

    timestep: float = 0.005  # the server's physics step; 4 per 20 ms agent cycle
    iterations: int | None = None  # None: 100 for MuJoCo C, 4 for MJX
    ls_iterations: int | None = None  # None: 50 for MuJoCo C, 8 for MJX
    floor_contacts: str = "all"  # mjx only: "all" colliders or the "feet" touch the floor
    mjx_soles: str = "corners"  # mjx only: feet touch the floor by 4 "corners" or the "box"
    ball_pos: tuple = (1.0, 0.0)  # ball start (x, y) on the floor
    fluid: bool | None = None  # the server's air (density 1.2, viscosity 2e-5); None: C only
    sensors: bool | None = None  # keep the server's sensors; None: C only
    self_collision: bool | None = None  # robot colliders against each other; None: C only
    mjx_max_contacts: int = -1  # mjx only: the N deepest contacts per condim kept (-1: all)


def _hull_bounds(vert: np.ndarray, scale) -> tuple[np.ndarray, np.ndarray]:
    v = vert * np.asarray(scale)
    return v.min(0), v.max(0)


def _edit_robot(spec: mujoco.MjSpec, robot: str, mjx: bool) -> list[str]:
    """Drop visuals and the server's actuators, name and convert colliders, add the motors.
    Returns the collider names."""
    for g in list(spec.geoms):
        if g.classname.name == "visual":
            spec.delete(g)
    hulls = assets.hulls(robot)
    used = {g.meshname for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    bounds = {}
    for ms in list(spec.meshes):
        if ms.name not in used:
            spec.delete(ms)
            continue
        bounds[ms.name] = _hull_bounds(hulls[ms.file], ms.scale)
        ms.uservert = hulls[ms.file].ravel().tolist()
        ms.file = ""
    names = []
    for i, g in enumerate(spec.geoms):
        if not g.name:
            g.name = f"{g.parent.name}_c{i}"
        names.append(g.name)
        if mjx and g.type == mujoco.mjtGeom.mjGEOM_MESH:
            lo, hi = bounds[g.meshname]
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = (hi - lo) / 2
            centre = np.zeros(3)  # of the hull's box, mesh file frame -> body frame
            mujoco.mju_rotVecQuat(centre, (hi + lo) / 2, np.asarray(g.quat, float))
            g.pos = np.asarray(g.pos) + centre
            g.meshname = ""
    if mjx:
        for ms in list(spec.meshes):
            spec.delete(ms)
    for a in list(spec.actuators):
        spec.delete(a)
    for name, joint, lim in zip(C.actuators(robot), C.joints(robot), C.force_limits(robot)):
        spec.add_actuator(name=name, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                          ctrllimited=True, ctrlrange=(-lim, lim))
    return names


def _add_ball(spec: mujoco.MjSpec, xy) -> None:
    """The server's ball (world.xml): r 0.11 m, 0.41 kg, condim 6, its own contact softness."""
    b = spec.worldbody.add_body(name=BALL, pos=(xy[0], xy[1], 0.11))
    b.add_freejoint(name="ball-root")
    b.add_geom(name=BALL, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(0.11, 0, 0), mass=0.41,
               friction=(0.4, 0.01, 0.01), condim=6, priority=1, solref=(-5000, -20),
               rgba=(1, 1, 1, 1))


def build_model(robot: str = "T1", with_ball: bool = False, mjx: bool = False,
                options: BuildOptions | None = None, **kw) -> mujoco.MjModel:
    """The robot (torso at the origin, keyframe "stand") on a floor, MuJoCo C or MJX form.
    Keyword arguments override BuildOptions fields."""
    C.actuators(robot)  # ValueError on an unknown name
    o = dataclasses.replace(options or BuildOptions(), **kw)
    if o.floor_contacts not in ("all", "feet"):
        raise ValueError(f"floor_contacts must be 'all' or 'feet', not {o.floor_contacts!r}")
    if o.mjx_soles not in ("corners", "box"):
        raise ValueError(f"mjx_soles must be 'corners' or 'box', not {o.mjx_soles!r}")
    if o.mjx_max_contacts == 0 or o.mjx_max_contacts < -1:
        raise ValueError(f"mjx_max_contacts must be -1 (all) or >= 1, not {o.mjx_max_contacts}")
    spec = mujoco.MjSpec.from_file(str(assets.robot_xml(robot)))
    colliders = _edit_robot(spec, robot, mjx)
    spec.modelname = f"{robot}-{'mjx' if mjx else 'c'}"
    opt = spec.option
    opt.timestep = o.timestep
    opt.iterations = o.iterations or (4 if mjx else 100)
    opt.ls_iterations = o.ls_iterations or (8 if mjx else 50)
    if o.fluid if o.fluid is not None else not mjx:
        opt.density, opt.viscosity = 1.2, 2e-5
    if not (o.sensors if o.sensors is not None else not mjx):
        for sen in list(spec.sensors):
            spec.delete(sen)
    spec.worldbody.add_geom(name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=(27.5, 18.0, 0.05), rgba=(0.2, 0.6, 0.2, 1))
    if with_ball:
        _add_ball(spec, o.ball_pos)
    self_collision = o.self_collision if o.self_collision is not None else not mjx
    if mjx:
        own = _mjx_self_pairs(spec.compile(), colliders, robot) if self_collision else []
        for g in spec.geoms:
            g.contype = g.conaffinity = 0
        feet = FEET[robot]
        for name in colliders:
            g = spec.geom(name)
            on_foot = g.parent.name in feet
            if on_foot and o.mjx_soles == "corners" and g.type == mujoco.mjtGeom.mjGEOM_BOX:
                for corner in _sole_spheres(g):
                    spec.add_pair(name=f"{corner}-floor", geomname1=corner, geomname2=FLOOR)
            elif o.floor_contacts == "all" or on_foot:
                spec.add_pair(name=f"{name}-floor", geomname1=name, geomname2=FLOOR)
            if with_ball:
                spec.add_pair(name=f"{name}-ball", geomname1=name, geomname2=BALL)
        if with_ball:
            spec.add_pair(name="ball-floor", geomname1=BALL, geomname2=FLOOR)
        for a, b in own:
            spec.add_pair(name=f"{a}-{b}", geomname1=a, geomname2=b)
        if o.mjx_max_contacts >= 0:
            spec.add_numeric(name="max_contact_points", data=[o.mjx_max_contacts])
    elif not self_collision:  # robot 1 / 2, everything else 3 / 3: never robot with robot
        for g in spec.geoms:
            if g.contype or g.conaffinity:
                g.contype, g.conaffinity = (1, 2) if g.name in colliders else (3, 3)
    m = spec.compile()
    for p in spec.pairs:  # a <pair> does not mix its geoms' parameters: do it here
        _set_pair_params(p, m, m.geom(p.geomname1).id, m.geom(p.geomname2).id)
    spec.add_key(name="stand", qpos=stand_qpos(m, robot))
    return spec.compile()


SOLE_SPHERE = 0.005  # m: radius of the MJX sole spheres


def _mjx_self_pairs(m: mujoco.MjModel, names, robot: str) -> list[tuple[str, str]]:
    """``self_collision_pairs`` for the MJX variant; a ValueError naming the pairs MJX has
    no collision function for (the K1's cylinders against boxes)."""
    from mujoco.mjx._src.collision_driver import has_collision_fn
    from mujoco.mjx._src.types import GeomType

    pairs = self_collision_pairs(m, names)
    bad = [f"{a}-{b}" for a, b in pairs if not has_collision_fn(
        *sorted((GeomType(m.geom(a).type[0]), GeomType(m.geom(b).type[0]))))]
    if bad:
        raise ValueError(f"{robot}: self_collision=True in MJX: MJX cannot collide "
                         f"{', '.join(bad[:4])}{' ...' if len(bad) > 4 else ''}")
    return pairs


def self_collision_pairs(m: mujoco.MjModel, names) -> list[tuple[str, str]]:
    """The pairs of geoms ``names`` that MuJoCo C's collision filter lets collide in ``m``:
    contype / conaffinity compatible, on different weld bodies, not a body and its parent
    (unless the filterparent flag is off), not an excluded body pair."""
    ids = sorted(m.geom(n).id for n in names)
    weld = m.body_weldid
    excluded = {int(x) for x in m.exclude_signature[:m.nexclude]}
    filterparent = not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    out = []
    for i, g1 in enumerate(ids):
        for g2 in ids[i + 1:]:
            if not (m.geom_contype[g1] & m.geom_conaffinity[g2]
                    or m.geom_contype[g2] & m.geom_conaffinity[g1]):
                continue
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            w1, w2 = int(weld[b1]), int(weld[b2])
            if w1 == w2:
                continue
            p1, p2 = int(weld[m.body_parentid[w1]]), int(weld[m.body_parentid[w2]])
            if filterparent and w1 and w2 and (w1 == p2 or w2 == p1):
                continue
            if (min(b1, b2) << 16) + max(b1, b2) in excluded:
                continue
            out.append((m.geom(g1).name, m.geom(g2).name))
    return out


def _sole_spheres(box) -> list[str]:
    """Four massless spheres at the bottom corners of foot box ``box`` (inset by their
    radius, their lowest points on the box's sole), with its contact parameters; their
    names. Not colliders of the robot's group: geometry and clearances stay the box's."""
    r = SOLE_SPHERE
    hx, hy, hz = (float(v) for v in box.size[:3])
    names = []
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        local = np.array([sx * (hx - r), sy * (hy - r), -hz + r])
        off = np.zeros(3)
        mujoco.mju_rotVecQuat(off, local, np.asarray(box.quat, float))
        name = f"{box.name}_sole{i}"
        box.parent.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(r, 0, 0),
                            pos=np.asarray(box.pos, float) + off, density=0.0, mass=0.0,
                            contype=0, conaffinity=0, group=SOLE_GROUP,
                            friction=box.friction, priority=box.priority, condim=box.condim,
                            solref=box.solref, solimp=box.solimp, solmix=box.solmix,
                            margin=box.margin, gap=box.gap, rgba=(1, 0, 0, 1))
        names.append(name)
    return names


def _set_pair_params(p, m: mujoco.MjModel, g1: int, g2: int) -> None:
    """The contact parameters MuJoCo would give the two geoms' dynamic contact: the
    higher-priority geom's, or at equal priority the larger condim and friction and the
    solmix-weighted solref / solimp (elementwise min of solref if either is direct)."""
    if m.geom_priority[g1] != m.geom_priority[g2]:
        w = 1.0 if m.geom_priority[g1] > m.geom_priority[g2] else 0.0
        condim = m.geom_condim[g1 if w else g2]
        fr = m.geom_friction[g1 if w else g2]
    else:
        s1, s2 = m.geom_solmix[g1], m.geom_solmix[g2]
        w = 0.5 if s1 + s2 < mujoco.mjMINVAL else s1 / (s1 + s2)
        condim = max(m.geom_condim[g1], m.geom_condim[g2])
        fr = np.maximum(m.geom_friction[g1], m.geom_friction[g2])
    r1, r2 = m.geom_solref[g1], m.geom_solref[g2]
    standard = r1[0] > 0 and r2[0] > 0
    p.solref = w * r1 + (1 - w) * r2 if standard or w in (0.0, 1.0) else np.minimum(r1, r2)
    p.solimp = w * m.geom_solimp[g1] + (1 - w) * m.geom_solimp[g2]
    p.condim = int(condim)
    p.friction = (fr[0], fr[0], fr[1], fr[2], fr[2])
    p.margin = max(m.geom_margin[g1], m.geom_margin[g2])
    p.gap = max(m.geom_gap[g1], m.geom_gap[g2])


def stand_qpos(m: mujoco.MjModel, robot: str, clearance: float = 0.0,
               prefix: str = "") -> np.ndarray:
    """qpos with the stand pose and the torso raised so the lowest sole corner is
    `clearance` above the floor (other free bodies keep qpos0). `prefix`: the robot's
    name prefix (the server's world attaches it under one)."""
    d = mujoco.MjData(m)
    qadr = m.jnt_qposadr[[m.joint(prefix + j).id for j in C.joints(robot)]]
    d.qpos[qadr] = C.stand_pose(robot)
    mujoco.mj_kinematics(m, d)
    root = m.jnt_qposadr[m.body(prefix + TORSO).jntadr[0]]
    feet = tuple(prefix + f for f in FEET[robot])
    d.qpos[root + 2] += clearance - _lowest_point(m, d, feet)
    return d.qpos.copy()


def _geom_world_aabb(m, d, g):
    c, h = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
    R = d.geom_xmat[g].reshape(3, 3)
    return d.geom_xpos[g] + R @ c, np.abs(R) @ h


def _lowest_point(m, d, bodies) -> float:
    zs = []
    for g in robot_colliders(m):
        if m.body(m.geom_bodyid[g]).name in bodies:
            c, h = _geom_world_aabb(m, d, g)
            zs.append(c[2] - h[2])
    return min(zs)


COLLIDER_GROUP = 3  # the server's "collision" default class (visual meshes are group 2)
SOLE_GROUP = 4  # the MJX sole spheres (mjx_soles="corners")


def robot_colliders(m) -> list[int]:
    """Geom ids of the robot's colliders (ours or the server's model)."""
    return [g for g in range(m.ngeom) if m.geom_group[g] == COLLIDER_GROUP]


def model_facts(m: mujoco.MjModel, robot: str) -> dict:
    """Mass (kg), hinge count and height (m: top of the highest collider above the lowest
    sole at the zero pose) read from a built model."""
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    boxes = [_geom_world_aabb(m, d, g) for g in robot_colliders(m)]
    top = max(c[2] + h[2] for c, h in boxes)
    hinges = int(np.sum(m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE))
    return {"mass": float(m.body_subtreemass[m.body(TORSO).id]), "hinges": hinges,
            "height": float(top - _lowest_point(m, d, FEET[robot]))}
