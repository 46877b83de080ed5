#!/usr/bin/env bash
# docs/walk.md's per-direction speed table for one walk set, hand-tuned or learned:
#   bash results/walk_runs/speed_table.sh SET OUTDIR [PARAMS]
# SET: default (the goto block's set), sprint, positioning or approach; PARAMS: a run's
# exported file (its block of SET is read, max_step_size_y tied as the task learns it).
# MuJoCo C, type 0, 20 s per command after the CLI's standing settle. Full speed in each
# direction: 5 m/s (rad/s) asked, above every set's cap (the engine turns a request into
# v * phase_length per phase, clipped to the set's max steps), so the set, not the request,
# decides; and the hand-tuned table's partial requests (backward 0.3, left 0.4 m/s, turn
# 1.5 rad/s, curve 0.5 m/s with 0.6 rad/s). Writes OUTDIR/<name>.json
# (scripts/evaluate.py walk --json) and prints one line per command. Existing files are kept.
set -u
set_name=$1 out=$2 params=${3:-}
export XLA_FLAGS=${XLA_FLAGS:---xla_cpu_enable_concurrency_optimized_scheduler=false}
mkdir -p "$out"
for spec in forward:5,0,0 backward:-5,0,0 left:0,5,0 right:0,-5,0 turn:0,0,5 \
    backward_0.3:-0.3,0,0 left_0.4:0,0.4,0 turn_1.5:0,0,1.5 curve:0.5,0,0.6; do
  name=${spec%%:*} f="$out/${spec%%:*}.json"
  if [ ! -s "$f" ]; then
    python scripts/evaluate.py walk --body-type 0 --set "$set_name" --command="${spec#*:}" \
      --seconds 20 ${params:+--params "$params"} --json >"$f.tmp" && mv "$f.tmp" "$f" || continue
  fi
  echo "$name: $(python -c "import json,sys; d=json.load(open(sys.argv[1])); print({k: d[k] for k in d if k in ('mean_body_velocity','mean_velocity','falls','distance')})" "$f")"
done
