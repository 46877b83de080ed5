"""MuJoCo C stepping of a Booster world, ours or the server's own, one 20 ms cycle at a time.

`CSim(build_model(...), robot)` drives our model (one motor per joint, torque from
envs.booster.servo). `server_world(robot)` loads the server's original soccer world and
robot (from the cache: `python -m envs.booster.assets --wheel ...`) and attaches the robot
as the server does; `CSim(m, robot, server=True)` then commands it as the server's
`ctrl_motor` does: it writes the gains into the position/velocity actuators' gain and bias
and the targets into their ctrl. Both start from the same state (`reset`), so the two can
be compared step by step.
"""
from __future__ import annotations

import mujoco
import numpy as np

from envs.booster import assets
from envs.booster import constants as C
from envs.booster.model import TORSO, BuildOptions, stand_qpos
from envs.booster.servo import MotorCommand, joints, physics_step_c, stand_command

CYCLE = 0.02  # s
SERVER_PREFIX = "r-"


def server_world(robot: str) -> mujoco.MjModel:
    """The server's soccer world.xml (pitch plane, ball at the centre spot, 5 ms, air) with
    the server's robot.xml attached under the prefix "r-", torso at the origin."""
    C.actuators(robot)
    world = mujoco.MjSpec.from_file(str(assets.cached_world_xml()))
    rob = mujoco.MjSpec.from_file(str(assets.cached_robot_dir(robot) / "robot.xml"))
    world.worldbody.add_frame().attach_body(rob.body(TORSO), SERVER_PREFIX, "")
    return world.compile()


class CSim:
    """One robot, stepped per agent cycle under a MotorCommand (default: our stand)."""

    def __init__(self, m: mujoco.MjModel, robot: str, server: bool = False):
        self.m, self.d, self.robot, self.server = m, mujoco.MjData(m), robot, server
        self.prefix = SERVER_PREFIX if server else ""
        self.J = joints(m, robot, self.prefix, "_tau" if server else "")
        self.torso = m.body(self.prefix + TORSO).id
        self.n_sub = round(CYCLE / m.opt.timestep)
        if server:
            self.a_tau, self.a_pos, self.a_vel = (
                joints(m, robot, self.prefix, k).act for k in ("_tau", "_pos", "_vel"))
        self.reset()

    def reset(self, qpos=None):
        """Stand pose with the soles on the floor (or the given qpos), at rest."""
        mujoco.mj_resetData(self.m, self.d)
        self.d.qpos[:] = stand_qpos(self.m, self.robot, prefix=self.prefix) if qpos is None else qpos
        if self.server and qpos is None:  # the ball from the centre spot to ours
            adr = self.m.jnt_qposadr[self.m.joint("ball-root").id]
            self.d.qpos[adr:adr + 2] = BuildOptions().ball_pos
        mujoco.mj_forward(self.m, self.d)

    @property
    def q(self) -> np.ndarray:
        return self.d.qpos[self.J.qadr].copy()

    @property
    def torso_pos(self) -> np.ndarray:
        return self.d.xpos[self.torso].copy()

    def _server_command(self, cmd: MotorCommand):
        m, d, n = self.m, self.d, len(self.J.act)
        b = np.broadcast_to
        d.ctrl[self.a_tau] = b(cmd.tau, n)
        d.ctrl[self.a_pos] = b(cmd.q, n)
        d.ctrl[self.a_vel] = b(cmd.dq, n)
        m.actuator_gainprm[self.a_pos, 0] = b(cmd.kp, n)
        m.actuator_biasprm[self.a_pos, 1] = -b(cmd.kp, n)
        m.actuator_gainprm[self.a_vel, 0] = b(cmd.kd, n)
        m.actuator_biasprm[self.a_vel, 2] = -b(cmd.kd, n)

    def step(self, cmd: MotorCommand | None = None) -> None:
        """One 20 ms cycle (4 physics steps) with the command held."""
        cmd = cmd if cmd is not None else stand_command(self.robot)
        if self.server:
            self._server_command(cmd)
            mujoco.mj_step(self.m, self.d, self.n_sub)
        else:
            for _ in range(self.n_sub):
                physics_step_c(self.m, self.d, cmd, self.J)

    def run(self, seconds: float, cmd: MotorCommand | None = None) -> dict:
        """Step `seconds` under one command; per cycle: time, torso position, joint angles."""
        t, pos, q = [], [], []
        for k in range(round(seconds / CYCLE)):
            self.step(cmd)
            t.append((k + 1) * CYCLE)
            pos.append(self.torso_pos)
            q.append(self.q)
        return {"t": np.array(t), "torso_pos": np.array(pos), "q": np.array(q)}


def compare_with_server(robot: str, seconds: float = 2.0, tilt: float = 0.0,
                        z: float | None = None, gain_scale: float = 1.0) -> dict:
    """Run the server's own world, our MuJoCo C model and our MJX variant (stepped by
    MuJoCo C) from the same state under the same command for `seconds`: the stand pose
    with the stand gains times `gain_scale`, starting from the stand (soles on the floor)
    or, with `tilt` (rad, pitch about the torso origin, positive forward) and torso height
    `z`, from a pose that falls. Returns per model the torso-height range, the largest
    joint-angle (rad) and torso-position (m) differences to the server's over every cycle,
    and the largest joint error from the stand pose at the end."""
    from envs.booster.model import build_model
    from envs.booster.servo import stand_command

    base = stand_command(robot)
    cmd = base.replace(kp=base.kp * gain_scale, kd=base.kd * gain_scale)
    sims = {"server": CSim(server_world(robot), robot, server=True),
            "c": CSim(build_model(robot, with_ball=True), robot),
            "mjx_variant": CSim(build_model(robot, with_ball=True, mjx=True), robot)}
    runs = {}
    for k, sim in sims.items():
        if tilt or z is not None:
            q = sim.d.qpos.copy()
            adr = sim.m.jnt_qposadr[sim.m.body(sim.torso).jntadr[0]]
            q[adr + 3:adr + 7] = (np.cos(tilt / 2), 0.0, np.sin(tilt / 2), 0.0)
            if z is not None:
                q[adr + 2] = z
            sim.reset(q)
        runs[k] = sim.run(seconds, cmd)
    srv = runs["server"]
    out = {}
    for k, r in runs.items():
        h = r["torso_pos"][:, 2]
        out[k] = {"torso_z_min": float(h.min()), "torso_z_max": float(h.max()),
                  "max_dq": float(np.abs(r["q"] - srv["q"]).max()),
                  "max_dpos": float(np.abs(r["torso_pos"] - srv["torso_pos"]).max()),
                  "pose_err_end": float(np.abs(r["q"][-1] - C.stand_pose(robot)).max())}
    return out


if __name__ == "__main__":  # python -m envs.booster.sim: the comparison, both robots
    import json

    for rob in C.ACTUATORS:
        print(rob, "stand", json.dumps(compare_with_server(rob)))
        print(rob, "fall", json.dumps(compare_with_server(rob, 1.5, tilt=1.2, z=0.45,
                                                          gain_scale=0.2)))
