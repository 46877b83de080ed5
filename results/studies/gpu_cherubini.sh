#!/usr/bin/env bash
# Cherubini et al.'s learner study (../shared/papers/003) on the Nao's attacking task
# (configs/studies/cherubini_attack.yaml: GA, Nelder-Mead, policy gradient and CMA-ES in each
# of three layers, against all 69 parameters at once; 3 seeds; 10 evaluations per open
# parameter and layer at population 16, 8 scenarios each) on a GPU, within one deadline,
# resumable across calls:
#   bash results/studies/gpu_cherubini.sh SECONDS        (carry .whl; on a fresh machine
#                                                          also runs/studies/cherubini_attack)
# The study file sets batched: true, so each layer is one program: 4 learners x 3 seeds x
# 16 candidates x 8 scenarios = 1,536 rollouts a generation, and four compiles in all (three
# layers, the all-at-once layer) instead of 48. Layer studies checkpoint every 5 generations;
# a call stopped by its time limit exits 0 after a checkpoint and the next call resumes.
# The summary (results.json, study.md, curves/learners.png) goes to
# results/studies/cherubini_attack/ once the study is complete; everything to
# $OUT/cherubini_gpu.tgz (while it runs, a snapshot every 60 s: $OUT/cherubini_gpu.partial.tgz,
# which is what comes back if the device ends the command early). The compile cache lives outside the run folder (runs/jaxcache/cherubini),
# so a carried run folder does not wipe it: on a warm machine the next call's compiles hit it.
# EXTRA passes learner_study.py flags, e.g. EXTRA="--defer-heldout --first at_once": train
# the all-at-once structure first and leave every held-out evaluation to a CPU (the same
# command there, without EXTRA).
set -u
deadline=$(( $(date +%s) + ${1:-540} ))
root=runs/studies/cherubini_attack
mkdir -p "$root"
export PYTHONUNBUFFERED=1 JAX_COMPILATION_CACHE_DIR=$PWD/runs/jaxcache/cherubini
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
left=$(( deadline - $(date +%s) - 20 ))
source "$(dirname "$0")/../snapshot.sh"
snapshot_start cherubini_gpu "$root"
t0=$(date +%s)  # (not /usr/bin/time: it dies at SIGTERM and orphans the trainer)
timeout -s TERM -k 30 "$left" python3 scripts/learner_study.py cherubini_attack \
  --run-dir "$root" --progress --checkpoint-every 5 --time-limit-s $(( left - 30 )) ${EXTRA:-} >>"$root.log" 2>&1
rc=$?; echo "$(( $(date +%s) - t0 ))_s_wall" >>"$root.time"
echo "== rc=$rc"; tail -25 "$root.log"
tar czf "$OUT/cherubini_gpu.tgz" --exclude=jaxcache "$root" "$root".* results/studies/cherubini_attack 2>/dev/null
snapshot_stop cherubini_gpu  # (whatever tar's status: the summary folder is absent until the study ends)
du -sh "$JAX_COMPILATION_CACHE_DIR" 2>/dev/null || true
