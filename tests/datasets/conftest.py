"""Small recorded datasets shared by the dataset tests (recording is the slow part: do it once)."""

import os
from pathlib import Path

import pytest

pytest.importorskip("mujoco")
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ["HF_HUB_OFFLINE"] = "1"

from lerobot_ghcbc.datasets.record import RecordConfig, record

NUM_EPISODES = 2


@pytest.fixture(scope="session")
def record_dataset(tmp_path_factory):
    """`record_dataset(task, action_space, images)` -> (root, repo_id), recorded once per combination."""
    cache: dict[tuple, tuple[Path, str]] = {}

    def _record(task: str, action_space: str = "ee_pose", images: str = "png") -> tuple[Path, str]:
        key = (task, action_space, images)
        if key not in cache:
            root = tmp_path_factory.mktemp("datasets") / f"{task}_{action_space}_{images}"
            cfg = RecordConfig(
                task=task,
                root=root,
                num_episodes=NUM_EPISODES,
                action_space=action_space,
                images=images,
                progress=False,
            )
            record(cfg)
            cache[key] = (root, cfg.repo_id)
        return cache[key]

    return _record
