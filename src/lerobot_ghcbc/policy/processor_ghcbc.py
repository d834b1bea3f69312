"""Pre/post-processing pipelines of GHCBC (LeRobot's default steps + reference normalisation)."""

from typing import Any

import torch
from lerobot.processor import PolicyAction, PolicyProcessorPipeline
from lerobot.processor.factory import make_default_policy_processor_steps, make_policy_processor_pipelines

from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.processor_steps import ReferencePoseNormalizerStep


def make_ghcbc_pre_post_processors(
    config: GHCBCConfig,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
    **kwargs: Any,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """rename -> batch dim -> device -> normalise (inputs, actions) -> normalise a_ref, p_ref with
    the statistics of a_t, p_t; and unnormalise -> cpu. The statistics are saved with the
    pipelines. The policy therefore sees Δ = normalised pose − normalised reference, and its
    action history lives in the same normalised space as the dataset actions."""
    steps = make_default_policy_processor_steps(config, dataset_stats, normalizer_device=config.device)
    references = config.reference_features()
    reference_normalizer = ReferencePoseNormalizerStep(
        features={key: feature for key, (_, feature) in references.items()},
        norm_map=config.normalization_mapping,
        stats={
            key: dataset_stats[pose_key]
            for key, (pose_key, _) in references.items()
            if pose_key in dataset_stats
        }
        if dataset_stats
        else None,
        device=config.device,
    )
    return make_policy_processor_pipelines(
        input_steps=[
            steps.rename_observations,
            steps.add_batch_dim,
            steps.to_device,
            steps.normalize,
            reference_normalizer,
        ],
        output_steps=[steps.unnormalize, steps.to_cpu],
    )
