"""What the client plays: the stand, the T1/K1 walk engine, keyframe skills, and a player.

Policies map a ``Perception`` to joint commands (``actuator -> JointCommand``), one call per
20 ms cycle; those with a ``reset()`` start over when it is called.

- :class:`HoldPose`: the same command every cycle (the stand; ``<params>/<model>_stand.txt``:
  ``<actuator>`` lines set stand angles (rad), ``kp.<actuator>`` / ``kd.<actuator>`` gains).
- :class:`WalkPolicy`: the walk engine (``envs.walk.WalkEngine.for_robot``, the set of
  ``envs/walk_params/<robot>.txt`` or ``<params>/<model>_walk.txt``) fed with what the
  server reports (hinge angles, gyro in rad/s, accelerometer), its targets sent with the
  walking gains of ``envs.booster.walk.walk_gains`` -- the loop of ``walk_in_c`` in MuJoCo
  C. The server places robots with their joints at zero, so the first ``ramp`` cycles blend
  from the perceived pose to the engine's targets, and the request starts after ``settle``
  more cycles of standing (``walk_in_c`` starts in the engine's stand and stands 25 cycles).
- :class:`SkillPolicy`: a compiled keyframe skill (``envs.skills``; library ``t1_getup_front``,
  ``t1_getup_back``, ``t1_kick``, parameters overridden by ``<params>/<library name>.params``)
  from the perceived pose: the whole target table is computed when it starts (a skill's
  targets do not depend on sensors), each cycle commands ``q + s (t - q)`` with the stand
  gains as ``envs.booster.skills.run_skill`` does; afterwards its ``after`` (the stand).
- :class:`AfterGetupStand`: what the T1 getup tasks command after the skill (the stand
  crouched, ankle feedback on the perceived lean); the Player's getups end with it.
- :class:`Player`: the requested behaviour, and when the robot lies (torso tilted more than
  60 deg for ``lying_cycles``) the getup for the side it lies on, then the behaviour again.

Everything jitted is compiled when a policy is built (a warm-up call): in ``--sync`` and
``--sequential`` mode the server drops an agent that takes more than 5 s to answer, so
compiling inside the loop would end the game.
"""
from __future__ import annotations

import dataclasses
import os

import mujoco
import numpy as np

from envs.agents.rcssmj.effectors import JointCommand
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.perception import is_lying
from envs.agents.rcssmj.robots import RobotSpec

SKILLS = ("stand", "walk", "getup", "kick")
CYCLE = 0.02  # s


@dataclasses.dataclass(frozen=True)
class HoldPose:
    """Policy: the same joint command every cycle."""

    commands: dict[str, JointCommand]
    source: str

    def __call__(self, perception) -> dict[str, JointCommand]:
        return self.commands

    def reset(self) -> None:
        pass


def stand_policy(robot: RobotSpec) -> HoldPose:
    return HoldPose({a: JointCommand(robot.stand[a], robot.kp[a], robot.kd[a])
                     for a in robot.actuators}, source=f"built-in {robot.model} stand pose")


def stand_from_file(robot: RobotSpec, path: str) -> HoldPose:
    from oll.params import ParamError, read_param_lines  # the one reader of the format

    q, kp, kd = dict(robot.stand), dict(robot.kp), dict(robot.kd)
    tables = {"": q, "kp.": kp, "kd.": kd}
    for line in read_param_lines(path):
        prefix, _, act = line.name.rpartition(".")
        table = tables.get(prefix + "." if prefix else "")
        if table is None or act not in robot.actuators:
            raise ParamError(f"{line.name!r} is not '<actuator>', 'kp.<actuator>' or "
                             f"'kd.<actuator>' of {robot.model}", line.file, line.line, line.col)
        table[act] = line.value
    return HoldPose({a: JointCommand(q[a], kp[a], kd[a]) for a in robot.actuators},
                    source=path)


