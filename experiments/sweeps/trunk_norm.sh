#!/usr/bin/env bash
# Issue 12's trunk-normalisation experiment: does the trunk's normalisation explain why the policies
# on GHCBC's code (GHCBC, row 1) release 20-30 mm further from the rim's centre than LeRobot's ACT
# (experiments/diagnostics/gripper_trace.py)? Row 1 differs from ACT mainly there: GroupNorm trained from scratch
# against ACT's frozen batch-norm, which with random weights normalises nothing. This trains the
# policies on TASK with NORM instead, on the default world's demos, in its own runs and results
# directories (outputs/, results/<TASK>_<NORM>/), then traces the selected checkpoint on validation
# seeds. Every stage resumes or skips what exists.
#   TASK=basketball NORM=frozen_batch_norm POLICIES="row1" STEPS=15000 bash experiments/sweeps/trunk_norm.sh
# SEEDS (default 1000) the training seeds, each its own run (the driver's --train-seeds: seed 1000's
# run is <policy>, another's <policy>_seed<S>); the trace follows seed 1000's run.
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-basketball}"
NORM="${NORM:-frozen_batch_norm}"
STEPS="${STEPS:-15000}"
POLICIES="${POLICIES:-row1}"
SEEDS="${SEEDS:-1000}"
STAGES="${STAGES:-record train evaluate test collect trace}"
TAG="${TASK}_${NORM}"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
RUN=(--tasks "$TASK" --runs-dir "outputs/$TAG" --results-dir "results/$TAG" --policy-flag "backbone_norm=$NORM")
for stage in $STAGES; do
  case "$stage" in
    record) "$PY" -m experiments.reproduce record --tasks "$TASK" ;;  # the default world's demos
    trace)
      for pol in $POLICIES; do
        step=$("$PY" -c "import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]][sys.argv[3]]['selection']['best_step'])" "results/$TAG/summary.json" "$TASK" "$pol")
        space=$([ "$pol" = row1 ] && echo joint || echo ee_pose)
        "$PY" -m experiments.diagnostics.gripper_trace --task "$TASK" --seed 100020 --episodes 30 \
          --policy "outputs/$TAG/$TASK/$pol/checkpoints/$(printf %06d "$step")/pretrained_model" \
          --root "data/${TASK}_$space" --output "results/$TAG/${TASK}_gripper_trace_$pol.json"
      done ;;
    *) "$PY" -m experiments.reproduce "$stage" "${RUN[@]}" --policies $POLICIES --steps "$STEPS" --train-seeds $SEEDS ;;
  esac
done
