"""MJCF generator for the SimSpark Nao, body types 0-4, with the field and ball.

Every number comes from `constants.py` (the facts' section 4); nothing is hand-copied XML.
The server's robot frame is X right, Y forward, Z up; MuJoCo's is x forward, y left, z up,
so a server vector (X, Y, Z) is written here as (Y, -X, Z) via `_srv`. The map is a proper
rotation, so joint senses are kept: positive hip pitch still flexes the hip.

Structure per robot (one body per SimSpark body, one hinge per body except the torso):
torso(free) -> neck(hj1) -> head(hj2); torso -> shoulder(aj1) -> upperarm(aj2) -> elbow(aj3)
-> lowerarm(aj4); torso -> hip1(lj1) -> hip2(lj2) -> thigh(lj3) -> shank(lj4) -> ankle(lj5)
-> foot(lj6) [-> toe(lj7), type 4]. Masses and inertias are explicit (solid primitives);
the small joint spheres carry mass only. Collision geoms: torso, neck, head, upper/lower
arms, thighs, shanks, feet, toes; all collisions come from explicit <pair>s (every geom has
contype = conaffinity = 0), so the contact set is exactly what is listed, self-collision is
off, and MJX compiles only the pairs we need.

Servo: SimSpark's motor is ODE's velocity constraint: the joint is driven to a target velocity
by whatever force is needed, up to 10 N m, solved together with the contacts. The MuJoCo
counterpart is a constraint row too: every hinge has `frictionloss` = 10 N m (a velocity
constraint with force bounded by +/-10) whose reference velocity the rollout shifts from 0 to
the commanded velocity (envs/nao/servo.py adds b*u to the row's reference acceleration). The
constraint solver then treats motors and contacts consistently. `velocity` actuators with
kv = 0 hold the command (ctrl = target velocity, ctrlrange = +/- the joint's max speed,
forcerange = +/- 10) so the model documents the servo and a viewer shows the commands.

Why not a plain velocity actuator: a stiff kv must be integrated implicitly, and MuJoCo's
implicit integrators compute contact forces for the unmodified (limp-jointed) dynamics and then
apply them to the stiff ones: the robot bounced off the floor and exploded; explicit kv small
enough to be stable (dt kv / I < 2, I ~ 1e-4 kg m^2 for a forearm) cannot hold the robot up.
"""
from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from envs import field
from envs.nao import constants as C
from envs.nao.colliders import robot_prefix, sole_sphere_names
from envs.nao.solver import EXACT_LINESEARCH_TAG

# --------------------------------------------------------------------------------------
# small helpers


def _srv(x, y, z):
    """Server-frame vector (X right, Y forward, Z up) -> MuJoCo (x fwd, y left, z up)."""
    return (y, -x, z)


def _fmt(v) -> str:
    if isinstance(v, (int, float, np.floating)):
        v = (v,)
    return " ".join(f"{float(a):.9g}" for a in v)


def _box_inertia(m, full):
    a, b, c = full  # full side lengths along the body's x, y, z
    return (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)


def _sphere_inertia(m, r):
    i = 0.4 * m * r * r
    return (i, i, i)


def _capsule_inertia(m, r, length):
    """Solid capsule along z: cylinder of `length` plus two hemispherical caps."""
    vc = math.pi * r * r * length
    vs = 4.0 / 3.0 * math.pi * r ** 3
    mc, ms = m * vc / (vc + vs), m * vs / (vc + vs)
    izz = mc * r * r / 2 + ms * 0.4 * r * r
    # caps: hemisphere COM at 3r/8 from the flat face
    d = length / 2 + 3 * r / 8
    icap = ms * (0.4 * r * r - (3 * r / 8) ** 2) + ms * d * d  # both caps together
    ixx = mc * (3 * r * r + length * length) / 12 + icap
    return (ixx, ixx, izz)


# --------------------------------------------------------------------------------------
# configuration of the generated world


