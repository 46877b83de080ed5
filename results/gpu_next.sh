#!/usr/bin/env bash
# The GPU work still open after 2026-12-24 (evening), in priority order, for one device call:
#   bash results/gpu_next.sh SECONDS        (carry .whl, runs/t1_getups, runs/walk_ball)
# 1. The T1 getups (issue 20 needs one learned on a GPU): T1_GetUp_Front and T1_GetUp_Back
#    side by side in one program (results/t1_getups_gpu/run.sh: concurrent_layers, each from
#    the MuJoCo C search's best candidate for the task's own starts), at the curriculum
#    file's budget, in runs/t1_getups (nothing to set up: the first call starts them).
#    Checked on the 2-core CPU on 2026-12-24 with EXTRA=preset=quick: rc 0, start means
#    -5.955 (front) and -5.785 (back); 8 and 10 of the 40 stored values within 5 % of a bound.
# 2. With the time left, the ball walk layers (issue 16's PositionToDribble, then
#    ApproachToKick) in runs/walk_ball, set up once from the committed run (generation 30):
#    cp -r results/walk_runs/ball_h200_2026-12-24/walk_ball runs/walk_ball
# Each step stops at its time limit after a checkpoint and resumes in the next call (carry
# the run folders back, without their jaxcache when the carry is tight: 64 MiB with the
# ~38 MB of wheels). Outputs: $OUT/t1_getups.tgz, $OUT/walk_run.tgz.
set -u
end=$(( $(date +%s) + ${1:-560} ))
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash results/t1_getups_gpu/run.sh $(( end - $(date +%s) ))
left=$(( end - $(date +%s) ))
if [ "$left" -gt 200 ] && [ -d runs/walk_ball ]; then
  G=results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt
  W=results/walk_runs/goto_sprint_h200_2026-12-24/walk/params/all.txt
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/walk_ball/jaxcache EVERY=5 ROOT=runs/walk_ball \
    LAYERS=Walk_PositionToDribble,Walk_ApproachToKick EXTRA="init_params=[$G,$W]" \
    bash results/walk_runs/gpu_walk.sh "$left"
fi
