"""Tiny GHCBC configs and a tiny annotated LeRobotDataset for the policy tests (CPU, offline)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.datasets import LeRobotDataset
from lerobot.datasets.factory import resolve_delta_timestamps
from lerobot.utils.feature_utils import dataset_to_policy_features

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.pose_vectors import segment_annotations
from lerobot_ghcbc.policy.processor_ghcbc import make_ghcbc_pre_post_processors
from lerobot_ghcbc.presets import PRESETS

IMAGE_SHAPE = (32, 40, 3)  # H, W, C: the smallest the backbones accept
# The tiny preset of lerobot_ghcbc.presets (the one table), with what these tests pin down on top:
# exact history, two decoder layers, a 4-d latent and a chunk of 5 (the artifact depends on them).
TINY = {
    **PRESETS["tiny"],
    "n_decoder_layers": 2,
    "latent_dim": 4,
    "chunk_size": 5,
    "history_vision_mode": "exact",
    "device": "cpu",
    "push_to_hub": False,
}

# Gripper command per episode: (close at, open at); the episode lengths are 18 and 14.
EPISODES = [(18, 5, 11), (14, 3, None)]


def policy_features(image_shape: tuple[int, int, int] = IMAGE_SHAPE) -> tuple[dict, dict]:
    """input_features, output_features of the test dataset."""
    h, w, c = image_shape
    inputs = {
        OBS_WRIST_IMAGE: PolicyFeature(type=FeatureType.VISUAL, shape=(c, h, w)),
        OBS_STATE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
        OBS_EE_POSE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
    }
    return inputs, {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(8,))}


def tiny_config(**overrides: Any) -> GHCBCConfig:
    inputs, outputs = policy_features()
    return GHCBCConfig(**{**TINY, "input_features": inputs, "output_features": outputs, **overrides})


def tiny_stats() -> dict[str, dict[str, np.ndarray]]:
    """Non-trivial statistics so that normalisation matters (gripper channel: mean 0.5, std 0.5)."""
    rng = np.random.default_rng(0)
    stats = {}
    for key in (OBS_STATE, OBS_EE_POSE, ACTION):
        mean = rng.normal(size=8).astype(np.float32)
        std = rng.uniform(0.5, 2.0, size=8).astype(np.float32)
        mean[7], std[7] = 0.5, 0.5
        stats[key] = {"mean": mean, "std": std, "min": mean - 2 * std, "max": mean + 2 * std}
    stats[OBS_WRIST_IMAGE] = {
        "mean": np.full((3, 1, 1), 0.5, np.float32),
        "std": np.full((3, 1, 1), 0.25, np.float32),
    }
    return stats


def episode_arrays(length: int, close_at: int, open_at: int | None, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    # Non-binary commands that sit inside the 0.4-0.6 hysteresis band between the crossings: the
    # toggles then depend on the exact unnormalisation before the thresholds (binary 0/1 commands
    # would cross them even under a wrong scale or offset).
    gripper = np.full(length, 0.45, np.float32)
    gripper[close_at : open_at if open_at is not None else length] = 0.55
    gripper[close_at] = 0.62
    gripper[close_at - 2] = 0.55  # in the band while open: only a wrong unnormalisation closes here
    if open_at is not None:
        gripper[open_at] = 0.38
    state = rng.normal(size=(length, 8)).astype(np.float32)
    ee_pose = rng.normal(size=(length, 8)).astype(np.float32)
    action = rng.normal(size=(length, 8)).astype(np.float32)
    action[:, 7] = gripper
    images = rng.integers(0, 256, size=(length, *IMAGE_SHAPE), dtype=np.uint8)
    return {"state": state, "ee_pose": ee_pose, "action": action, "images": images}


def make_dataset(root: Path, annotate: bool = True) -> LeRobotDataset:
    """Two episodes with gripper toggles, images stored as PNG (exact pixels for parity)."""
    features = {
        OBS_WRIST_IMAGE: {"dtype": "image", "shape": IMAGE_SHAPE, "names": ["height", "width", "channels"]},
        OBS_STATE: {"dtype": "float32", "shape": (8,), "names": None},
        OBS_EE_POSE: {"dtype": "float32", "shape": (8,), "names": None},
        ACTION: {"dtype": "float32", "shape": (8,), "names": None},
    }
    if annotate:
        features[REFERENCE_STATE] = {"dtype": "float32", "shape": (8,), "names": None}
        features[REFERENCE_EE_POSE] = {"dtype": "float32", "shape": (8,), "names": None}
        features[STEPS_SINCE_TOGGLE] = {"dtype": "float32", "shape": (1,), "names": None}
    dataset = LeRobotDataset.create(
        "local/ghcbc_tiny", fps=20, features=features, root=root, use_videos=False
    )
    for seed, (length, close_at, open_at) in enumerate(EPISODES):
        arrays = episode_arrays(length, close_at, open_at, seed)
        notes = segment_annotations(arrays["action"][:, 7], arrays["state"], arrays["ee_pose"])
        for t in range(length):
            frame = {
                OBS_WRIST_IMAGE: arrays["images"][t],
                OBS_STATE: arrays["state"][t],
                OBS_EE_POSE: arrays["ee_pose"][t],
                ACTION: arrays["action"][t],
                "task": "test",
            }
            if annotate:
                frame.update({key: value[t] for key, value in notes.items()})
            dataset.add_frame(frame)
        dataset.save_episode()
    dataset.finalize()
    return dataset


def dataset_config(dataset: LeRobotDataset, **overrides: Any) -> GHCBCConfig:
    features = dataset_to_policy_features(dataset.meta.features)
    outputs = {k: f for k, f in features.items() if f.type is FeatureType.ACTION}
    inputs = {k: f for k, f in features.items() if k not in outputs}
    return GHCBCConfig(**{**TINY, "input_features": inputs, "output_features": outputs, **overrides})


def delta_timestamps(config: GHCBCConfig, dataset: LeRobotDataset) -> dict[str, list[float]] | None:
    """What lerobot-train derives from the config's delta indices."""
    return resolve_delta_timestamps(config, dataset.meta)


def collate(items: list[dict[str, Any]]) -> dict[str, Any]:
    return torch.utils.data.default_collate(items)


def training_batch(dataset: LeRobotDataset, config: GHCBCConfig, indices=range(8)) -> dict:
    """A preprocessed training batch of the dataset's windows, as lerobot-train feeds the policy."""
    windows = LeRobotDataset(
        dataset.repo_id,
        root=dataset.root,
        delta_timestamps=delta_timestamps(config, dataset),
        video_backend="pyav",
    )
    preprocessor, _ = make_ghcbc_pre_post_processors(config, dataset.meta.stats)
    return preprocessor(collate([windows[i] for i in indices]))
