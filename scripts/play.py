"""Play one robot on a running RCSSServerMJ (the RoboCup 3D league's MuJoCo server).

    python scripts/play.py --robot T1 --params DIR --host 127.0.0.1 --port 60000 --cycles 500
    python scripts/play.py --robot T1 --skill walk --walk 0.3 0 0 --cycles 575
    python scripts/play.py --robot T1 --skill kick --kick-foot left --cycles 200
    python scripts/play.py --robot T1 --skill getup --cycles 400

``--skill stand|walk|getup|kick`` (default stand); every skill gets up after a fall unless
``--no-getup``. ``--params DIR`` may hold ``T1_stand.txt``, ``T1_walk.txt``,
``t1_getup_front.params``, ``t1_getup_back.params``, ``t1_kick.params``; see docs/league.md,
"Playing in RCSSServerMJ". The logic lives in ``envs.agents.rcssmj.play``.
"""
import sys

from envs.agents.rcssmj.play import main

if __name__ == "__main__":
    sys.exit(main())
