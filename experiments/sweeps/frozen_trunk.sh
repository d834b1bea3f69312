#!/usr/bin/env bash
# Issue 33 item 1, the frozen-trunk second stage: does a stage that trains everything but the vision
# trunk buy learning per CPU-hour? A step with a frozen trunk skips the trunk's backward
# (benchmarks/frozen_trunk_cost.py times it); what the stage learns is measured here. It starts from
# a trained GHCBC checkpoint FROM (its trunk, its weights) with a fresh optimiser and cosine over
# STEPS, through LeRobot's own fine-tuning path (--policy.path plus --policy.freeze_backbone=true),
# in its own directories, and scores every checkpoint on the validation seeds only.
#   TASK=basketball FROM=outputs/<run>/checkpoints/006000/pretrained_model TAG=none6000 STEPS=6000 \
#       bash experiments/sweeps/frozen_trunk.sh
# FREEZE=false continues FROM the same way with the trunk training (the control at equal steps).
# POLICY (default ghcbc) is FROM's policy, e.g. POLICY=row1 for the same two stages on a baseline.
# LR=<rate> trains the stage at that constant learning rate (trunk and transformer alike) instead of
# a fresh cosine from the preset's peak, in directories of its own (..._<arm>_lr<rate>_steps<N>):
# with FREEZE=false, whether the rate rather than the pass count gates what a run learns.
# SEEDS, EVAL_JOBS and EVAL_STEPS as in augmentation.sh; SAVE_FREQ (default STEPS / 10) the checkpoint
# schedule. Every stage resumes or skips what exists.
# Once a recipe is chosen on validation, CHOSEN=1 STAGES="test collect empty" tests it: the checkpoint
# chosen on validation on the test seeds (100 episodes, seeds 200000..), then with an empty history
# (experiments/sweeps/empty_history.sh, the control at beta = 0; no z = 0 test). Without CHOSEN=1
# both stages are refused, so a sweep never reaches the test seeds by accident.
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-basketball}"
STEPS="${STEPS:-6000}"
SEEDS="${SEEDS:-1000}"
EVAL_JOBS="${EVAL_JOBS:-1}"
FREEZE="${FREEZE:-true}"
POLICY="${POLICY:-ghcbc}"
STAGES="${STAGES:-train evaluate collect}"
FROM="${FROM:-}"
TAG="${TAG:-}"
[ -f "$FROM/model.safetensors" ] && [ -f "$FROM/config.json" ] || {
  echo "frozen_trunk.sh: FROM=${FROM:-<unset>} is not a GHCBC checkpoint (a pretrained_model folder with config.json and model.safetensors); set FROM=outputs/<run>/checkpoints/<step>/pretrained_model" >&2; exit 2; }
[[ "$TAG" =~ ^[A-Za-z0-9._-]+$ ]] || {
  echo "frozen_trunk.sh: TAG=${TAG:-<unset>} must name the stage-1 run in letters, digits, '.', '_' or '-' (e.g. TAG=none6000); it names the directories" >&2; exit 2; }
case "$FREEZE" in
  true) ARM=frozen ;;
  false) ARM=trained ;;
  *) echo "frozen_trunk.sh: FREEZE=$FREEZE is not true or false; set FREEZE=true (the frozen stage) or false (its control)" >&2; exit 2 ;;
esac
LR="${LR:-}"
if [ -n "$LR" ]; then
  [[ "$LR" =~ ^[0-9]+(\.[0-9]+)?(e-?[0-9]+)?$ ]] || {
    echo "frozen_trunk.sh: LR=$LR is not a learning rate; set e.g. LR=2e-5 (a constant rate) or leave it unset (a fresh cosine from the preset's peak)" >&2; exit 2; }
  ARM="${ARM}_lr$LR"
fi
DIR="frozen_trunk/${TASK}_${TAG}_${ARM}_steps$STEPS"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
RUN=(--tasks "$TASK" --policies "$POLICY" --steps "$STEPS" --train-seeds $SEEDS --eval-jobs "$EVAL_JOBS"
     --confirm-episodes 0 --runs-dir "outputs/$DIR" --results-dir "results/$DIR"
     --init-from "$FROM" --policy-flag "freeze_backbone=$FREEZE")
[ -z "${EVAL_STEPS:-}" ] || RUN+=(--eval-steps $EVAL_STEPS)
[ -z "${SAVE_FREQ:-}" ] || RUN+=(--save-freq "$SAVE_FREQ")
[ -z "$LR" ] || RUN+=(--policy-flag "optimizer_lr=$LR" --policy-flag "optimizer_lr_backbone=$LR"
                    --policy-flag scheduler=constant)
# Refused before anything runs: the test seeds only for a chosen recipe, the history only for GHCBC.
for stage in $STAGES; do
  case "$stage" in
    test|empty) [ "${CHOSEN:-0}" = 1 ] || {
      echo "frozen_trunk.sh: STAGES=$stage reaches the test seeds; these runs choose a recipe on validation seeds, so set CHOSEN=1 only for the recipe chosen there (docs/experiments.md names the rule)" >&2; exit 2; } ;;&
    empty) [ "$POLICY" = ghcbc ] || {
      echo "frozen_trunk.sh: STAGES=empty needs GHCBC's history, not POLICY=$POLICY; leave it out for $POLICY" >&2; exit 2; } ;;
  esac
done
for stage in $STAGES; do
  case "$stage" in
    test) "$PY" -m experiments.reproduce test "${RUN[@]}" --no-prior-test ;;
    empty) TASK="$TASK" SEEDS="$SEEDS" RUNS="outputs/$DIR" RESULTS="results/$DIR" PYTHON="$PY" \
             bash experiments/sweeps/empty_history.sh ;;
    *) "$PY" -m experiments.reproduce "$stage" "${RUN[@]}" ;;
  esac
done
