#!/usr/bin/env bash
# The walk layers at the paper's budget (300 x 150), one layer at a time alone on the card,
# within one deadline, resumable across calls:
#   bash results/walk_runs/gpu_walk.sh SECONDS
# Walk_GoToTarget first, then Walk_Sprint (which uses and is seeded from it: one run folder,
# runs/walk/, trains both in order). Checkpoints every 10 generations; carry runs/walk back
# to continue. A finished run is evaluated held out on MJX: the held-out course (6 legs, 4
# start draws each: one draw per leg missed the falls on 2026-12-23) and the 10 s forward
# course. Everything goes to $OUT/walk_run.tgz. The getups the walk uses
# after a fall are the registry's (hand-written) unless EXTRA passes the learned ones, e.g.
# EXTRA="init_params=[results/<getup run>/params/all.txt]". EVERY (default 10) is the
# checkpoint interval in generations.
# LAYERS (comma-separated) and ROOT pick other walk layers and their run folder: the two
# ball layers after the two course layers, in a run of their own that starts from the walk
# run's values (they use both course sets and are seeded from the goto set):
#   ROOT=runs/walk_ball LAYERS=Walk_PositionToDribble,Walk_ApproachToKick \
#     EXTRA="init_params=[<getup params>,runs/walk/params/all.txt]" bash results/walk_runs/gpu_walk.sh 560
# A ball layer's held-out check is 64 start draws from a seed the training never used.
# EVAL_OPTIONS adds eval_layer.py flags to every check, so a run trained with a task option
# is measured with it too; the lateral-tie run (docs/results.md, Walk_GoToTarget):
#   ROOT=runs/walk_tie077 LAYERS=Walk_GoToTarget EVAL_OPTIONS="--option step_y_ratio=0.770079" \
#     EXTRA="init_params=[<getup params>] +task_options.step_y_ratio=0.770079" bash results/walk_runs/gpu_walk.sh 560
set -u
deadline=$(( $(date +%s) + ${1:-540} ))
root=${ROOT:-runs/walk}
layers=${LAYERS:-Walk_GoToTarget,Walk_Sprint}
mkdir -p "$root"
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
source "$(dirname "$0")/../snapshot.sh"
snapshot_start walk_run "$root"
if [ "$(cat "$root.rc" 2>/dev/null)" != 0 ]; then
  left=$(( deadline - $(date +%s) - 15 ))
  t0=$(date +%s)  # (not /usr/bin/time: it dies at SIGTERM and orphans the trainer)
  timeout -s TERM -k 30 "$left" python3 scripts/train.py curriculum=oll2014 \
    "layers=[$layers]" checkpoint_every=${EVERY:-10} progress=false \
    tensorboard=false run_dir="$root" time_limit_s=$(( left - 20 )) ${EXTRA:-} >>"$root.log" 2>&1
  rc=$?; echo "$(( $(date +%s) - t0 ))_s_wall" >>"$root.time"; echo $rc >"$root.rc"  # 0 only once every layer is learned (time_limit_s stops with 0)
  [ "$(cat "$root.rc")" = 0 ] && [ ! -s "$root/params/all.txt" ] && echo stopped >"$root.rc"
  echo "== rc=$(cat "$root.rc")"; tail -3 "$root.log"
fi
if [ "$(cat "$root.rc")" = 0 ]; then
  for layer in ${layers//,/ }; do
    case $layer in  # name:scenarios[:course option]; heldout: 4 start draws per leg
      Walk_GoToTarget|Walk_Sprint) checks="heldout:24:course=heldout forward10:1:course=forward10" ;;
      *) checks="starts:64" ;;
    esac
    for c in $checks; do
      IFS=: read -r name n opt <<<"$c"
      out="$root.$layer.$name.eval.json"
      [ -s "$out" ] && continue
      left=$(( deadline - $(date +%s) - 10 )); [ "$left" -lt 60 ] && break 2
      timeout -s KILL "$left" python3 scripts/eval_layer.py --layer $layer ${opt:+--option $opt} ${EVAL_OPTIONS:-} \
        --scenarios $n --seed 20261216 --params "$root/params/all.txt" --json \
        > "$out" 2>"$out.err" || rm -f "$out"
    done
  done
fi
tar czf "$OUT/walk_run.tgz" "$root" "$root".*
snapshot_stop walk_run
