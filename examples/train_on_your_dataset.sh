#!/usr/bin/env bash
# Train GHCBC on your own LeRobotDataset (e.g. one recorded with `lerobot-record` on an SO-101):
# add GHCBC's annotations with lerobot-ghcbc-annotate, then lerobot-train with the flags it prints.
#
#   REPO_ID=<user>/so101_pick_place ROOT=~/.cache/huggingface/lerobot/<user>/so101_pick_place \
#   ANNOTATE_ARGS="--gripper-close-threshold 21.8 --gripper-open-threshold 14.9" \
#       bash examples/train_on_your_dataset.sh
#
# Environment variables:
#   REPO_ID        the dataset's repo id (required)
#   ROOT           its local directory (default: LeRobot's cache, $HF_LEROBOT_HOME/$REPO_ID); never modified
#   ANNOTATED_ROOT where the annotated copy goes (default: ${ROOT}_ghcbc; rewritten on every run)
#   ANNOTATE_ARGS  what the annotator cannot know by itself, e.g. the gripper thresholds in your
#                  gripper's units (an SO-101's gripper.pos is 0-100), --gripper-index N for unnamed
#                  channels, --ee-pose-key KEY; run once without it: it stops with one line naming
#                  the flag it needs (and, for the thresholds, values read off your data)
#   DEVICE         cuda | mps | cpu (default: the best available)
#   PRESET         a named set of --policy.* flags, `python -m lerobot_ghcbc.presets --help`
#                  (default: cpu on a CPU, paper on a GPU; paper loads EfficientNet-B0's ImageNet
#                  weights from the torch hub cache, downloaded once with network access)
#   STEPS          training steps (default 20000)   BATCH_SIZE (default 8)   NUM_WORKERS (default 4)
#   OUTPUT_DIR     default outputs/ghcbc_<dataset name>
#   TRAIN_ARGS     more lerobot-train flags, e.g. "--policy.resize_shape=[240,320]" (frames are
#                  resized inside the policy) or --policy.history_image_key=observation.images.<cam>
#                  (the camera whose past frames feed GHCBC's history; default the wrist camera)
# Uses the repository's .venv when there is one, else the lerobot-* commands on PATH.
set -euo pipefail
HERE="$(cd "$(dirname "$0")/.." && pwd)"
if [ -z "${BIN+x}" ]; then
    if [ -x "$HERE/.venv/bin/lerobot-train" ]; then BIN="$HERE/.venv/bin/"; else BIN=""; fi
fi

: "${REPO_ID:?set REPO_ID to the repo id of your dataset, e.g. REPO_ID=<user>/so101_pick_place}"
ROOT="${ROOT:-${HF_LEROBOT_HOME:-$HOME/.cache/huggingface/lerobot}/$REPO_ID}"
ROOT="${ROOT%/}"
ANNOTATED_ROOT="${ANNOTATED_ROOT:-${ROOT}_ghcbc}"
DEVICE="${DEVICE:-$("${BIN}python" -m lerobot_ghcbc.device)}"
if [ "$DEVICE" = cpu ]; then PRESET="${PRESET:-cpu}"; else PRESET="${PRESET:-paper}"; fi
STEPS="${STEPS:-20000}"
BATCH_SIZE="${BATCH_SIZE:-8}"
NUM_WORKERS="${NUM_WORKERS:-4}"
OUTPUT_DIR="${OUTPUT_DIR:-outputs/ghcbc_$(basename "$ROOT")}"
if [ -e "$OUTPUT_DIR" ]; then  # lerobot-train would refuse it only after the annotation
    echo "train_on_your_dataset.sh: OUTPUT_DIR=$OUTPUT_DIR already exists; set OUTPUT_DIR to a new folder, or resume" \
        "it with ${BIN}lerobot-train --config_path=$OUTPUT_DIR/checkpoints/last/pretrained_model/train_config.json --resume=true" >&2
    exit 2
fi
DECODER="$("${BIN}python" -m lerobot_ghcbc.datasets.video)"
export WANDB_MODE="${WANDB_MODE:-disabled}"

# 1. annotate: reference poses at the gripper toggles, written to a new dataset (the source is untouched)
LOG="$(mktemp)"
trap 'rm -f "$LOG"' EXIT
# shellcheck disable=SC2086  # ANNOTATE_ARGS is a list of flags
"${BIN}lerobot-ghcbc-annotate" --repo-id "$REPO_ID" --root "$ROOT" --output-root "$ANNOTATED_ROOT" \
    --overwrite ${ANNOTATE_ARGS:-} | tee "$LOG"
FLAGS="$(sed -n 's/^Train on it with: lerobot-train //p' "$LOG")"
[ -n "$FLAGS" ] || { echo "train_on_your_dataset.sh: the annotator printed no lerobot-train flags" >&2; exit 1; }

# 2. train with the flags the annotator printed (dataset, keys, gripper channel and thresholds)
echo "== lerobot-train $FLAGS (preset $PRESET, $DEVICE, $STEPS steps) -> $OUTPUT_DIR"
# shellcheck disable=SC2046,SC2086  # FLAGS, the preset and TRAIN_ARGS are lists of flags
"${BIN}lerobot-train" $FLAGS $("${BIN}python" -m lerobot_ghcbc.presets "$PRESET") \
    --dataset.video_backend="$DECODER" --policy.device="$DEVICE" --policy.push_to_hub=false \
    --wandb.enable=false --steps="$STEPS" --save_freq="$STEPS" --batch_size="$BATCH_SIZE" \
    --num_workers="$NUM_WORKERS" --output_dir="$OUTPUT_DIR" ${TRAIN_ARGS:-}

echo "checkpoint: $OUTPUT_DIR/checkpoints/last/pretrained_model"
