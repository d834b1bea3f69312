"""Pre/post-processing pipelines of GHCBC: LeRobot's default steps, with the statistics that make
the reference poses comparable to the poses they are subtracted from."""

from typing import Any

import torch
from lerobot.processor import PolicyAction, PolicyProcessorPipeline
from lerobot.processor.factory import make_default_policy_processor_steps, make_policy_processor_pipelines

from lerobot_ghcbc.policy import legacy_steps  # noqa: F401  (old checkpoints' pipelines name its step)
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig


def annotation_stats(
    config: GHCBCConfig, dataset_stats: dict[str, dict[str, Any]] | None
) -> dict[str, dict[str, Any]] | None:
    """``dataset_stats`` with each reference annotation carrying the statistics of its pose
    (a_ref those of a_t, p_ref those of p_t) instead of its own, and no statistics for the
    steps-since-toggle counter (LeRobot's normaliser leaves a key without statistics as it is).

    Δa_t = a_t − a_ref is then a difference of identically normalised vectors, i.e. the raw
    difference divided by a_t's std. The references' own statistics (LeRobot computes them for
    every feature) would not give that.
    """
    if dataset_stats is None:
        return None
    stats = {key: value for key, value in dataset_stats.items() if key != config.steps_since_toggle_key}
    for reference, (pose, _) in config.reference_features().items():
        if pose in dataset_stats:
            stats[reference] = dataset_stats[pose]
        else:
            stats.pop(reference, None)
    return stats


def make_ghcbc_pre_post_processors(
    config: GHCBCConfig,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
    **kwargs: Any,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """rename -> batch dim -> device -> normalise (inputs, references, actions); and unnormalise
    -> cpu. The statistics are saved with the pipelines. The policy therefore sees Δ = normalised
    pose − normalised reference, and its action history lives in the same normalised space as the
    dataset actions. The references are normalised whether or not ``input_features`` lists them
    (LeRobot lists every ``observation.*`` feature of the dataset; a hand-built config may not)."""
    steps = make_default_policy_processor_steps(
        config, annotation_stats(config, dataset_stats), normalizer_device=config.device
    )
    references = {key: feature for key, (_, feature) in config.reference_features().items()}
    steps.normalize.features = {**references, **steps.normalize.features}
    return make_policy_processor_pipelines(
        input_steps=[steps.rename_observations, steps.add_batch_dim, steps.to_device, steps.normalize],
        output_steps=[steps.unnormalize, steps.to_cpu],
    )