@dataclasses.dataclass(frozen=True)
class BuildOptions:
    """Physics options of the generated model (benchmarked in docs/benchmarks.md)."""

    timestep: float = 0.005  # 4 substeps per 20 ms agent cycle
    iterations: int = 4  # constraint solver iterations (Newton; converges in 1-3 here)
    # line-search iterations of MuJoCo C (and of MJX's own search, linesearch="mjx"): the
    # servo rows need ~20 (8 gave cm-level errors on C vs 100)
    ls_iterations: int = 20
    solver: str = "Newton"
    cone: str = "pyramidal"
    # MJX line search: "exact" (envs/nao/solver.py: one sort instead of ls_iterations
    # sequential steps; needs Newton + pyramidal) or "mjx" (MJX's own, as the
    # runs in results/ up to 2026-12-13 used). MuJoCo C always uses its own search.
    linesearch: str = "exact"
    # servo constraint: time constant (clamped by MuJoCo to >= 2 timestep) and impedance
    servo_timeconst: float = 0.0  # 0 -> 2 * timestep (the stiffest MuJoCo allows)
    servo_impedance: float = 0.99
    # which robot colliders touch the floor: "full" = all 15 (17 with toes), "legs" = feet,
    # shanks, thighs, torso, head (enough for falls), "feet" = feet only (+ toes).
    floor_contacts: str = "full"
    # which robot colliders touch the ball: "full" or "legs" (feet, toes, shanks, thighs)
    ball_contacts: str = "full"
    robot_robot: bool = True  # capsule bumpers between robots (torso, legs)
    floor_friction: float = 1.0
    ball_rolling_friction: float = 0.0005  # m, rolling resistance of the ball on the floor
    # impedance of the ball-floor contact at zero penetration (rising to 0.95 over 2 mm): at
    # MuJoCo's default 0.9 a resting ball keeps hopping (+-0.05 m/s forever, in C and MJX),
    # which reads as touches; 0.5 lets it settle and leaves the drop bounce unchanged
    ball_floor_impedance: float = 0.5
    goal_colliders: bool = True  # goal posts and bar collide with the ball (capsules; not the robot)
    # feet (and type 4's toes) touch the floor through 5 mm spheres at the corners of their
    # boxes instead of the box, for MJX: its box-plane contact keeps only the corners within
    # 1 mm of the deepest one, so on a walk it drops a corner that MuJoCo C holds. Off by
    # default: it brings an MJX walk to C's but the back getup away from it (docs/nao.md,
    # "Sole spheres"). The boxes always touch the ball
    sole_spheres: bool = False


# --------------------------------------------------------------------------------------
# the robot


def _body(parent, name, pos, mass, inertia, ipos=(0, 0, 0)):
    b = ET.SubElement(parent, "body", name=name, pos=_fmt(pos))
    ET.SubElement(b, "inertial", pos=_fmt(ipos), mass=_fmt(mass), diaginertia=_fmt(inertia))
    return b


def _geom(body, name, gtype, size, pos=(0, 0, 0), collider=True, rgba=None, group=None):
    g = ET.SubElement(body, "geom", name=name, type=gtype, size=_fmt(size), pos=_fmt(pos),
                      contype="0", conaffinity="0", mass="0")
    if rgba is not None:
        g.set("rgba", rgba)
    g.set("group", str(group if group is not None else (0 if collider else 1)))
    return g


_RGBA = {"body": "0.85 0.85 0.9 1", "limb": "0.35 0.45 0.8 1", "joint": "0.6 0.6 0.6 1",
         "foot": "0.2 0.2 0.25 1"}


def servo_joint_attrs(o: BuildOptions) -> dict:
    """Hinge attributes of the servo constraint (see the module docstring)."""
    tc = o.servo_timeconst or 2 * o.timestep
    imp = o.servo_impedance
    return {"frictionloss": _fmt(C.MAX_MOTOR_FORCE), "solreffriction": _fmt((tc, 1.0)),
                "solimpfriction": _fmt((imp, imp, 0.001, 0.5, 2))}


SOLE_SPHERE_RADIUS = 0.005  # m (BuildOptions.sole_spheres)


