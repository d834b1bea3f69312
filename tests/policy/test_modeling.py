"""GHCBCConfig / GHCBCPolicy behaviour: ablation rows, bad input, training and inference."""

from __future__ import annotations

import copy
from types import SimpleNamespace

import pytest
import torch

from lerobot_ghcbc.constants import OBS_EE_POSE, OBS_STATE, OBS_WRIST_IMAGE, REFERENCE_STATE
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.policy.backbones import weights_from_checkpoint
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from lerobot_ghcbc.presets import PRESETS
from tests.policy.policy_helpers import (
    TINY,
    dataset_config,
    policy_features,
    tiny_config,
    training_batch,
)

# Paper Table 2 rows 2-7 (row 1 is LeRobot's ACT).
TABLE2_ROWS = {
    2: {"pose_input": "joint", "latent": "cvae"},
    3: {"pose_input": "joint+ee", "latent": "cvae"},
    4: {"pose_input": "gcbc", "latent": "cvae"},
    5: {"pose_input": "gcbc", "latent": "none"},
    6: {"pose_input": "gcbc", "latent": "hcbc_actions"},
    7: {"pose_input": "gcbc", "latent": "hcbc_actions_images"},
}


def test_defaults_are_the_paper_table3():
    inputs, outputs = policy_features((120, 160, 3))
    config = GHCBCConfig(input_features=inputs, output_features=outputs, device="cpu")
    assert (config.vision_backbone, config.dim_model, config.n_heads) == ("efficientnet_b0", 512, 8)
    assert (config.n_latent_encoder_layers, config.n_encoder_layers, config.n_decoder_layers) == (4, 4, 7)
    assert (config.chunk_size, config.history_length, config.latent_dim) == (20, 20, 32)
    assert (config.gripper_close_threshold, config.gripper_open_threshold) == (0.6, 0.4)
    assert (config.temporal_ensemble_coeff, config.kl_weight, config.reconstruction_loss) == (
        0.01,
        10.0,
        "l1",
    )
    # The authors' ImageNet weights with frozen statistics; built here without the download.
    assert (config.pretrained_backbone_weights, config.backbone_norm) == ("DEFAULT", "frozen_batch_norm")
    with weights_from_checkpoint():
        policy = GHCBCPolicy(config)
    observation = {
        OBS_WRIST_IMAGE: torch.rand(1, 3, 120, 160),
        OBS_STATE: torch.randn(1, 8),
        OBS_EE_POSE: torch.randn(1, 8),
    }
    inputs, _ = policy.build_inference_inputs(observation)
    assert inputs["vision_tokens"].shape == (1, 20, 512)  # EfficientNet-B0: 1280 x 4 x 5 -> 20 tokens
    assert [f.shape[-1] for f in inputs["gc_inputs"]] == [15, 15]


@pytest.mark.parametrize("row", sorted(TABLE2_ROWS))
def test_every_ablation_row_trains_and_acts(tiny_dataset, row):
    config = dataset_config(tiny_dataset, **TABLE2_ROWS[row])
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config)
    loss, parts = policy.forward(batch)
    loss.backward()
    assert torch.isfinite(loss) and parts["reconstruction_loss"] > 0
    assert ("kld_loss" in parts) == (config.latent != "none")
    observation = {
        k: v[:1, -1] if v.dim() > 2 and k != OBS_WRIST_IMAGE else v[:1]
        for k, v in batch.items()
        if k.startswith("observation.") and not k.endswith("_is_pad")
    }
    if config.uses_history_images:
        observation[OBS_WRIST_IMAGE] = batch[OBS_WRIST_IMAGE][:1, -1]
    policy.reset()
    assert policy.select_action(observation).shape == (1, 8)


