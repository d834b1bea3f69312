"""Checkpoints: exact save/load, processors, the Hub cache offline, foreign or corrupted files,
the model card, and a seeded backward-compatibility artifact."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import pytest
import torch
from lerobot.policies.act.configuration_act import ACTConfig
from lerobot.policies.act.modeling_act import ACTPolicy
from lerobot.policies.factory import make_pre_post_processors
from safetensors.torch import load_file, save_file

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from lerobot_ghcbc.policy.processor_ghcbc import make_ghcbc_pre_post_processors
from tests.policy.policy_helpers import TINY, policy_features, tiny_config, tiny_stats

ARTIFACT = Path(__file__).parent / "artifacts" / "ghcbc_tiny_seed0.safetensors"
# config.json and processor files of the tiny config as saved before the annotations became
# `observation.ghcbc.*` (keys `ghcbc.*`, a `ghcbc_reference_normalizer` step); the weights are
# those of a fresh policy (the architecture did not change), saved by the test.
LEGACY_CHECKPOINT = Path(__file__).parent / "artifacts" / "legacy_checkpoint"
REGENERATE = os.environ.get("GHCBC_REGENERATE_ARTIFACTS") == "1"


def synthetic_batch(config, batch_size: int = 2, seed: int = 0) -> dict[str, torch.Tensor]:
    """A normalised training batch with the config's windows (k past + chunk future actions)."""
    g = torch.Generator().manual_seed(seed)
    k, chunk = config.history_length, config.chunk_size
    n_obs = len(config.observation_delta_indices or [0])
    return {
        OBS_WRIST_IMAGE: torch.rand(batch_size, n_obs, 3, 32, 40, generator=g),
        f"{OBS_WRIST_IMAGE}_is_pad": torch.zeros(batch_size, n_obs, dtype=torch.bool),
        OBS_STATE: torch.randn(batch_size, n_obs, 8, generator=g),
        OBS_EE_POSE: torch.randn(batch_size, n_obs, 8, generator=g),
        ACTION: torch.randn(batch_size, k + chunk, 8, generator=g),
        f"{ACTION}_is_pad": torch.zeros(batch_size, k + chunk, dtype=torch.bool),
        REFERENCE_STATE: torch.randn(batch_size, 8, generator=g),
        REFERENCE_EE_POSE: torch.randn(batch_size, 8, generator=g),
        STEPS_SINCE_TOGGLE: torch.tensor([[2.0], [9.0]])[:batch_size],
        "index": torch.arange(batch_size) + 10,
    }


def observations(steps: int = 4, seed: int = 1) -> list[dict[str, torch.Tensor]]:
    g = torch.Generator().manual_seed(seed)
    return [
        {
            OBS_WRIST_IMAGE: torch.rand(1, 3, 32, 40, generator=g),
            OBS_STATE: torch.randn(1, 8, generator=g),
            OBS_EE_POSE: torch.randn(1, 8, generator=g),
        }
        for _ in range(steps)
    ]


def rollout(policy: GHCBCPolicy) -> torch.Tensor:
    policy.reset()
    torch.manual_seed(0)
    return torch.cat([policy.select_action(obs) for obs in observations()])


def test_save_load_round_trip_is_exact(tmp_path):
    policy = GHCBCPolicy(tiny_config(), dataset_stats=tiny_stats())
    policy.save_pretrained(tmp_path)
    loaded = GHCBCPolicy.from_pretrained(tmp_path)
    assert loaded.config == policy.config
    state, loaded_state = policy.state_dict(), loaded.state_dict()
    assert state.keys() == loaded_state.keys()
    for key, value in state.items():
        torch.testing.assert_close(loaded_state[key], value, rtol=0, atol=0)
    assert float(loaded.gripper_action_scale) == 0.5  # gripper normalisation survives the checkpoint
    torch.testing.assert_close(rollout(loaded), rollout(policy.eval()), rtol=0, atol=0)