def _sole_spheres(body, box_name, half, centre):
    """Massless spheres of radius ``SOLE_SPHERE_RADIUS`` at the corners of a box geom of
    ``half`` sizes at ``centre`` in ``body``: at its bottom corners (lowest points = the sole's
    corners, so a level sole stands on exactly C's four support points) and at its top
    corners (flush with the top face), so a foot on its heel, toe or side still rests on its
    corners. Eight spheres, or four for a box no thicker than two radii (type 4's toes);
    invisible (group 3). Names: ``<box>_sole<i>``."""
    r = SOLE_SPHERE_RADIUS
    hx, hy, hz = half
    corners = [(x, y, z) for z in sorted({-(hz - r), hz - r}) for x in (-hx, hx)
               for y in (-hy, hy)]
    for i, (x, y, z) in enumerate(corners):
        _geom(body, f"{box_name}_sole{i}", "sphere", (r,),
              pos=(centre[0] + x, centre[1] + y, centre[2] + z), group=3)


def add_robot(worldbody, body_type: int, prefix: str = "", pos=(0.0, 0.0, 0.385),
              rgba_torso: str | None = None, bumpers: bool = False, servo_attrs=None,
              sole_spheres: bool = False):
    """Append one Nao of `body_type` (bodies, joints, geoms) under `worldbody`; with
    ``sole_spheres`` its sole boxes also carry their floor spheres."""
    global _SERVO_ATTRS
    _SERVO_ATTRS = servo_attrs or {}
    if body_type not in C.BODY_TYPES:
        raise ValueError(f"body_type must be 0-4, got {body_type}")
    p = C.TYPE_PARAMS[body_type]
    M = C.MASSES
    P = prefix

    def jn(n):  # joint names carry the prefix too
        return P + n

    torso = ET.SubElement(worldbody, "body", name=P + "torso", pos=_fmt(pos))
    ET.SubElement(torso, "freejoint", name=P + "root")
    ET.SubElement(torso, "inertial", pos="0 0 0", mass=_fmt(M["torso"]),
                  diaginertia=_fmt(_box_inertia(M["torso"], _srv_size(0.10, 0.10, 0.18))))
    _geom(torso, P + "torso", "box", (0.05, 0.05, 0.09), rgba=rgba_torso or _RGBA["body"])
    ET.SubElement(torso, "site", name=P + "imu", pos="0 0 0", size="0.01")
    if bumpers:
        _bumper(torso, P + "bump_torso", 0.055, 0.05)

    # head
    neck = _body(torso, P + "neck", _srv(0, 0, 0.09), M["neck"],
                 _capsule_inertia(M["neck"], 0.015, 0.08))
    _hinge_p(neck, jn("hj1"), "hj1", (0, 0, 1))
    _geom(neck, P + "neck", "capsule", (0.015, 0.04), rgba=_RGBA["joint"])
    head = _body(neck, P + "head", _srv(0, 0, 0.065), M["head"], _sphere_inertia(M["head"], 0.065))
    _hinge_p(head, jn("hj2"), "hj2", _srv(1, 0, 0), _srv(0, 0, -0.005))
    _geom(head, P + "head", "sphere", (0.065,), rgba=_RGBA["body"])

    for side, sx in (("l", -1.0), ("r", 1.0)):  # server X of the left side is negative
        sh = _body(torso, P + f"{side}_shoulder", _srv(sx * 0.098, 0, 0.075), M["shoulder"],
                   _sphere_inertia(M["shoulder"], 0.01))
        _hinge_p(sh, jn(f"{side}aj1"), f"{side}aj1", _srv(1, 0, 0))
        _geom(sh, P + f"{side}_shoulder_vis", "sphere", (0.01,), collider=False,
              rgba=_RGBA["joint"])
        ua_off = (sx * 0.01, 0.02, 0.0)
        ua = _body(sh, P + f"{side}_upperarm", _srv(*ua_off), M["upperarm"],
                   _box_inertia(M["upperarm"], _srv_size(0.07, 0.08, 0.06)))
        _hinge_p(ua, jn(f"{side}aj2"), f"{side}aj2", _srv(0, 0, 1), _srv(*[-v for v in ua_off]))
        _geom(ua, P + f"{side}_upperarm", "box", _half(_srv_size(0.07, 0.08, 0.06)),
              rgba=_RGBA["limb"])
        el = _body(ua, P + f"{side}_elbow", _srv(-sx * 0.01, p["elbow_y"], 0.009), M["elbow"],
                   _sphere_inertia(M["elbow"], 0.01))
        _hinge_p(el, jn(f"{side}aj3"), f"{side}aj3", _srv(0, 1, 0))
        _geom(el, P + f"{side}_elbow_vis", "sphere", (0.01,), collider=False, rgba=_RGBA["joint"])
        la = _body(el, P + f"{side}_lowerarm", _srv(0, 0.05, 0), M["lowerarm"],
                   _box_inertia(M["lowerarm"], _srv_size(0.05, 0.11, 0.05)))
        _hinge_p(la, jn(f"{side}aj4"), f"{side}aj4", _srv(0, 0, 1), _srv(0, -0.05, 0))
        _geom(la, P + f"{side}_lowerarm", "box", _half(_srv_size(0.05, 0.11, 0.05)),
              rgba=_RGBA["limb"])

    for side, sx in (("l", -1.0), ("r", 1.0)):
        h1 = _body(torso, P + f"{side}_hip1", _srv(sx * p["hip1_x"], -0.01, -0.115), M["hip1"],
                   _sphere_inertia(M["hip1"], 0.01))
        # hip yaw-pitch: server axis (-0.7071, 0, -0.7071) left, (-0.7071, 0, +0.7071) right
        _hinge_p(h1, jn(f"{side}lj1"), f"{side}lj1", _srv(-0.7071, 0, sx * 0.7071))
        _geom(h1, P + f"{side}_hip_vis", "sphere", (0.01,), collider=False, rgba=_RGBA["joint"])
        h2 = _body(h1, P + f"{side}_hip2", (0, 0, 0), M["hip2"], _sphere_inertia(M["hip2"], 0.01))
        _hinge_p(h2, jn(f"{side}lj2"), f"{side}lj2", _srv(0, 1, 0))
        th = _body(h2, P + f"{side}_thigh", _srv(0, 0.01, p["thigh_z"]), M["thigh"],
                   _box_inertia(M["thigh"], _srv_size(0.07, 0.07, 0.14)))
        _hinge_p(th, jn(f"{side}lj3"), f"{side}lj3", _srv(1, 0, 0), _srv(0, -0.01, -p["thigh_z"]))
        _geom(th, P + f"{side}_thigh", "box", _half(_srv_size(0.07, 0.07, 0.14)),
              rgba=_RGBA["limb"])
        if bumpers:
            _bumper(th, P + f"bump_{side}_thigh", 0.035, 0.045)
        sk = _body(th, P + f"{side}_shank", _srv(0, 0.005, C.SHANK_REL_THIGH_Z), M["shank"],
                   _box_inertia(M["shank"], _srv_size(0.08, 0.07, 0.11)))
        _hinge_p(sk, jn(f"{side}lj4"), f"{side}lj4", _srv(1, 0, 0),
                 _srv(0, -0.01, C.KNEE_ANCHOR_Z))
        _geom(sk, P + f"{side}_shank", "box", _half(_srv_size(0.08, 0.07, 0.11)),
              rgba=_RGBA["limb"])
        if bumpers:
            _bumper(sk, P + f"bump_{side}_shank", 0.035, 0.035)
        an = _body(sk, P + f"{side}_ankle", _srv(0, -0.01, p["ankle_z"]), M["ankle"],
                   _sphere_inertia(M["ankle"], 0.01))
        _hinge_p(an, jn(f"{side}lj5"), f"{side}lj5", _srv(1, 0, 0))
        _geom(an, P + f"{side}_ankle_vis", "sphere", (0.01,), collider=False, rgba=_RGBA["joint"])
        foot_pos = _srv(0, 0.03, C.FOOT_REL_ANKLE_Z)
        toe = p["toe_length"]
        if toe == 0.0:
            ft = _body(an, P + f"{side}_foot", foot_pos, M["foot"],
                       _box_inertia(M["foot"], _srv_size(0.08, 0.16, 0.02)))
            _hinge_p(ft, jn(f"{side}lj6"), f"{side}lj6", _srv(0, 1, 0), _srv(0, -0.03, 0.035))
            _geom(ft, P + f"{side}_foot", "box", _half(_srv_size(0.08, 0.16, 0.02)),
                  rgba=_RGBA["foot"])
            if sole_spheres:
                _sole_spheres(ft, P + f"{side}_foot", _half(_srv_size(0.08, 0.16, 0.02)),
                              (0.0, 0.0, 0.0))
            ET.SubElement(ft, "site", name=P + f"{side}_sole", pos=_fmt((0, 0, -0.01)),
                          size="0.005")
        else:
            # type 4: the 0.16 m foot envelope is split into a 0.1245 m foot and the toe box
            flen = 0.16 - toe
            fc = _srv(0, -toe / 2, 0)  # foot box centre, shifted back inside the envelope
            ft = _body(an, P + f"{side}_foot", foot_pos, C.TYPE4_FOOT_MASS,
                       _box_inertia(C.TYPE4_FOOT_MASS, _srv_size(0.08, flen, 0.02)), ipos=fc)
            _hinge_p(ft, jn(f"{side}lj6"), f"{side}lj6", _srv(0, 1, 0), _srv(0, -0.03, 0.035))
            _geom(ft, P + f"{side}_foot", "box", _half(_srv_size(0.08, flen, 0.02)), pos=fc,
                  rgba=_RGBA["foot"])
            if sole_spheres:
                _sole_spheres(ft, P + f"{side}_foot", _half(_srv_size(0.08, flen, 0.02)), fc)
            ET.SubElement(ft, "site", name=P + f"{side}_sole", pos=_fmt((0, 0, -0.01)),
                          size="0.005")
            # toe box 0.08 x toe x 0.01 at the front, its sole flush with the foot's sole
            tp = _srv(0, 0.08 - toe / 2, -0.005)
            tb = _body(ft, P + f"{side}_toe", tp, C.TYPE4_TOE_MASS,
                       _box_inertia(C.TYPE4_TOE_MASS, _srv_size(0.08, toe, 0.01)))
            _hinge_p(tb, jn(f"{side}lj7"), f"{side}lj7", _srv(1, 0, 0), _srv(0, -toe / 2, -0.005))
            _geom(tb, P + f"{side}_toe", "box", _half(_srv_size(0.08, toe, 0.01)),
                  rgba=_RGBA["foot"])
            if sole_spheres:
                _sole_spheres(tb, P + f"{side}_toe", _half(_srv_size(0.08, toe, 0.01)),
                              (0.0, 0.0, 0.0))
    return torso


