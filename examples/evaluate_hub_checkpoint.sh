#!/usr/bin/env bash
# Evaluate a GHCBC checkpoint from the Hugging Face Hub (or a local checkpoint directory) in the
# Sawyer simulation with lerobot-eval, and print its success rate and failure categories.
#
#   POLICY=<user>/ghcbc_sawyer_sort TASK=sort bash examples/evaluate_hub_checkpoint.sh
#   POLICY=outputs/ghcbc_sort/checkpoints/last/pretrained_model TASK=sort bash examples/evaluate_hub_checkpoint.sh
#
# A Hub repo id needs network access the first time: lerobot-eval downloads config.json,
# model.safetensors and the pre/post-processor files into the Hugging Face cache (a private repo
# also needs `huggingface-cli login`). After that, or with a local path, it runs offline
# (HF_HUB_OFFLINE=1). Needs the simulation extra: pip install ".[sim]".
#
# Environment variables:
#   POLICY       <user>/<repo> on the Hub, or a local pretrained_model directory (required)
#   TASK         sort | push_button | basketball: the task the checkpoint was trained on (default sort)
#   EPISODES     evaluation episodes (default 50)     SEED  first env seed (default 100000)
#   BATCH_SIZE   environments run in parallel (default 2)
#   DEVICE       cuda | mps | cpu (default: the best available)
#   OUTPUT_DIR   default outputs/eval_<repo name>_<task>: eval_info.json, outcomes.jsonl, videos/
#   EVAL_ARGS    more lerobot-eval flags, e.g. --env.action_space=joint for a joint-action checkpoint
#                (a mismatch stops before the first episode with both sides named)
# Uses the repository's .venv when there is one, else the lerobot-* commands on PATH.
set -euo pipefail
HERE="$(cd "$(dirname "$0")/.." && pwd)"
if [ -z "${BIN+x}" ]; then
    if [ -x "$HERE/.venv/bin/lerobot-eval" ]; then BIN="$HERE/.venv/bin/"; else BIN=""; fi
fi

: "${POLICY:?set POLICY to <user>/<repo> on the Hub or a local pretrained_model directory}"
TASK="${TASK:-sort}"
EPISODES="${EPISODES:-50}"
SEED="${SEED:-100000}"
BATCH_SIZE="${BATCH_SIZE:-2}"
DEVICE="${DEVICE:-$("${BIN}python" -m lerobot_ghcbc.device)}"
NAME="$(basename "${POLICY%/pretrained_model}")"
[ "$NAME" != last ] || NAME="$(basename "$(dirname "$(dirname "${POLICY%/pretrained_model}")")")"
OUTPUT_DIR="${OUTPUT_DIR:-outputs/eval_${NAME}_${TASK}}"
export MUJOCO_GL="${MUJOCO_GL:-egl}"

# shellcheck disable=SC2086  # EVAL_ARGS is a list of flags
"${BIN}lerobot-eval" --policy.path="$POLICY" --policy.device="$DEVICE" \
    --env.type=ghcbc_sawyer --env.task="$TASK" --eval.n_episodes="$EPISODES" \
    --eval.batch_size="$BATCH_SIZE" --seed="$SEED" --output_dir="$OUTPUT_DIR" ${EVAL_ARGS:-}

"${BIN}python" - "$OUTPUT_DIR" <<'EOF'
import json
import sys
from pathlib import Path

from lerobot_ghcbc.evaluation.failures import failure_counts

out = Path(sys.argv[1])
overall = json.loads((out / "eval_info.json").read_text())["overall"]
failures = ", ".join(f"{k} {v}" for k, v in failure_counts(out).items() if v)
print(f"success rate: {overall['pc_success']:.1f}% over {overall['n_episodes']} episodes")
print(f"failures:     {failures or 'none'} (episodes per category, from the simulator)")
print(f"results:      {out}/eval_info.json, {out}/outcomes.jsonl, {out}/videos")
EOF
