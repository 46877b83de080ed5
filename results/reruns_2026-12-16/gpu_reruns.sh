#!/usr/bin/env bash
# The issue-15 reruns still to do, one layer at a time alone on the card, within one
# deadline, resumable across calls:
#   bash results/reruns_2026-12-16/gpu_reruns.sh SECONDS
# GetUp_Front and GetUp_Back start fresh under the new start distribution (pushed, out of
# walking, placed lying): 200 generations x 150 x 4 scenarios; Kick_Long 300 x 150 x 2 (fresh:
# the 2026-12-15 checkpoint belongs to the curriculum before the walk layers' masks and
# scenarios changed, and its identity refuses it). Run folders:
# runs/reruns16/<layer> (checkpoints every 10 generations; carry the folder back to go on).
# A finished layer is evaluated held out: 64 scenarios, seed 20261215. Everything goes to
# $OUT/reruns16.tgz.
# LAYERS lists LAYER:SCENARIOS[:OVERRIDE,OVERRIDE...] (hydra overrides of that layer's
# train.py run, e.g. +task_options.stratified=true); ROOT (default runs/reruns16) is the
# folder of the run folders. The GetUp_Front redo (docs/results.md, 2026-12-23):
#   ROOT=runs/reruns23 LAYERS="GetUp_Front_Primitive:8:+task_options.stratified=true \
#     Kick_Long_Primitive:2" bash results/reruns_2026-12-16/gpu_reruns.sh 560
# CURRICULUM (default oll2014) names configs/curriculum/<name>.yaml, e.g. the T1's walk:
#   CURRICULUM=t1 ROOT=runs/t1 LAYERS="T1_Walk_ToTarget:16" bash results/reruns_2026-12-16/gpu_reruns.sh 560
set -u
deadline=$(( $(date +%s) + ${1:-540} ))
root=${ROOT:-runs/reruns16}
cur=${CURRICULUM:-oll2014}
mkdir -p "$root"
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
for spec in ${LAYERS:-GetUp_Front_Primitive:4 GetUp_Back_Primitive:4 Kick_Long_Primitive:2}; do
  IFS=: read -r layer scen extra <<<"$spec"
  IFS=, read -r -a overrides <<<"${extra:-}"
  if [ "$(cat "$root/$layer.rc" 2>/dev/null)" != 0 ]; then
    left=$(( deadline - $(date +%s) - 15 ))
    [ "$left" -lt 60 ] && break
    timer=""; [ -x /usr/bin/time ] && timer="/usr/bin/time -f %e_s_wall -a -o $root/$layer.time"
    t0=$(date +%s)
    timeout -s TERM -k 30 "$left" $timer \
      python3 scripts/train.py curriculum="$cur" "layers=[$layer]" budget.scenarios="$scen" \
      "${overrides[@]}" checkpoint_every=10 progress=false tensorboard=false run_dir="$root/$layer" \
      time_limit_s=$(( left - 20 )) \
      >>"$root/$layer.log" 2>&1
    echo $? >"$root/$layer.rc"  # 0 only once the layer is learned (time_limit_s stops with 0)
    [ "$(cat "$root/$layer.rc")" = 0 ] && [ ! -s "$root/$layer/params/$layer.txt" ] \
      && echo stopped >"$root/$layer.rc"
    echo "$(( $(date +%s) - t0 ))_s_this_call" >>"$root/$layer.time"
    echo "== $layer rc=$(cat "$root/$layer.rc")"; tail -2 "$root/$layer.log"
  fi
  if [ "$(cat "$root/$layer.rc")" = 0 ] && [ ! -s "$root/$layer.eval.json" ]; then
    left=$(( deadline - $(date +%s) - 10 ))
    [ "$left" -lt 40 ] && break
    timeout -s KILL "$left" python3 scripts/eval_layer.py --curriculum "configs/curriculum/$cur.yaml" \
      --layer "$layer" --scenarios 64 \
      --seed 20261215 --params "$root/$layer/params/$layer.txt" --json \
      > "$root/$layer.eval.json" 2> "$root/$layer.eval.err" || rm -f "$root/$layer.eval.json"
    tail -c 300 "$root/$layer.eval.json" 2>/dev/null; echo
  fi
done
tar czf "$OUT/$(basename "$root").tgz" "$root"
ls -la "$root"