class AfterGetupStand:
    """Policy: what the T1 getup tasks command once a getup skill has ended -- ``stand``'s
    pose crouched by ``crouch_deg`` with the ankle pitch targets moved against the torso's
    perceived lean (``torso_quat``) and pitch rate (``gyro``, the torso frame), by
    ``envs.booster.tasks.common.after_skill_targets``, the one function the MJX task, its
    null policy and its MuJoCo C replay use; ``stand``'s gains. The defaults are the tasks'
    (``T1GetupConfig``); all zero is ``stand`` exactly. ``hold_cycles`` (None: for ever)
    cycles after a ``reset``, the crouch and both gains ramp down to zero over
    ``release_cycles``, ending on ``stand``: what follows it (the Player's stand or walk)
    then starts from the stand pose (a jump from the crouch to the stand toppled the
    learned back getup in MuJoCo C and on the server; a 0.5 s ramp did not)."""

    def __init__(self, robot: RobotSpec, stand: HoldPose | None = None,
                 crouch_deg: float | None = None, lean_gain: float | None = None,
                 rate_gain: float | None = None, hold_cycles: int | None = None,
                 release_cycles: int = 0):
        from envs.booster.tasks import common
        from envs.booster.tasks.getup import T1GetupConfig

        if robot.model != common.ROBOT:
            raise ValueError(f"the after-getup stand is the {common.ROBOT} getup tasks'; "
                             f"{robot.model} has no getup")
        d = T1GetupConfig()
        self.crouch_deg = d.after_crouch_deg if crouch_deg is None else float(crouch_deg)
        self.lean_gain = d.after_lean_gain if lean_gain is None else float(lean_gain)
        self.rate_gain = d.after_rate_gain if rate_gain is None else float(rate_gain)
        T1GetupConfig(after_crouch_deg=self.crouch_deg, after_lean_gain=self.lean_gain,
                      after_rate_gain=self.rate_gain).resolve()  # the tasks' range checks
        self.robot, self._targets = robot, common.after_skill_targets
        stand = stand or stand_policy(robot)
        c = [stand.commands[a] for a in robot.actuators]
        self.stand_q = np.array([x.q for x in c], np.float64)
        self.kp = np.array([x.kp for x in c], np.float64)
        self.kd = np.array([x.kd for x in c], np.float64)
        if (hold_cycles is not None and hold_cycles < 0) or release_cycles < 0:
            raise ValueError(f"hold_cycles {hold_cycles} / release_cycles {release_cycles} "
                             "must be >= 0")
        self.hold_cycles, self.release_cycles = hold_cycles, int(release_cycles)
        self.source = (f"{stand.source}, crouched {self.crouch_deg:g} deg, ankle feedback "
                       f"{self.lean_gain:g} / {self.rate_gain:g}")
        if hold_cycles is not None:
            self.source += f", released after {hold_cycles} cycles over {release_cycles}"
        self.reset()

    def share(self) -> float:
        """How much of the crouch and the gains the next call applies: 1 while held, then
        down to 0 over ``release_cycles``."""
        if self.hold_cycles is None or self.k < self.hold_cycles:
            return 1.0
        if self.release_cycles == 0:
            return 0.0
        return max(0.0, 1.0 - (self.k - self.hold_cycles + 1) / self.release_cycles)

    def targets(self, perception, share: float = 1.0) -> np.ndarray:
        """Joint targets (actuator order) for this perception, crouch and gains times
        ``share``."""
        if perception.torso_quat is None or perception.gyro is None:
            raise ProtocolError("the after-getup stand needs the torso orientation (quat) "
                                "and the gyro in every perception")
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, np.asarray(perception.torso_quat, np.float64))
        return self._targets(self.stand_q, share * self.crouch_deg, share * self.lean_gain,
                             share * self.rate_gain, R.reshape(3, 3), float(perception.gyro[1]))

    def __call__(self, perception) -> dict[str, JointCommand]:
        t = self.targets(perception, self.share())
        self.k += 1
        return {a: JointCommand(float(t[i]), float(self.kp[i]), float(self.kd[i]))
                for i, a in enumerate(self.robot.actuators)}

    def reset(self) -> None:
        self.k = 0


