"""Several cameras: every camera's vision tokens in the encoder, one camera's features in the history."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.datasets import LeRobotDataset

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from lerobot_ghcbc.policy.pose_vectors import segment_annotations
from lerobot_ghcbc.policy.processor_ghcbc import make_ghcbc_pre_post_processors
from tests.policy import test_parity
from tests.policy.policy_helpers import (
    EPISODES,
    IMAGE_SHAPE,
    TINY,
    collate,
    dataset_config,
    delta_timestamps,
    episode_arrays,
    policy_features,
    tiny_config,
)

EXTERNAL = "observation.images.external"
EXTERNAL_SHAPE = (64, 64, 3)  # another size than the wrist's: 2 x 2 tokens after small_cnn's /32
WRIST_TOKENS, EXTERNAL_TOKENS = 1 * 2, 2 * 2  # 32 x 40 -> 1 x 2


def two_camera_features() -> tuple[dict, dict]:
    inputs, outputs = policy_features()
    h, w, c = EXTERNAL_SHAPE
    inputs[EXTERNAL] = PolicyFeature(type=FeatureType.VISUAL, shape=(c, h, w))
    return inputs, outputs


def two_camera_config(**overrides) -> GHCBCConfig:
    inputs, outputs = two_camera_features()
    return GHCBCConfig(**{**TINY, "input_features": inputs, "output_features": outputs, **overrides})


def make_two_camera_dataset(root: Path) -> LeRobotDataset:
    """policy_helpers' two annotated episodes with an external camera beside the wrist (PNG)."""
    image = {"dtype": "image", "names": ["height", "width", "channels"]}
    pose = {"dtype": "float32", "shape": (8,), "names": None}
    features = {
        OBS_WRIST_IMAGE: {**image, "shape": IMAGE_SHAPE},
        EXTERNAL: {**image, "shape": EXTERNAL_SHAPE},
        OBS_STATE: pose,
        OBS_EE_POSE: pose,
        ACTION: pose,
        REFERENCE_STATE: pose,
        REFERENCE_EE_POSE: pose,
        STEPS_SINCE_TOGGLE: {"dtype": "float32", "shape": (1,), "names": None},
    }
    dataset = LeRobotDataset.create(
        "local/ghcbc_two_cameras", fps=20, features=features, root=root, use_videos=False
    )
    for seed, (length, close_at, open_at) in enumerate(EPISODES):
        arrays = episode_arrays(length, close_at, open_at, seed)
        external = np.random.default_rng(100 + seed).integers(
            0, 256, (length, *EXTERNAL_SHAPE), dtype=np.uint8
        )
        notes = segment_annotations(arrays["action"][:, 7], arrays["state"], arrays["ee_pose"])
        for t in range(length):
            dataset.add_frame(
                {
                    OBS_WRIST_IMAGE: arrays["images"][t],
                    EXTERNAL: external[t],
                    OBS_STATE: arrays["state"][t],
                    OBS_EE_POSE: arrays["ee_pose"][t],
                    ACTION: arrays["action"][t],
                    **{key: value[t] for key, value in notes.items()},
                    "task": "test",
                }
            )
        dataset.save_episode()
    dataset.finalize()
    return dataset


@pytest.fixture(scope="module")
def two_camera_dataset(tmp_path_factory) -> LeRobotDataset:
    return make_two_camera_dataset(tmp_path_factory.mktemp("cameras") / "dataset")


def observation(seed: int = 0) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return {
        OBS_WRIST_IMAGE: torch.rand(1, 3, 32, 40, generator=g),
        EXTERNAL: torch.rand(1, 3, 64, 64, generator=g),
        OBS_STATE: torch.randn(1, 8, generator=g),
        OBS_EE_POSE: torch.randn(1, 8, generator=g),
    }


