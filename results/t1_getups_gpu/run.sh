#!/usr/bin/env bash
# The two T1 getup layers (issue 20) learned side by side in one program on a GPU
# (concurrent_layers=true: each keeps its own CMA-ES state; one rollout holds both
# populations), each from the MuJoCo C search's best candidate for the task's own starts
# (results/t1_getup_c_search_2026-12-23/), at the curriculum file's budget (64 x 150 x 16),
# resumable across device calls:
#   bash results/t1_getups_gpu/run.sh SECONDS        (carry .whl and runs/t1_getups_sc)
# When the layers are learned, each is evaluated held out (64 scenarios, seed 20261215) in
# MJX and, trial for trial, in MuJoCo C (eval_layer.py --mujoco-c, one process per core),
# and replayed by replay_c.py (eight of C's own falls, the server's model and the getup
# tasks' MJX model in C).
# EVERY (default 5) is the checkpoint interval in generations: the deadline is checked
# between such epochs, so a call's time limit must hold the compile and one epoch.
# Everything goes to $OUT/t1_getups.tgz, the compile cache to $OUT/t1_jaxcache.tgz. EXTRA adds hydra overrides (e.g. preset=quick for a
# CPU check, with SCEN=4 held-out scenarios instead of 64). FACES picks the layers (default
# "front back"; "back" learns T1_GetUp_Back alone, in about half the time per generation).
# INIT replaces the start candidates (comma-separated parameter files, e.g. an earlier run's
# export_run.py output).
set -u
end=$(( $(date +%s) + ${1:-560} ))
cd "$(dirname "$0")/../.."
root=${ROOT:-runs/t1_getups_sc}  # _sc: the tasks with self-collision and air (2026-12-24)
C=results/t1_getup_c_search_2026-12-23
faces=${FACES:-front back}
layers=$(for f in $faces; do printf 'T1_GetUp_%s,' "${f^}"; done); layers=${layers%,}
inits=$(for f in $faces; do printf '%s,' "$C/t1_getup_$f.taskstarts.best.txt"; done); inits=${INIT:-${inits%,}}
last=${layers##*,}  # its params file says the run has ended
mkdir -p "$root"
export PYTHONUNBUFFERED=1 JAX_COMPILATION_CACHE_DIR=$(realpath -m "$root")/jaxcache
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
if [ "$(cat "$root/train.rc" 2>/dev/null)" != 0 ]; then
  left=$(( end - $(date +%s) - 30 ))
  t0=$(date +%s)
  timeout -s TERM -k 30 "$left" python3 scripts/train.py curriculum=t1 \
    "layers=[$layers]" concurrent_layers=true "init_params=[$inits]" \
    checkpoint_every=${EVERY:-5} progress=false tensorboard=false run_dir="$root/run" \
    time_limit_s=$(( left - 20 )) ${EXTRA:-} >>"$root/train.log" 2>&1
  echo $? >"$root/train.rc"  # time_limit_s stops with 0: learned only once the params exist
  [ "$(cat "$root/train.rc")" = 0 ] && [ ! -s "$root/run/params/$last.txt" ] \
    && echo stopped >"$root/train.rc"
  echo "$(( $(date +%s) - t0 ))_s_this_call" >>"$root/train.time"
  echo "== train rc=$(cat "$root/train.rc")"; tail -6 "$root/train.log"
fi
if [ "$(cat "$root/train.rc")" = 0 ]; then
  for layer in ${layers//,/ }; do
    [ -s "$root/$layer.eval.json" ] && continue
    left=$(( end - $(date +%s) - 10 ))
    [ "$left" -lt 40 ] && break
    timeout -s KILL "$left" python3 scripts/eval_layer.py --curriculum configs/curriculum/t1.yaml \
      --layer "$layer" --scenarios "${SCEN:-64}" --seed 20261215 --params "$root/run/params/$layer.txt" \
      --mujoco-c --json >"$root/$layer.eval.json" 2>"$root/$layer.eval.err" || rm -f "$root/$layer.eval.json"
    tail -c 300 "$root/$layer.eval.json" 2>/dev/null; echo
  done
fi
if [ -s "$root/$last.eval.json" ]; then  # the MuJoCo C replay (CPU, ~10 s a getup)
  for face in $faces; do
    [ -s "$root/replay_c_$face.txt" ] && continue
    RUN="$root/run" timeout 120 python3 results/t1_getups_gpu/replay_c.py "$face" task8:0 c mjx_task \
      >"$root/replay_c_$face.txt" 2>&1 || mv "$root/replay_c_$face.txt" "$root/replay_c_$face.err"
    cat "$root/replay_c_$face".*
  done
fi
# the compile cache apart (files come back at up to 16 MiB each)
tar czf "$OUT/t1_getups.tgz" --exclude=jaxcache "$root"
tar czf "$OUT/t1_jaxcache.tgz" -C "$root" jaxcache 2>/dev/null || true
