"""The one LeRobot-internal workaround (lerobot_ghcbc.policy.lerobot_compat) still does its job on
the installed LeRobot: annotations survive a pipeline loaded from disk with the stock converters."""

from __future__ import annotations

import pytest
import torch
from lerobot.processor import converters

from lerobot_ghcbc.constants import REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.policy import lerobot_compat
from lerobot_ghcbc.policy.processor_steps import ANNOTATION_KEYS


def test_installed_lerobot_is_the_tested_series():
    assert lerobot_compat.lerobot_version().startswith(lerobot_compat.TESTED_LEROBOT + "."), (
        "a new LeRobot minor release: re-check lerobot_compat.py, then update TESTED_LEROBOT"
    )


def test_stock_converters_keep_the_annotations():
    batch = {
        "observation.state": torch.zeros(2, 8),
        REFERENCE_STATE: torch.ones(2, 8),
        STEPS_SINCE_TOGGLE: torch.ones(2, 1),
    }
    transition = converters.batch_to_transition(batch)
    back = converters.transition_to_batch(transition)
    for key in (REFERENCE_STATE, STEPS_SINCE_TOGGLE):
        assert torch.equal(back[key], batch[key]), key
    assert set(ANNOTATION_KEYS) <= set(converters._COMPLEMENTARY_KEYS)


def test_a_changed_internal_fails_loudly(monkeypatch):
    monkeypatch.delattr(converters, "_COMPLEMENTARY_KEYS")
    with pytest.raises(ImportError, match="lerobot_compat"):
        lerobot_compat.carry_complementary_keys(("x",))
