"""The K1's walk set of envs/walk_params/k1.txt measured in MuJoCo C (envs.booster.walk:
walk_in_c, summary; 25 cycles standing first): the table of docs/league.md.
    python measure.py > measure.txt"""
import numpy as np

from envs import walk
from envs.booster import walk as bw
from envs.booster.model import build_model

m, eng = build_model("K1"), walk.WalkEngine.for_robot("K1")
p = walk.load_walk_params("K1")
for cmd, cycles in [((0.3, 0, 0), 500), ((0.15, 0, 0), 500), ((0.5, 0, 0), 250),
                    ((0.0, 0, 0.5), 200), ((0.0, 0, 0.5), 500), ((0.0, 0.2, 0), 250),
                    ((0.0, -0.2, 0), 250), ((0.3, 0, 0), 200),
                    ((0.3, 0, 0.3), 250), ((-0.2, 0, 0), 250)]:
    s = bw.summary(bw.walk_in_c("K1", p, np.tile(cmd, (cycles, 1)), eng=eng, m=m), 0.4)
    print(f"request {cmd} {cycles * 0.02:.0f} s: " + ", ".join(
        f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in s.items()))
