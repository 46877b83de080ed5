"""The K1's walk set in the league's own server (rcssservermj 0.2.1, --sequential, its own
venv), through scripts/play.py's library entry: 0.3 m/s forward, CYCLES cycles.
    python server_walk.py [CYCLES] > server_walk.txt"""
import os
import sys

from envs.agents.rcssmj.play import main
from envs.agents.rcssmj.server import ServerProcess, ensure_server_venv

cycles = sys.argv[1] if len(sys.argv) > 1 else "550"
venv = os.path.join(os.path.expanduser("~"), ".cache", "oll-rcssmj", "rcsssmj-0.2.1-venv")
exe = ensure_server_venv(venv, python=sys.executable)
for cmd in (("0.3", "0", "0"), ("0", "0", "0.5")):
    with ServerProcess(exe, mode="--sequential") as srv:
        print("request", cmd, flush=True)
        main(["--robot", "K1", "--port", str(srv.aport), "--skill", "walk", "--walk", *cmd,
              "--cycles", cycles, "--json"])
