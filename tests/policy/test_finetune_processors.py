"""Fine-tuning a GHCBC checkpoint (``lerobot-train --policy.path=...``): LeRobot rebuilds the saved
preprocessor with the dataset's statistics for every feature. The references must still be
normalised with their pose's statistics and the steps-since-toggle counter not at all (inference
computes both online), and a checkpoint saved before 0.2.0 is refused with the command that
converts it."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.policies.factory import make_pre_post_processors
from lerobot.processor.factory import make_default_policy_processor_steps, make_policy_processor_pipelines

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.policy import upgrade_checkpoint
from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
from lerobot_ghcbc.policy.processor_ghcbc import make_ghcbc_pre_post_processors
from tests.policy.policy_helpers import policy_features, tiny_config, tiny_stats
from tests.policy.test_checkpoints import LEGACY_CHECKPOINT, synthetic_batch

ANNOTATED = {
    REFERENCE_STATE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
    REFERENCE_EE_POSE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
    STEPS_SINCE_TOGGLE: PolicyFeature(type=FeatureType.STATE, shape=(1,)),
}


def annotated_config(**overrides):
    """The config LeRobot builds from an annotated dataset: the annotations among the inputs."""
    inputs, _ = policy_features()
    return tiny_config(input_features={**inputs, **ANNOTATED}, **overrides)


def dataset_stats() -> dict[str, dict[str, np.ndarray]]:
    """What LeRobot computes for an annotated dataset: each annotation with statistics of its own."""
    stats = tiny_stats()
    for key, size, shift in (
        (REFERENCE_STATE, 8, 0.3),
        (REFERENCE_EE_POSE, 8, -0.2),
        (STEPS_SINCE_TOGGLE, 1, 20.0),
    ):
        stats[key] = {"mean": np.full(size, shift, np.float32), "std": np.full(size, 3.0, np.float32),
                      "min": np.zeros(size, np.float32), "max": np.full(size, 40.0, np.float32)}  # fmt: skip
    return stats


def finetune_processors(config, path, stats):
    """The preprocessor as ``lerobot-train --policy.path`` builds it (lerobot_train.py, not resuming)."""
    features = {**config.input_features, **config.output_features}
    norm = {"features": features, "norm_map": config.normalization_mapping, "stats": stats}
    post = {"features": config.output_features, "norm_map": config.normalization_mapping, "stats": stats}
    return make_pre_post_processors(
        config,
        pretrained_path=str(path),
        preprocessor_overrides={
            "device_processor": {"device": "cpu"},
            "normalizer_processor": norm,
            "rename_observations_processor": {"rename_map": {}},
        },
        postprocessor_overrides={"unnormalizer_processor": post},
    )


def raw_batch() -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    return {
        OBS_WRIST_IMAGE: torch.rand(2, 3, 32, 40, generator=g),
        OBS_STATE: torch.randn(2, 8, generator=g),
        OBS_EE_POSE: torch.randn(2, 8, generator=g),
        REFERENCE_STATE: torch.randn(2, 8, generator=g),
        REFERENCE_EE_POSE: torch.randn(2, 8, generator=g),
        STEPS_SINCE_TOGGLE: torch.tensor([[3.0], [17.0]]),
        ACTION: torch.randn(2, 8, generator=g),
    }


def normalised_as(stats, key, x):
    return (x - torch.as_tensor(stats[key]["mean"])) / (torch.as_tensor(stats[key]["std"]) + 1e-8)


def old_pipeline(config, stats):
    """A 0.1.0 preprocessor: LeRobot's normaliser over every input, references given their pose's
    statistics and the counter none (what was saved before the GHCBC steps)."""
    old = {k: v for k, v in stats.items() if k != STEPS_SINCE_TOGGLE}
    old.update({REFERENCE_STATE: stats[OBS_STATE], REFERENCE_EE_POSE: stats[OBS_EE_POSE]})
    steps = make_default_policy_processor_steps(config, old)
    return make_policy_processor_pipelines(
        [steps.rename_observations, steps.add_batch_dim, steps.to_device, steps.normalize],
        [steps.unnormalize, steps.to_cpu],
    )


@pytest.mark.parametrize("fine_tuned", [False, True], ids=["fresh", "fine-tuned"])
def test_references_take_their_pose_statistics_and_the_counter_stays_a_count(tmp_path, fine_tuned):
    config, stats = annotated_config(), dataset_stats()
    pre, post = make_ghcbc_pre_post_processors(config, stats)
    if fine_tuned:
        pre.save_pretrained(tmp_path), post.save_pretrained(tmp_path)
        pre, _ = finetune_processors(config, tmp_path, stats)
    batch = raw_batch()
    out = pre(dict(batch))
    for reference, pose in ((REFERENCE_STATE, OBS_STATE), (REFERENCE_EE_POSE, OBS_EE_POSE)):
        torch.testing.assert_close(out[pose], normalised_as(stats, pose, batch[pose]))
        torch.testing.assert_close(out[reference], normalised_as(stats, pose, batch[reference]))
    torch.testing.assert_close(out[STEPS_SINCE_TOGGLE], batch[STEPS_SINCE_TOGGLE])
    torch.testing.assert_close(out[ACTION], normalised_as(stats, ACTION, batch[ACTION]))
    assert "ghcbc.stacked_references" not in out  # the steps' bookkeeping does not reach the policy


def test_references_keep_windowed_shapes_and_inference_batches_pass_unchanged():
    config, stats = annotated_config(), dataset_stats()
    pre, _ = make_ghcbc_pre_post_processors(config, stats)
    batch = raw_batch()
    windowed = {**batch, OBS_STATE: batch[OBS_STATE].unsqueeze(1).repeat(1, 3, 1)}  # (B, 3, 8) against (B, 8)
    out = pre(windowed)
    assert out[OBS_STATE].shape == (2, 3, 8) and out[REFERENCE_STATE].shape == (2, 8)
    torch.testing.assert_close(out[REFERENCE_STATE], normalised_as(stats, OBS_STATE, batch[REFERENCE_STATE]))
    inference = {k: v for k, v in batch.items() if k not in ANNOTATED}
    out = pre(inference)
    assert not set(ANNOTATED) & set(out)
    torch.testing.assert_close(out[OBS_EE_POSE], normalised_as(stats, OBS_EE_POSE, batch[OBS_EE_POSE]))


def test_a_state_that_is_the_ee_pose_normalises_both_references_with_its_statistics(tmp_path):
    """Meta-World's layout: ``--policy.ee_pose_key=observation.state``, so one pose has two references."""
    inputs = {k: v for k, v in annotated_config().input_features.items() if k != OBS_EE_POSE}
    config, stats = tiny_config(input_features=inputs, ee_pose_key=OBS_STATE), dataset_stats()
    pre, post = make_ghcbc_pre_post_processors(config, stats)
    pre.save_pretrained(tmp_path), post.save_pretrained(tmp_path)
    batch = {k: v for k, v in raw_batch().items() if k != OBS_EE_POSE}
    for processor in (pre, finetune_processors(config, tmp_path, stats)[0]):
        out = processor(dict(batch))
        for key in (OBS_STATE, REFERENCE_STATE, REFERENCE_EE_POSE):
            assert out[key].shape == (2, 8)
            torch.testing.assert_close(out[key], normalised_as(stats, OBS_STATE, batch[key]))
        torch.testing.assert_close(out[STEPS_SINCE_TOGGLE], batch[STEPS_SINCE_TOGGLE])