def test_processors_round_trip_through_lerobot_factory(tmp_path):
    config = tiny_config()
    preprocessor, postprocessor = make_pre_post_processors(config, dataset_stats=tiny_stats())
    preprocessor.save_pretrained(tmp_path)
    postprocessor.save_pretrained(tmp_path)
    loaded_pre, loaded_post = make_pre_post_processors(config, pretrained_path=str(tmp_path))
    batch = {key: value for key, value in synthetic_batch(config).items() if key != "index"}
    batch[OBS_STATE], batch[OBS_EE_POSE], batch[OBS_WRIST_IMAGE] = (
        batch[OBS_STATE][:, -1],
        batch[OBS_EE_POSE][:, -1],
        batch[OBS_WRIST_IMAGE][:, -1],
    )
    raw_reference = batch[REFERENCE_STATE].clone()
    out, loaded_out = preprocessor(dict(batch)), loaded_pre(dict(batch))
    for key, value in out.items():
        if isinstance(value, torch.Tensor):
            torch.testing.assert_close(loaded_out[key], value, rtol=0, atol=0)
    # The reference a_ref is normalised with the statistics of a_t (so Δa_t = a_t − a_ref normalised).
    stats = tiny_stats()[OBS_STATE]
    expected = (raw_reference - torch.as_tensor(stats["mean"])) / (torch.as_tensor(stats["std"]) + 1e-8)
    torch.testing.assert_close(out[REFERENCE_STATE], expected)
    action = torch.randn(2, 8)
    torch.testing.assert_close(loaded_post(action), postprocessor(action), rtol=0, atol=0)


@pytest.mark.slow
def test_from_pretrained_reads_the_hub_cache_offline(tmp_path):
    policy = GHCBCPolicy(tiny_config(), dataset_stats=tiny_stats())
    revision = "0123456789abcdef0123456789abcdef01234567"
    snapshot = tmp_path / "hub" / "models--someone--ghcbc-tiny" / "snapshots" / revision
    policy.save_pretrained(snapshot)
    (snapshot.parents[1] / "refs").mkdir()
    (snapshot.parents[1] / "refs" / "main").write_text(revision)
    code = textwrap.dedent(
        f"""
        import torch
        from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
        policy = GHCBCPolicy.from_pretrained("someone/ghcbc-tiny")
        expected = torch.load({str(tmp_path / "state.pt")!r})
        assert all(torch.equal(expected[k], v) for k, v in policy.state_dict().items())
        print("loaded", type(policy).__name__)
        """
    )
    torch.save(policy.state_dict(), tmp_path / "state.pt")
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HUB_CACHE": str(tmp_path / "hub")}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "loaded GHCBCPolicy" in proc.stdout


def test_loading_an_act_checkpoint_is_refused(tmp_path):
    inputs, outputs = policy_features()
    act = ACTPolicy(
        ACTConfig(
            input_features=inputs,
            output_features=outputs,
            pretrained_backbone_weights=None,
            dim_model=32,
            dim_feedforward=64,
            n_heads=2,
            chunk_size=5,
            n_action_steps=5,
            device="cpu",
        )
    )
    act.save_pretrained(tmp_path)
    with pytest.raises(TypeError, match="'act' policy, not 'ghcbc'"):
        GHCBCPolicy.from_pretrained(tmp_path)


def test_corrupted_or_incomplete_weights_are_refused(tmp_path):
    policy = GHCBCPolicy(tiny_config())
    policy.save_pretrained(tmp_path)
    weights = tmp_path / "model.safetensors"
    state = load_file(weights)
    state.pop(next(iter(state)))
    save_file(state, weights)
    with pytest.raises(ValueError, match="does not hold the weights"):
        GHCBCPolicy.from_pretrained(tmp_path)
    weights.write_bytes(b"\x00garbage" * 10)
    with pytest.raises(ValueError, match="not a readable safetensors file"):
        GHCBCPolicy.from_pretrained(tmp_path)


