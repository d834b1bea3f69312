"""Which cameras GHCBC reads: every camera of its inputs as vision tokens, one of them for the history.

- ``image_keys`` (None: every image feature of ``input_features``, in their order) are the cameras
  whose feature maps become vision tokens; with several, each camera's tokens get a learned camera
  embedding on top of the shared 2-D sine embedding (the backbone and the 1x1 projection are shared,
  as in LeRobot's ACT).
- ``history_image_key`` is the one camera whose pooled feature enters the HC history (and the
  feature cache); None: ``observation.images.wrist`` if it is among the cameras, else the single camera.
- ``image_key``, the single-camera field of earlier releases, still means what it meant: that camera
  alone, for the tokens and the history. Checkpoints written before ``image_keys`` existed (one
  camera, ``image_key`` set or None) therefore load and act as before.
"""

from __future__ import annotations

from typing import Protocol

from lerobot.configs.types import FeatureType, PolicyFeature

from lerobot_ghcbc.constants import OBS_WRIST_IMAGE


class CameraFields(Protocol):
    """The fields of ``configuration_ghcbc.GHCBCConfig`` read here (no import: no cycle)."""

    image_key: str | None
    image_keys: list[str] | None
    history_image_key: str | None
    input_features: dict[str, PolicyFeature]
    resize_shape: tuple[int, int] | None

    @property
    def uses_history_images(self) -> bool: ...


def check_camera_fields(config: CameraFields) -> None:
    """The camera fields' values on their own (no features needed): raises ``ValueError``."""
    if config.image_keys is not None:
        config.image_keys = list(config.image_keys)
        if not config.image_keys or len(set(config.image_keys)) != len(config.image_keys):
            raise ValueError(
                f"image_keys={config.image_keys} must name at least one camera, each once "
                "(e.g. --policy.image_keys='[observation.images.wrist,observation.images.external]'), or be null for all."
            )
    if config.image_key is not None and (
        config.image_keys is not None or config.history_image_key is not None
    ):
        raise ValueError(
            f"image_key={config.image_key!r} (one camera only, the earlier releases' field) cannot be combined "
            "with image_keys / history_image_key; drop image_key and set image_keys and history_image_key."
        )


def camera_keys(config: CameraFields) -> list[str]:
    """The cameras whose vision tokens the encoder sees, in token order."""
    if config.image_key is not None:
        return [config.image_key]
    if config.image_keys is not None:
        return list(config.image_keys)
    return [key for key, feature in config.input_features.items() if feature.type is FeatureType.VISUAL]


def history_camera(config: CameraFields) -> str:
    """The camera whose pooled feature the HC history holds (see the module docstring)."""
    if config.image_key is not None:
        return config.image_key
    cameras = camera_keys(config)
    if config.history_image_key is not None:
        return config.history_image_key
    if OBS_WRIST_IMAGE in cameras:
        return OBS_WRIST_IMAGE
    if len(cameras) == 1:
        return cameras[0]
    raise ValueError(
        f"history_image_key=None is ambiguous: the cameras {cameras} include no {OBS_WRIST_IMAGE!r}; set "
        "--policy.history_image_key to the camera whose features the history holds."
    )


def check_camera_features(config: CameraFields, min_side: int) -> None:
    """The cameras against ``input_features``: each a 3 x H x W image feature, the history camera among them."""
    available = sorted(config.input_features)
    images = [key for key, f in config.input_features.items() if f.type is FeatureType.VISUAL]
    cameras = camera_keys(config)
    if not cameras:
        raise ValueError(
            f"no image feature among input_features (inputs: {available}): the policy needs at least one "
            "camera; record one, or name it with --policy.image_keys."
        )
    field = "image_key" if config.image_key is not None else "image_keys"
    for key in cameras:
        if key not in images:
            value = config.image_key if config.image_key is not None else cameras
            raise ValueError(
                f"{field}={value!r}: {key!r} is not an image feature of the dataset (cameras: {images}, "
                f"inputs: {available}); set --policy.{field}."
            )
        channels, height, width = config.input_features[key].shape
        if config.resize_shape is not None:
            height, width = config.resize_shape
        if channels != 3 or min(height, width) < min_side:
            raise ValueError(
                f"{key} has shape {tuple(config.input_features[key].shape)} (after resize_shape="
                f"{config.resize_shape}); the policy needs 3 x H x W RGB with H, W >= {min_side}; set "
                "--policy.resize_shape."
            )
    if config.uses_history_images and (history := history_camera(config)) not in cameras:
        raise ValueError(
            f"history_image_key={history!r} is not among the cameras the policy reads {cameras}; set "
            "--policy.history_image_key to one of them."
        )
