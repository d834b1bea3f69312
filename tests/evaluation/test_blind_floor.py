"""The blind floor (issue 13 item 4): the demos' mean trajectory, replayed open loop on the eval seeds."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lerobot_ghcbc.evaluation.blind_floor import main, mean_trajectory


def test_mean_holds_short_demos_at_their_end_and_aligns_quaternion_signs() -> None:
    a = np.zeros((2, 8))
    a[:, 3:7] = [0.0, -1.0, 0.0, 0.0]
    b = np.ones((3, 8))
    b[:, 3:7] = [0.0, 1.0, 0.0, 0.0]  # the same rotation as a's, other sign
    mean = mean_trajectory([a, b], "ee_pose")
    assert mean.shape == (3, 8) and mean.dtype == np.float32
    np.testing.assert_allclose(mean[:, 3:7], [[0.0, -1.0, 0.0, 0.0]] * 3)
    np.testing.assert_allclose(mean[:, [0, 1, 2, 7]], 0.5)  # a is held at its last action at step 2
    joint = mean_trajectory([a, b], "joint")
    np.testing.assert_allclose(joint[:, 4], 0.0)  # joint actions: a plain mean


@pytest.mark.slow
def test_command_writes_the_floor(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("mujoco")
    from lerobot_ghcbc.datasets.record import main as record

    root = tmp_path / "demos"
    argv = ["--task", "push_button", "--num-episodes", "2", "--root", str(root), "--image-size", "32", "40"]
    assert record([*argv, "--no-progress"]) == 0
    output = tmp_path / "floor.json"
    assert main(["--root", str(root), "--n-episodes", "2", "--seed", "100000", "--output", str(output)]) == 0
    result = json.loads(output.read_text())["push_button"]
    assert (result["n_demos"], result["action_space"], result["n_episodes"]) == (2, "ee_pose", 2)
    assert result["pc_success"] == 50.0 * sum(result["successes"])
    assert sum(result["failures"].values()) == 2 - sum(result["successes"])
    assert "blind floor of push_button" in capsys.readouterr().out


def test_not_a_dataset_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["--root", str(tmp_path), "--task", "sort"]) == 2
    assert "is not a LeRobotDataset" in capsys.readouterr().err
