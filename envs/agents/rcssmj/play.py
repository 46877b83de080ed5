"""``scripts/play.py``: play one robot on a running rcssservermj.

Today this holds the stand (the built-in pose, or ``<params>/<model>_stand.txt``): no T1/K1
walk, getup or kick exists in this repository yet. The summary line reports cycles, the
loop's cycles per wall second, and the torso at the end (ground truth from the perceptions).
"""
from __future__ import annotations

import argparse
import sys

from envs.agents.rcssmj.client import AgentClient
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.perception import is_lying
from envs.agents.rcssmj.policies import load_policy
from envs.agents.rcssmj.robots import ROBOTS, robot_spec


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="play.py", description="Play one robot on a running rcssservermj (holds the "
        "stand today: no T1/K1 walk, getup or kick exists in this repository yet).")
    p.add_argument("--robot", default="T1", choices=sorted(ROBOTS))
    p.add_argument("--params", default=None, help="folder of learned parameter files")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=60000, help="the server's agent port")
    p.add_argument("--team", default="oll")
    p.add_argument("--unum", type=int, default=1, help="player number 1-99")
    p.add_argument("--cycles", type=int, default=None,
                   help="cycles to play (50 per simulated second); default: until the "
                        "server closes the connection")
    p.add_argument("--timeout", type=float, default=10.0,
                   help="seconds to wait for a perception before giving up")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    return p


def play(args) -> dict:
    robot = robot_spec(args.robot)
    policy = load_policy(robot, args.params)
    with AgentClient(robot, args.host, args.port, args.team, args.unum, args.timeout) as ag:
        first = ag.wait_first_perception()
        stats = ag.run(policy, cycles=args.cycles)
        last = ag.last
    return {
        "robot": robot.model, "policy": policy.source, "cycles": stats.cycles,
        "cycles_per_s": round(stats.cycles_per_s, 1),
        "sim_seconds": round((stats.sim_end or first.time) - first.time, 2),
        "play_mode": last.play_mode, "torso_pos": last.torso_pos,
        "lying": is_lying(last, min_height=robot.lying_height),
    }


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.cycles is not None and args.cycles < 0:
        parser().error("--cycles must be >= 0")
    try:
        result = play(args)
    except (OSError, ConnectionError, ProtocolError, ValueError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"play.py: error: {msg}", file=sys.stderr)
        return 2
    from envs.cli_output import print_result

    print_result(result, args.json)
    return 0
