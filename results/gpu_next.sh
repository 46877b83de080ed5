#!/usr/bin/env bash
# The GPU work still open after 2026-12-24, in priority order, for one device call (the
# bench rows and the step profile ran on 2026-12-24: results/gpu_bench_2026-12-24/):
#   bash results/gpu_next.sh SECONDS        (carry .whl, runs/walk, runs/t1)
# 1. Walk_GoToTarget generations 201-300, then Walk_Sprint (issue 16; the 2026-12-24 call
#    for it was refused by the run-identity check after step_y_ratio was added; fixed in
#    d7fd11e, and the resume of runs/walk checked on the CPU):
#    results/walk_runs/gpu_walk.sh in runs/walk (set up once from the committed run:
#    cp -r results/walk_runs/goto_h200_2026-12-23/walk runs/walk).
# 2. With the time left, T1_Walk_ToTarget generations 31-150 (issue 20):
#    results/reruns_2026-12-16/gpu_reruns.sh in runs/t1 (set up once:
#    mkdir -p runs/t1 && cp -r results/t1_walk_gpu_2026-12-23/T1_Walk_ToTarget runs/t1/).
# Each step stops at its time limit after a checkpoint and resumes in the next call; the
# compilation caches live in the run folders (runs/walk/jaxcache, runs/t1/jaxcache), so a
# later call skips most of the compile. Outputs: $OUT/walk_run.tgz, $OUT/t1.tgz.
# results/gpu_concurrent.sh runs the same two as two processes on the card at once (the T1
# run stopped if it slows the walk by more than 1.3x); it has not yet run on a card (every
# start of 2026-12-24 was refused). Its T1_LAYERS can add the T1 getup from the C search:
#   T1_LAYERS="T1_Walk_ToTarget:16 T1_GetUp_Back:16:init_params=[results/t1_getup_c_search_2026-12-23/t1_getup_back.taskstarts.best.txt]"
# (that init_params override was checked with preset=quick on the 2-core CPU, 2026-12-24).
set -u
end=$(( $(date +%s) + ${1:-560} ))
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
if [ "$(cat runs/walk.rc 2>/dev/null)" != 0 ] || [ ! -s runs/walk.Walk_Sprint.forward10.eval.json ]; then
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/walk/jaxcache EVERY=5 \
    EXTRA="init_params=[results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt]" \
    bash results/walk_runs/gpu_walk.sh $(( end - $(date +%s) ))
fi
left=$(( end - $(date +%s) ))
if [ "$left" -gt 150 ] && [ -d runs/t1/T1_Walk_ToTarget ]; then
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/t1/jaxcache CURRICULUM=t1 ROOT=runs/t1 \
    LAYERS="T1_Walk_ToTarget:16" bash results/reruns_2026-12-16/gpu_reruns.sh "$left"
fi
