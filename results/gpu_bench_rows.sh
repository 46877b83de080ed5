#!/usr/bin/env bash
# Every scripts/bench.py variant on the GPU at 4,800 worlds, then the default and the
# fastest at 19,200, for one device call (issue 18's bench rows; docs/benchmarks.md):
#   bash results/gpu_bench_rows.sh SECONDS        (carry .whl)
# bench.py writes its JSON after every row, so a call cut short keeps the rows it ran.
# Output: $OUT/bench_gpu.json, $OUT/bench_gpu.txt, $OUT/profile_step.json, .txt, $OUT/card.txt.
set -u
budget=${1:-400}  # bench rows; the profile after them takes about 2 min
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
# the six rows issue 18 names first, then the rest of the variants, then 19,200 worlds
plan=it1:4800,legs:4800,feet:4800,fast:4800,dt10:4800,ball:4800,default:4800,mjxls:4800
plan=${PLAN:-$plan,it2:4800,ls10:4800,dt4:4800,fast10:4800,default:19200,fast10:19200}
timeout -s KILL $(( budget + 45 )) python3 scripts/bench.py --c-baseline \
  --time-budget "$budget" --out "$OUT/bench_gpu.json" --plan "$plan" | tee "$OUT/bench_gpu.txt"
# then where one physics step's time goes, stage by stage, at the walk layer's batch and
# at 4,800 worlds (scripts/profile_step.py; envs/nao/profile.py; PROFILE_BATCHES picks them)
[ "${PROFILE_BATCHES-x}" = "" ] && exit 0  # PROFILE_BATCHES="" skips the profile
timeout -s KILL 150 python3 scripts/profile_step.py --batch ${PROFILE_BATCHES:-2100 4800} --out "$OUT/profile_step.json" \
  | tee "$OUT/profile_step.txt"
