"""A client for RCSSServerMJ (rcsssmj), the RoboCup 3D league's MuJoCo server.

Modules: ``framing`` (length-prefixed messages), ``sexp`` (s-expressions), ``perception``
(typed perceptions, SI units), ``effectors`` (checked joint commands, init, beam),
``client`` (``AgentClient``: the 50 Hz perceive-act loop), ``monitor`` (``MonitorClient``:
trainer commands and the ball / robot positions of the state stream), ``robots`` (T1 / K1
tables), ``policies`` (the stand). See docs/league.md.
"""
from envs.agents.rcssmj.client import AgentClient, RunStats
from envs.agents.rcssmj.effectors import JointCommand, effector_message, init_message
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.framing import FrameDecoder, encode
from envs.agents.rcssmj.monitor import MonitorClient, SceneTracker
from envs.agents.rcssmj.perception import Perception, is_lying, parse_perception
from envs.agents.rcssmj.robots import RobotSpec, robot_spec

__all__ = ["AgentClient", "FrameDecoder", "JointCommand", "MonitorClient", "Perception",
           "ProtocolError", "RobotSpec", "RunStats", "SceneTracker", "effector_message",
           "encode", "init_message", "is_lying", "parse_perception", "robot_spec"]
