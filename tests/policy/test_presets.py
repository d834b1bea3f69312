"""Presets: ACT trained with GHCBC's schedule gets exactly GHCBC's optimiser and learning rates."""

from __future__ import annotations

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


def _learning_rates(optimizer_cfg: OptimizerConfig, scheduler_cfg: LRSchedulerConfig, steps: int) -> list[float]:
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


def test_constant_schedule_needs_no_flags() -> None:
    assert GHCBCConfig().get_scheduler_preset() is None
    assert matching_schedule_flags("paper") == []


def test_cli_prints_act_flags_with_ghcbc_schedule(capsys) -> None:
    from lerobot_ghcbc.presets import main

    assert main(["act_cpu", "--schedule-like", "cpu"]) == 0
    printed = capsys.readouterr().out.split()
    assert "--policy.chunk_size=20" in printed and "--scheduler.type=cosine_decay_with_warmup" in printed
    assert printed[-len(matching_schedule_flags("cpu")) :] == matching_schedule_flags("cpu")
