"""MuJoCo C stepping of a Nao world with the same servo and observations as the rollout.

For tests, debugging and single-world baselines; the batched MJX harness is envs/rollout.py.
"""
from __future__ import annotations

import mujoco
import numpy as np

from envs.nao.layout import joint_ranges, layout, max_speeds
from envs.nao.obs import Obs, make_obs_c
from envs.nao.servo import ServoConfig, physics_step_c, servo_rows, velocity_command

CYCLE = 0.02  # s, agent cycle


class CSim:
    """One world, stepped one 20 ms agent cycle at a time: P(D) law -> velocity servo."""

    def __init__(self, m: mujoco.MjModel, cfg: ServoConfig | None = None,
                 cycle: float = CYCLE):
        self.m, self.d = m, mujoco.MjData(m)
        self.cfg = cfg if cfg is not None else ServoConfig()
        self.rows = servo_rows(m)
        self.L = layout(m)
        self.n_sub = round(cycle / m.opt.timestep)
        if abs(self.n_sub * m.opt.timestep - cycle) > 1e-9:
            raise ValueError("the timestep must divide the 20 ms cycle")
        self.cycle = cycle
        self.reset()

    def reset(self):
        mujoco.mj_resetData(self.m, self.d)
        mujoco.mj_forward(self.m, self.d)
        self._start()

    def _start(self):
        self.e_prev = np.zeros(self.L.qadr.shape)
        self.prev_vel = np.array(self.d.qvel[self.L.root_dadr[:, None] + np.arange(3)])
        self.t = 0.0
        self.obs = make_obs_c(self.m, self.d, self.L, self.prev_vel, self.cycle, 0.0)

    def beam(self, poses, joint_q=None, ball=None, z=None):
        from envs import field

        mujoco.mj_resetData(self.m, self.d)
        field.beam(self.m, self.d, poses, joint_q, ball, z)
        self._start()

    def velocity(self, targets, scale=1.0):
        """Velocity commands of the P(D) law; ``scale`` multiplies its output per joint (the
        skill language's setscale, as ``envs.rollout.JointCommand.scale``). Non-finite
        targets hold the current angle, as in the rollout."""
        L = self.L
        q = self.d.qpos[L.qadr]
        targets = np.asarray(targets, float).reshape(q.shape)
        targets = np.where(np.isfinite(targets), targets, q)
        cfg = self.cfg if np.all(np.asarray(scale) == 1.0) else self.cfg.replace(
            scale=self.cfg.scale * np.asarray(scale, float))
        vel, e = velocity_command(cfg, targets, q, self.e_prev, joint_ranges(self.m, L),
                                  max_speeds(self.m, L))
        return vel, e

    def step(self, targets=None, velocity=None, scale=1.0) -> Obs:
        """Advance one agent cycle with joint-angle targets (rad; (H,) or (R, H)) and output
        scales, or, if `velocity` is given, with raw velocity commands. Returns the new
        observation."""
        L = self.L
        if velocity is None:
            velocity, self.e_prev = self.velocity(targets, scale)
        self.d.ctrl[L.act] = np.asarray(velocity).reshape(L.act.shape)
        prev_vel = np.array(self.d.qvel[L.root_dadr[:, None] + np.arange(3)])
        for _ in range(self.n_sub):
            physics_step_c(self.m, self.d, self.rows)
        self.t += self.cycle
        self.obs = make_obs_c(self.m, self.d, self.L, prev_vel, self.cycle, self.t)
        return self.obs
