"""Tiny checkpoints, saved as lerobot-train saves them, for the evaluation tests (CPU, seconds)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import torch
from lerobot.configs import FeatureType, PolicyFeature

from lerobot_ghcbc.constants import ACTION, OBS_EE_POSE, OBS_STATE, OBS_WRIST_IMAGE
from lerobot_ghcbc.world import ACTION_NAMES

TINY_IMAGE = (32, 40)  # H, W: the smallest the backbones accept


def features(image_size: tuple[int, int]) -> tuple[dict, dict]:
    h, w = image_size
    inputs = {
        OBS_WRIST_IMAGE: PolicyFeature(type=FeatureType.VISUAL, shape=(3, h, w)),
        OBS_STATE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
        OBS_EE_POSE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
    }
    return inputs, {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(8,))}


def stats(action_space: str) -> dict[str, dict[str, np.ndarray]]:
    """Normaliser statistics shaped like a recorded dataset's: the action mean near the state (joint)
    or near the EE pose (ee_pose)."""
    state = np.array([0.0, -1.0, 0.0, 1.0, 0.0, 1.6, 0.0, 0.3], np.float32)
    ee = np.array([0.65, 0.1, 0.2, 0.08, -0.99, 0.0, 0.02, 0.3], np.float32)
    action = (state if action_space == "joint" else ee) + 0.01
    out = {key: {"mean": m, "std": np.full(8, 0.2, np.float32), "min": m - 1, "max": m + 1}
           for key, m in ((OBS_STATE, state), (OBS_EE_POSE, ee), (ACTION, action))}  # fmt: skip
    out[OBS_WRIST_IMAGE] = {
        "mean": np.full((3, 1, 1), 0.5, np.float32),
        "std": np.full((3, 1, 1), 0.2, np.float32),
    }
    return out


def fake_dataset(root: Path, action_space: str, task: str) -> Path:
    """The two files the checkpoint check reads from a training dataset (meta/info.json, recording info)."""
    (root / "meta").mkdir(parents=True)
    info = {
        "features": {ACTION: {"dtype": "float32", "shape": [8], "names": list(ACTION_NAMES[action_space])}}
    }
    (root / "meta" / "info.json").write_text(json.dumps(info))
    (root / "meta" / "ghcbc_recording.json").write_text(
        json.dumps({"task": task, "action_space": action_space})
    )
    return root


@pytest.fixture
def checkpoint(tmp_path: Path) -> Callable[..., Path]:
    """``checkpoint(kind, action_space, image_size, dataset_task, with_stats)``: a saved pretrained_model dir.

    kind "ghcbc" (the tiny preset) or "act" (LeRobot's ACT, small); with ``dataset_task`` a
    train_config.json points at a fake training dataset of that task and action space."""
    torch.set_num_threads(1)

    def make(
        kind: str = "ghcbc",
        action_space: str = "ee_pose",
        image_size: tuple[int, int] = TINY_IMAGE,
        dataset_task: str | None = "push_button",
        with_stats: bool = True,
    ) -> Path:
        from lerobot.policies.factory import make_pre_post_processors

        inputs, outputs = features(image_size)
        if kind == "ghcbc":
            from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
            from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
            from lerobot_ghcbc.presets import PRESETS

            cfg = GHCBCConfig(**PRESETS["tiny"], device="cpu", push_to_hub=False,
                              input_features=inputs, output_features=outputs)  # fmt: skip
            policy = GHCBCPolicy(cfg)
        else:
            from lerobot.policies.act.configuration_act import ACTConfig
            from lerobot.policies.act.modeling_act import ACTPolicy

            inputs.pop(OBS_EE_POSE)  # ACT takes one state: the joint one (row 1)
            cfg = ACTConfig(device="cpu", pretrained_backbone_weights=None, dim_model=32, dim_feedforward=64,
                            n_encoder_layers=1, n_decoder_layers=1, chunk_size=4, n_action_steps=4,
                            push_to_hub=False, input_features=inputs, output_features=outputs)  # fmt: skip
            policy = ACTPolicy(cfg)
        out = tmp_path / f"{kind}_{action_space}_{image_size[0]}x{image_size[1]}" / "pretrained_model"
        policy.save_pretrained(out)
        pre, post = make_pre_post_processors(cfg, dataset_stats=stats(action_space) if with_stats else None)
        pre.save_pretrained(out)
        post.save_pretrained(out)
        if dataset_task is not None:
            root = fake_dataset(out.parent / "dataset", action_space, dataset_task)
            train = {"dataset": {"repo_id": "local/demo", "root": str(root)}, "env": None}
            (out / "train_config.json").write_text(json.dumps(train))
        return out

    return make
