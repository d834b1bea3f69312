#!/usr/bin/env bash
# Issue 33 item 2: does a KL with free nats (or a smaller beta) keep GHCBC's HC latent informative,
# and does the policy then use it? Trains GHCBC on TASK with --policy.kl_free_nats=FREE_NATS and
# --policy.kl_weight=BETA in its own directories, chooses the checkpoint on validation seeds, tests
# it on the test seeds with the encoder's z and with z = 0 (the driver's test stage does both for
# GHCBC; collect's history_effect is the paired McNemar test), and records the KL per latent
# dimension of every checkpoint (experiments/diagnostics/latent_usage.py) under results/.
# Every stage resumes or skips what exists: rerun the same command after an interruption.
#   TASK=basketball FREE_NATS=0.5 BETA=10 STEPS=7500 SAVE_FREQ=1500 CONFIRM=0 bash experiments/sweeps/history.sh
# SAVE_FREQ (default STEPS / 10) sets the checkpoint and validation schedule; CONFIRM (default 50) the
# episodes of the top-3 confirmation before the test (0: choose on the 20 validation episodes alone);
# EVAL_JOBS (default 1) the evaluations run side by side (the driver's --eval-jobs); SEEDS (default
# 1000) the training seeds, each its own run (latent readings in latent_usage_seed<S>.json); HISTORY
# (default cached) the history's vision features: cached (the preset's) or exact (the trunk re-run on
# every past frame, slower per step), which also names the run.
# WARMUP (default 0) ramps beta from 0 over that many steps (--policy.kl_warmup_steps); NORM (default:
# the preset's group_norm) sets the trunk's normalisation (--policy.backbone_norm, e.g.
# frozen_batch_norm, the recipe chosen on basketball); both name the run when set.
# The run's directories carry the step count: the cosine schedule depends on it. PRIOR_TEST=0 leaves
# the z = 0 tests out of the test stage (the driver's --no-prior-test; a later run with the default
# adds them): at beta = 0 the empty-history stage is the control that counts, so it goes first.
# Stage `empty` (after `test collect`): experiments/sweeps/empty_history.sh on each seed's selected
# checkpoint, the same test seeds with z from an empty history, paired with its test by episode.
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-basketball}"
FREE_NATS="${FREE_NATS:-0.5}"
BETA="${BETA:-10}"
STEPS="${STEPS:-15000}"
SAVE_FREQ="${SAVE_FREQ:-$((STEPS / 10))}"
CONFIRM="${CONFIRM:-50}"
EVAL_JOBS="${EVAL_JOBS:-1}"
HISTORY="${HISTORY:-cached}"
case "$HISTORY" in cached|exact) ;; *) echo "history.sh: HISTORY=$HISTORY is not cached or exact; set HISTORY=cached or HISTORY=exact" >&2; exit 2 ;; esac
WARMUP="${WARMUP:-0}"
NORM="${NORM:-}"
case "$WARMUP" in ''|*[!0-9]*) echo "history.sh: WARMUP=$WARMUP is not a whole number of steps; set e.g. WARMUP=3000 (0: none)" >&2; exit 2 ;; esac
SEEDS="${SEEDS:-1000}"  # training seeds, e.g. "1000 1001 1002": collect pools them in the paired test
STAGES="${STAGES:-record train evaluate test collect latent}"
TAG="history/${TASK}_free${FREE_NATS}_beta${BETA}_steps${STEPS}"
[ "$HISTORY" = cached ] || TAG="${TAG}_$HISTORY"  # cached keeps the names of the runs before HISTORY
[ "$WARMUP" = 0 ] || TAG="${TAG}_warmup$WARMUP"
[ -z "$NORM" ] || TAG="${TAG}_$NORM"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
RUN=(--tasks "$TASK" --policies ghcbc --steps "$STEPS" --save-freq "$SAVE_FREQ" --confirm-episodes "$CONFIRM" --eval-jobs "$EVAL_JOBS"
     --train-seeds $SEEDS --runs-dir "outputs/$TAG" --results-dir "results/$TAG"
     --policy-flag "kl_free_nats=$FREE_NATS" --policy-flag "kl_weight=$BETA")
[ "$HISTORY" = cached ] || RUN+=(--policy-flag "history_vision_mode=$HISTORY")  # cached is the preset's
[ "$WARMUP" = 0 ] || RUN+=(--policy-flag "kl_warmup_steps=$WARMUP")
[ -z "$NORM" ] || RUN+=(--policy-flag "backbone_norm=$NORM")
case "${PRIOR_TEST:-1}" in 1) ;; 0) RUN+=(--no-prior-test) ;; *) echo "history.sh: PRIOR_TEST=$PRIOR_TEST is not 0 or 1; set PRIOR_TEST=0 to leave the z = 0 tests out" >&2; exit 2 ;; esac
for stage in $STAGES; do
  case "$stage" in
    record) "$PY" -m experiments.reproduce record --tasks "$TASK" --policies ghcbc ;;  # the default world's demos
    latent) for seed in $SEEDS; do  # the driver names seed 1000's run ghcbc, another's ghcbc_seed<S>
              name=ghcbc; [ "$seed" = 1000 ] || name="ghcbc_seed$seed"
              out="results/$TAG/latent_usage${name#ghcbc}.json"  # adds only the checkpoints it lacks
              if [ -f "$out" ] && [ ! -d "outputs/$TAG/$TASK/$name/checkpoints" ]; then
                echo "[latent] outputs/$TAG/$TASK/$name is gone; keeping $out as measured"; continue
              fi
              "$PY" -m experiments.diagnostics.latent_usage --run "outputs/$TAG/$TASK/$name" \
                --root "data/${TASK}_ee_pose" --output "$out"
            done ;;
    empty) TASK="$TASK" SEEDS="$SEEDS" RUNS="outputs/$TAG" RESULTS="results/$TAG" PYTHON="$PY" \
             bash experiments/sweeps/empty_history.sh ;;  # the control that counts at beta = 0
    *) "$PY" -m experiments.reproduce "$stage" "${RUN[@]}" ;;
  esac
done