def test_a_reference_without_its_pose_is_refused_and_a_float64_reference_takes_the_pose_dtype():
    config, stats = annotated_config(), dataset_stats()
    pre, _ = make_ghcbc_pre_post_processors(config, stats)
    batch = raw_batch()
    with pytest.raises(ValueError, match=f"has {REFERENCE_EE_POSE} but not its pose {OBS_EE_POSE}"):
        pre({k: v for k, v in batch.items() if k != OBS_EE_POSE})
    out = pre({**batch, REFERENCE_STATE: batch[REFERENCE_STATE].double().numpy()})
    assert out[REFERENCE_STATE].dtype == out[OBS_STATE].dtype == torch.float32
    torch.testing.assert_close(out[REFERENCE_STATE], normalised_as(stats, OBS_STATE, batch[REFERENCE_STATE]))


def test_a_normalised_counter_is_refused_with_the_command_that_converts_the_checkpoint():
    config = annotated_config()
    policy = GHCBCPolicy(config, dataset_stats=tiny_stats())
    batch = synthetic_batch(config)
    batch[STEPS_SINCE_TOGGLE] = (
        batch[STEPS_SINCE_TOGGLE] - 20.0
    ) / 3.0  # what the old pipeline fine-tuned gives
    with pytest.raises(ValueError, match=r"not a count.*upgrade_checkpoint CKPT --output NEW"):
        policy.forward(batch)


def save_old_checkpoint(path, config, stats):
    GHCBCPolicy(config, dataset_stats=tiny_stats()).save_pretrained(path)
    pre, post = old_pipeline(config, stats)
    pre.save_pretrained(path), post.save_pretrained(path)


