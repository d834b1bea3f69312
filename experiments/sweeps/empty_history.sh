#!/usr/bin/env bash
# The empty-history control of a tested GHCBC run (issue 33 item 2): each training seed's selected
# checkpoint on the same test seeds with z from an empty history at every step
# (--policy.latent_empty_history_at_inference=true), paired with its test by episode
# (experiments/diagnostics/paired_test.py). With beta = 0, z = 0 is an input the decoder never saw,
# so this is the control that isolates what the history holds. Called by history.sh and
# frozen_trunk.sh after their `test collect` stages, with the run's directories:
#   TASK=basketball SEEDS="1000 1001" RUNS=outputs/<tag> RESULTS=results/<tag> bash experiments/sweeps/empty_history.sh
# A finished evaluation is kept; an interrupted one (.partial) is redone.
set -euo pipefail
cd "$(dirname "$0")/../.."
TASK="${TASK:-basketball}"
SEEDS="${SEEDS:-1000}"
RUNS="${RUNS:-}"
RESULTS="${RESULTS:-}"
[ -n "$RUNS" ] && [ -n "$RESULTS" ] || {
  echo "empty_history.sh: RUNS=${RUNS:-<unset>} RESULTS=${RESULTS:-<unset>}: set both to the run's directories, e.g. RUNS=outputs/history/<tag> RESULTS=results/history/<tag>" >&2; exit 2; }
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled TQDM_DELAY="${TQDM_DELAY:-30}"
PY="${PYTHON:-.venv/bin/python}"
for seed in $SEEDS; do
  name=ghcbc; [ "$seed" = 1000 ] || name="ghcbc_seed$seed"  # the driver's name for each seed's run
  read -r step tested < <("$PY" - "$RESULTS/summary.json" "$TASK" "$seed" 2>/dev/null <<'PYEOF'
import json, sys
summary = json.load(open(sys.argv[1]))[sys.argv[2]]["ghcbc"]
entry = next(e for e in summary["per_seed"] if e["seed"] == int(sys.argv[3]))
print(entry["selected_step"], entry["test"]["eval_info"])
PYEOF
  ) || { echo "empty_history.sh: no tested checkpoint of seed $seed in $RESULTS/summary.json; run the test and collect stages first" >&2; exit 2; }
  out="$RUNS/$TASK/$name/test_empty_history/$(printf %06d "$step")"
  if [ ! -f "$out/eval_info.json" ]; then
    rm -rf "$out.partial"
    "$PY" -m lerobot.scripts.lerobot_eval \
      --policy.path="$RUNS/$TASK/$name/checkpoints/$(printf %06d "$step")/pretrained_model" \
      --policy.latent_empty_history_at_inference=true --policy.device=cpu \
      --env.type=ghcbc_sawyer --env.task="$TASK" --env.action_space=ee_pose \
      --eval.n_episodes=100 --eval.batch_size=2 --seed=200000 --output_dir="$out.partial"
    mv "$out.partial" "$out"
  fi
  # The episodes' seeds and failure categories, which the pairing reads (idempotent).
  "$PY" -c 'import sys; from pathlib import Path; from experiments.reproduce.evaluate import attach_failures; attach_failures(Path(sys.argv[1]))' "$out"
  "$PY" -m experiments.diagnostics.paired_test --a "encoder_z=$tested" --b "empty_history=$out" \
    --task "$TASK" --policy "$name" --copy-to "$RESULTS" \
    --output "$RESULTS/paired_empty_history${name#ghcbc}.json"
done