def _bumper(body, name, r, half):
    """Invisible capsule along the body's z, used only for robot-robot contact pairs."""
    ET.SubElement(body, "geom", name=name, type="capsule", fromto=f"0 0 {-half:g} 0 0 {half:g}",
                  size=f"{r:g}", contype="0", conaffinity="0", mass="0", group="3",
                  rgba="1 0 0 0.2")


def _srv_size(x, y, z):
    """Box full sizes given along server axes -> along MuJoCo body axes (absolute values)."""
    return (y, x, z)


def _half(full):
    return tuple(v / 2 for v in full)


_SERVO_ATTRS: dict = {}


def _hinge_p(body, full_name, base_name, axis, pos=(0, 0, 0)):
    lo, hi = C.JOINT_RANGES_DEG[base_name]
    ET.SubElement(body, "joint", name=full_name, type="hinge", axis=_fmt(axis), pos=_fmt(pos),
                  range=f"{lo:g} {hi:g}", limited="true", **_SERVO_ATTRS)


# --------------------------------------------------------------------------------------
# whole world


def build_mjcf(body_type=0, n_robots: int = 1, with_ball: bool = True,
               options: BuildOptions = BuildOptions(), body_types=None) -> str:
    """MJCF text of a world: field, `n_robots` Naos (types `body_types` or all `body_type`),
    and optionally the ball."""
    types = tuple(body_types) if body_types is not None else (body_type,) * n_robots
    if len(types) != n_robots:
        raise ValueError("body_types must have n_robots entries")
    o = options
    root = ET.Element("mujoco", model=f"nao_t{'-'.join(map(str, types))}")
    ET.SubElement(root, "compiler", angle="degree", inertiafromgeom="false", autolimits="true")
    opt = ET.SubElement(root, "option", timestep=_fmt(o.timestep), iterations=str(o.iterations),
                        ls_iterations=str(o.ls_iterations), solver=o.solver, cone=o.cone,
                        integrator="Euler", gravity="0 0 -9.81")
    ET.SubElement(opt, "flag", eulerdamp="disable")  # only the ball's tiny drag is damping
    if o.linesearch not in ("exact", "mjx"):
        raise ValueError(f"linesearch must be 'exact' or 'mjx', got {o.linesearch!r}")
    if o.linesearch == "exact":
        if (o.solver, o.cone) != ("Newton", "pyramidal"):
            raise ValueError("linesearch='exact' needs solver='Newton' and cone='pyramidal' "
                             "(or pass linesearch='mjx')")
        custom = ET.SubElement(root, "custom")  # read by envs.nao.solver.uses_exact_linesearch
        ET.SubElement(custom, "numeric", name=EXACT_LINESEARCH_TAG, data="1")
    vis = ET.SubElement(root, "visual")
    ET.SubElement(vis, "global", offwidth="640", offheight="480")
    ET.SubElement(vis, "headlight", ambient="0.4 0.4 0.4", diffuse="0.6 0.6 0.6")
    field.add_assets(root)
    wb = ET.SubElement(root, "worldbody")
    field.add_field(wb, o)
    colours = ["0.85 0.85 0.9 1", "0.9 0.55 0.4 1", "0.5 0.8 0.5 1", "0.8 0.8 0.4 1"]
    for i, t in enumerate(types):
        pre = robot_prefix(i, n_robots)
        add_robot(wb, t, pre, pos=(0.0, 1.0 * i, 0.385 + _leg_extra(t)),
                  rgba_torso=colours[i % len(colours)], bumpers=n_robots > 1 and o.robot_robot,
                  servo_attrs=servo_joint_attrs(o), sole_spheres=o.sole_spheres)
    if with_ball:
        field.add_ball(wb)
    contact = ET.SubElement(root, "contact")
    field.add_contact_pairs(contact, types, with_ball, o, sole_sphere_names(wb))
    act = ET.SubElement(root, "actuator")
    for i, t in enumerate(types):
        pre = robot_prefix(i, n_robots)
        speeds = C.max_speeds(t)
        for n in C.joint_names(t):
            ET.SubElement(act, "velocity", name=pre + n, joint=pre + n, kv="0",
                          ctrlrange=f"{-speeds[n]:.9g} {speeds[n]:.9g}",
                          forcerange=f"{-C.MAX_MOTOR_FORCE:g} {C.MAX_MOTOR_FORCE:g}")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def _leg_extra(t):
    l0 = C.leg_lengths(0)
    lt = C.leg_lengths(t)
    return (lt["thigh"] - l0["thigh"]) + (lt["shank"] - l0["shank"])


def build_model(body_type: int = 0, n_robots: int = 1, with_ball: bool = True,
                options: BuildOptions | None = None, body_types=None,
                **option_overrides) -> mujoco.MjModel:
    """Compiled MuJoCo model of the field with `n_robots` Naos and optionally the ball.

    `options` (or keyword overrides of BuildOptions fields, e.g. timestep=0.004) set the
    physics."""
    o = options or BuildOptions()
    if option_overrides:
        o = dataclasses.replace(o, **option_overrides)
    xml = build_mjcf(body_type, n_robots, with_ball, o, body_types)
    m = mujoco.MjModel.from_xml_string(xml)
    if with_ball:
        _set_ball_drag(m)
    return m


def _set_ball_drag(m: mujoco.MjModel) -> None:
    """SimSpark's ball drag (linear 0.01, angular 5e-5) as damping of the ball's free joint."""
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ball_root")
    d0 = m.jnt_dofadr[j]
    m.dof_damping[d0:d0 + 3] = field.BALL_LINEAR_DRAG
    m.dof_damping[d0 + 3:d0 + 6] = field.BALL_ANGULAR_DRAG
