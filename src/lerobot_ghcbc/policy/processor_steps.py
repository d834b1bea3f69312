"""Processor step that normalises the reference poses a_ref, p_ref like a_t, p_t.

The annotations (``ghcbc.reference_state`` ...) are not ``observation.*`` keys, so LeRobot's
``batch_to_transition`` would drop them before any step runs; importing this module adds them to
the complementary-data keys that it carries through (in every pipeline, including ones loaded
with ``from_pretrained``, whose converters we cannot choose). The step then normalises them with
the statistics of the pose they reference, so that Δ = normalised pose − normalised reference.
"""

from dataclasses import dataclass

import torch
from lerobot.configs.types import PipelineFeatureType, PolicyFeature
from lerobot.lerobot_types import EnvTransition, TransitionKey
from lerobot.processor import converters
from lerobot.processor.normalize_processor import _NormalizationMixin
from lerobot.processor.pipeline import ProcessorStep, ProcessorStepRegistry

from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE

ANNOTATION_KEYS = (REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE)


def carry_annotation_keys(keys: tuple[str, ...] = ANNOTATION_KEYS) -> None:
    """Make LeRobot's batch <-> transition converters keep ``keys`` as complementary data."""
    missing = tuple(key for key in keys if key not in converters._COMPLEMENTARY_KEYS)
    converters._COMPLEMENTARY_KEYS = (*converters._COMPLEMENTARY_KEYS, *missing)


carry_annotation_keys()


@dataclass
@ProcessorStepRegistry.register(name="ghcbc_reference_normalizer")
class ReferencePoseNormalizerStep(_NormalizationMixin, ProcessorStep):
    """Normalise complementary-data reference poses; ``features``/``stats`` are keyed by the
    annotation key and hold the statistics of the referenced pose (saved with the pipeline).
    Keys absent from a transition (inference) are skipped."""

    def __call__(self, transition: EnvTransition) -> EnvTransition:
        data = transition.get(TransitionKey.COMPLEMENTARY_DATA)
        if not data:
            return transition
        data = dict(data)
        for key, feature in self.features.items():
            if key in data:
                data[key] = self._apply_transform(torch.as_tensor(data[key]), key, feature.type)
        new_transition = transition.copy()
        new_transition[TransitionKey.COMPLEMENTARY_DATA] = data
        return new_transition

    def transform_features(
        self, features: dict[PipelineFeatureType, dict[str, PolicyFeature]]
    ) -> dict[PipelineFeatureType, dict[str, PolicyFeature]]:
        return features