# What makes each row that row: the widths of its pose tokens (paper: f_arm = concat(Δa_t, a_t) and
# f_ee = concat(Δp_t, p_t), 15 each; raw a_t / p_t, 8 each), and which inputs move its latent.
ROW_TOKENS = {2: [8], 3: [8, 8], 4: [15, 15], 5: [15, 15], 6: [15, 15], 7: [15, 15]}
# inputs that must move mu (the others must not): future actions for the CVAE (it encodes the chunk
# to come, as ACT), past actions for HCBC, and for GHCBC (row 7) also the past frames' features
ROW_LATENT_READS = {
    2: {"future_actions"},
    3: {"future_actions"},
    4: {"future_actions"},
    5: None,  # no latent at all
    6: {"history_actions"},
    7: {"history_actions", "history_vision"},
}


def _moved(model, inputs, key: str) -> bool:
    """Does changing inputs[key] (where the masks let it be seen) change the latent's mean?"""
    torch.manual_seed(0)
    _, (mu, _) = model(inputs)
    changed = dict(inputs)
    changed[key] = inputs[key] + 1.0
    _, (mu_changed, _) = model(changed)
    return not torch.allclose(mu, mu_changed)


@pytest.mark.parametrize("row", sorted(TABLE2_ROWS))
def test_each_ablation_row_reads_what_its_row_says(tiny_dataset, row):
    config = dataset_config(tiny_dataset, dropout=0.0, **TABLE2_ROWS[row])
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config, indices=range(10, 18))  # mid-episode: some history
    inputs = policy.build_training_inputs(batch)
    assert [x.shape[-1] for x in inputs["gc_inputs"]] == ROW_TOKENS[row]
    if config.pose_input == "gcbc":  # Δa_t: the first 7 of f_arm are a_t - a_ref, the last 8 are a_t
        f_arm, reference = inputs["gc_inputs"][0], batch[REFERENCE_STATE]
        reference = reference[:, -1] if reference.dim() == 3 else reference  # exact mode: a window
        torch.testing.assert_close(f_arm[:, :7], f_arm[:, 7:14] - reference[:, :7])
    assert ("history_actions" in inputs) == config.uses_history
    assert ("history_vision" in inputs) == config.uses_history_images
    policy.model.train()
    reads = ROW_LATENT_READS[row]
    if reads is None:
        assert policy.model(inputs)[1] == (None, None)
        assert "kld_loss" not in policy.forward(batch)[1]
        return
    if config.uses_history:
        assert bool(inputs["history_valid"].any()), "the batch must hold some history to test the encoder"
    for key in ("future_actions", "history_actions", "history_vision"):
        if key in inputs:
            assert _moved(policy.model, inputs, key) == (key in reads), key
    policy.model.eval()  # at inference the CVAE's z is 0 (ACT); HCBC's still comes from the history
    _, (mu, _) = policy.model(inputs)
    assert (mu is None) == (config.latent == "cvae")


def test_forward_and_select_action_do_not_mutate_inputs(tiny_dataset):
    config = dataset_config(tiny_dataset, history_vision_mode="cached")
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats, dataset_meta=tiny_dataset.meta)
    batch = training_batch(tiny_dataset, config)
    before = copy.deepcopy(batch)
    policy.forward(batch)
    observation = {
        OBS_WRIST_IMAGE: batch[OBS_WRIST_IMAGE][:2].clone(),  # cached mode: current frames only
        OBS_STATE: batch[OBS_STATE][:2].clone(),
        OBS_EE_POSE: batch[OBS_EE_POSE][:2].clone(),
    }
    observation_before = copy.deepcopy(observation)
    for _ in range(3):
        policy.select_action(observation)
    for original, now in ((before, batch), (observation_before, observation)):
        assert original.keys() == now.keys()
        for key, value in original.items():
            if isinstance(value, torch.Tensor):
                assert torch.equal(value, now[key]), key


