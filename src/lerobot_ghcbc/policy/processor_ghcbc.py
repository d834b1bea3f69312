"""Pre/post-processing pipelines of GHCBC: LeRobot's default steps, arranged so that the reference
poses are normalised exactly as the poses they are subtracted from, whatever statistics LeRobot
hands the normaliser (a fresh run's, or a fine-tuning run's ``dataset.meta.stats`` override)."""

from dataclasses import dataclass, field
from typing import Any

import torch
from lerobot.configs.types import PipelineFeatureType, PolicyFeature
from lerobot.processor import (
    EnvTransition,
    PolicyAction,
    PolicyProcessorPipeline,
    ProcessorStep,
    ProcessorStepRegistry,
    TransitionKey,
)
from lerobot.processor.factory import make_default_policy_processor_steps, make_policy_processor_pipelines

from lerobot_ghcbc.policy import legacy_steps  # noqa: F401  (old checkpoints' pipelines name its step)
from lerobot_ghcbc.policy.configuration_ghcbc import ANNOTATION_FIELDS, GHCBCConfig

STACK_REFERENCES = "ghcbc_stack_references"
SPLIT_REFERENCES = "ghcbc_split_references"
_STACKED = "ghcbc.stacked_references"  # complementary-data key: the references stacked on their pose


@dataclass
class _ReferencePairsStep(ProcessorStep):
    """A step over the (reference, pose) pairs of the config; it changes no feature's shape."""

    pairs: dict[str, str] = field(default_factory=dict)  # reference key -> pose key

    def get_config(self) -> dict[str, Any]:
        return {"pairs": dict(self.pairs)}

    def transform_features(
        self, features: dict[PipelineFeatureType, dict[str, PolicyFeature]]
    ) -> dict[PipelineFeatureType, dict[str, PolicyFeature]]:
        return features

    @staticmethod
    def _with(transition: EnvTransition, observation: dict, complementary: dict) -> EnvTransition:
        return {
            **transition,
            TransitionKey.OBSERVATION: observation,
            TransitionKey.COMPLEMENTARY_DATA: complementary,
        }


@dataclass
@ProcessorStepRegistry.register(name=STACK_REFERENCES)
class StackReferencesStep(_ReferencePairsStep):
    """Before the normaliser: stack each reference under its pose's key, ``p_t -> [p_t; p_ref]``
    (rows of the pose's last dim, any leading shapes), so that the normaliser applies a_t's
    statistics to a_ref and p_t's to p_ref: Δa_t = a_t − a_ref is then a difference of identically
    normalised vectors. A pose may carry two references (a state that is the EE pose):
    ``[p_t; a_ref; p_ref]``. Inference batches carry no references (the policy computes them
    online) and pass unchanged."""

    def __call__(self, transition: EnvTransition) -> EnvTransition:
        observation = dict(transition.get(TransitionKey.OBSERVATION) or {})
        stacked = {}  # pose -> [(key, shape)]: the pose first, then its references in order
        for reference, pose in self.pairs.items():
            if reference not in observation:
                continue
            if pose not in observation:  # the normaliser would leave the reference raw
                raise ValueError(
                    f"the batch has {reference} but not its pose {pose}; a reference is normalised with "
                    "its pose's statistics, so pass both (or check --policy.state_key / --policy.ee_pose_key)"
                )
            ref, current = torch.as_tensor(observation.pop(reference)), torch.as_tensor(observation[pose])
            layout = stacked.setdefault(pose, [(pose, current.shape)])  # shape before any stacking
            if layout[0][1][-1:] != ref.shape[-1:]:
                raise ValueError(
                    f"{reference} has shape {tuple(ref.shape)} but {pose} has {tuple(layout[0][1])}; "
                    "a reference pose must have its pose's size (re-annotate the dataset with lerobot-ghcbc-annotate)"
                )
            rows = [current.reshape(-1, ref.shape[-1]), ref.to(current).reshape(-1, ref.shape[-1])]
            observation[pose] = torch.cat(rows)
            layout.append((reference, ref.shape))
        if not stacked:
            return transition
        complementary = {**(transition.get(TransitionKey.COMPLEMENTARY_DATA) or {}), _STACKED: stacked}
        return self._with(transition, observation, complementary)


@dataclass
@ProcessorStepRegistry.register(name=SPLIT_REFERENCES)
class SplitReferencesStep(_ReferencePairsStep):
    """After the normaliser: undo :class:`StackReferencesStep`, ``[p_t; p_ref] -> p_t, p_ref``, by the
    layout it left in the complementary data (its ``pairs`` check that layout)."""

    def __call__(self, transition: EnvTransition) -> EnvTransition:
        complementary = dict(transition.get(TransitionKey.COMPLEMENTARY_DATA) or {})
        stacked = complementary.pop(_STACKED, None)
        if not stacked:
            return transition
        observation = dict(transition[TransitionKey.OBSERVATION])
        if unknown := {key for layout in stacked.values() for key, _ in layout[1:]} - set(self.pairs):
            raise ValueError(f"stacked references {sorted(unknown)} are not this step's pairs {self.pairs}")
        for pose, layout in stacked.items():
            rows = observation[pose].split([shape.numel() // shape[-1] for _, shape in layout])
            for (key, shape), part in zip(layout, rows, strict=True):
                observation[key] = part.reshape(shape)
        return self._with(transition, observation, complementary)


def make_ghcbc_pre_post_processors(
    config: GHCBCConfig,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
    **kwargs: Any,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """rename -> batch dim -> device -> stack references -> normalise -> split references; and
    unnormalise -> cpu. The statistics are saved with the pipelines.

    The normaliser is LeRobot's, told which observations it normalises (``normalize_observation_keys``,
    saved with it): every input but the annotations. LeRobot lists the annotations among the inputs
    and, when it fine-tunes a checkpoint (``--policy.path``), replaces the saved statistics with the
    dataset's for every feature; the annotations are therefore left to the two GHCBC steps, which
    normalise a reference with its pose's statistics and leave the steps-since-toggle counter a
    count, so a fine-tuned policy sees what its inference sees."""
    steps = make_default_policy_processor_steps(config, dataset_stats, normalizer_device=config.device)
    pairs = {reference: pose for reference, (pose, _) in config.reference_features().items()}
    annotations = {getattr(config, name) for name in ANNOTATION_FIELDS}
    steps.normalize.normalize_observation_keys = {
        key for key in config.input_features if key not in annotations
    }
    return make_policy_processor_pipelines(
        input_steps=[
            steps.rename_observations,
            steps.add_batch_dim,
            steps.to_device,
            StackReferencesStep(pairs),
            steps.normalize,
            SplitReferencesStep(pairs),
        ],
        output_steps=[steps.unnormalize, steps.to_cpu],
    )