@pytest.mark.parametrize("mode", ["exact", "cached"])
def test_a_two_camera_dataset_trains(two_camera_dataset, mode):
    config = dataset_config(two_camera_dataset, history_vision_mode=mode)
    assert config.camera_keys == [OBS_WRIST_IMAGE, EXTERNAL]
    assert config.resolved_history_image_key == OBS_WRIST_IMAGE
    meta = two_camera_dataset.meta
    torch.manual_seed(0)
    policy = GHCBCPolicy(config, dataset_stats=meta.stats, dataset_meta=meta).train()
    preprocessor, _ = make_ghcbc_pre_post_processors(config, meta.stats)
    windows = LeRobotDataset(
        two_camera_dataset.repo_id,
        root=two_camera_dataset.root,
        delta_timestamps=delta_timestamps(config, two_camera_dataset),
    )
    loader = torch.utils.data.DataLoader(windows, batch_size=4, shuffle=True, collate_fn=collate)
    optimizer = torch.optim.AdamW(policy.parameters(), lr=1e-3)
    before = policy.model.vision_camera_embed.weight.detach().clone()
    for _, batch in zip(range(3), loader, strict=False):
        loss, _ = policy.forward(preprocessor(batch))
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        assert torch.isfinite(loss)
    assert not torch.equal(policy.model.vision_camera_embed.weight, before), "the camera embedding learns"


def test_vision_tokens_are_the_sum_over_cameras():
    policy = GHCBCPolicy(two_camera_config()).eval()
    inputs, pooled = policy.build_inference_inputs(observation())
    assert inputs["vision_tokens"].shape[1] == WRIST_TOKENS + EXTERNAL_TOKENS
    assert inputs["vision_pos"].shape[1] == WRIST_TOKENS + EXTERNAL_TOKENS
    # The two cameras' embeddings differ by the learned camera embedding (the sine part is shared).
    wrist_only = GHCBCPolicy(two_camera_config(image_keys=[OBS_WRIST_IMAGE])).eval()
    assert wrist_only.build_inference_inputs(observation())[0]["vision_tokens"].shape[1] == WRIST_TOKENS
    external_only = GHCBCPolicy(two_camera_config(image_keys=[EXTERNAL], latent="hcbc_actions")).eval()
    assert external_only.build_inference_inputs(observation())[0]["vision_tokens"].shape[1] == EXTERNAL_TOKENS
    assert pooled.shape == (1, policy.config.dim_model)


def test_the_external_image_moves_the_action_not_the_history():
    policy = GHCBCPolicy(two_camera_config(latent_sample_at_inference=False)).eval()
    obs = observation()
    other = {**obs, EXTERNAL: torch.rand(1, 3, 64, 64, generator=torch.Generator().manual_seed(9))}
    actions, fifos = [], []
    for batch in (obs, other):
        policy.reset()
        actions.append(policy.select_action(batch))
        fifos.append(policy.history.vision.clone())
    assert not torch.allclose(actions[0], actions[1]), "the external camera is an input"
    torch.testing.assert_close(fifos[0], fifos[1], rtol=0, atol=0)  # the history never sees it
    assert fifos[0].shape == (
        1,
        policy.config.history_length,
        policy.config.dim_model,
    )  # one camera's feature
    with torch.no_grad():
        wrist_feature = policy.model.encode_frames(obs[OBS_WRIST_IMAGE])[2]
    torch.testing.assert_close(fifos[0][:, -1], wrist_feature)


def test_the_history_camera_can_be_the_external_one():
    policy = GHCBCPolicy(
        two_camera_config(history_image_key=EXTERNAL, latent_sample_at_inference=False)
    ).eval()
    policy.select_action(observation())
    with torch.no_grad():
        external_feature = policy.model.encode_frames(observation()[EXTERNAL])[2]
    torch.testing.assert_close(policy.history.vision[:, -1], external_feature)


def test_the_feature_cache_holds_the_history_camera(two_camera_dataset):
    config = dataset_config(two_camera_dataset, history_vision_mode="cached")
    meta = two_camera_dataset.meta
    policy = GHCBCPolicy(config, dataset_stats=meta.stats, dataset_meta=meta).train()
    preprocessor, _ = make_ghcbc_pre_post_processors(config, meta.stats)
    deltas = delta_timestamps(config, two_camera_dataset)
    windows = LeRobotDataset(
        two_camera_dataset.repo_id, root=two_camera_dataset.root, delta_timestamps=deltas
    )
    batch = preprocessor(collate([windows[i] for i in range(4)]))
    with torch.no_grad():
        policy.build_training_inputs(batch)
        policy.eval()
        wrist = policy.model.encode_frames(batch[OBS_WRIST_IMAGE])[2]
    torch.testing.assert_close(policy.feature_cache.features[batch["index"]], wrist)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("latent", "mode"), [("hcbc_actions_images", "exact"), ("hcbc_actions_images", "cached")]
)
def test_training_and_inference_histories_agree_with_two_cameras(two_camera_dataset, latent, mode):
    test_parity.test_inference_history_equals_training_history(two_camera_dataset, latent, mode)


