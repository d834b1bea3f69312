"""Train/inference parity: the history tokens, masks and pose vectors that select_action builds
step by step equal what the training path builds from a real LeRobotDataset window."""

from __future__ import annotations

import pytest
import torch
from lerobot.datasets import LeRobotDataset

from lerobot_ghcbc.constants import ACTION
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from lerobot_ghcbc.policy.processor_ghcbc import make_ghcbc_pre_post_processors
from tests.policy.policy_helpers import collate, dataset_config, delta_timestamps


class TeacherForcing:
    """Stands in for the core model: records its inputs, predicts the recorded chunk of step t."""

    def __init__(self, future: torch.Tensor) -> None:
        self.future, self.t, self.inputs = future, 0, []

    def __call__(self, inputs: dict) -> tuple[torch.Tensor, tuple[None, None]]:
        self.inputs.append(inputs)
        return self.future[self.t].unsqueeze(0), (None, None)


@pytest.mark.parametrize(
    ("latent", "mode"),
    [("hcbc_actions_images", "exact"), ("hcbc_actions_images", "cached"), ("hcbc_actions", "exact")],
)
def test_inference_history_equals_training_history(tiny_dataset, latent, mode):
    config = dataset_config(tiny_dataset, latent=latent, history_vision_mode=mode)
    meta = tiny_dataset.meta
    policy = GHCBCPolicy(config, dataset_stats=meta.stats, dataset_meta=meta).eval()
    preprocessor, _ = make_ghcbc_pre_post_processors(config, tiny_dataset.meta.stats)
    root, repo_id = tiny_dataset.root, tiny_dataset.repo_id
    deltas = delta_timestamps(config, tiny_dataset)
    windows = LeRobotDataset(repo_id, root=root, delta_timestamps=deltas, video_backend="pyav")
    frames = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    k = config.history_length

    for episode in range(frames.meta.total_episodes):
        start = int(frames.meta.episodes["dataset_from_index"][episode])
        stop = int(frames.meta.episodes["dataset_to_index"][episode])
        with torch.no_grad():
            batch = preprocessor(collate([windows[i] for i in range(start, stop)]))
            if mode == "cached":  # a training pass writes every frame's feature into the cache
                policy.train().build_training_inputs(batch)
                policy.eval()
            training = policy.build_training_inputs(batch)
        future = batch[ACTION][:, k:]  # (T, chunk, A) normalised recorded actions u_t..u_{t+c-1}

        # Teacher forcing: the "model" predicts the recorded future, so the ensembled executed
        # action u_t is the recorded one and the FIFOs see the same actions as the dataset.
        teacher = TeacherForcing(future)
        policy.model.forward = teacher
        policy.reset()
        for t, index in enumerate(range(start, stop)):
            teacher.t = t
            observation = {key: v for key, v in frames[index].items() if key.startswith("observation.")}
            policy.select_action(preprocessor(observation))
        del policy.model.forward
        captured = teacher.inputs
        assert len(captured) == stop - start, "every step of the episode must be compared"

        valid = training["history_valid"]
        assert (~valid[1:].any(-1)).any(), "the episode must contain a toggle that empties the history"
        for t, inputs in enumerate(captured):
            torch.testing.assert_close(inputs["history_valid"][0], valid[t])
            torch.testing.assert_close(inputs["history_actions"][0], training["history_actions"][t])
            for f_infer, f_train in zip(inputs["gc_inputs"], training["gc_inputs"], strict=True):
                torch.testing.assert_close(f_infer[0], f_train[t])  # concat(Δa_t, a_t), concat(Δp_t, p_t)
            if latent == "hcbc_actions_images":
                torch.testing.assert_close(inputs["history_vision"][0], training["history_vision"][t])
                assert torch.equal(inputs["history_vision_valid"][0], training["history_vision_valid"][t])