@pytest.mark.slow
def test_cached_history_equals_exact_history(tiny_dataset):
    exact_config = dataset_config(tiny_dataset, dropout=0.0)
    cached_config = dataset_config(tiny_dataset, dropout=0.0, history_vision_mode="cached")
    assert cached_config.observation_delta_indices is None  # the loader serves the current frame only
    assert exact_config.observation_delta_indices == list(range(-exact_config.history_length, 1))
    exact = GHCBCPolicy(exact_config, dataset_stats=tiny_dataset.meta.stats)
    cached = GHCBCPolicy(cached_config, dataset_stats=tiny_dataset.meta.stats, dataset_meta=tiny_dataset.meta)
    cached.load_state_dict(exact.state_dict())
    every_frame = range(tiny_dataset.meta.total_frames)
    batch = training_batch(tiny_dataset, exact_config, indices=every_frame)
    current_only = training_batch(tiny_dataset, cached_config, indices=every_frame)
    assert current_only["observation.images.wrist"].dim() == 4  # (B, 3, H, W): no frame window
    cached.train()  # a training forward writes the cache
    with torch.no_grad():
        reference = exact.build_training_inputs(batch)
        cold = cached.build_training_inputs(current_only)
        warm = cached.build_training_inputs(current_only)
    valid = reference["history_valid"]
    # Cold cache: this batch's own current frames were written first, so every slot hits here;
    # a never-written frame is masked out of the vision history only (its action slot stays).
    torch.testing.assert_close(cold["history_vision"], reference["history_vision"])
    torch.testing.assert_close(warm["history_vision"], reference["history_vision"])
    assert torch.equal(warm["history_vision_valid"], valid)
    torch.testing.assert_close(warm["history_actions"], reference["history_actions"])


def test_cached_history_masks_frames_not_in_the_cache(tiny_dataset):
    config = dataset_config(tiny_dataset, dropout=0.0, history_vision_mode="cached")
    policy = GHCBCPolicy(
        config, dataset_stats=tiny_dataset.meta.stats, dataset_meta=tiny_dataset.meta
    ).train()
    last_frames = range(tiny_dataset.meta.total_frames - 3, tiny_dataset.meta.total_frames)
    with torch.no_grad():
        inputs, stats = policy._training_inputs(training_batch(tiny_dataset, config, indices=last_frames))
    valid, vision_valid = inputs["history_valid"], inputs["history_vision_valid"]
    assert bool(valid.any()) and not bool((vision_valid & ~valid).any())
    # Only the batch's own frames are cached: the older slots are misses, zeroed and masked.
    assert bool((valid & ~vision_valid).any()) and 0.0 < stats["feature_cache_hit_rate"] < 1.0
    assert torch.count_nonzero(inputs["history_vision"][~vision_valid]) == 0
    # Entries older than feature_cache_refresh_steps (when set) are misses too.
    policy.feature_cache.refresh_steps = 1
    policy.training_step += 5
    with torch.no_grad():
        inputs, stats = policy._training_inputs(training_batch(tiny_dataset, config, indices=last_frames))
    assert stats["feature_cache_hit_rate"] < 1.0


@pytest.mark.slow
def test_overfits_a_tiny_dataset(tiny_dataset):
    torch.manual_seed(0)
    config = dataset_config(
        tiny_dataset, history_vision_mode="cached", optimizer_lr=1e-3, optimizer_lr_backbone=1e-3, dropout=0.0
    )
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats, dataset_meta=tiny_dataset.meta)
    batch = training_batch(tiny_dataset, config, indices=range(0, 16, 2))
    optimizer = torch.optim.AdamW(policy.get_optim_params(), lr=1e-3)
    losses = []
    for _ in range(150):
        loss, parts = policy.forward(batch)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        losses.append(parts["reconstruction_loss"])
    assert losses[-1] < losses[0] / 5, (losses[0], losses[-1])