def test_single_camera_configs_keep_their_weights_and_actions(tmp_path):
    """image_key set or not, one camera: the state dict of earlier releases, the same actions."""
    torch.manual_seed(0)
    implicit = GHCBCPolicy(tiny_config()).eval()
    explicit = GHCBCPolicy(tiny_config(image_key=OBS_WRIST_IMAGE)).eval()
    assert implicit.model.vision_camera_embed is None
    assert set(implicit.state_dict()) == set(explicit.state_dict())
    explicit.load_state_dict(implicit.state_dict())
    obs = {k: v for k, v in observation().items() if k != EXTERNAL}
    for policy in (implicit, explicit):
        policy.reset()
    torch.manual_seed(1)
    first = implicit.select_action(obs)
    torch.manual_seed(1)
    torch.testing.assert_close(explicit.select_action(obs), first, rtol=0, atol=0)
    # image_key set on a two-camera dataset: that camera alone, as before image_keys existed.
    legacy = GHCBCPolicy(two_camera_config(image_key=OBS_WRIST_IMAGE)).eval()
    assert legacy.model.vision_camera_embed is None
    assert legacy.build_inference_inputs(observation())[0]["vision_tokens"].shape[1] == WRIST_TOKENS


def test_a_two_camera_checkpoint_round_trips(tmp_path):
    policy = GHCBCPolicy(two_camera_config(latent_sample_at_inference=False)).eval()
    policy.save_pretrained(tmp_path)
    loaded = GHCBCPolicy.from_pretrained(tmp_path).eval()
    assert loaded.config.camera_keys == [OBS_WRIST_IMAGE, EXTERNAL]
    for p in (policy, loaded):
        p.reset()
    torch.testing.assert_close(loaded.select_action(observation()), policy.select_action(observation()))


@pytest.mark.parametrize(
    ("overrides", "flag"),
    [
        ({"image_keys": ["observation.images.top"]}, "--policy.image_keys="),
        ({"history_image_key": "observation.images.top"}, "--policy.history_image_key="),
        ({"image_keys": [EXTERNAL], "history_image_key": OBS_WRIST_IMAGE}, "--policy.history_image_key="),
        ({"image_key": "observation.images.top"}, "--policy.image_key="),
    ],
)
def test_bad_camera_names_are_one_line_naming_the_flag(overrides, flag):
    config = two_camera_config(**overrides)
    with pytest.raises(GHCBCConfigError) as error:
        GHCBCPolicy(config)
    message = str(error.value)
    assert flag in message and "\n" not in message


def test_an_ambiguous_history_camera_names_history_image_key():
    inputs, outputs = two_camera_features()
    inputs["observation.images.top"] = inputs.pop(OBS_WRIST_IMAGE)
    config = GHCBCConfig(**{**TINY, "input_features": inputs, "output_features": outputs})
    with pytest.raises(GHCBCConfigError, match=r"--policy.history_image_key=None is ambiguous"):
        GHCBCPolicy(config)
    GHCBCPolicy(
        GHCBCConfig(**{**TINY, "input_features": inputs, "output_features": outputs, "latent": "cvae"})
    )


@pytest.mark.parametrize(
    ("overrides", "flag"),
    [
        ({"image_keys": []}, "--policy.image_keys="),
        ({"image_keys": [EXTERNAL, EXTERNAL]}, "--policy.image_keys="),
        ({"image_key": OBS_WRIST_IMAGE, "image_keys": [EXTERNAL]}, "--policy.image_key="),
    ],
)
def test_bad_camera_fields_are_refused_when_parsed(overrides, flag):
    with pytest.raises(GHCBCConfigError) as error:
        two_camera_config(**overrides)
    assert flag in str(error.value)


def test_a_missing_camera_at_inference_is_named():
    policy = GHCBCPolicy(two_camera_config()).eval()
    obs = {k: v for k, v in observation().items() if k != EXTERNAL}
    with pytest.raises(ValueError, match=r"lacks the cameras \['observation.images.external'\]"):
        policy.select_action(obs)
