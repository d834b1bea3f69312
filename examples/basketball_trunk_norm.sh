#!/usr/bin/env bash
# Issue 12's basketball experiment: does the trunk's normalisation explain why the policies on GHCBC's
# code (GHCBC, row 1) release 20-30 mm further from the rim's centre than LeRobot's ACT
# (benchmarks/gripper_trace.py)? Row 1 differs from ACT mainly there: GroupNorm trained from scratch
# against ACT's frozen batch-norm, which with random weights normalises nothing. This trains the
# policies with NORM instead, on the default world's demos, in its own runs and results directories,
# then traces the selected checkpoint on validation seeds. Every stage resumes or skips what exists.
#   NORM=frozen_batch_norm POLICIES="row1" STEPS=15000 bash examples/basketball_trunk_norm.sh
set -euo pipefail
cd "$(dirname "$0")/.."
NORM="${NORM:-frozen_batch_norm}"
STEPS="${STEPS:-15000}"
POLICIES="${POLICIES:-row1}"
STAGES="${STAGES:-record train evaluate test collect trace}"
TAG="basketball_${NORM}"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
RUN=(--tasks basketball --runs-dir "outputs/$TAG" --results-dir "results/$TAG" --policy-flag "backbone_norm=$NORM")
for stage in $STAGES; do
  case "$stage" in
    record) "$PY" examples/reproduce.py record --tasks basketball ;;  # the default world's demos
    trace)
      for pol in $POLICIES; do
        step=$("$PY" -c "import json, sys; print(json.load(open(sys.argv[1]))['basketball'][sys.argv[2]]['selection']['best_step'])" "results/$TAG/summary.json" "$pol")
        space=$([ "$pol" = row1 ] && echo joint || echo ee_pose)
        "$PY" benchmarks/gripper_trace.py --task basketball --seed 100020 --episodes 30 \
          --policy "outputs/$TAG/basketball/$pol/checkpoints/$(printf %06d "$step")/pretrained_model" \
          --root "data/basketball_$space" --output "results/$TAG/basketball_gripper_trace_$pol.json"
      done ;;
    *) "$PY" examples/reproduce.py "$stage" "${RUN[@]}" --policies $POLICIES --steps "$STEPS" ;;
  esac
done