def test_push_to_hub_goes_through_lerobot_with_a_paper_model_card(tmp_path, monkeypatch):
    """LeRobot's PreTrainedPolicy.push_model_to_hub, with HfApi replaced by a recorder (offline)."""
    uploaded = {}

    class RecordingApi:
        def create_repo(self, repo_id, **kwargs):
            return SimpleNamespace(repo_id=repo_id)

        def upload_folder(self, folder_path, **kwargs):
            uploaded.update(
                {p.name: p.read_text() for p in Path(folder_path).iterdir() if p.suffix in (".md", ".json")}
            )
            return SimpleNamespace(repo_url=SimpleNamespace(url="https://huggingface.co/someone/ghcbc"))

    monkeypatch.setattr("lerobot.policies.pretrained.HfApi", RecordingApi)
    monkeypatch.setattr("huggingface_hub.ModelCard.validate", lambda self, *a, **k: None)  # asks the Hub
    policy = GHCBCPolicy(tiny_config(repo_id="someone/ghcbc"))
    train_cfg = SimpleNamespace(
        dataset=SimpleNamespace(repo_id="someone/sawyer_sort"),
        steps=5,
        batch_size=8,
        seed=0,
        optimizer=None,
        save_pretrained=lambda path: (Path(path) / "train_config.json").write_text("{}"),
    )
    policy.push_model_to_hub(train_cfg)
    assert "Constrained Behavior Cloning for Robotic Learning" in uploaded["README.md"]
    assert json.loads(uploaded["config.json"])["type"] == "ghcbc"


def test_backward_compatibility_artifact():
    """Loss and actions of a seeded tiny config. Regenerate (after an intended change) with
    GHCBC_REGENERATE_ARTIFACTS=1 .venv/bin/python -m pytest tests/policy/test_checkpoints.py -k artifact"""
    config = tiny_config(**{**TINY, "dropout": 0.0})
    torch.manual_seed(0)
    policy = GHCBCPolicy(config, dataset_stats=tiny_stats())
    torch.manual_seed(0)
    loss, _ = policy.forward(synthetic_batch(config))
    result = {"loss": loss.detach().reshape(1), "actions": rollout(policy)}
    if REGENERATE:
        ARTIFACT.parent.mkdir(exist_ok=True)
        save_file(result, ARTIFACT)
    expected = load_file(ARTIFACT)
    torch.testing.assert_close(result["loss"], expected["loss"], rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(result["actions"], expected["actions"], rtol=1e-5, atol=1e-6)


def test_checkpoint_with_the_earlier_annotation_keys_loads_and_acts(tmp_path):
    """Backward compatibility: a checkpoint whose config.json names `ghcbc.reference_state` ... and
    whose preprocessor ends in the old reference normaliser loads through LeRobot's factory and
    acts exactly as the same weights in today's pipeline."""
    config = tiny_config(**{**TINY, "dropout": 0.0})
    fresh = GHCBCPolicy(config, dataset_stats=tiny_stats())
    fresh.save_pretrained(tmp_path / "fresh")
    old = shutil.copytree(LEGACY_CHECKPOINT, tmp_path / "old")
    shutil.copy(tmp_path / "fresh" / "model.safetensors", old / "model.safetensors")
    assert json.loads((old / "config.json").read_text())["reference_state_key"] == "ghcbc.reference_state"

    loaded = GHCBCPolicy.from_pretrained(old)
    assert (loaded.config.reference_state_key, loaded.config.steps_since_toggle_key) == (
        REFERENCE_STATE,
        STEPS_SINCE_TOGGLE,
    )
    old_pre, old_post = make_pre_post_processors(loaded.config, pretrained_path=str(old))
    assert "ReferencePoseNormalizerStep" in [type(step).__name__ for step in old_pre.steps]
    new_pre, new_post = make_ghcbc_pre_post_processors(config, tiny_stats())

    def actions(policy, pre, post):
        policy.reset()
        torch.manual_seed(0)
        return torch.cat([post(policy.select_action(pre(obs))) for obs in observations()])

    torch.testing.assert_close(actions(loaded, old_pre, old_post), actions(fresh.eval(), new_pre, new_post))
    # Its training cannot be resumed: the old pipeline would pass the references on unnormalised.
    batch = {**observations()[0], REFERENCE_STATE: torch.zeros(1, 8)}
    with pytest.raises(ValueError, match="cannot be resumed"):
        old_pre(batch)
