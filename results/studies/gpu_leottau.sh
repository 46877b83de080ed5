#!/usr/bin/env bash
# Leottau et al.'s study (../shared/papers/002: SLL / PCLL / CLL / from scratch, 10 seeds
# each) on Walk_PositionToDribble at a GPU scale, within one deadline, resumable across calls:
#   bash results/studies/gpu_leottau.sh SECONDS
# One program: 4 variants x 10 seeds x POPULATION candidates x SCENARIOS full 15 s dribbles
# per generation (defaults 60 generations x 32 x 2: 2,560 rollouts of 775 cycles a
# generation; the layer's paper budget, 300 x 150 x 8, is GENERATIONS=300 POPULATION=150
# SCENARIOS=8). Checkpoints every 5 generations; carry runs/studies/leottau_gpu back to
# continue (a call killed at its deadline resumes from the last checkpoint). The store is the
# registry's (hand-tuned walk sets) unless runs/walk/params/all.txt (results/walk_runs/
# gpu_walk.sh's learned Walk_GoToTarget + Walk_Sprint) is there at the first call: the
# choice is recorded in $root.init and kept. Threshold: the paper's F = 27 (configs/
# leottau.yaml; THRESHOLD=auto takes the worst variant's best mean-curve F). At the end:
# results.json, study.md, tradeoff.json/.md, curves/ (tradeoff.png, leottau_F.png,
# study.png). Everything goes to $OUT/leottau_gpu.tgz.
set -u
deadline=$(( $(date +%s) + ${1:-540} ))
root=runs/studies/leottau_gpu
mkdir -p runs/studies
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
if [ ! -f "$root.init" ]; then
  if [ -s runs/walk/params/all.txt ]; then echo "init_params=[runs/walk/params/all.txt]" >"$root.init"
  else echo "" >"$root.init"; fi
fi
if [ "$(cat "$root.rc" 2>/dev/null)" != 0 ]; then
  left=$(( deadline - $(date +%s) - 20 ))
  t0=$(date +%s)  # (not /usr/bin/time: it dies at SIGTERM and orphans the trainer)
  timeout -s TERM -k 30 "$left" python3 scripts/study.py --config-name leottau \
    generations="${GENERATIONS:-60}" budget.population="${POPULATION:-32}" \
    budget.scenarios="${SCENARIOS:-2}" tradeoff.threshold="${THRESHOLD:-27.0}" \
    checkpoint_every=5 run_dir="$root" time_limit_s=$(( left - 20 )) $(cat "$root.init") \
    ${EXTRA:-} >>"$root.log" 2>&1
  rc=$?; echo "$(( $(date +%s) - t0 ))_s_wall" >>"$root.time"; echo $rc >"$root.rc"  # 0 only once the study is complete (time_limit_s stops with 0)
  [ "$(cat "$root.rc")" = 0 ] && [ ! -s "$root/study.md" ] && echo stopped >"$root.rc"
  echo "== rc=$(cat "$root.rc")"; tail -25 "$root.log"
fi
tar czf "$OUT/leottau_gpu.tgz" "$root" "$root".*