def test_temporal_ensembling_matches_offline_weighted_average():
    torch.manual_seed(0)
    config = tiny_config(temporal_ensemble_coeff=0.1, latent="none", gripper_index=None)
    policy = GHCBCPolicy(config).eval()
    chunks = torch.randn(
        12, 1, config.chunk_size, 8
    )  # prediction made at step s: chunks[s, 0, i] for step s+i
    step = {"s": 0}
    policy.model.forward = lambda inputs: (chunks[step["s"]], (None, None))
    observation = {
        OBS_WRIST_IMAGE: torch.rand(1, 3, 32, 40),
        OBS_STATE: torch.randn(1, 8),
        OBS_EE_POSE: torch.randn(1, 8),
    }
    policy.reset()
    for t in range(12):
        step["s"] = t
        executed = policy.select_action(observation)
        # Algorithm 2: all chunks covering t, i = 0 the oldest, w_i = exp(-m i).
        predictions = torch.stack(
            [chunks[s, 0, t - s] for s in range(max(0, t - config.chunk_size + 1), t + 1)]
        )
        weights = torch.exp(-0.1 * torch.arange(len(predictions), dtype=torch.float32))
        expected = (weights[:, None] * predictions).sum(0) / weights.sum()
        torch.testing.assert_close(executed[0], expected)


def test_plain_chunk_execution_predicts_every_n_action_steps():
    config = tiny_config(temporal_ensemble_coeff=None, n_action_steps=3)
    policy = GHCBCPolicy(config).eval()
    calls = []
    forward = policy.model.forward
    policy.model.forward = lambda inputs: (calls.append(1), forward(inputs))[1]
    observation = {
        OBS_WRIST_IMAGE: torch.rand(1, 3, 32, 40),
        OBS_STATE: torch.randn(1, 8),
        OBS_EE_POSE: torch.randn(1, 8),
    }
    policy.reset()
    for _ in range(7):
        policy.select_action(observation)
    assert len(calls) == 3
    assert len(policy.history) == 4  # history_length: FIFO capped at k


def test_missing_annotations_say_how_to_annotate(tiny_dataset):
    config = dataset_config(tiny_dataset)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config)
    del batch[REFERENCE_STATE]
    with pytest.raises(ValueError, match="lerobot-ghcbc-annotate --root"):
        policy.forward(batch)


def test_missing_annotations_fail_at_construction_with_the_annotated_root(tiny_dataset):
    """lerobot-train builds the policy with the dataset's metadata: the check runs before step 1."""
    config = dataset_config(tiny_dataset)
    features = {k: v for k, v in tiny_dataset.meta.features.items() if k != REFERENCE_STATE}
    meta = SimpleNamespace(features=features, root=tiny_dataset.root, stats=tiny_dataset.meta.stats)
    root = str(tiny_dataset.root)
    with pytest.raises(GHCBCConfigError, match=f"--root {root}.*--dataset.root={root}_ghcbc"):
        GHCBCPolicy(config, dataset_stats=meta.stats, dataset_meta=meta)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"history_length": 0}, "history_length=0"),
        ({"chunk_size": 2, "n_action_steps": 3, "temporal_ensemble_coeff": None}, "chunk_size=2"),
        ({"n_action_steps": 2}, "n_action_steps=2"),
        ({"pose_input": "gcbcx"}, "pose_input='gcbcx'"),
        ({"latent": "vae"}, "latent='vae'"),
        ({"vision_backbone": "vgg16"}, "vision_backbone='vgg16'"),
        ({"ee_pose_key": None}, "ee_pose_key=None"),
        ({"gripper_open_threshold": 0.7}, "open_threshold=0.7"),
    ],
)
def test_bad_config_values_raise(overrides, message):
    # GHCBCConfigError, not ValueError: draccus would hide a ValueError from lerobot-train (errors.py).
    with pytest.raises(GHCBCConfigError, match=message):
        tiny_config(**overrides)


