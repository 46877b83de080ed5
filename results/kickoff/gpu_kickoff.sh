#!/usr/bin/env bash
# The kickoff chain at the paper's budget (issue 17, item 6), within one deadline, resumable
# across calls:
#   bash results/kickoff/gpu_kickoff.sh SECONDS     (carry .whl; on a fresh machine also
#                                                   runs/kickoff)
# KickOff_Touch_Primitive (100 generations) and KickOff_Kick_Primitive (300) are independent
# and learn side by side in one program (concurrent_layers=true); KickOff_Kick_Behavior (100:
# both robots in one world, the two ball offsets reopened and the touch's wait opened) then
# uses them. One run folder, runs/kickoff, checkpointed every 10 generations; a call stopped
# by its time limit exits 0 after a checkpoint and the next call resumes. Once all three are
# learned each is measured held out in MJX (64 start draws of seed 20261216, eval_layer.py,
# by results/walk_runs/gpu_walk.sh, which this script drives), and the behaviour is replayed
# in MuJoCo C on 16 scenarios of the same seed (scripts/evaluate.py agent). Everything goes
# to $OUT/walk_run.tgz (gpu_walk.sh's name). A CPU smoke of the same command line:
#   python scripts/train.py curriculum=oll2014 "layers=[KickOff_Touch_Primitive,KickOff_Kick_Primitive,KickOff_Kick_Behavior]" \
#     concurrent_layers=true budget.generations=2 budget.population=4 budget.scenarios=1 run_dir=/tmp/kick_smoke
# (3 min 51 s on the 2-core CPU, 2026-12-25: compiles 102 s for the two primitives, 76 s for
# the behaviour). The clip is drawn on a CPU afterwards (see docs/skills.md, KickOff_Kick_Behavior).
set -u
end=$(( $(date +%s) + ${1:-560} ))
here=$(cd "$(dirname "$0")/../.." && pwd)
cd "$here"
root=runs/kickoff
ROOT=$root LAYERS=KickOff_Touch_Primitive,KickOff_Kick_Primitive,KickOff_Kick_Behavior \
  EXTRA="concurrent_layers=true ${EXTRA:-}" bash results/walk_runs/gpu_walk.sh $(( end - $(date +%s) - 5 ))
out="$root.KickOff_Kick_Behavior.replay_c.json"
left=$(( end - $(date +%s) - 10 ))
if [ "$(cat "$root.rc" 2>/dev/null)" = 0 ] && [ ! -s "$out" ] && [ "$left" -gt 60 ]; then
  timeout -s KILL "$left" python3 scripts/evaluate.py agent --layer KickOff_Kick_Behavior \
    --scenarios 16 --seed 20261216 --json --params "$root/params/all.txt" >"$out" 2>"$out.err" \
    || rm -f "$out"
  tar czf "$OUT/walk_run.tgz" "$root" "$root".*
fi
