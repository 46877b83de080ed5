"""``scripts/play.py``: play one robot on a running rcssservermj.

``--skill`` picks the behaviour (``envs.agents.rcssmj.policies.load_player``): ``stand``
(the built-in pose, or ``<params>/<model>_stand.txt``), ``walk`` (the walk engine at
``--walk VX VY VTH``; set ``envs/walk_params/<robot>.txt`` or ``<params>/<model>_walk.txt``),
``getup`` (stand, and get up when lying), ``kick`` (the kick once from where the robot
stands, then stand; ``<params>/<model>_kick.params``). With every skill a robot that lies
for 0.5 s runs the getup for its side (``<params>/<model>_getup_front.params``,
``..._getup_back.params``) unless ``--no-getup``, then holds what the getup tasks learned
with after the skill (``--getup-stand task``: the stand crouched, ankle feedback on the
torso's lean, for 6 s from the skill's start; ``plain``: the stand). Policies are built (and jit-compiled)
before connecting: the server drops an agent that is silent for 5 s in sync modes.
The summary reports cycles, the loop's cycles per wall second, the torso at the start and
the end (ground truth from the perceptions), the distance between them and the getups run.
"""
from __future__ import annotations

import argparse
import math
import sys

from envs.agents.rcssmj.client import AgentClient
from envs.agents.rcssmj.errors import ProtocolError
from envs.agents.rcssmj.perception import is_lying
from envs.agents.rcssmj.policies import GETUP_STANDS, SKILLS, load_player
from envs.agents.rcssmj.robots import ROBOTS, robot_spec


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="play.py", description="Play one robot on a running rcssservermj: stand, walk, "
        "get up or kick, from learned parameter files where --params has them.")
    p.add_argument("--robot", default="T1", choices=sorted(ROBOTS))
    p.add_argument("--params", default=None,
                   help="folder of parameter files: <model>_stand.txt, <model>_walk.txt, "
                        "<model lower>_getup_front.params, ..._getup_back.params, "
                        "..._kick.params (each optional; missing: the built-in / library one)")
    p.add_argument("--skill", default="stand", choices=SKILLS)
    p.add_argument("--walk", nargs=3, type=float, default=(0.3, 0.0, 0.0),
                   metavar=("VX", "VY", "VTH"),
                   help="walk request: m/s forward, m/s left, rad/s (default 0.3 0 0)")
    p.add_argument("--kick-foot", default="left", choices=("left", "right"))
    p.add_argument("--no-getup", action="store_true", help="do not get up after a fall")
    p.add_argument("--getup-stand", default="task", choices=GETUP_STANDS,
                   help="after a getup skill: 'task', the getup tasks' crouched stand with "
                        "ankle feedback for 6 s from the skill's start (what they learned "
                        "with); 'plain', the stand (default task)")
    p.add_argument("--stand-first", type=int, default=0, metavar="N",
                   help="stand N cycles before the skill (time for a trainer to place the "
                        "robot and the ball on the monitor port)")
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
    player = load_player(robot, args.params, args.skill, tuple(args.walk), args.kick_foot,
                         getups=not args.no_getup, stand_first=args.stand_first,
                         getup_stand=args.getup_stand)
    with AgentClient(robot, args.host, args.port, args.team, args.unum, args.timeout) as ag:
        first = ag.wait_first_perception()
        stats = ag.run(player, cycles=args.cycles)
        last = ag.last
    p0, p1 = first.torso_pos, last.torso_pos
    moved = (None if p0 is None or p1 is None
             else round(math.hypot(p1[0] - p0[0], p1[1] - p0[1]), 3))
    return {
        "robot": robot.model, "skill": args.skill, "policy": player.source,
        "cycles": stats.cycles, "cycles_per_s": round(stats.cycles_per_s, 1),
        "sim_seconds": round((stats.sim_end or first.time) - first.time, 2),
        "play_mode": last.play_mode, "start_torso_pos": p0, "torso_pos": p1,
        "moved_m": moved, "lying": is_lying(last, min_height=robot.lying_height),
        "getups": player.getup_count, "events": player.log,
    }


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.cycles is not None and args.cycles < 0:
        parser().error("--cycles must be >= 0")
    if args.stand_first < 0:
        parser().error("--stand-first must be >= 0")
    try:
        result = play(args)
    except (OSError, ConnectionError, ProtocolError, ValueError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"play.py: error: {msg}", file=sys.stderr)
        return 2
    from envs.cli_output import print_result

    print_result(result, args.json)
    return 0
