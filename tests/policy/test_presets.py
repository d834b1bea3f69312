"""Presets: ACT trained with GHCBC's schedule gets exactly GHCBC's optimiser and learning rates."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import draccus
import pytest
import torch
from lerobot.optim.optimizers import OptimizerConfig
from lerobot.optim.schedulers import LRSchedulerConfig

from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.presets import PRESETS, matching_schedule_flags


@dataclass
class _TrainFlags:  # the part of LeRobot's TrainPipelineConfig the flags address
    use_policy_training_preset: bool = True
    optimizer: OptimizerConfig | None = None
    scheduler: LRSchedulerConfig | None = None


def _learning_rates(optimizer_cfg: OptimizerConfig, scheduler_cfg: LRSchedulerConfig, steps: int) -> list:
    optimizer = optimizer_cfg.build([torch.nn.Parameter(torch.zeros(1))])
    scheduler = scheduler_cfg.build(optimizer, steps)
    rates = []
    for _ in range(steps):
        rates.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    return rates


def test_matching_flags_reproduce_ghcbc_cosine_schedule() -> None:
    flags = matching_schedule_flags("cpu")
    parsed = draccus.parse(config_class=_TrainFlags, args=flags)
    ghcbc = GHCBCConfig(**{k: v for k, v in PRESETS["cpu"].items()})
    assert parsed.use_policy_training_preset is False
    assert parsed.optimizer == ghcbc.get_optimizer_preset()
    assert parsed.scheduler == ghcbc.get_scheduler_preset()
    rates = _learning_rates(parsed.optimizer, parsed.scheduler, 300)
    assert rates == _learning_rates(ghcbc.get_optimizer_preset(), ghcbc.get_scheduler_preset(), 300)
    assert max(rates) == pytest.approx(ghcbc.optimizer_lr, rel=0.02) and rates[-1] < 0.2 * ghcbc.optimizer_lr


def test_flags_address_lerobots_train_config() -> None:
    from lerobot.configs.train import TrainPipelineConfig

    lerobot_fields = {f.name: f.type for f in dataclasses.fields(TrainPipelineConfig)}
    assert {f.name for f in dataclasses.fields(_TrainFlags)} <= set(lerobot_fields)


def test_constant_schedule_needs_no_flags() -> None:
    assert GHCBCConfig().get_scheduler_preset() is None
    assert matching_schedule_flags("paper") == []
    with pytest.raises(ValueError, match="not a GHCBC preset"):
        matching_schedule_flags("act_cpu")


def test_act_and_ghcbc_cpu_presets_share_learning_rates() -> None:
    # ACT's backbone group takes its rate from its own preset, not from the matched optimiser.
    for key in ("optimizer_lr", "optimizer_lr_backbone"):
        assert PRESETS["act_cpu"][key] == PRESETS["cpu"][key]


def test_cli_prints_act_flags_with_ghcbc_schedule(capsys) -> None:
    from lerobot_ghcbc.presets import main

    assert main(["act_cpu", "--schedule-like", "cpu"]) == 0
    printed = capsys.readouterr().out.split()
    assert "--policy.chunk_size=20" in printed and "--scheduler.type=cosine_decay_with_warmup" in printed
    assert printed[-len(matching_schedule_flags("cpu")) :] == matching_schedule_flags("cpu")


def test_a_sequence_field_is_one_shell_word_draccus_reads() -> None:
    from lerobot_ghcbc.presets import _fmt

    assert _fmt((96, 128)) == "[96,128]" and _fmt(None) == "null"
    (flag,) = [f"--resize_shape={_fmt((96, 128))}"]
    assert " " not in flag  # `$(python -m lerobot_ghcbc.presets ...)` splits on spaces
    config = draccus.parse(GHCBCConfig, args=[flag, "--vision_backbone=small_cnn"])
    assert config.resize_shape == (96, 128)
