#!/usr/bin/env bash
# Finish the Kick_Long_Primitive rerun from its checkpoint (results/reruns_2026-12-15/partial),
# alone on the card, then evaluate it held out (64 scenarios, seed 20261215). Resumable: the
# run folder goes to $OUT/kick_long_run.tgz; carry it back (runs/reruns) to continue.
set -u
layer=Kick_Long_Primitive
if [ ! -d runs/reruns/$layer ]; then
  mkdir -p runs/reruns && cp -r results/reruns_2026-12-15/partial/$layer runs/reruns/
fi
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/card.txt"
rm -f runs/reruns/$layer.rc
MEM_FRACTION=0.9 LAYERS="$layer:2" bash results/reruns_2026-12-15/gpu_batch.sh "${1:-470}" | tee "$OUT/batch.txt"
if [ "$(cat runs/reruns/$layer.rc 2>/dev/null)" = 0 ]; then
  python3 scripts/eval_layer.py --layer $layer --scenarios 64 --seed 20261215 \
    --params runs/reruns/$layer/params/$layer.txt --json > "$OUT/eval_heldout_64.json" 2> "$OUT/eval.err"
  tail -c 600 "$OUT/eval_heldout_64.json"
fi
tar czf "$OUT/kick_long_run.tgz" runs/reruns