def _check_dir(params_dir: str | None) -> None:
    if params_dir and not os.path.isdir(params_dir):
        raise FileNotFoundError(f"--params {params_dir!r} is not a directory")


def _param_path(params_dir: str | None, name: str) -> str | None:
    _check_dir(params_dir)
    if not params_dir:
        return None
    path = os.path.join(params_dir, name)
    return path if os.path.exists(path) else None


def load_policy(robot: RobotSpec, params_dir: str | None) -> HoldPose:
    """The learned stand if ``params_dir`` holds ``<model>_stand.txt``, else the built-in."""
    path = _param_path(params_dir, f"{robot.model}_stand.txt")
    return stand_from_file(robot, path) if path else stand_policy(robot)


def _angles(robot: RobotSpec, perception) -> np.ndarray:
    """Perceived joint angles (rad) in actuator order."""
    return np.array(list(robot.joint_angles(perception).values()), np.float64)


# -- the walk ----------------------------------------------------------------------------
def walk_params(model: str, path: str | None = None):
    """(WalkParams, source): the built-in set of ``envs/walk_params/<model>.txt``, with the
    names a file at ``path`` lists overriding it. A file uses that format (``utwalk_<name>``
    lines; bare ``<name>`` works too, and so does ``<model>_walk.<name>``, the walk block of a
    robot curriculum's training files, e.g. ``params/T1_Walk_ToTarget.txt``; lines of the
    other sets, ``sprint_`` ``pos_`` ``app_``, are ignored); an unknown name is a
    ``ParamError`` naming file:line."""
    from envs.walk import SET_PREFIXES, WalkParams, param_file, walk_param_dict
    from oll.params import ParamError, read_param_lines

    values = walk_param_dict(model)
    if path is None:
        return WalkParams.from_dict(values), param_file(model)
    own = SET_PREFIXES["default"]
    others = tuple(p for k, p in SET_PREFIXES.items() if k != "default")
    for line in read_param_lines(path):
        name = line.name.removeprefix(own).removeprefix(f"{model.lower()}_walk.")
        if name in values:
            values[name] = line.value
        elif not name.startswith(others):
            raise ParamError(f"{line.name!r} is not a walk parameter of {model} "
                             f"({own}<name> or <name>, <name> one of {', '.join(values)})",
                             line.file, line.line, line.col)
    return WalkParams.from_dict(values), path


class WalkPolicy:
    """The walk engine on the live perceptions (see the module doc). ``command`` is
    (vx m/s, vy m/s, vtheta rad/s); it may be changed between cycles."""

    def __init__(self, robot: RobotSpec, params=None, command=(0.0, 0.0, 0.0),
                 source: str | None = None, ramp: int = 50, settle: int = 25, engine=None):
        import jax.numpy as jnp

        from envs.booster.walk import jitted_step, walk_gains
        from envs.walk import WalkEngine, WalkSensors

        if params is None:
            params, src = walk_params(robot.model)
            source = source or src
        self.robot, self.params, self.source = robot, params, source or "walk parameters"
        self.command = tuple(float(c) for c in command)
        self.ramp, self.settle = int(ramp), int(settle)
        self.engine = engine if engine is not None else WalkEngine.for_robot(robot.model)
        if tuple(self.engine.names) != tuple(robot.actuators):
            raise ValueError(f"walk engine joints {self.engine.names} are not the "
                             f"{robot.model} actuators {robot.actuators}")
        self._jnp, self._sensors = jnp, WalkSensors
        self._step = jitted_step(self.engine)
        self.kp, self.kd = (np.asarray(g, np.float64) for g in walk_gains(robot.model))
        self.reset()
        # compile now (the server drops agents that take more than 5 s to answer)
        q = np.array([robot.stand[a] for a in robot.actuators])
        self._engine_step(q, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81), (0.0, 0.0, 0.0))
        self.reset()

    def reset(self) -> None:
        self.state = self.engine.init()
        self.k = 0
        self._from: np.ndarray | None = None

    @property
    def walking(self) -> bool:
        """True once the request is being sent (after the ramp and the settle)."""
        return self.k >= self.ramp + self.settle

    def _engine_step(self, q, gyro, acc, command) -> np.ndarray:
        jnp = self._jnp
        sen = self._sensors(q=jnp.asarray(q, jnp.float32), gyro=jnp.asarray(gyro, jnp.float32),
                            accel=jnp.asarray(acc, jnp.float32))
        self.state, tgt = self._step(self.params, self.state,
                                     jnp.asarray(command, jnp.float32), sen)
        return np.asarray(tgt, np.float64)

    def __call__(self, perception) -> dict[str, JointCommand]:
        q = _angles(self.robot, perception)
        cmd = self.command if self.walking else (0.0, 0.0, 0.0)
        tgt = self._engine_step(q, perception.gyro or (0.0, 0.0, 0.0),
                                perception.acc or (0.0, 0.0, 9.81), cmd)
        if self.k < self.ramp:
            if self._from is None:
                self._from = q
            a = (self.k + 1) / self.ramp
            tgt = self._from + a * (tgt - self._from)
        self.k += 1
        return {a: JointCommand(float(tgt[i]), float(self.kp[i]), float(self.kd[i]))
                for i, a in enumerate(self.robot.actuators)}


