#!/usr/bin/env bash
# Issue 12's sort experiment: the same pipeline as python -m experiments.reproduce on demos whose expert carries
# the block at CARRY m instead of 0.20 m, so the 75-deg wrist camera sees the target box early in the
# carry (experiments/diagnostics/target_visibility.py: at 0.20 m the box is out of view for the first 46 of the 76
# steps after the grasp in all 50 demos). Its own data, runs and results directories, so the default
# world's results are untouched. Every stage resumes or skips what exists; re-run to continue.
#   STAGES="record train" POLICIES="ghcbc act row1" STEPS=15000 bash experiments/sweeps/sort_carry_height.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
CARRY="${CARRY:-0.40}"
EPISODE_LENGTH="${EPISODE_LENGTH:-240}"  # the higher carry adds ~45 steps to a demo (sort's default: 170)
STEPS="${STEPS:-15000}"
POLICIES="${POLICIES:-ghcbc}"
STAGES="${STAGES:-record train evaluate test blind-floor collect}"
TAG="sort_carry${CARRY/./}"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
WORLD=(--tasks sort --data-dir "data/$TAG" --runs-dir "outputs/$TAG" --results-dir "results/$TAG")
for stage in $STAGES; do
  case "$stage" in
    record) "$PY" -m experiments.reproduce record "${WORLD[@]}" --carry-height "$CARRY" --episode-length "$EPISODE_LENGTH" ;;
    blind-floor) "$PY" -m experiments.reproduce blind-floor "${WORLD[@]}" ;;
    *) "$PY" -m experiments.reproduce "$stage" "${WORLD[@]}" --policies $POLICIES --steps "$STEPS" ;;
  esac
done
