"""Play one robot on a running RCSSServerMJ (the RoboCup 3D league's MuJoCo server).

    python scripts/play.py --robot T1 --params runs/.../params --host 127.0.0.1 --port 60000 --cycles 500

Holds the stand today (see docs/league.md, "Playing in RCSSServerMJ"); the logic lives in
``envs.agents.rcssmj.play``.
"""
import sys

from envs.agents.rcssmj.play import main

if __name__ == "__main__":
    sys.exit(main())
