#!/usr/bin/env bash
# Issue 33 item 4: the robustness suite on the checkpoints the comparison chose, on test seeds.
# One lerobot-ghcbc-robustness call per checkpoint (every condition that applies to the task, the same
# seeds in each), into results/robustness.json under the label <task>_<policy>_seed<S>_step<N>.
# An interrupted suite resumes: a rerun keeps the conditions already measured.
#   TASK=basketball RUNS="ghcbc_seed1001:013500 row1_seed1001:013500" \
#     bash experiments/sweeps/robustness.sh
# RUNS: <run>:<step> pairs under $ROOT/$TASK (the driver's run names; a run without _seed<S> is seed 1000).
# SEED=100000 runs the validation seeds into results/robustness_validation.json (choosing on the suite).
# VARIANT names a setting other than the comparison's in the label, <task>_<policy>_<variant>_seed<S>_step<N>:
#   ROOT=outputs/history/basketball_free0_beta0_steps7500_frozen_batch_norm RUNS=ghcbc:007500 VARIANT=beta0_steps7500 ...
# CONDITIONS (default: all) runs a subset, so one suite can be split over calls side by side; rows of
# one label from calls with the same checkpoint, seeds and episodes are kept together.
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-basketball}"
ROOT="${ROOT:-outputs/basketball_frozen_batch_norm}"
RUNS="${RUNS:-ghcbc_seed1001:013500 row1_seed1001:013500}"
N="${N:-20}"
SEED="${SEED:-200000}"  # test seeds: the checkpoints were chosen on validation before
# Validation seeds (SEED=100000, to choose a recipe on the suite) keep their own table and runs, so the
# test-seed table results/robustness.json only ever holds test seeds.
if [ "$SEED" = 200000 ]; then SUITE=robustness; else SUITE=robustness_validation; fi
OUT="${OUT:-results/$SUITE.json}"
EVAL_ROOT="${EVAL_ROOT:-outputs/$SUITE}"
[ "$SEED" = 200000 ] || [ "$OUT" != results/robustness.json ] || { echo "OUT: results/robustness.json holds test seeds only, not SEED=$SEED; leave OUT unset (results/robustness_validation.json)" >&2; exit 2; }
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 TQDM_DELAY="${TQDM_DELAY:-30}"
BIN="${BIN:-.venv/bin}"
VARIANT="${VARIANT:-}"
[[ "$VARIANT" =~ ^[A-Za-z0-9._]*$ ]] || { echo "VARIANT: '$VARIANT' has characters other than letters, digits, '.' and '_'; e.g. VARIANT=beta0_steps7500" >&2; exit 2; }
for pair in $RUNS; do
  run="${pair%%:*}" step="${pair##*:}"
  [[ "$pair" == *:* && "$step" =~ ^[0-9]+$ ]] || { echo "RUNS: '$pair' is not <run>:<step>, e.g. ghcbc_seed1001:013500" >&2; exit 2; }
  ckpt="$ROOT/$TASK/$run/checkpoints/$step/pretrained_model"
  [ -d "$ckpt" ] || { echo "RUNS: '$pair' has no checkpoint $ckpt; train it first or fix ROOT/TASK" >&2; exit 2; }
  policy="${run%%_seed*}" seed=1000
  [[ "$run" == *_seed* ]] && seed="${run##*_seed}"
  "$BIN/lerobot-ghcbc-robustness" --policy-path "$ckpt" --task "$TASK" \
    --label "${TASK}_${policy}${VARIANT:+_$VARIANT}_seed${seed}_step$((10#$step))" --n-episodes "$N" --seed "$SEED" \
    --batch-size 1 --device cpu --output "$OUT" --eval-root "$EVAL_ROOT" ${CONDITIONS:+--conditions $CONDITIONS}
done
