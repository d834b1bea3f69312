"""config.ema_decay: an exponential moving average of the weights, stepped by update() after each
optimiser step (LeRobot's train loop calls it), acts at inference and survives a checkpoint."""

from __future__ import annotations

import pytest
import torch

from lerobot_ghcbc.constants import OBS_WRIST_IMAGE
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from tests.policy.policy_helpers import dataset_config, training_batch

DECAY = 0.5


def train_steps(policy: GHCBCPolicy, batch: dict, n: int) -> list[dict[str, torch.Tensor]]:
    """n AdamW steps as lerobot-train takes them (update() after each); the raw weights after each."""
    optimizer = torch.optim.AdamW(policy.get_optim_params(), lr=1e-2)
    policy.train()
    history = []
    for _ in range(n):
        policy.forward(batch)[0].backward()
        optimizer.step()
        optimizer.zero_grad()
        policy.update()
        history.append({k: v.detach().clone() for k, v in policy.model.state_dict().items()})
    return history


def test_the_average_follows_the_weights_by_the_decay(tiny_dataset):
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, ema_decay=DECAY)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    assert not any(p.requires_grad for p in policy.ema_model.parameters())
    optimised = {id(p) for group in policy.get_optim_params() for p in group["params"]}
    assert optimised.isdisjoint(id(p) for p in policy.ema_model.parameters())
    history = train_steps(policy, training_batch(tiny_dataset, config), 3)
    name = "action_head.weight"
    # torch's EMA: the first update copies the weights, each later one moves by (1 - decay).
    expected = history[0][name]
    for weights in history[1:]:
        expected = DECAY * expected + (1 - DECAY) * weights[name]
    torch.testing.assert_close(policy.ema_model.module.state_dict()[name], expected)
    assert not torch.allclose(expected, history[-1][name])  # so the two networks differ


def test_inference_acts_with_the_average(tiny_dataset):
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, ema_decay=DECAY, dropout=0.0)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    batch = training_batch(tiny_dataset, config)
    train_steps(policy, batch, 3)
    assert policy.inference_model is policy.ema_model.module
    observation = {
        k: v[:1, -1] if v.dim() > 2 and k != OBS_WRIST_IMAGE else v[:1]
        for k, v in batch.items()
        if k.startswith("observation.") and not k.endswith("_is_pad")
    }
    observation[OBS_WRIST_IMAGE] = batch[OBS_WRIST_IMAGE][:1, -1]
    config.latent_sample_at_inference = False  # z = mu: the same z for both networks
    policy.reset()
    chunk = policy.predict_action_chunk(observation)
    inputs, _ = policy.build_inference_inputs(observation)
    torch.testing.assert_close(chunk, policy.ema_model.module(inputs)[0])
    assert not torch.allclose(chunk, policy.model(inputs)[0])


def test_a_checkpoint_keeps_both_networks(tiny_dataset, tmp_path):
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, ema_decay=DECAY)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    train_steps(policy, training_batch(tiny_dataset, config), 2)
    policy.save_pretrained(tmp_path)
    loaded = GHCBCPolicy.from_pretrained(tmp_path)
    assert loaded.config.ema_decay == DECAY
    saved, back = policy.state_dict(), loaded.state_dict()
    assert saved.keys() == back.keys() and any(k.startswith("ema_model.module.") for k in back)
    for key, value in saved.items():
        torch.testing.assert_close(back[key], value, msg=key)
    assert int(loaded.ema_model.n_averaged) == 2  # a resumed run goes on averaging where it stopped


def test_without_a_decay_there_is_no_average(tiny_dataset):
    policy = GHCBCPolicy(dataset_config(tiny_dataset), dataset_stats=tiny_dataset.meta.stats)
    assert policy.ema_model is None and policy.inference_model is policy.model
    assert not any(k.startswith("ema_model") for k in policy.state_dict())  # old checkpoints load
    policy.update()  # a no-op, as lerobot-train calls it


@pytest.mark.parametrize("decay", [1.0, -0.1])
def test_a_bad_decay_names_itself(tiny_dataset, decay):
    with pytest.raises(GHCBCConfigError, match=rf"ema_decay={decay} must be in \[0, 1\)"):
        dataset_config(tiny_dataset, ema_decay=decay)
