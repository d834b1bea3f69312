#!/usr/bin/env bash
# The paper-size comparison on one GPU, time-boxed: GHCBC at Table 3 sizes (EfficientNet-B0 with
# its ImageNet weights where they can be loaded, d 512, 120 x 160) against LeRobot's ACT at the
# paper's sizes and row 1 inside the plugin, on one task, through python -m experiments.reproduce. Each policy
# trains for at most TRAIN_MIN minutes (a killed run keeps its checkpoints and resumes later), then
# every checkpoint is scored on validation seeds and the best and final ones on test seeds.
#   TASK=push_button STEPS=3000 TRAIN_MIN=3 WEIGHTS=default bash experiments/sweeps/paper_size_gpu.sh
# WEIGHTS=none trains every trunk from scratch (GroupNorm), for machines without the torch hub file.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/bootstrap.sh
TASK="${TASK:-push_button}"
STEPS="${STEPS:-3000}"
TRAIN_MIN="${TRAIN_MIN:-3}"
WEIGHTS="${WEIGHTS:-default}"
RUNS="${RUNS:-outputs/paper_gpu}"
DEVICE="${DEVICE:-$(.venv/bin/python -m lerobot_ghcbc.device)}"
[ "$DEVICE" = cpu ] && echo "[paper-gpu] no GPU found: running on the CPU (expect hours, not minutes)" >&2
R=(.venv/bin/python -m experiments.reproduce --tasks "$TASK" --preset paper --pretrained-weights "$WEIGHTS"
   --device "$DEVICE" --steps "$STEPS" --save-freq "$((STEPS / 10))" --runs-dir "$RUNS" --results-dir "$RUNS/results")
"${R[@]}" record
for policy in ghcbc act row1; do
    # timeout ends the run at the box; the checkpoints written so far stay and resume next time.
    timeout --signal=INT "$((TRAIN_MIN * 60))" "${R[@]}" train --policies "$policy" || true
done
"${R[@]}" evaluate --policies ghcbc act row1
"${R[@]}" test --policies ghcbc act row1 --test-unfinished
"${R[@]}" collect
echo "[paper-gpu] results in $RUNS/results (device: $DEVICE)"
