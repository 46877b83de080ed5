#!/usr/bin/env bash
# The walk layers at the paper's budget (300 x 150, 14 scenarios = the course's legs), one
# layer at a time alone on the card, within one deadline, resumable across calls:
#   bash results/walk_runs/gpu_walk.sh SECONDS
# Walk_GoToTarget first, then Walk_Sprint (which uses and is seeded from it: one run folder,
# runs/walk/, trains both in order). Checkpoints every 10 generations; carry runs/walk back
# to continue. A finished run is evaluated held out on MJX: the held-out course (6 legs, 4
# start draws each: one draw per leg missed the falls on 2026-12-23) and the 10 s forward
# course. Everything goes to $OUT/walk_run.tgz. The getups the walk uses
# after a fall are the registry's (hand-written) unless EXTRA passes the learned ones, e.g.
# EXTRA="init_params=[results/<getup run>/params/all.txt]". EVERY (default 10) is the
# checkpoint interval in generations.
set -u
deadline=$(( $(date +%s) + ${1:-540} ))
root=runs/walk
mkdir -p "$root"
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
if [ "$(cat "$root.rc" 2>/dev/null)" != 0 ]; then
  left=$(( deadline - $(date +%s) - 15 ))
  timer=""; [ -x /usr/bin/time ] && timer="/usr/bin/time -f %e_s_wall -a -o $root.time"
  timeout -s TERM -k 30 "$left" $timer python3 scripts/train.py curriculum=oll2014 \
    "layers=[Walk_GoToTarget,Walk_Sprint]" checkpoint_every=${EVERY:-10} progress=false \
    tensorboard=false run_dir="$root" time_limit_s=$(( left - 20 )) ${EXTRA:-} >>"$root.log" 2>&1
  echo $? >"$root.rc"  # 0 only once both layers are learned (time_limit_s stops with 0)
  [ "$(cat "$root.rc")" = 0 ] && [ ! -s "$root/params/all.txt" ] && echo stopped >"$root.rc"
  echo "== rc=$(cat "$root.rc")"; tail -3 "$root.log"
fi
if [ "$(cat "$root.rc")" = 0 ]; then
  for layer in Walk_GoToTarget Walk_Sprint; do
    for c in heldout:24 forward10:1; do  # heldout: 4 start draws per leg
      out="$root.$layer.${c%%:*}.eval.json"
      [ -s "$out" ] && continue
      left=$(( deadline - $(date +%s) - 10 )); [ "$left" -lt 60 ] && break 2
      timeout -s KILL "$left" python3 scripts/eval_layer.py --layer $layer --option course=${c%%:*} \
        --scenarios ${c##*:} --seed 20261216 --params "$root/params/all.txt" --json \
        > "$out" 2>"$out.err" || rm -f "$out"
    done
  done
fi
tar czf "$OUT/walk_run.tgz" "$root" "$root".*
