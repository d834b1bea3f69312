"""The user-facing example scripts, run as a user runs them (bash, environment variables):
`examples/train_on_your_dataset.sh` on the synthetic SO-101 dataset, `examples/evaluate_hub_checkpoint.sh`
on a local checkpoint (offline; a Hub repo id takes the same path once downloaded)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from lerobot_ghcbc.presets import as_cli_flags
from tests.integration.conftest import BIN, ENV, run_cli
from tests.integration.layouts import LAYOUTS

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"


def run_script(name: str, cwd: Path, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(EXAMPLES / name)], cwd=cwd, capture_output=True, text=True,
        env={**ENV, "BIN": f"{BIN}/", **env}, timeout=900,
    )  # fmt: skip


@pytest.mark.slow
def test_scripts_parse_and_want_their_inputs(tmp_path):
    """`bash -n` is clean, and a missing required variable is one line naming it."""
    for script in ("quickstart.sh", "train_on_your_dataset.sh", "evaluate_hub_checkpoint.sh"):
        assert subprocess.run(["bash", "-n", str(EXAMPLES / script)]).returncode == 0
    proc = run_script("train_on_your_dataset.sh", tmp_path)
    assert proc.returncode != 0 and "REPO_ID: set REPO_ID" in proc.stderr
    # A finished run's folder is refused before annotating, naming how to resume it.
    (tmp_path / "done" / "keep.txt").parent.mkdir()
    (tmp_path / "done" / "keep.txt").write_text("mine")
    proc = run_script("train_on_your_dataset.sh", tmp_path, REPO_ID="me/x", ROOT=str(tmp_path / "src"),
                      OUTPUT_DIR=str(tmp_path / "done"))  # fmt: skip
    last = proc.stderr.strip().splitlines()[-1]
    assert proc.returncode == 2 and "OUTPUT_DIR=" in last and "--resume=true" in last, proc.stderr
    assert (tmp_path / "done" / "keep.txt").read_text() == "mine" and not (tmp_path / "src_ghcbc").exists()
    proc = run_script("evaluate_hub_checkpoint.sh", tmp_path)
    assert proc.returncode != 0 and "POLICY: set POLICY" in proc.stderr


@pytest.mark.slow
def test_train_on_your_dataset_so101(foreign_datasets, tmp_path):
    """The script on an SO-101 layout: the first run stops at the annotator's one-line question (the
    gripper thresholds), the second, with them in ANNOTATE_ARGS, annotates and trains a checkpoint
    that reads both cameras and keeps the thresholds."""
    source = foreign_datasets["so101"]
    env = {
        "REPO_ID": LAYOUTS["so101"].repo_id, "ROOT": str(source), "ANNOTATED_ROOT": str(tmp_path / "so101_ghcbc"),
        "DEVICE": "cpu", "PRESET": "tiny", "STEPS": "2", "BATCH_SIZE": "2", "NUM_WORKERS": "0",
        "OUTPUT_DIR": str(tmp_path / "run"), "TRAIN_ARGS": "--policy.resize_shape=[48,64] --log_freq=1",
    }  # fmt: skip
    first = run_script("train_on_your_dataset.sh", tmp_path, **env)
    assert first.returncode == 2, first.stderr[-3000:]
    question = first.stderr.strip().splitlines()[-1]
    assert "--gripper-close-threshold" in question and not (tmp_path / "run").exists()
    close, open_ = (
        question.split("e.g. --gripper-close-threshold ")[1]
        .split(" (60 %")[0]
        .split(" --gripper-open-threshold ")
    )
    env["ANNOTATE_ARGS"] = f"--gripper-close-threshold {close} --gripper-open-threshold {open_}"
    proc = run_script("train_on_your_dataset.sh", tmp_path, **env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    checkpoint = tmp_path / "run" / "checkpoints" / "last" / "pretrained_model"
    assert f"checkpoint: {tmp_path / 'run'}/checkpoints/last/pretrained_model" in proc.stdout
    config = json.loads((checkpoint / "config.json").read_text())
    assert config["gripper_index"] == 5 and config["pose_input"] == "joint"
    assert (config["gripper_close_threshold"], config["gripper_open_threshold"]) == (
        float(close),
        float(open_),
    )
    assert config["resize_shape"] == [48, 64]
    assert {"observation.images.front", "observation.images.wrist"} <= set(config["input_features"])


@pytest.mark.slow
@pytest.mark.sim
def test_evaluate_hub_checkpoint_on_a_local_path(tmp_path):
    pytest.importorskip("mujoco")
    demos = tmp_path / "demos"
    run_cli("lerobot-ghcbc-record", "--task", "push_button", "--num-episodes", "1", "--root", str(demos))
    out = tmp_path / "train"
    run_cli(
        "lerobot-train", "--policy.type=ghcbc", *as_cli_flags("tiny"), "--dataset.repo_id=local/demos",
        f"--dataset.root={demos}", "--dataset.video_backend=pyav", "--policy.device=cpu",
        "--policy.push_to_hub=false", "--wandb.enable=false", "--steps=2", "--save_freq=2",
        "--batch_size=2", "--num_workers=0", f"--output_dir={out}",
    )  # fmt: skip
    # As a Hub download lands: a directory holding only the pretrained_model files.
    local = tmp_path / "user" / "ghcbc_push_button"
    shutil.copytree(out / "checkpoints" / "last" / "pretrained_model", local)
    proc = run_script(
        "evaluate_hub_checkpoint.sh", tmp_path, POLICY=str(local), TASK="push_button", EPISODES="1",
        BATCH_SIZE="1", DEVICE="cpu", EVAL_ARGS="--eval.use_async_envs=false",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    eval_dir = tmp_path / "outputs" / "eval_ghcbc_push_button_push_button"
    info = json.loads((eval_dir / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 1
    assert "success rate:" in proc.stdout and "over 1 episodes" in proc.stdout
    assert (eval_dir / "outcomes.jsonl").is_file()


@pytest.mark.slow
def test_quickstart_reports_what_it_did(tmp_path):
    """The README's first command at toy sizes: record -> lerobot-train -> lerobot-eval, then the
    summary lines and a report with each phase's time; a second run reuses the demos and the run."""
    env = {"OUT": str(tmp_path / "qs"), "EPISODES": "2", "STEPS": "2", "EVAL_EPISODES": "1", "PRESET": "tiny",
           "DEVICE": "cpu"}  # fmt: skip
    proc = run_script("quickstart.sh", REPO, **env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    report = json.loads((tmp_path / "qs" / "quickstart_report.json").read_text())
    assert report["steps"] == 2 and report["demos"] == 2 and report["n_episodes"] == 1
    (eval_info,) = (tmp_path / "qs").glob("eval_push_button_*_2steps_*/eval_info.json")
    assert report["pc_success"] == json.loads(eval_info.read_text())["overall"]["pc_success"]
    assert report["task"] == "push_button" and report["preset"] == "tiny"
    seconds = report["seconds"]
    assert all(seconds[k] >= 0 for k in ("record", "train", "evaluate"))
    # whole seconds per phase: each may round up by nearly one against the total
    assert seconds["total"] + 3 >= seconds["record"] + seconds["train"] + seconds["evaluate"]
    assert "== quickstart done in" in proc.stdout and "success rate:" in proc.stdout
    again = run_script("quickstart.sh", REPO, **env)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "recording reused, training reused" in again.stdout
    # Other steps: a run of their own beside the first (never the first's checkpoint, never replacing it).
    other = run_script("quickstart.sh", REPO, **{**env, "STEPS": "3"})
    assert other.returncode == 0, other.stderr[-3000:]
    assert "recording reused, training reused" not in other.stdout
    assert json.loads((tmp_path / "qs" / "quickstart_report.json").read_text())["steps"] == 3
    assert len(list((tmp_path / "qs").glob("train_push_button_*/checkpoints/last/pretrained_model"))) == 2
    assert not list((tmp_path / "qs").glob("*.partial"))
