#!/usr/bin/env bash
# The GPU work still open after 2026-12-24 (night), for one device call:
#   bash results/gpu_next.sh SECONDS        (carry .whl, runs/walk_ball)
# The ball walk layers (issue 16's PositionToDribble, then ApproachToKick) in runs/walk_ball,
# set up once from the committed run (generation 30):
#    cp -r results/walk_runs/ball_h200_2026-12-24/walk_ball runs/walk_ball
# It stops at its time limit after a checkpoint and resumes in the next call (carry the run
# folder back, without its jaxcache when the carry is tight: 64 MiB with the ~38 MB of
# wheels). Output: $OUT/walk_run.tgz.
# The T1 getups are no longer here: 40 generations of results/t1_getups_gpu/run.sh learned
# them in MJX only (in MuJoCo C they score the failure value; results/t1_getups_gpu/
# README.md). Their tasks now have self-collision and air in MJX; a new run needs a fresh
# run folder (the old one's task identity differs) and first a GPU measurement of the
# new model's cost (scripts/bench_layer.py --curriculum configs/curriculum/t1.yaml
# --layer T1_GetUp_Back; 2-3 times the old per-step cost on the 2-core CPU).
set -u
end=$(( $(date +%s) + ${1:-560} ))
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
[ -d runs/walk_ball ] || { echo "runs/walk_ball: not set up (see this file's header)" >&2; exit 2; }
left=$(( end - $(date +%s) ))
if [ "$left" -gt 200 ]; then
  G=results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt
  W=results/walk_runs/goto_sprint_h200_2026-12-24/walk/params/all.txt
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/walk_ball/jaxcache EVERY=5 ROOT=runs/walk_ball \
    LAYERS=Walk_PositionToDribble,Walk_ApproachToKick EXTRA="init_params=[$G,$W]" \
    bash results/walk_runs/gpu_walk.sh "$left"
fi
