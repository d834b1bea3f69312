"""config.freeze_backbone: the second stage of a two-stage recipe keeps the loaded trunk as it is,
sends no gradient through it, and trains everything after it; started from a checkpoint the way
lerobot-train does with ``--policy.path=... --policy.freeze_backbone=true``."""

from __future__ import annotations

import torch
from lerobot.configs.policies import PreTrainedConfig

from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from tests.policy.policy_helpers import dataset_config, training_batch


def take_steps(policy: GHCBCPolicy, batch: dict, n: int) -> None:
    optimizer = torch.optim.AdamW(policy.get_optim_params(), lr=1e-2)
    policy.train()
    for _ in range(n):
        policy.forward(batch)[0].backward()
        optimizer.step()
        optimizer.zero_grad(set_to_none=False)


def snapshot(module: torch.nn.Module) -> dict[str, torch.Tensor]:
    return {k: v.detach().clone() for k, v in module.state_dict().items()}


def test_a_frozen_trunk_stays_as_loaded_while_the_rest_trains(tiny_dataset):
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset, freeze_backbone=True)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    trunk, projection = snapshot(policy.model.backbone), snapshot(policy.model.vision_input_proj)
    head = policy.model.action_head.weight.detach().clone()
    optimised = {id(p) for group in policy.get_optim_params() for p in group["params"]}
    assert len(policy.get_optim_params()) == 1  # no empty backbone group
    assert optimised.isdisjoint(id(p) for p in policy.model.backbone.parameters())
    take_steps(policy, training_batch(tiny_dataset, config), 2)
    for key, value in policy.model.backbone.state_dict().items():
        torch.testing.assert_close(value, trunk[key], msg=key)
    assert all(p.grad is None for p in policy.model.backbone.parameters())  # no backward through it
    assert not torch.allclose(policy.model.vision_input_proj.weight, projection["weight"])
    assert not torch.allclose(policy.model.action_head.weight, head)


def test_the_unfrozen_default_trains_the_trunk(tiny_dataset):
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset)
    policy = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    assert not config.freeze_backbone and len(policy.get_optim_params()) == 2
    trunk = snapshot(policy.model.backbone)
    take_steps(policy, training_batch(tiny_dataset, config), 2)
    changed = [k for k, v in policy.model.backbone.state_dict().items() if not torch.equal(v, trunk[k])]
    assert changed  # the same steps move the trunk when it is not frozen


def test_a_second_stage_starts_from_a_checkpoint_with_its_trunk(tiny_dataset, tmp_path):
    torch.manual_seed(0)
    config = dataset_config(tiny_dataset)
    first = GHCBCPolicy(config, dataset_stats=tiny_dataset.meta.stats)
    take_steps(first, training_batch(tiny_dataset, config), 2)
    first.save_pretrained(tmp_path)
    # What lerobot-train does with --policy.path=<dir> --policy.freeze_backbone=true.
    second_config = PreTrainedConfig.from_pretrained(tmp_path, cli_overrides=["--freeze_backbone=true"])
    assert second_config.freeze_backbone
    second = GHCBCPolicy.from_pretrained(tmp_path, config=second_config)
    saved = first.model.backbone.state_dict()
    for key, value in second.model.backbone.state_dict().items():
        torch.testing.assert_close(value, saved[key], msg=key)
    assert not any(p.requires_grad for p in second.model.backbone.parameters())
    take_steps(second, training_batch(tiny_dataset, second_config), 1)
    for key, value in second.model.backbone.state_dict().items():
        torch.testing.assert_close(value, saved[key], msg=key)
