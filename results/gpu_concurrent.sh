#!/usr/bin/env bash
# Two latency-bound layers side by side on one card, as two processes, for one device call:
#   bash results/gpu_concurrent.sh SECONDS        (carry .whl, runs/walk, runs/t1)
# The walk run (results/walk_runs/gpu_walk.sh: Walk_GoToTarget, then Walk_Sprint) starts
# alone; after WARM (default 2) of its checkpoint epochs the T1 walk
# (results/reruns_2026-12-16/gpu_reruns.sh, T1_Walk_ToTarget) joins it. The walk's seconds
# per generation alone and shared are written to $OUT/concurrency.txt; if sharing slows the
# walk by more than SLOWDOWN (default 1.3) times, the T1 run is sent SIGTERM and stops
# after its running epoch (resumable), so the walk, which issue 16 waits on, keeps the card.
# T1_LAYERS (gpu_reruns.sh's LAYERS, default "T1_Walk_ToTarget:16") picks the T1 layers, e.g.
#   T1_LAYERS="T1_GetUp_Back:16:init_params=[results/t1_getup_c_search_2026-12-23/t1_getup_back.taskstarts.best.txt]"
# Each process gets MEM (default 0.45) of the card's memory. Outputs: $OUT/walk_run.tgz,
# $OUT/t1.tgz, $OUT/concurrency.txt, $OUT/*.out.
set -u
end=$(( $(date +%s) + ${1:-560} ))
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
export XLA_PYTHON_CLIENT_MEM_FRACTION=${MEM:-0.45} PYTHONUNBUFFERED=1
report=$OUT/concurrency.txt
metrics=runs/walk/metrics.jsonl
rows() { [ -s "$1" ] && wc -l <"$1" || echo 0; }
# seconds per generation over the metrics rows after the first $2 ones (epoch averages)
rate() { python3 -c "import json,sys,statistics as s; r=[json.loads(l)['wall_time'] for l in open(sys.argv[1])][int(sys.argv[2]):]; print(round(s.median(r),3) if r else 'none', len(r))" "$1" "$2"; }
gpu() { nvidia-smi --query-gpu=utilization.gpu,memory.used --format=csv,noheader; }

JAX_COMPILATION_CACHE_DIR=$PWD/runs/walk/jaxcache EVERY=5 \
  EXTRA="init_params=[results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt]" \
  bash results/walk_runs/gpu_walk.sh $(( end - $(date +%s) )) >"$OUT/walk.out" 2>&1 &
walk=$!
n0=$(rows $metrics)
# alone: until WARM epochs (5 generations each) are logged after the resume's first
until [ "$(rows $metrics)" -ge $(( n0 + 5 * (1 + ${WARM:-2}) )) ] || ! kill -0 $walk 2>/dev/null \
  || [ $(( end - $(date +%s) )) -lt 200 ]; do sleep 2; done
n1=$(( n0 + 5 ))  # the resume's first epoch may hold cache loading: left out
alone=$(rate $metrics $n1)
echo "$(date -u +%T) walk alone: $alone (s/gen, rows); gpu $(gpu)" | tee -a "$report"
left=$(( end - $(date +%s) ))
t1layers=${T1_LAYERS:-T1_Walk_ToTarget:16}
first=""  # the first T1 layer not learned yet: its metrics tell when the T1 run is running
for spec in $t1layers; do
  [ "$(cat "runs/t1/${spec%%:*}.rc" 2>/dev/null)" != 0 ] && { first=${spec%%:*}; break; }
done
if [ "$left" -gt 200 ] && [ -n "$first" ] && kill -0 $walk 2>/dev/null; then
  mkdir -p runs/t1
  t1m=runs/t1/$first/metrics.jsonl
  m0=$(rows $t1m)
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/t1/jaxcache CURRICULUM=t1 ROOT=runs/t1 \
    LAYERS="$t1layers" bash results/reruns_2026-12-16/gpu_reruns.sh "$left" \
    >"$OUT/t1.out" 2>&1 &
  t1=$!
  until [ "$(rows $t1m)" -gt "$m0" ] || ! kill -0 $t1 2>/dev/null; do sleep 2; done
  n2=$(rows $metrics)
  until [ "$(rows $metrics)" -ge $(( n2 + 10 )) ] || ! kill -0 $walk 2>/dev/null \
    || ! kill -0 $t1 2>/dev/null; do sleep 2; done
  shared=$(rate $metrics $(( n2 + 5 )))  # epochs wholly after the T1 run's first one
  echo "$(date -u +%T) walk shared: $shared; T1 $(rate $t1m $m0); gpu $(gpu)" | tee -a "$report"
  python3 - "$report" <<EOF
import sys
alone, shared = "${alone%% *}", "${shared%% *}"
ok = alone != "none" and shared != "none" and float(shared) <= ${SLOWDOWN:-1.3} * float(alone)
open(sys.argv[1], "a").write("keep" if ok else "stop")
EOF
  if [ "$(tail -c 4 "$report")" = stop ]; then
    echo " -> the T1 run stops (SIGTERM)" | tee -a "$report"
    pkill -TERM -f "^python3 scripts/train.py curriculum=t1"  # python only: not timeout or time
  else
    echo " -> both go on" | tee -a "$report"
  fi
  wait $t1
  echo "$(date -u +%T) T1 done: $(tail -1 "$OUT/t1.out")" >>"$report"
fi
wait $walk
echo "$(date -u +%T) walk done: $(tail -1 "$OUT/walk.out")" >>"$report"
