#!/bin/bash
# The back getup's three parameter sets of results/t1_gap_2026-12-25 through the gap tool,
# after the skill the getup tasks' stand (task) and the plain stand (plain), every place.
set -e
cd "$(dirname "$0")/../.."
out=results/t1_gap_after_stand_2026-12-25
for stand in task plain; do
  for n in start mean best; do
    python -m envs.agents.rcssmj.gap --only getup_back --getup-stand $stand \
      --params results/t1_gap_2026-12-25/params_back_$n --json > $out/gap_back_${n}_$stand.json
  done
done
