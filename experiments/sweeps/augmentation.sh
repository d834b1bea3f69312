#!/usr/bin/env bash
# Issue 33 item 1: does image augmentation buy learning per CPU-hour on sort and basketball? Trains
# POLICIES on TASK with one augmentation arm, through LeRobot's own --dataset.image_transforms (so
# the same flags reach LeRobot's ACT), in its own directories, and scores every checkpoint on the
# validation seeds only: these runs choose a recipe, so they never see the test seeds.
#   AUG=none     no augmentation (the headline recipe)
#   AUG=lerobot  LeRobot's default set: up to 3 of colour jitter, sharpness, +-5 deg / 5 % affine
#   AUG=shift    a DrQ-style random shift on every frame: torchvision's RandomCrop back to the frame's
#                size after SHIFT_PAD px of edge padding (default 6, 5 % of 120 rows), which LeRobot
#                builds from any torchvision.transforms.v2 class, so no code of ours is involved
#   AUG=photometric  what the robustness suite's lighting and tables do to the wrist frame (issue 33
#                item 4; results/basketball_condition_frames.json: dimmer x0.54 brightness, plain
#                table x1.40, checker table x2.5 contrast): up to 2 of a brightness (0.4-1.6) and a
#                contrast (0.6-2.5) jitter, a gamma curve (0.5-2), bright or dark Gaussian patches
#                and a shadow band, all LeRobot's own transforms; choose it on the suite run with
#                validation seeds (lerobot-ghcbc-robustness --seed 100000)
#   TASK=sort AUG=shift POLICIES=ghcbc STEPS=15000 bash experiments/sweeps/augmentation.sh
# NORM (default: each policy's preset) sets --policy.backbone_norm; SEEDS the training seeds;
# EVAL_JOBS the evaluations run side by side; EVAL_STEPS (default: every checkpoint) the checkpoints
# validated. BETA and FREE_NATS (default: the preset's) set --policy.kl_weight / --policy.kl_free_nats
# and name the run (e.g. BETA=0 FREE_NATS=0, the recipe whose history is used: results/history/).
# Every stage resumes or skips what exists. Two arms side by side, one thread each:
#   OMP_NUM_THREADS=1 AUG=none ... & OMP_NUM_THREADS=1 AUG=shift ... &
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-sort}"
AUG="${AUG:-shift}"
POLICIES="${POLICIES:-ghcbc}"
STEPS="${STEPS:-15000}"
SEEDS="${SEEDS:-1000}"
EVAL_JOBS="${EVAL_JOBS:-1}"
SHIFT_PAD="${SHIFT_PAD:-6}"
HEIGHT="${HEIGHT:-120}" WIDTH="${WIDTH:-160}"  # the recorder's default frame (lerobot-ghcbc-record --help)
STAGES="${STAGES:-record train evaluate collect}"
case "$AUG" in
  none) FLAGS=() ;;
  lerobot) FLAGS=(--train-flag dataset.image_transforms.enable=true) ;;
  shift) FLAGS=(--train-flag dataset.image_transforms.enable=true --train-flag dataset.image_transforms.max_num_transforms=1
                --train-flag "dataset.image_transforms.tfs={\"shift\": {\"type\": \"RandomCrop\", \"kwargs\": {\"size\": [$HEIGHT, $WIDTH], \"padding\": $SHIFT_PAD, \"padding_mode\": \"edge\"}}}") ;;
  photometric) FLAGS=(--train-flag dataset.image_transforms.enable=true --train-flag dataset.image_transforms.max_num_transforms=2
                --train-flag 'dataset.image_transforms.tfs={"brightness": {"type": "ColorJitter", "kwargs": {"brightness": [0.4, 1.6]}}, "contrast": {"type": "ColorJitter", "kwargs": {"contrast": [0.6, 2.5]}}, "gamma": {"type": "GammaCorrection", "kwargs": {"gamma": [0.5, 2.0]}}, "patches": {"type": "GaussianPatchBrightness", "kwargs": {}}, "shadow": {"type": "RandomShadow", "kwargs": {}}}') ;;
  *) echo "augmentation.sh: AUG=$AUG is not none, lerobot, shift or photometric; set one of them" >&2; exit 2 ;;
esac
TAG="augmentation/${TASK}_${AUG}"
[ "$AUG" != shift ] || [ "$SHIFT_PAD" = 6 ] || TAG="${TAG}${SHIFT_PAD}"
[ -z "${NORM:-}" ] || { FLAGS+=(--policy-flag "backbone_norm=$NORM"); TAG="${TAG}_$NORM"; }
if [ -n "${BETA:-}${FREE_NATS:-}" ]; then  # both or neither: one without the other is the preset's other half
  [ -n "${BETA:-}" ] && [ -n "${FREE_NATS:-}" ] || { echo "augmentation.sh: BETA='${BETA:-}' FREE_NATS='${FREE_NATS:-}': set both (e.g. BETA=0 FREE_NATS=0) or neither" >&2; exit 2; }
  FLAGS+=(--policy-flag "kl_weight=$BETA" --policy-flag "kl_free_nats=$FREE_NATS"); TAG="${TAG}_free${FREE_NATS}_beta$BETA"
fi
[ "$STEPS" = 15000 ] || TAG="${TAG}_steps$STEPS"  # another budget is another run, never a resumed one
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
RUN=(--tasks "$TASK" --policies $POLICIES --steps "$STEPS" --train-seeds $SEEDS --eval-jobs "$EVAL_JOBS"
     --confirm-episodes 0 --runs-dir "outputs/$TAG" --results-dir "results/$TAG" "${FLAGS[@]}")
[ -z "${EVAL_STEPS:-}" ] || RUN+=(--eval-steps $EVAL_STEPS)
for stage in $STAGES; do
  case "$stage" in
    record) "$PY" -m experiments.reproduce record --tasks "$TASK" --policies $POLICIES ;;  # the default world's demos
    test) echo "augmentation.sh: these runs choose a recipe on validation seeds; test the chosen recipe with the driver" >&2; exit 2 ;;
    *) "$PY" -m experiments.reproduce "$stage" "${RUN[@]}" ;;
  esac
done
