"""Fixtures of the policy tests: one tiny annotated dataset per session."""

from __future__ import annotations

import pytest
import torch
from lerobot.datasets import LeRobotDataset

from tests.policy.policy_helpers import make_dataset


@pytest.fixture(autouse=True)
def _single_thread():
    # Two shared cores: extra intra-op threads only contend (see the LeRobot notes).
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> LeRobotDataset:
    return make_dataset(tmp_path_factory.mktemp("ghcbc") / "dataset")