def test_a_bad_chunk_size_names_only_itself():
    with pytest.raises(GHCBCConfigError) as error:
        tiny_config(chunk_size=0)
    assert "--policy.chunk_size=0" in str(error.value) and "n_action_steps" not in str(error.value)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda f: f.pop(OBS_WRIST_IMAGE), r"no image feature among input_features"),
        (lambda f: f.pop(OBS_STATE), r"state_key='observation.state' is not among"),
        (lambda f: f.pop(OBS_EE_POSE), r"ee_pose_key='observation.ee_pose' is not among"),
        (
            lambda f: f.__setitem__(
                OBS_WRIST_IMAGE, type(f[OBS_WRIST_IMAGE])(f[OBS_WRIST_IMAGE].type, (3, 16, 20))
            ),
            r"resize_shape",
        ),
        (lambda f: f.__setitem__(OBS_STATE, type(f[OBS_STATE])(f[OBS_STATE].type, (6,))), r"gripper_index=7"),
    ],
)
def test_bad_features_raise_at_construction(change, message):
    inputs, outputs = policy_features()
    change(inputs)
    config = GHCBCConfig(**{**TINY, "input_features": inputs, "output_features": outputs})
    with pytest.raises(GHCBCConfigError, match=message):
        GHCBCPolicy(config)


def test_other_datasets_single_image_and_state_only():
    """`observation.image` only + `observation.state`, joint pose input, resized inside the policy."""
    inputs, outputs = policy_features((24, 30, 3))
    inputs = {"observation.image": inputs.pop(OBS_WRIST_IMAGE), OBS_STATE: inputs[OBS_STATE]}
    config = GHCBCConfig(
        **{
            **TINY,
            "input_features": inputs,
            "output_features": outputs,
            "pose_input": "joint",
            "ee_pose_key": None,
            "resize_shape": (48, 64),
        }
    )
    policy = GHCBCPolicy(config)
    action = policy.select_action(
        {"observation.image": torch.rand(1, 3, 24, 30), OBS_STATE: torch.randn(1, 8)}
    )
    assert action.shape == (1, 8)
    assert (
        policy.build_inference_inputs(
            {"observation.image": torch.rand(1, 3, 24, 30), OBS_STATE: torch.randn(1, 8)}
        )[0]["vision_tokens"].shape[1]
        == 2 * 2
    )


def test_cpu_preset():
    inputs, outputs = policy_features()
    config = GHCBCConfig(**PRESETS["cpu"], input_features=inputs, output_features=outputs)
    assert config.vision_backbone == "resnet18" and config.history_vision_mode == "cached"
    assert (config.pretrained_backbone_weights, config.backbone_norm) == (None, "group_norm")
    assert config.chunk_size == 20 and config.history_length == 20


def test_free_bits_leave_small_kl_unpenalised(tiny_dataset):
    """kl_free_nats: a latent dimension below the allowance adds a constant, so no gradient pushes it
    to the prior (the measured collapse of the HC latent at beta = 10)."""
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, dropout=0.0, kl_free_nats=5.0)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config)
    loss, parts = policy.forward(batch)
    assert parts["kld_loss"] < 5.0  # every dimension is under its allowance here
    expected = parts["reconstruction_loss"] + config.kl_weight * 5.0 * config.latent_dim
    assert abs(float(loss) - expected) < 1e-4
    # The KL term adds no gradient: beta 10 and beta 1000 give the same gradients.
    grads = []
    for beta in (10.0, 1000.0):
        policy.config.kl_weight = beta
        policy.zero_grad()
        torch.manual_seed(1)
        policy.forward(batch)[0].backward()
        grads.append(policy.model.latent_output_proj.weight.grad.clone())
    torch.testing.assert_close(grads[0], grads[1])
    with pytest.raises(GHCBCConfigError, match="kl_free_nats"):
        dataset_config(tiny_dataset, kl_free_nats=-1.0)


