#!/usr/bin/env bash
# The CPU checks of a learned walk set, as docs/results.md reports them (MuJoCo C replays by
# scripts/evaluate.py course, the same agent and score as training; MJX by eval_layer.py):
#   bash results/walk_runs/eval_cpu.sh LAYER PARAMS OUTDIR [GETUP_PARAMS]
# LAYER: Walk_GoToTarget or Walk_Sprint; PARAMS: the walk run's exported file (e.g.
# walk/params/Walk_GoToTarget.g300.mean.txt, or all.txt); GETUP_PARAMS (default the learned
# GetUp_Back of 2026-12-23) goes first, as in training. Writes OUTDIR/c_forward10.json,
# c_gototarget.json, c_heldout.json (noise-free), c_heldout_seed<N>.json for N in SEEDS
# (default 4-11) and mjx_heldout_24_seed7.json (4 start draws per leg). Existing files are
# kept (delete one to redo it). OPTIONS adds task options to every check, as
# "--option KEY=VALUE ..." (both tools take it), e.g. OPTIONS="--option step_y_ratio=0.770079"
# for a run trained with that option.
set -u
layer=$1 params=$2 out=$3
getup=${4:-results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt}
export XLA_FLAGS=${XLA_FLAGS:---xla_cpu_enable_concurrency_optimized_scheduler=false}
mkdir -p "$out"
c() {  # c NAME COURSE [--seed N]
  local f="$out/$1.json"; shift
  [ -s "$f" ] && return
  python scripts/evaluate.py course --course "$1" "${@:2}" ${OPTIONS:-} --layer "$layer" \
    --params "$getup" --params "$params" --json >"$f.tmp" && mv "$f.tmp" "$f"
  echo "$f: $(python -c "import json,sys; d=json.load(open(sys.argv[1])); print({k: d[k] for k in ('score','falls','targets_reached','mean_speed')})" "$f")"
}
c c_forward10 forward10
c c_gototarget gototarget
c c_heldout heldout
for s in ${SEEDS:-4 5 6 7 8 9 10 11}; do c "c_heldout_seed$s" heldout --seed "$s"; done
f="$out/mjx_heldout_24_seed7.json"
if [ ! -s "$f" ]; then
  python scripts/eval_layer.py --layer "$layer" --option course=heldout ${OPTIONS:-} --scenarios 24 \
    --seed 7 --params "$getup" "$params" --json >"$f.tmp" && mv "$f.tmp" "$f"
  tail -c 400 "$f"; echo
fi
