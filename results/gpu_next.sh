#!/usr/bin/env bash
# The GPU work still open after 2026-12-24 (night), in priority order, for one device call:
#   bash results/gpu_next.sh SECONDS        (carry .whl, runs/t1_getups_sc, runs/walk_ball)
# 1. The T1 getups (issue 20 needs one learned on a GPU): both layers side by side
#    (results/t1_getups_gpu/run.sh), now with self-collision, air and 20 / 30 solver
#    iterations in their MJX model,
#    in a fresh run folder runs/t1_getups_sc (the 40-generation run of 2026-12-24 learned
#    in the old model, which MuJoCo C does not confirm). Its cost per generation on a GPU is
#    not measured (the old model: 19.4 s on an H100; on the 2-core CPU a step of 64 lying
#    worlds takes 74 ms against the old 24-29 ms). It ends with held-out evaluations and a
#    MuJoCo C replay.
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
if [ "$left" -gt 200 ]; then
  [ -d runs/walk_ball ] || { echo "runs/walk_ball: not set up (see this file's header)" >&2; exit 2; }
  G=results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt
  W=results/walk_runs/goto_sprint_h200_2026-12-24/walk/params/all.txt
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/walk_ball/jaxcache EVERY=5 ROOT=runs/walk_ball \
    LAYERS=Walk_PositionToDribble,Walk_ApproachToKick EXTRA="init_params=[$G,$W]" \
    bash results/walk_runs/gpu_walk.sh "$left"
fi