def test_upgrade_converts_an_old_checkpoint_and_leaves_it_untouched(tmp_path, capsys):
    config, stats = annotated_config(), dataset_stats()
    old, new = tmp_path / "old", tmp_path / "new"
    save_old_checkpoint(old, config, stats)
    before = {p.name: p.read_bytes() for p in old.iterdir()}
    old_pre, _ = finetune_processors(config, old, stats)
    assert not torch.equal(old_pre(raw_batch())[STEPS_SINCE_TOGGLE], raw_batch()[STEPS_SINCE_TOGGLE])

    assert upgrade_checkpoint.main([str(old), "--output", str(new)]) == 0
    assert {p.name: p.read_bytes() for p in old.iterdir()} == before
    assert (new / "model.safetensors").read_bytes() == before["model.safetensors"]
    new_pre, _ = finetune_processors(config, new, stats)
    out, batch = new_pre(raw_batch()), raw_batch()
    torch.testing.assert_close(out[STEPS_SINCE_TOGGLE], batch[STEPS_SINCE_TOGGLE])
    torch.testing.assert_close(
        out[REFERENCE_EE_POSE], normalised_as(stats, OBS_EE_POSE, batch[REFERENCE_EE_POSE])
    )
    # Evaluated as saved (no overrides), the converted checkpoint normalises as the old one did.
    as_saved_old, _ = make_pre_post_processors(config, pretrained_path=str(old))
    as_saved_new, _ = make_pre_post_processors(config, pretrained_path=str(new))
    inference = {k: v for k, v in batch.items() if k not in ANNOTATED}
    for key, value in as_saved_old(dict(inference)).items():
        torch.testing.assert_close(as_saved_new(dict(inference))[key], value)

    assert upgrade_checkpoint.main([str(new), "--output", str(tmp_path / "again")]) == 0
    assert "already in the current format" in capsys.readouterr().out and not (tmp_path / "again").exists()


def test_upgrade_refuses_bad_input_in_one_line(tmp_path, capsys):
    config, stats = annotated_config(), dataset_stats()
    old = tmp_path / "old"
    save_old_checkpoint(old, config, stats)
    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "keep.txt").write_text("mine")
    act = shutil.copytree(old, tmp_path / "act")  # another policy's checkpoint, same files
    act_config = {**json.loads((old / "config.json").read_text()), "type": "act"}
    (act / "config.json").write_text(json.dumps(act_config))
    broken = shutil.copytree(old, tmp_path / "broken")  # its statistics unreadable
    next(broken.glob("policy_preprocessor_*.safetensors")).write_bytes(b"not safetensors")
    before = {p.name: p.read_bytes() for p in old.iterdir()}
    cases = [([str(tmp_path / "nothing"), "--output", str(tmp_path / "x")], "is not a GHCBC checkpoint"),
             ([str(old), "--output", str(taken)], "already exists"),
             ([str(act), "--output", str(tmp_path / "x")], "is a 'act' checkpoint, not GHCBC"),
             ([str(old), "--output", str(old / "new")], "--output " + str(old / "new") + " is inside CKPT"),
             ([str(broken), "--output", str(tmp_path / "x")], "cannot be loaded")]  # fmt: skip
    for argv, message in cases:
        assert upgrade_checkpoint.main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    assert (taken / "keep.txt").read_text() == "mine" and not (tmp_path / "x").exists()
    assert {p.name: p.read_bytes() for p in old.iterdir()} == before


def test_upgrade_converts_a_checkpoint_from_before_the_annotation_rename(tmp_path):
    config = tiny_config()
    old = shutil.copytree(LEGACY_CHECKPOINT, tmp_path / "old")
    GHCBCPolicy(config, dataset_stats=tiny_stats()).save_pretrained(tmp_path / "fresh")
    shutil.copy(tmp_path / "fresh" / "model.safetensors", old / "model.safetensors")
    assert upgrade_checkpoint.main([str(old), "--output", str(tmp_path / "new")]) == 0
    loaded = GHCBCPolicy.from_pretrained(tmp_path / "new")
    pre, _ = make_pre_post_processors(loaded.config, pretrained_path=str(tmp_path / "new"))
    assert "ReferencePoseNormalizerStep" not in [type(step).__name__ for step in pre.steps]
    batch = {**raw_batch(), REFERENCE_STATE: torch.zeros(2, 8)}
    out = pre({k: v for k, v in batch.items() if k not in (REFERENCE_EE_POSE,)})  # no refusal: it trains
    torch.testing.assert_close(
        out[REFERENCE_STATE], normalised_as(tiny_stats(), OBS_STATE, torch.zeros(2, 8))
    )
