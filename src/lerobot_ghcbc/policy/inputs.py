"""Assembly of the core model's inputs, for training (dataset windows) and inference (FIFOs).

Both paths produce the same keys (the parity test compares them key by key):
    vision_tokens (B, S, D), vision_pos (1, S, D): the current frames' tokens of every camera,
        S = sum over the cameras of h w
    gc_inputs: [f_arm (B, 2Ds−1), f_ee (B, 2De−1)] for gcbc, else the raw poses
    state (B, Ds) or None: a_t (the CVAE's extra token)
    history_actions (B, k, A), history_valid (B, k) bool: past executed actions, masked
    history_vision (B, k, D), history_vision_valid (B, k) bool: pooled past vision features
    future_actions (B, c, A), future_is_pad (B, c): training targets only
"""

import torch
import torch.nn.functional as F
from torch import Tensor

from lerobot_ghcbc.constants import ACTION, LEGACY_ANNOTATION_KEYS
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.feature_cache import VisionFeatureCache
from lerobot_ghcbc.policy.history import HistoryBuffer, history_valid_mask
from lerobot_ghcbc.policy.pose_vectors import pose_vector

ModelInputs = dict[str, Tensor | list[Tensor] | None]


def prepare_images(config: GHCBCConfig, images: Tensor) -> Tensor:
    """Optional in-policy resize to ``resize_shape``: (N, 3, H, W) -> (N, 3, H', W')."""
    if config.resize_shape is None or tuple(images.shape[-2:]) == tuple(config.resize_shape):
        return images
    return F.interpolate(images, size=tuple(config.resize_shape), mode="bilinear", align_corners=False)


def current_images(config: GHCBCConfig, batch: dict[str, Tensor], windowed: bool) -> list[Tensor]:
    """The current frame (B, 3, H, W) of each camera in ``config.camera_keys``, resized."""
    missing = [key for key in config.camera_keys if key not in batch]
    if missing:
        raise ValueError(
            f"the observation lacks the cameras {missing} this policy reads ({config.camera_keys}); "
            "give it every camera it was trained on (Sawyer env: --env.cameras=wrist,external)."
        )
    images = [batch[key][:, -1] if windowed else batch[key] for key in config.camera_keys]
    return [prepare_images(config, image) for image in images]


def gc_inputs(
    config: GHCBCConfig,
    state: Tensor | None,
    ee_pose: Tensor | None,
    reference_state: Tensor | None,
    reference_ee_pose: Tensor | None,
) -> list[Tensor]:
    """Inputs of the GC tokens: [f_arm, f_ee] (gcbc), or the raw poses for the other rows."""
    if config.pose_input == "gcbc":
        return [
            pose_vector(state, reference_state, config.gripper_index),  # concat(Δa_t, a_t)
            pose_vector(ee_pose, reference_ee_pose, config.gripper_index),  # concat(Δp_t, p_t)
        ]
    return {"joint": [state], "ee": [ee_pose], "joint+ee": [state, ee_pose]}[config.pose_input]


def check_annotations(config: GHCBCConfig, batch: dict[str, Tensor]) -> None:
    """The recorder's / annotator's per-frame keys that this configuration trains on."""
    missing = [key for key in config.annotation_keys() if key not in batch]
    if legacy := sorted(set(LEGACY_ANNOTATION_KEYS) & set(batch)):
        raise ValueError(
            f"The training batch carries the GHCBC annotations under their earlier names {legacy}; "
            "convert the dataset once with `lerobot-ghcbc-annotate --root <dataset root> --output-root "
            "<new root>` (it renames them to observation.ghcbc.*), then train on the new root."
        )
    if missing:
        raise ValueError(
            f"The training batch lacks the GHCBC annotations {missing} (pose_input={config.pose_input!r}, "
            f"latent={config.latent!r}). Annotate the dataset once with "
            "`lerobot-ghcbc-annotate --root <dataset root>` (it writes reference poses and "
            "steps since the last gripper toggle to <dataset root>_ghcbc), then train on that root."
        )


