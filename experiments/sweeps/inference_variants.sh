#!/usr/bin/env bash
# Inference settings of one trained checkpoint, compared on validation seeds (issue 12): GHCBC's
# temporal ensembling (Algorithm 2, m = 0.01: every action averages the ~20 predictions made for
# that step, so a release predicted only by the newest ones may open the gripper late) against plain
# execution of the newest prediction, one step or a chunk at a time. lerobot-eval runs each through
# lerobot-ghcbc-robustness (default scene only), so every row has success, failure categories and the
# timeouts that held the object over its goal. Pick a setting here; score it on test seeds after.
#   CKPT=outputs/reproduce/sort/ghcbc/checkpoints/012000/pretrained_model TASK=sort N=20 \
#     bash experiments/sweeps/inference_variants.sh   # README "Inference settings": basketball, step 13500
set -euo pipefail
cd "$(dirname "$0")/../.."
CKPT="${CKPT:-outputs/reproduce/sort/ghcbc/checkpoints/012000/pretrained_model}"
TASK="${TASK:-sort}"
N="${N:-20}"
SEED="${SEED:-100000}"  # validation seeds
VARIANTS="${VARIANTS:-ensemble_m0.01 newest_every_step chunk_10}"
OUT="${OUT:-results/${TASK}_inference_variants.json}"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 TQDM_DELAY="${TQDM_DELAY:-30}"
BIN="${BIN:-.venv/bin}"
[ -d "$CKPT" ] || { echo "CKPT=$CKPT: no such checkpoint directory; train first or pass CKPT=<pretrained_model dir>" >&2; exit 2; }
for variant in $VARIANTS; do
  case "$variant" in
    ensemble_m0.01) args=() ;;  # as trained and as every reported number was evaluated
    newest_every_step) args=(--policy.temporal_ensemble_coeff=null --policy.n_action_steps=1) ;;
    chunk_10) args=(--policy.temporal_ensemble_coeff=null --policy.n_action_steps=10) ;;
    chunk_20) args=(--policy.temporal_ensemble_coeff=null --policy.n_action_steps=20) ;;
    *) echo "VARIANTS: '$variant' is unknown; use ensemble_m0.01, newest_every_step, chunk_10, chunk_20" >&2; exit 2 ;;
  esac
  "$BIN/lerobot-ghcbc-robustness" --policy-path "$CKPT" --task "$TASK" --label "$variant" \
    --n-episodes "$N" --seed "$SEED" --batch-size 2 --device cpu --conditions default \
    --output "$OUT" --eval-root "outputs/inference_variants/$TASK" -- ${args[@]+"${args[@]}"}
done
