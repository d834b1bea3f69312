#!/usr/bin/env bash
# Issue 35's camera comparison: GHCBC reading the wrist and the external camera against GHCBC
# reading the wrist camera alone, on the same demos (recorded once with both cameras, data/cameras/),
# at the same budget and seed. The wrist-only arm differs only by --policy.image_keys. The two
# trainings run side by side with one thread each, so one core is free for evaluations once the
# cheaper arm is done; the checkpoint is chosen on validation seeds and reported on test seeds.
# Every stage resumes or skips what exists: rerun the same command after an interruption (Ctrl-C
# stops both trainings).
#   TASK=basketball STEPS=6000 bash experiments/sweeps/cameras.sh
#   STAGES="evaluate test collect" bash experiments/sweeps/cameras.sh   # once both trainings are done
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-basketball}"
STEPS="${STEPS:-6000}"
SAVE_FREQ="${SAVE_FREQ:-600}"
STAGES="${STAGES:-record train evaluate test collect}"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
# The comparison is of cameras, not of the history: no z = 0 tests; the checkpoint is chosen on the
# 20 validation episodes alone unless CONFIRM (episodes for the top 3) says otherwise.
CONFIRM="${CONFIRM:-0}"
COMMON=(--tasks "$TASK" --policies ghcbc --cameras wrist,external --data-dir data/cameras --steps "$STEPS"
        --save-freq "$SAVE_FREQ" --confirm-episodes "$CONFIRM" --no-prior-test)
# Each arm's own directories (and, for the wrist-only arm, its one policy flag).
WRIST=(--runs-dir outputs/cameras/wrist --results-dir results/cameras/wrist
       --policy-flag "image_keys=[observation.images.wrist]")
WRIST_EXTERNAL=(--runs-dir outputs/cameras/wrist_external --results-dir results/cameras/wrist_external)
mkdir -p logs
for stage in $STAGES; do
  case "$stage" in
    record) "$PY" -m experiments.reproduce record "${COMMON[@]}" "${WRIST_EXTERNAL[@]}" ;;
    train)
      OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 "$PY" -m experiments.reproduce train "${COMMON[@]}" "${WRIST[@]}" \
        > logs/cameras_train_wrist.log 2>&1 &
      wrist=$!
      OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 "$PY" -m experiments.reproduce train "${COMMON[@]}" "${WRIST_EXTERNAL[@]}" \
        > logs/cameras_train_wrist_external.log 2>&1 &
      both=$!
      trap 'kill "$wrist" "$both" 2>/dev/null' INT TERM
      rc=0; wait "$wrist" || rc=1; wait "$both" || rc=1; trap - INT TERM
      [ "$rc" = 0 ] || { echo "a training failed: see logs/cameras_train_*.log" >&2; exit 1; } ;;
    *)
      "$PY" -m experiments.reproduce "$stage" "${COMMON[@]}" "${WRIST[@]}"
      "$PY" -m experiments.reproduce "$stage" "${COMMON[@]}" "${WRIST_EXTERNAL[@]}" ;;
  esac
done
