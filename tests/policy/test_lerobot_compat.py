"""GHCBC uses LeRobot only through its public surface: importing the plugin patches nothing, and
the annotations, being `observation.*` features, reach the policy through LeRobot's stock
batch -> transition converters, with the references normalised like the poses they refer to."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch
from lerobot.datasets import LeRobotDataset
from lerobot.processor import converters

from lerobot_ghcbc.constants import (
    OBS_EE_POSE,
    OBS_STATE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from lerobot_ghcbc.policy.processor_ghcbc import make_ghcbc_pre_post_processors
from tests.policy.policy_helpers import collate, dataset_config, delta_timestamps

EPS = 1e-8  # LeRobot's NormalizerProcessorStep default


@pytest.mark.slow
def test_importing_the_plugin_leaves_lerobot_converters_unchanged() -> None:
    code = (
        "from lerobot.processor import converters\n"
        "before = converters._COMPLEMENTARY_KEYS\n"
        "from lerobot.utils.import_utils import register_third_party_plugins\n"
        "register_third_party_plugins()\n"
        "import lerobot_policy_ghcbc, lerobot_ghcbc.policy.modeling_ghcbc, lerobot_ghcbc.policy.processor_ghcbc\n"
        "assert converters._COMPLEMENTARY_KEYS == before, converters._COMPLEMENTARY_KEYS\n"
        "assert not any('ghcbc' in key for key in before)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=300)


def _raw_batch(dataset: LeRobotDataset, config, indices=range(6)) -> dict:
    windows = LeRobotDataset(
        dataset.repo_id,
        root=dataset.root,
        delta_timestamps=delta_timestamps(config, dataset),
        video_backend="pyav",
    )
    return collate([windows[i] for i in indices])


def test_fresh_training_batch_carries_normalised_annotations_through_stock_converters(tiny_dataset) -> None:
    config = dataset_config(tiny_dataset, history_vision_mode="cached")  # one frame per key
    assert {REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE} <= set(config.input_features)
    raw = _raw_batch(tiny_dataset, config)
    transition = converters.batch_to_transition(raw)  # LeRobot's own, unpatched
    assert REFERENCE_STATE in transition["observation"] and STEPS_SINCE_TOGGLE in transition["observation"]
    preprocessor, _ = make_ghcbc_pre_post_processors(config, tiny_dataset.meta.stats)
    out = preprocessor(dict(raw))
    stats = tiny_dataset.meta.stats
    for pose, reference in ((OBS_STATE, REFERENCE_STATE), (OBS_EE_POSE, REFERENCE_EE_POSE)):
        mean, std = (torch.as_tensor(stats[pose][k], dtype=torch.float32) for k in ("mean", "std"))
        # The reference carries its pose's statistics, not its own ...
        torch.testing.assert_close(out[reference], (raw[reference] - mean) / (std + EPS))
        # ... so Δ of the normalised vectors is the raw Δ scaled by the pose's std.
        torch.testing.assert_close(out[pose] - out[reference], (raw[pose] - raw[reference]) / (std + EPS))
    torch.testing.assert_close(out[STEPS_SINCE_TOGGLE], raw[STEPS_SINCE_TOGGLE])  # a count: not normalised


def test_exact_history_reads_the_current_frame_of_windowed_annotations(tiny_dataset) -> None:
    exact = dataset_config(tiny_dataset, latent="hcbc_actions_images", history_vision_mode="exact")
    cached = dataset_config(tiny_dataset, latent="hcbc_actions_images", history_vision_mode="cached")
    windowed, single = _raw_batch(tiny_dataset, exact), _raw_batch(tiny_dataset, cached)
    assert windowed[REFERENCE_STATE].shape == (6, exact.history_length + 1, 8)
    torch.testing.assert_close(windowed[REFERENCE_STATE][:, -1], single[REFERENCE_STATE])
    torch.testing.assert_close(windowed[STEPS_SINCE_TOGGLE][:, -1], single[STEPS_SINCE_TOGGLE])
    preprocessor, _ = make_ghcbc_pre_post_processors(exact, tiny_dataset.meta.stats)
    policy = GHCBCPolicy(exact, dataset_stats=tiny_dataset.meta.stats)
    inputs = policy.build_training_inputs(preprocessor(dict(windowed)))
    assert inputs["gc_inputs"][0].shape == (6, 15)  # f_arm = concat(Δa_t, a_t) of the current frame
