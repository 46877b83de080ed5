#!/usr/bin/env bash
# All the GPU work waiting for issues 15 and 16 in one device call, as parallel processes on
# one card (each layer alone is a small batch: 300-2100 worlds leave an H100 mostly idle, and
# the 30-60 s compiles run on separate CPU cores):
#   bash results/gpu_2026-12-19/gpu_all.sh SECONDS
# Jobs: GetUp_Front_Primitive and GetUp_Back_Primitive (200 x 150 x 4 scenarios, fresh, the
# new fall distribution), Kick_Long_Primitive (300 x 150 x 2), and Walk_GoToTarget then
# Walk_Sprint (300 x 150 x 14 legs, one run folder). Every job checkpoints every 10
# generations under runs/gpu19/<job>/ and resumes from there when the folder is carried back;
# a finished primitive layer is evaluated held out (64 scenarios, seed 20261215), a finished
# walk on the held-out course (6 legs) and the 10 s forward course (seed 20261216).
# Everything goes to $OUT/gpu19.tgz.
set -u
deadline=$(( $(date +%s) + ${1:-540} ))
root=runs/gpu19
mkdir -p "$root"
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"

train() {  # train JOB SECONDS ARGS...: one resumable train.py run, rc in JOB.rc
  local job=$1 left=$2; shift 2
  [ "$(cat "$root/$job.rc" 2>/dev/null)" = 0 ] && return 0
  local t0; t0=$(date +%s)
  timeout -s KILL "$left" python3 scripts/train.py curriculum=oll2014 checkpoint_every=10 \
    progress=false tensorboard=false run_dir="$root/$job" "$@" ${EXTRA:-} >>"$root/$job.log" 2>&1
  echo $? >"$root/$job.rc"
  echo "$(( $(date +%s) - t0 ))_s_this_call" >>"$root/$job.time"
  [ "$(cat "$root/$job.rc")" = 0 ]
}

evaluate() {  # evaluate OUT LAYER PARAMS ARGS...: held-out MJX numbers as JSON
  local out=$1 layer=$2 params=$3; shift 3
  [ -s "$out" ] && return 0
  local left=$(( deadline - $(date +%s) - 10 )); [ "$left" -lt 40 ] && return 1
  timeout -s KILL "$left" python3 scripts/eval_layer.py --layer "$layer" --params "$params" \
    --json "$@" >"$out" 2>"$out.err" || rm -f "$out"
}

primitive() {  # primitive LAYER SCENARIOS
  local layer=$1 scen=$2 left=$(( deadline - $(date +%s) - 20 ))
  train "$layer" "$left" "layers=[$layer]" budget.scenarios="$scen" &&
    evaluate "$root/$layer.eval.json" "$layer" "$root/$layer/params/$layer.txt" \
      --scenarios 64 --seed 20261215
}

walk() {
  local left=$(( deadline - $(date +%s) - 20 ))
  train walk "$left" "layers=[Walk_GoToTarget,Walk_Sprint]" || return
  for layer in Walk_GoToTarget Walk_Sprint; do
    evaluate "$root/walk.$layer.heldout.eval.json" "$layer" "$root/walk/params/all.txt" \
      --option course=heldout --scenarios 6 --seed 20261216
    evaluate "$root/walk.$layer.forward10.eval.json" "$layer" "$root/walk/params/all.txt" \
      --option course=forward10 --scenarios 1 --seed 20261216
  done
}

for job in ${JOBS:-GetUp_Front_Primitive:4 GetUp_Back_Primitive:4 Kick_Long_Primitive:2 walk}; do
  # memory shares: the walk (2,100 worlds, 14 legs) gets the most
  if [ "$job" = walk ]; then XLA_PYTHON_CLIENT_MEM_FRACTION=0.4 walk &
  else XLA_PYTHON_CLIENT_MEM_FRACTION=0.18 primitive "${job%%:*}" "${job##*:}" & fi
done
wait
for f in "$root"/*.rc; do echo "== $f rc=$(cat "$f")"; tail -n 2 "${f%.rc}.log"; done
ls "$root"/*.eval.json 2>/dev/null && tail -c 400 "$root"/*.eval.json
nvidia-smi --query-gpu=memory.used --format=csv,noheader
tar czf "$OUT/gpu19.tgz" "$root"
