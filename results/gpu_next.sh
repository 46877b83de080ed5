#!/usr/bin/env bash
# The GPU work still open after 2026-12-25, in priority order, for one device call:
#   bash results/gpu_next.sh SECONDS        (carry .whl; on a fresh machine also
#                                            runs/t1_getup_back_s01, runs/walk_ball)
# 1. The T1 back getup (issue 20 needs one learned on a GPU that stands in MuJoCo C), alone
#    (FACES=back), with the tasks' model randomisation (friction +-10 %, torso mass +-5 % per
#    scenario: 15.2 s a generation of 64 x 16 worlds on an H200), seeded from the
#    2026-12-25 run's generation-90 best candidate (held out on 32 randomised scenarios:
#    -4.53 in MJX and in MuJoCo C, 6 of 32 standing at the end; in C it rises in all 32 at
#    the skill's end and topples in 26), at a small step (optimizer.std_init=0.1): around
#    that candidate, samples at 0.3 or 1 scale unit score -5.29 / -5.37 against its -4.79,
#    at 0.1 -4.77 (results/t1_getups_gpu/step_size.py), and the seeded run at 1.0 lost it
#    (search mean -5.32 held out after 8 generations: results/t1_getups_gpu/t1_getup_back_dr).
#    A fresh run folder runs/t1_getup_back_s01, cut to GENS (default 60) generations so that
#    one session's device time ends it with its evaluation (about 910 s of generations; the deadline stops a call after a
#    checkpoint and the next call resumes). It ends with the held-out evaluation (MJX and,
#    trial for trial, MuJoCo C) and the C replay; then results/t1_getups_gpu/anatomy_c.py
#    and sensitivity_c.py on CPU. The task now stands crouched with ankle feedback after the
#    skill (T1GetupConfig.after_*): the seed scores -2.85 in MJX, -3.43 in C there (21 / 17
#    of 32 standing at the end), so the run's identity is new and starts from generation 0.
# 2. With the time left, the ball walk layers (issue 16's PositionToDribble, then
#    ApproachToKick) in runs/walk_ball, set up once from the committed run (generation 30):
#    cp -r results/walk_runs/ball_h200_2026-12-24/walk_ball runs/walk_ball
# Beside these (their own commands, see their headers and READMEs): the Cherubini learner
# study, resumed from results/studies/cherubini_attack_h200_2026-12-25 (Attack_Kick and the
# all-at-once layer left: about 1,000 s of device time with EXTRA="--defer-heldout", the
# held-out evaluations then on a CPU), and the kickoff chain at the paper's budget
# (results/kickoff/gpu_kickoff.sh: about 20 min of generations, projected).
# Each step stops at its time limit after a checkpoint and resumes in the next call: on a
# warm machine the run folders stay there (carry only .whl); on a fresh one carry them
# back (without their jaxcache when the carry is tight: 64 MiB with the ~38 MB of wheels).
# Outputs: $OUT/t1_getups.tgz, $OUT/t1_jaxcache.tgz, $OUT/walk_run.tgz.
set -u
end=$(( $(date +%s) + ${1:-560} ))
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
INIT=results/t1_getups_gpu/t1_getup_back_sc/params/T1_GetUp_Back.g90.best.txt \
FACES=back EVERY=2 ROOT=runs/t1_getup_back_s01 EXTRA="budget.generations=${GENS:-60} optimizer.std_init=0.1" \
  bash results/t1_getups_gpu/run.sh $(( end - $(date +%s) ))
left=$(( end - $(date +%s) ))
if [ "$left" -gt 200 ]; then
  [ -d runs/walk_ball ] || { echo "runs/walk_ball: not set up (see this file's header)" >&2; exit 2; }
  G=results/getup_reruns_2026-12-23/GetUp_Back_Primitive/params/GetUp_Back_Primitive.txt
  W=results/walk_runs/goto_sprint_h200_2026-12-24/walk/params/all.txt
  JAX_COMPILATION_CACHE_DIR=$PWD/runs/walk_ball/jaxcache EVERY=5 ROOT=runs/walk_ball \
    LAYERS=Walk_PositionToDribble,Walk_ApproachToKick EXTRA="init_params=[$G,$W]" \
    bash results/walk_runs/gpu_walk.sh "$left"
fi