def training_inputs(
    config: GHCBCConfig,
    model: torch.nn.Module,
    batch: dict[str, Tensor],
    cache: VisionFeatureCache | None,
    step: int,
    write_cache: bool,
) -> tuple[ModelInputs, dict[str, float]]:
    """Model inputs from a preprocessed dataset batch with the config's delta indices, and
    statistics of the assembly (``feature_cache_hit_rate`` in cached mode).

    History slots come from the real past actions (and, exact mode, the real past frames) of the
    window, masked by ``steps_since_toggle`` and ``*_is_pad`` (:mod:`lerobot_ghcbc.policy.history`).
    In cached mode the batch holds only the current frame; past features come from ``cache``.
    """
    check_annotations(config, batch)
    windowed = config.uses_frame_window
    tokens, pos, pooled = model.encode_cameras(current_images(config, batch, windowed))

    state = _current(batch.get(config.state_key), windowed)
    ee_pose = _current(batch.get(config.ee_pose_key), windowed)
    inputs: ModelInputs = {
        "vision_tokens": tokens,
        "vision_pos": pos,
        "gc_inputs": gc_inputs(
            config,
            state,
            ee_pose,
            _current_annotation(batch.get(config.reference_state_key)),
            _current_annotation(batch.get(config.reference_ee_pose_key)),
        ),
        "state": state,
    }
    stats: dict[str, float] = {}
    actions, actions_is_pad = batch[ACTION], batch[f"{ACTION}_is_pad"]  # (B, k + c, A), (B, k + c)
    k = config.n_history_steps
    inputs["future_actions"], inputs["future_is_pad"] = actions[:, k:], actions_is_pad[:, k:]
    if not config.uses_history:
        return inputs, stats

    # Past actions u_{t-k}..u_{t-1} are padded exactly where the frames o_{t-k}..o_{t-1} are.
    history_is_pad = actions_is_pad[:, :k]
    if windowed:
        history_is_pad = history_is_pad | batch[f"{config.resolved_history_image_key}_is_pad"][:, :k]
    # (B,), (B, 1), or windowed (B, k+1) in exact mode: the last entry is the current frame's.
    steps = batch[config.steps_since_toggle_key]
    steps_since_toggle = steps.reshape(steps.shape[0], -1)[:, -1]  # (B,)
    _check_is_count(config.steps_since_toggle_key, steps_since_toggle)
    valid = history_valid_mask(steps_since_toggle, history_is_pad, k)  # (B, k)
    inputs["history_valid"] = valid
    inputs["history_actions"] = actions[:, :k] * valid.unsqueeze(-1)  # (B, k, A)
    if not config.uses_history_images:
        return inputs, stats
    if cache is None:  # exact: the history camera's past frames go through the backbone with gradient
        features = pooled.new_zeros(*valid.shape, pooled.shape[-1])
        if bool(valid.any()):
            past = batch[config.resolved_history_image_key][:, :k][valid]
            features[valid] = model.encode_frames(prepare_images(config, past))[2]
        inputs["history_vision"], inputs["history_vision_valid"] = features, valid
        return inputs, stats
    if "index" not in batch:
        raise ValueError("history_vision_mode='cached' needs the dataset's 'index' in the batch.")
    index = batch["index"].reshape(-1).long()  # (B,) global dataset index of o_t
    if write_cache:
        cache.write(index, pooled, step)
    frame_index = index[:, None] - torch.arange(k, 0, -1, device=index.device)  # (B, k): t-k..t-1
    features, hit = cache.lookup(frame_index.clamp_min(0), step)  # (B, k, D), (B, k)
    vision_valid = valid & hit
    inputs["history_vision"] = features.to(pooled.dtype) * vision_valid.unsqueeze(-1)
    inputs["history_vision_valid"] = vision_valid
    n_valid = int(valid.sum())
    stats["feature_cache_hit_rate"] = float(vision_valid.sum()) / n_valid if n_valid else 1.0
    return inputs, stats


def inference_inputs(
    config: GHCBCConfig,
    model: torch.nn.Module,
    batch: dict[str, Tensor],
    references: tuple[Tensor | None, Tensor | None],
    history: HistoryBuffer,
) -> tuple[ModelInputs, Tensor]:
    """Model inputs for the current observation from the FIFOs and the references (a_ref, p_ref).

    Returns the inputs and the history camera's current pooled vision feature (B, D).
    """
    tokens, pos, pooled = model.encode_cameras(current_images(config, batch, windowed=False))
    state, ee_pose = current_poses(config, batch)
    inputs: ModelInputs = {
        "vision_tokens": tokens,
        "vision_pos": pos,
        "gc_inputs": gc_inputs(config, state, ee_pose, *references),
        "state": state,
    }
    if config.uses_history:
        action_dim = config.action_feature.shape[0]
        feature_dim = config.dim_model if config.uses_history_images else None
        actions, vision, valid = history.window(tokens.shape[0], action_dim, feature_dim, tokens)
        inputs["history_actions"], inputs["history_valid"] = actions, valid
        if vision is not None:
            inputs["history_vision"], inputs["history_vision_valid"] = vision, valid
    return inputs, pooled


def current_poses(config: GHCBCConfig, batch: dict[str, Tensor]) -> tuple[Tensor | None, Tensor | None]:
    """a_t (B, Ds) and p_t (B, De) of an inference batch (None where not configured)."""
    state = _batched(batch.get(config.state_key) if config.state_key else None)
    ee_pose = _batched(batch.get(config.ee_pose_key) if config.ee_pose_key else None)
    return state, ee_pose


def _current(pose: Tensor | None, windowed: bool) -> Tensor | None:
    """The current step of a pose that may carry the observation window (B, k+1, D) -> (B, D)."""
    if pose is None or not windowed:
        return pose
    return pose[:, -1]


def _check_is_count(key: str, steps: Tensor) -> None:
    """The history mask needs t − tau − 1 as a count; a normalised one would mask the wrong slots
    in training and not at inference (which counts online), so it is refused, not rounded."""
    bad = steps[(steps < 0) | (steps != steps.round())]
    if bad.numel():
        raise ValueError(
            f"{key} holds {bad[0].item():.3f}, not a count: the preprocessor normalised it, as LeRobot's "
            "fine-tuning (--policy.path) does with a GHCBC checkpoint saved before lerobot-ghcbc 0.2.0; convert "
            "it with `python -m lerobot_ghcbc.policy.upgrade_checkpoint CKPT --output NEW` and fine-tune from NEW"
        )


def _current_annotation(annotation: Tensor | None) -> Tensor | None:
    """The current frame of a reference pose, (B, D) or (B, k+1, D) -> (B, D): annotations are
    ``observation.*`` features, so exact history mode loads them with the frame window too."""
    if annotation is None or annotation.dim() < 3:
        return annotation
    return annotation[:, -1]


def _batched(pose: Tensor | None) -> Tensor | None:
    """(D,) -> (1, D): LeRobot's AddBatchDimension step batches only ``observation.state``."""
    return pose.unsqueeze(0) if pose is not None and pose.dim() == 1 else pose
