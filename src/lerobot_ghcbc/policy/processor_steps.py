"""Processor step that normalises the reference poses a_ref, p_ref like a_t, p_t.

The annotations (``ghcbc.reference_state`` ...) travel as complementary data (see
:mod:`lerobot_ghcbc.policy.lerobot_compat`, which importing this module applies). The step is
LeRobot's public ``NormalizerProcessorStep`` holding the statistics of the pose each reference
points to, applied to the references through its observation path, so Δ = normalised pose −
normalised reference. Its saved form (config and statistics) is the normaliser's own.
"""

from dataclasses import dataclass

from lerobot.configs.types import PipelineFeatureType, PolicyFeature
from lerobot.processor import (
    EnvTransition,
    NormalizerProcessorStep,
    ProcessorStepRegistry,
    TransitionKey,
    create_transition,
)

from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.policy.lerobot_compat import carry_complementary_keys

ANNOTATION_KEYS = (REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE)

carry_complementary_keys(ANNOTATION_KEYS)


@dataclass
@ProcessorStepRegistry.register(name="ghcbc_reference_normalizer")
class ReferencePoseNormalizerStep(NormalizerProcessorStep):
    """Normalise complementary-data reference poses; ``features``/``stats`` are keyed by the
    annotation key and hold the statistics of the referenced pose (saved with the pipeline).
    Keys absent from a transition (inference) are skipped."""

    def __call__(self, transition: EnvTransition) -> EnvTransition:
        data = transition.get(TransitionKey.COMPLEMENTARY_DATA)
        present = {key: data[key] for key in self.features if data and key in data}
        if not present:
            return transition
        normalised = super().__call__(create_transition(observation=present))[TransitionKey.OBSERVATION]
        new_transition = transition.copy()
        new_transition[TransitionKey.COMPLEMENTARY_DATA] = {**data, **normalised}
        return new_transition

    def transform_features(
        self, features: dict[PipelineFeatureType, dict[str, PolicyFeature]]
    ) -> dict[PipelineFeatureType, dict[str, PolicyFeature]]:
        return features