def load_walk(robot: RobotSpec, params_dir: str | None = None, command=(0.3, 0.0, 0.0),
              **kw) -> WalkPolicy:
    """The walk with ``<params>/<model>_walk.txt`` if there, else the built-in set."""
    params, src = walk_params(robot.model, _param_path(params_dir, f"{robot.model}_walk.txt"))
    return WalkPolicy(robot, params, command, source=src, **kw)


# -- keyframe skills ---------------------------------------------------------------------
class SkillPolicy:
    """One run of a compiled keyframe skill from the pose it starts in, then ``after``
    (default: the stand). ``done`` once the skill's last keyframe has been commanded."""

    def __init__(self, robot: RobotSpec, skill, theta=None, source: str | None = None,
                 after=None):
        from envs.skills import engine as E

        self.robot, self.skill, self.source = robot, skill, source or skill.name
        self.theta = np.asarray(skill.defaults if theta is None else theta, np.float64)
        if tuple(skill.effector_names) != tuple(robot.actuators):
            raise ValueError(f"skill {skill.name} drives {skill.effector_names}, not the "
                             f"{robot.model} actuators")
        self.after = after if after is not None else stand_policy(robot)
        self._E = E
        self.n_cycles = round(skill.duration(self.theta, CYCLE) / CYCLE) + 1  # at most
        self.kp = np.array([robot.kp[a] for a in robot.actuators])
        self.kd = np.array([robot.kd[a] for a in robot.actuators])
        self._table(np.array([robot.stand[a] for a in robot.actuators]))  # compile now
        self.reset()

    def _table(self, q0):
        t, s = self._E.skill_table(self.skill, self.theta, q0, CYCLE)
        return np.asarray(t, np.float64), np.asarray(s, np.float64)

    def reset(self) -> None:
        self.targets = self.scales = None
        self.k = 0
        self.start_q: np.ndarray | None = None
        if hasattr(self.after, "reset"):
            self.after.reset()

    @property
    def cycles(self) -> int | None:
        return None if self.targets is None else len(self.targets)

    @property
    def done(self) -> bool:
        return self.targets is not None and self.k >= len(self.targets)

    def __call__(self, perception) -> dict[str, JointCommand]:
        q = _angles(self.robot, perception)
        if self.targets is None:
            self.start_q = q
            self.targets, self.scales = self._table(q)
        if self.k >= len(self.targets):
            self.k += 1
            return self.after(perception)
        t = q + self.scales[self.k] * (self.targets[self.k] - q)
        self.k += 1
        return {a: JointCommand(float(t[i]), float(self.kp[i]), float(self.kd[i]))
                for i, a in enumerate(self.robot.actuators)}


def skill_library_name(model: str, skill: str) -> str:
    """``t1_getup_front`` for ("T1", "getup_front")."""
    return f"{model.lower()}_{skill}"


