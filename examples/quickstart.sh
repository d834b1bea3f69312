#!/usr/bin/env bash
# The whole pipeline on a small default that finishes in minutes on a laptop CPU:
# record expert demos -> train GHCBC (CPU preset) with lerobot-train -> evaluate with lerobot-eval.
# Sets up its own environment (.venv) first. Override the defaults with environment variables:
#   TASK=push_button EPISODES=50 STEPS=600 EVAL_EPISODES=20 PRESET=cpu_quick DEVICE=cuda OUT=outputs/quickstart \
#       bash examples/quickstart.sh
# DEVICE defaults to the best available (cuda > mps > cpu); the video decoder to torchcodec where
# the system FFmpeg libraries load, else pyav.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh

TASK="${TASK:-push_button}"
EPISODES="${EPISODES:-50}"
STEPS="${STEPS:-600}"
EVAL_EPISODES="${EVAL_EPISODES:-20}"
PRESET="${PRESET:-cpu_quick}"  # the cpu recipe at 64 x 80 images (docs/experiments.md, "A cheaper quickstart")
OUT="${OUT:-outputs/quickstart}"
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 WANDB_MODE=disabled
# One progress bar per long job: tqdm hides bars that end within 30 s (lerobot-eval's per-rollout
# bars), and it reads this only from the environment.
export TQDM_DELAY="${TQDM_DELAY:-30}" TQDM_MININTERVAL="${TQDM_MININTERVAL:-5}"  # and redraws at most every 5 s
BIN=.venv/bin
DEVICE="${DEVICE:-$("$BIN/python" -m lerobot_ghcbc.device)}"
DECODER="$("$BIN/python" -m lerobot_ghcbc.datasets.video)"
# Named by what makes them, so a rerun reuses only what it asked for and other settings never
# replace an earlier run's demos, checkpoint or evaluation.
DATA="$OUT/data_${TASK}_${EPISODES}demos"
RUN="$OUT/train_${TASK}_${EPISODES}demos_${PRESET}_${STEPS}steps"
EVAL="$OUT/eval_${TASK}_${EPISODES}demos_${PRESET}_${STEPS}steps_${EVAL_EPISODES}episodes"

# Seconds per phase (-1: reused from an earlier run), reported at the end and in $OUT/quickstart_report.json.
t0=$(date +%s); t_record=-1; t_train=-1
if [ ! -f "$DATA/meta/info.json" ]; then
    t=$(date +%s)
    "$BIN/lerobot-ghcbc-record" --task "$TASK" --num-episodes "$EPISODES" --root "$DATA" --seed 0
    t_record=$(( $(date +%s) - t ))
fi

if [ ! -f "$RUN/checkpoints/last/pretrained_model/model.safetensors" ]; then
    rm -rf "$RUN"
    t=$(date +%s)
    # shellcheck disable=SC2046  # the preset is a list of --policy.* flags
    "$BIN/lerobot-train" --policy.type=ghcbc $("$BIN/python" -m lerobot_ghcbc.presets "$PRESET") \
        --dataset.repo_id="local/quickstart_${TASK}" --dataset.root="$DATA" --dataset.video_backend="$DECODER" \
        --policy.device="$DEVICE" --policy.push_to_hub=false --wandb.enable=false \
        --steps="$STEPS" --save_freq="$STEPS" --batch_size=8 --num_workers=2 --log_freq=100 \
        --output_dir="$RUN"
    t_train=$(( $(date +%s) - t ))
fi

rm -rf "$EVAL"
t=$(date +%s)
"$BIN/lerobot-eval" --policy.path="$RUN/checkpoints/last/pretrained_model" --policy.device="$DEVICE" \
    --env.type=ghcbc_sawyer --env.task="$TASK" --eval.n_episodes="$EVAL_EPISODES" --eval.batch_size=2 \
    --seed=100000 --output_dir="$EVAL"
t_eval=$(( $(date +%s) - t ))

# The blind floor: the demos' mean trajectory replayed open loop on the same seeds.
FLOOR="$OUT/blind_floor_${TASK}_${EPISODES}demos_${EVAL_EPISODES}episodes.json"
[ -f "$FLOOR" ] || "$BIN/lerobot-ghcbc-blind-floor" --root "$DATA" --task "$TASK" \
    --n-episodes "$EVAL_EPISODES" --seed 100000 --output "$FLOOR"

"$BIN/python" - "$EVAL/eval_info.json" "$RUN" "$EVAL" "$t0" "$FLOOR" "$TASK" "$OUT" \
    "$t_record" "$t_train" "$t_eval" "$STEPS" "$EPISODES" "$PRESET" "$DEVICE" "$DATA" <<'EOF'
import datetime, json, os, sys, time
from pathlib import Path
info = json.load(open(sys.argv[1]))["overall"]
floor = json.load(open(sys.argv[5]))[sys.argv[6]]
total = time.time() - float(sys.argv[4])
phases = dict(zip(("record", "train", "evaluate"), map(int, sys.argv[8:11])))
# What the evaluated checkpoint and its demos are, read from them (a rerun may reuse either).
steps = json.load(open(Path(sys.argv[2]) / "checkpoints/last/pretrained_model/train_config.json"))["steps"]
demos = json.load(open(Path(sys.argv[15]) / "meta/info.json"))["total_episodes"]
took = lambda s: "reused" if s < 0 else f"{s / 60:.1f} min"
print(f"\n== quickstart done in {total / 60:.1f} min: recording {took(phases['record'])}, training "
      f"{took(phases['train'])}" + (f" ({steps / phases['train']:.2f} steps/s with start-up)" if phases["train"] > 0 else "")
      + f", evaluation {took(phases['evaluate'])} ==")
print(f"success rate: {info['pc_success']:.1f}% over {info['n_episodes']} episodes (seeds 100000..)")
print(f"blind floor:  {floor['pc_success']:.1f}% (the demos' mean trajectory, same seeds)")
from lerobot_ghcbc.evaluation.failures import failure_counts
failures = ", ".join(f"{k} {v}" for k, v in failure_counts(sys.argv[3]).items() if v)
print(f"failures:     {failures or 'none'} (episodes per category, from the simulator)")
print(f"checkpoint:   {sys.argv[2]}/checkpoints/last/pretrained_model")
print(f"videos:       {sys.argv[3]}/videos")
report = {
    "date": datetime.datetime.now().isoformat(timespec="minutes"), "cpu_cores": os.cpu_count(),
    "task": sys.argv[6], "demos": demos, "steps": steps, "preset": sys.argv[13], "device": sys.argv[14],
    "seconds": {**phases, "total": round(total)}, "pc_success": info["pc_success"], "n_episodes": info["n_episodes"],
    "eval_seeds": "100000..", "blind_floor_pc_success": floor["pc_success"],
}
out = Path(sys.argv[7]) / "quickstart_report.json"
out.with_suffix(".partial").write_text(json.dumps(report, indent=1) + "\n")
out.with_suffix(".partial").replace(out)
print(f"report:       {out}")
EOF
