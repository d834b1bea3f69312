"""End-to-end, as a user runs it: record demos with the recorder CLI, train with `lerobot-train`,
evaluate with `lerobot-eval` on the Sawyer env, all as subprocesses; plus kill-and-resume.

A few training steps teach nothing, so the evaluation is held to what must hold for any policy:
LeRobot's success count is the simulator's, episode by episode and seed by seed; every episode ends
in a success or a named failure within the step limit; the same command on the same seeds gives the
same episodes (lerobot-eval's --seed reaches the env and the policy's sampling)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

pytest.importorskip("mujoco")

from lerobot_ghcbc.constants import ANNOTATION_KEYS, OBS_EE_POSE, OBS_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.envs.outcomes import FAILURE_CATEGORIES, SUCCESS
from lerobot_ghcbc.envs.sawyer_env import STEP_LIMITS
from lerobot_ghcbc.evaluation.failures import read_outcomes
from lerobot_ghcbc.presets import as_cli_flags

pytestmark = [pytest.mark.slow, pytest.mark.sim]

BIN = Path(sys.executable).parent
ENV = {**os.environ, "MUJOCO_GL": "egl", "HF_HUB_OFFLINE": "1", "WANDB_MODE": "disabled"}
TASK = "push_button"  # the shortest episodes


def _cli(name: str, *args: str, timeout: int = 600) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(BIN / name), *args], capture_output=True, text=True, env=ENV, timeout=timeout)
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-8000:]}"
    return proc


@pytest.fixture(scope="module")
def demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("e2e") / "demos"
    _cli("lerobot-ghcbc-record", "--task", TASK, "--num-episodes", "2", "--root", str(root), "--seed", "0")
    return root


def _train_args(demos: Path, out: Path, steps: int, save_freq: int) -> list[str]:
    return [
        "--policy.type=ghcbc", *as_cli_flags("tiny"),
        "--dataset.repo_id=local/e2e", f"--dataset.root={demos}", "--dataset.video_backend=pyav",
        "--policy.device=cpu", "--policy.push_to_hub=false", "--wandb.enable=false",
        f"--steps={steps}", f"--save_freq={save_freq}", "--batch_size=2", "--num_workers=0",
        "--log_freq=1", f"--output_dir={out}",
    ]  # fmt: skip


def _eval(policy_dir: Path, out: Path, action_space: str) -> dict:
    _cli(
        "lerobot-eval", f"--policy.path={policy_dir}", "--policy.device=cpu", "--env.type=ghcbc_sawyer",
        f"--env.task={TASK}", f"--env.action_space={action_space}", "--eval.n_episodes=2",
        "--eval.batch_size=2", "--seed=100000", f"--output_dir={out}",
    )  # fmt: skip
    info = json.loads((out / "eval_info.json").read_text())
    assert len(list((out / "videos").rglob("*.mp4"))) == 2, "lerobot-eval wrote no video per episode"
    # LeRobot's count and the simulator's outcomes agree episode by episode, on the seeds asked for.
    records = read_outcomes(out)
    assert sorted(r["seed"] for r in records) == [100000, 100001]
    flags = info["per_task"][0]["metrics"]["successes"]
    assert sum(flags) == sum(r["outcome"] == SUCCESS for r in records)
    assert info["overall"]["pc_success"] == 100.0 * sum(flags) / 2
    for r in records:
        assert r["outcome"] in (SUCCESS, *FAILURE_CATEGORIES[TASK]), r
        assert 0 < r["steps"] <= STEP_LIMITS[TASK], r
    return info["overall"] | {"outcomes": sorted((r["seed"], r["outcome"], r["steps"]) for r in records)}


def test_train_then_eval_ghcbc(demos: Path, tmp_path: Path) -> None:
    out = tmp_path / "train"
    _cli("lerobot-train", *_train_args(demos, out, steps=3, save_freq=3))
    model = out / "checkpoints" / "last" / "pretrained_model"
    config = json.loads((model / "config.json").read_text())
    assert config["type"] == "ghcbc"
    for name in (
        "model.safetensors",
        "train_config.json",
        "policy_preprocessor.json",
        "policy_postprocessor.json",
    ):
        assert (model / name).exists(), name
    first = _eval(model, tmp_path / "eval", "ee_pose")
    again = _eval(model, tmp_path / "eval_again", "ee_pose")
    assert first["n_episodes"] == 2
    assert again["outcomes"] == first["outcomes"]  # same seeds, same episodes


def test_random_act_checkpoint_evaluates_in_joint_space(tmp_path: Path) -> None:
    """Issue 2: an untrained ACT saved from its random initialisation runs through lerobot-eval."""
    from lerobot.envs.utils import env_to_policy_features
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.factory import make_pre_post_processors

    from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig

    env_cfg = SawyerEnvConfig(task=TASK, action_space="joint")
    feats = env_to_policy_features(env_cfg)
    cfg = ACTConfig(
        device="cpu", pretrained_backbone_weights=None, dim_model=64, dim_feedforward=128, n_encoder_layers=1,
        n_decoder_layers=1, chunk_size=10, n_action_steps=10, push_to_hub=False,
        output_features={k: f for k, f in feats.items() if k == "action"},
        input_features={k: f for k, f in feats.items() if k != "action"},
    )  # fmt: skip
    policy = ACTPolicy(cfg)
    model = tmp_path / "act_random"
    policy.save_pretrained(model)
    pre, post = make_pre_post_processors(cfg, dataset_stats=None)
    pre.save_pretrained(model)
    post.save_pretrained(model)
    overall = _eval(model, tmp_path / "eval", "joint")
    assert overall["n_episodes"] == 2


def _training_step(run: Path) -> int:
    state = run / "checkpoints" / "last" / "training_state" / "training_step.json"
    return json.loads(state.read_text())["step"]


def _last_checkpoint(run: Path) -> int:
    last = run / "checkpoints" / "last"
    return int(last.resolve().name) if last.is_symlink() and (last / "training_state").exists() else 0


def test_killed_training_resumes(demos: Path, tmp_path: Path) -> None:
    """Issue 5: kill -9 mid-run, then `--resume=true` continues the step count from the checkpoint."""
    out = tmp_path / "train"
    log = (tmp_path / "first.log").open("w")
    proc = subprocess.Popen([str(BIN / "lerobot-train"), *_train_args(demos, out, steps=10_000, save_freq=2)],
                            stdout=log, stderr=subprocess.STDOUT, env=ENV, start_new_session=True)  # fmt: skip
    try:
        deadline = time.time() + 400
        # LeRobot writes the checkpoint, then moves `last` onto it: wait for the link, not the folder.
        while _last_checkpoint(out) < 4:
            assert proc.poll() is None, (tmp_path / "first.log").read_text()[-4000:]
            assert time.time() < deadline, "no checkpoint within the time limit"
            time.sleep(0.5)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    killed_at = _training_step(out)
    assert killed_at >= 4
    cfg = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    resumed = _cli("lerobot-train", f"--config_path={cfg}", "--resume=true", f"--steps={killed_at + 2}")
    assert _training_step(out) == killed_at + 2
    text = resumed.stdout + resumed.stderr
    assert f"step:{killed_at + 1}" in text.replace(" ", "") or f"step:{killed_at + 2}" in text.replace(
        " ", ""
    ), text[-3000:]


def test_lerobot_train_steps_the_weight_average_and_a_resume_goes_on(demos: Path, tmp_path: Path) -> None:
    """--policy.ema_decay: LeRobot's loop calls GHCBCPolicy.update() after each optimiser step, the
    checkpoint holds the average beside the weights, and `--resume=true` goes on averaging."""
    from safetensors.torch import load_file

    out = tmp_path / "train"
    _cli("lerobot-train", *_train_args(demos, out, steps=3, save_freq=3), "--policy.ema_decay=0.9")

    def weights() -> dict:
        return load_file(out / "checkpoints" / "last" / "pretrained_model" / "model.safetensors")

    first = weights()
    assert int(first["ema_model.n_averaged"]) == 3
    raw, average = first["model.action_head.weight"], first["ema_model.module.action_head.weight"]
    assert not raw.equal(average)  # three steps of a 0.9 average lag the weights
    cfg = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    _cli("lerobot-train", f"--config_path={cfg}", "--resume=true", "--steps=5")
    assert int(weights()["ema_model.n_averaged"]) == 5


def test_a_second_stage_with_a_frozen_trunk_starts_from_a_checkpoint(demos: Path, tmp_path: Path) -> None:
    """--policy.path=<checkpoint> --policy.freeze_backbone=true through lerobot-train: the second
    stage keeps the first stage's trunk weight for weight and trains the layers after it."""
    from safetensors.torch import load_file

    first = tmp_path / "stage1"
    _cli("lerobot-train", *_train_args(demos, first, steps=3, save_freq=3))
    model = first / "checkpoints" / "last" / "pretrained_model"
    second = tmp_path / "stage2"
    args = [a for a in _train_args(demos, second, steps=3, save_freq=3) if not a.startswith("--policy.")]
    _cli("lerobot-train", f"--policy.path={model}", "--policy.freeze_backbone=true", "--policy.device=cpu",
         "--policy.push_to_hub=false", *args)  # fmt: skip
    stage2 = second / "checkpoints" / "last" / "pretrained_model"
    assert json.loads((stage2 / "config.json").read_text())["freeze_backbone"] is True
    before, after = load_file(model / "model.safetensors"), load_file(stage2 / "model.safetensors")
    trunk = [k for k in before if k.startswith("model.backbone.")]
    assert trunk and all(after[k].equal(before[k]) for k in trunk)
    assert not after["model.action_head.weight"].equal(before["model.action_head.weight"])
    # LeRobot rebuilt stage 2's preprocessor with the dataset's statistics for every feature: it
    # still normalises poses, references and the counter exactly as stage 1's (docs/policy.md).
    one, two = _preprocessed(model, demos), _preprocessed(stage2, demos)
    for key in (*ANNOTATION_KEYS, OBS_STATE, OBS_EE_POSE):
        assert torch.equal(two[key], one[key]), key
    assert torch.equal(one[STEPS_SINCE_TOGGLE], _preprocessed(None, demos)[STEPS_SINCE_TOGGLE])  # a count


def _preprocessed(checkpoint: Path | None, demos: Path) -> dict:
    """A training frame of the demos through `checkpoint`'s saved preprocessor (None: the raw frame)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from lerobot.policies.factory import make_pre_post_processors

    from lerobot_policy_ghcbc import GHCBCConfig  # what LeRobot's plugin discovery imports: the steps too

    frame = LeRobotDataset("local/e2e", root=demos, video_backend="pyav")[40]
    batch = {k: v.unsqueeze(0) for k, v in frame.items() if k.startswith("observation.") and v.dim() < 3}
    if checkpoint is None:
        return batch
    pre, _ = make_pre_post_processors(GHCBCConfig.from_pretrained(checkpoint), pretrained_path=str(checkpoint))
    return pre(batch)