def test_beta_zero_drops_the_kl_and_a_negative_beta_is_refused(tiny_dataset):
    """kl_weight = 0 trains on the reconstruction alone (the KL is still logged); below 0 it would
    reward the KL, so it is refused in one line."""
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, dropout=0.0, kl_weight=0.0)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    loss, parts = policy.forward(training_batch(tiny_dataset, config))
    assert parts["kld_loss"] > 0 and abs(float(loss) - parts["reconstruction_loss"]) < 1e-6
    with pytest.raises(GHCBCConfigError, match=r"kl_weight=-1\.0"):
        dataset_config(tiny_dataset, kl_weight=-1.0)


def test_kl_warmup_ramps_beta_and_its_clock_survives_a_checkpoint(tiny_dataset, tmp_path):
    """kl_warmup_steps: beta is 0 at the first training step, kl_weight * n / W at step n, the full
    kl_weight from step W on; the count is saved with the weights (so --resume goes on from it),
    evaluation forwards do not advance it, and without a warm-up the checkpoint has no such key."""
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, dropout=0.0, kl_warmup_steps=4)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config)
    policy.train()
    betas = []
    for _ in range(3):
        loss, parts = policy.forward(batch)
        betas.append(parts["kl_weight"])
        # the loss is the reconstruction plus the ramped beta times the KL, nothing else
        assert abs(float(loss) - parts["reconstruction_loss"] - betas[-1] * parts["kld_loss"]) < 1e-3
    assert betas == [0.0, config.kl_weight / 4, config.kl_weight / 2]
    policy.eval()
    policy.forward(batch)  # an evaluation forward leaves the clock alone
    policy.save_pretrained(tmp_path)
    loaded = GHCBCPolicy.from_pretrained(tmp_path)
    loaded.train()
    assert [loaded.forward(batch)[1]["kl_weight"] for _ in range(3)] == [
        config.kl_weight * 3 / 4,
        config.kl_weight,
        config.kl_weight,
    ]
    plain = GHCBCPolicy(dataset_config(tiny_dataset), dataset_stats=tiny_dataset.meta.stats)
    assert "kl_warmup_step" not in plain.state_dict()
    assert plain.forward(batch)[1]["kl_weight"] == plain.config.kl_weight
    with pytest.raises(GHCBCConfigError, match="kl_warmup_steps"):
        dataset_config(tiny_dataset, kl_warmup_steps=-1)


def test_empty_history_at_inference_gives_the_z_of_a_fresh_toggle(tiny_dataset):
    """latent_empty_history_at_inference: at inference z is what the encoder gives with no history
    (every history token masked, as right after a toggle), whatever the history holds; training is
    unchanged. Refused without the HC latent and together with z = 0."""
    config = dataset_config(tiny_dataset, dropout=0.0, latent_sample_at_inference=False)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config, indices=range(10, 18))  # mid-episode: some history
    inputs = policy.build_training_inputs(batch)
    assert bool(inputs["history_valid"].any())
    fresh = {**inputs, "history_valid": torch.zeros_like(inputs["history_valid"]),
             "history_vision_valid": torch.zeros_like(inputs["history_vision_valid"])}  # fmt: skip
    policy.model.eval()
    with torch.no_grad():
        _, (mu_full, _) = policy.model(inputs)
        _, (mu_fresh, _) = policy.model(fresh)
        policy.model.config.latent_empty_history_at_inference = True
        _, (mu_empty, _) = policy.model(inputs)
        policy.model.train()
        _, (mu_train, _) = policy.model(inputs)
    torch.testing.assert_close(mu_empty, mu_fresh)
    assert not torch.allclose(mu_empty, mu_full), "the history must move z, or the test proves nothing"
    torch.testing.assert_close(mu_train, mu_full)  # training reads the history as before
    with pytest.raises(GHCBCConfigError, match="latent_empty_history_at_inference=true needs the HC latent"):
        dataset_config(tiny_dataset, latent="cvae", latent_empty_history_at_inference=True)
    with pytest.raises(GHCBCConfigError, match="choose one"):
        dataset_config(tiny_dataset, latent_empty_history_at_inference=True, latent_prior_at_inference=True)
