"""Processor steps that only old checkpoints' ``policy_preprocessor.json`` name, kept loadable.

Until the annotations became ``observation.ghcbc.*`` features, a GHCBC preprocessor ended with
``ghcbc_reference_normalizer``: a ``NormalizerProcessorStep`` that normalised the reference poses
carried as complementary data. Today's pipelines normalise them with LeRobot's own normaliser
(:mod:`lerobot_ghcbc.policy.processor_ghcbc`), and inference never receives references (the policy
computes them online), so the old step is a pass-through: it keeps its saved configuration and
statistics (``from_pretrained`` loads both) and changes nothing. Resuming such a checkpoint's
training is refused: its saved pipeline would hand the references on unnormalised;
:mod:`lerobot_ghcbc.policy.upgrade_checkpoint` converts it for fine-tuning.
"""

from dataclasses import dataclass

from lerobot.configs.types import PipelineFeatureType, PolicyFeature
from lerobot.processor import EnvTransition, NormalizerProcessorStep, ProcessorStepRegistry, TransitionKey

from lerobot_ghcbc.constants import ANNOTATION_KEYS

LEGACY_REFERENCE_NORMALIZER = "ghcbc_reference_normalizer"


@dataclass
@ProcessorStepRegistry.register(name=LEGACY_REFERENCE_NORMALIZER)
class ReferencePoseNormalizerStep(NormalizerProcessorStep):
    """The reference normaliser of checkpoints written before the rename; a no-op (see the module)."""

    def __call__(self, transition: EnvTransition) -> EnvTransition:
        observation = transition.get(TransitionKey.OBSERVATION) or {}
        if any(key in observation for key in ANNOTATION_KEYS):  # a training batch, not inference
            raise ValueError(
                "this checkpoint's preprocessor was saved before the GHCBC annotations became "
                f"{list(ANNOTATION_KEYS)}; it cannot normalise them, so its training cannot be resumed "
                "with this version: start a new run, or fine-tune a converted copy (python -m "
                "lerobot_ghcbc.policy.upgrade_checkpoint CKPT --output NEW); evaluating and deploying it still work."
            )
        return transition

    def transform_features(
        self, features: dict[PipelineFeatureType, dict[str, PolicyFeature]]
    ) -> dict[PipelineFeatureType, dict[str, PolicyFeature]]:
        return features