def load_skill_policy(robot: RobotSpec, skill: str, params_dir: str | None = None,
                      which: str | None = None, after=None) -> SkillPolicy:
    """Library skill ``<model>_<skill>`` (e.g. ``t1_kick``; ``which`` picks one of the file's
    skills, e.g. ``T1_KICK_RIGHT``), its defaults overridden by ``<params>/<that
    name>.params`` when that file exists."""
    compiled, src = load_library_skill(robot.model, skill, params_dir, which)
    return SkillPolicy(robot, compiled, source=src, after=after)


def load_library_skill(model: str, skill: str, params_dir: str | None = None,
                       which: str | None = None):
    """(compiled skill, source): library ``<model>_<skill>`` with ``<params>/<that
    name>.params`` over its defaults when that file exists (what :func:`load_skill_policy`
    plays; envs.agents.rcssmj.gap measures the same skill in MJX and MuJoCo C)."""
    from envs.skills.compiler import load_skill

    name = skill_library_name(model, skill)
    path = _param_path(params_dir, f"{name}.params")
    compiled = load_skill(name, robot=model, which=which,
                          extra_param_files=[path] if path else [])
    return compiled, f"{name}{'/' + which if which else ''} ({path or 'library defaults'})"


class Delayed:
    """``first`` for ``cycles`` cycles, then ``then`` (e.g. stand while a trainer places the
    robot and the ball, then kick). ``after`` is ``then``'s, so a Player resumes a delayed
    one-shot skill with what follows it."""

    def __init__(self, first, then, cycles: int):
        self.first, self.then, self.cycles_first = first, then, int(cycles)
        self.source = getattr(then, "source", "delayed")
        if hasattr(then, "after"):
            self.after = then.after
        self.reset()

    def reset(self) -> None:
        self.k = 0
        for p in (self.first, self.then):
            if hasattr(p, "reset"):
                p.reset()

    def __call__(self, perception):
        self.k += 1
        return (self.first if self.k <= self.cycles_first else self.then)(perception)


# -- the player --------------------------------------------------------------------------
def face_down(perception) -> bool:
    """Lying on the front: the torso's forward (x) axis points below the horizon."""
    w, x, y, z = perception.torso_quat
    return 2.0 * (x * z - w * y) < 0.0


class Player:
    """The behaviour ``main``; when the robot has lied for ``lying_cycles`` cycles, the getup
    for its side (``getups``: {True: face-down getup, False: face-up getup}), then, once it
    stands, ``main`` again from its start (``main.reset()``; a one-shot skill such as the
    kick resumes with what follows it, its ``after``). A getup decides, ``lying_cycles``
    after its skill and no sooner than ``settle_cycles`` after its start (what follows the
    skill, its ``after``, runs until then), whether the robot is up; still lying, it is
    retried. ``log`` lists (cycle, event) pairs."""

    def __init__(self, robot: RobotSpec, main, getups: dict | None = None,
                 lying_cycles: int = 25, source: str | None = None, settle_cycles: int = 0):
        self.robot, self.main, self.getups = robot, main, getups or {}
        self.lying_cycles, self.settle_cycles = int(lying_cycles), int(settle_cycles)
        self.source = source or getattr(main, "source", "player")
        self.resume = getattr(main, "after", main)  # what runs after a getup
        self.reset()

    def reset(self) -> None:
        self.k = 0
        self.lying_for = 0
        self.active = self.main  # the behaviour (main, or what resumes after a getup)
        self.getup = None  # the getup running, if any
        self.getup_count = 0
        self.log: list[tuple[int, str]] = []
        self.main.reset()

    def _lying(self, p) -> bool:
        return p.torso_quat is not None and is_lying(p)

    def _start_getup(self, perception, again: str = "") -> None:
        down = face_down(perception)
        self.getup = self.getups[down]
        self.getup.reset()
        self.getup_count += 1
        self.log.append((self.k, f"getup {'front' if down else 'back'}{again}"))

    def __call__(self, perception) -> dict[str, JointCommand]:
        self.k += 1
        self.lying_for = self.lying_for + 1 if self._lying(perception) else 0
        if self.getup is None:
            if self.getups and self.lying_for >= self.lying_cycles:
                self._start_getup(perception)
        elif self.getup.done and self.getup.k >= max(self.getup.cycles + self.lying_cycles,
                                                     self.settle_cycles):
            # the skill ran and its after held lying_cycles (and settle_cycles from its
            # start): up -> resume, still lying -> again
            if self.lying_for == 0:
                self.getup = None
                if self.active is self.main:
                    self.active = self.resume
                self.active.reset()
                self.log.append((self.k, "up"))
            else:
                self._start_getup(perception, " again")
        return (self.getup or self.active)(perception)


GETUP_STANDS = ("task", "plain")
GETUP_RELEASE = 50  # cycles (1 s) over which the after-getup stand ramps to the stand


def load_player(robot: RobotSpec, params_dir: str | None = None, skill: str = "stand",
                walk_command=(0.3, 0.0, 0.0), kick_foot: str = "left",
                getups: bool = True, stand_first: int = 0,
                getup_stand: str = "task") -> Player:
    """What ``scripts/play.py --skill`` runs: ``stand`` (hold the stand), ``walk`` (the walk
    engine at ``walk_command``), ``getup`` (stand; lying, get up), ``kick`` (the kick once
    from the pose it starts in, then stand); with ``getups`` every one of them gets up
    after a fall (only the T1 has getup skills). ``stand_first`` cycles of stand come first
    (time for a trainer to place the robot and the ball). After a getup skill,
    ``getup_stand``: ``task`` (default) holds :class:`AfterGetupStand`, what the getup tasks
    learned with, to the end of their scoring window (about 6 s from the skill's start),
    releases it into the stand over ``GETUP_RELEASE`` cycles, and then the behaviour
    resumes; ``plain``, the stand, deciding 0.5 s after the skill."""
    if skill not in SKILLS:
        raise ValueError(f"unknown skill {skill!r}; known: {', '.join(SKILLS)}")
    if getup_stand not in GETUP_STANDS:
        raise ValueError(f"unknown getup stand {getup_stand!r}; known: "
                         f"{', '.join(GETUP_STANDS)}")
    stand = load_policy(robot, params_dir)
    if skill == "walk":
        main = load_walk(robot, params_dir, walk_command)
    elif skill == "kick":
        if kick_foot not in ("left", "right"):
            raise ValueError(f"kick foot {kick_foot!r} must be left or right")
        main = load_skill_policy(robot, "kick", params_dir,
                                 which=f"{robot.model}_KICK_{kick_foot.upper()}", after=stand)
    else:
        main = stand
    if stand_first > 0 and main is not stand:
        main = Delayed(stand, main, stand_first)
    table, settle = {}, 0
    if getups or skill == "getup":
        try:
            sides = [load_skill_policy(robot, f"getup_{side}", params_dir)
                     for side in ("front", "back")]
        except FileNotFoundError:
            if skill == "getup":
                raise FileNotFoundError(f"no getup skills for {robot.model} "
                                        f"(envs/skills/library/{robot.model.lower()}_getup_*)"
                                        ) from None
            sides = []
        if sides:
            if getup_stand == "task":
                from envs.booster.tasks.getup import WINDOW

                window = round(WINDOW / CYCLE)
                settle = window + GETUP_RELEASE
                for p in sides:  # held to the window's end, then released
                    p.after = AfterGetupStand(robot, stand, hold_cycles=max(
                        window - p.n_cycles, 0), release_cycles=GETUP_RELEASE)
            else:
                for p in sides:
                    p.after = stand
            table = {True: sides[0], False: sides[1]}
    srcs = [getattr(main, "source", skill)] + [p.source for p in table.values()]
    if table:
        srcs.append(f"after a getup: {table[True].after.source}")
    return Player(robot, main, table, source="; ".join(srcs), settle_cycles=settle)
