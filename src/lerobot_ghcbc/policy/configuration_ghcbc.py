"""GHCBCConfig: the policy's configuration, registered in LeRobot as ``--policy.type=ghcbc``.

Importing this module must stay light (lerobot and torch only): LeRobot imports the plugin in
every CLI. The module is the dataclass and the validation of its values; what reads a dataset's
files lives in :mod:`lerobot_ghcbc.policy.training_dataset`.
"""

from dataclasses import dataclass, field
from typing import Any

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.configs.types import PolicyFeature
from lerobot.optim import AdamWConfig
from lerobot.optim.schedulers import CosineDecayWithWarmupSchedulerConfig

from lerobot_ghcbc.constants import (
    ACTION,
    ANNOTATION_KEYS,
    LEGACY_ANNOTATION_KEYS,
    OBS_EE_POSE,
    OBS_STATE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.errors import config_errors
from lerobot_ghcbc.policy.backbones import BACKBONE_NORMS, resolve_norm
from lerobot_ghcbc.policy.cameras import (
    camera_keys,
    check_camera_features,
    check_camera_fields,
    history_camera,
)
from lerobot_ghcbc.policy.gripper import DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD, check_thresholds

POSE_INPUTS = ("joint", "ee", "joint+ee", "gcbc")
LATENTS = ("cvae", "none", "hcbc_actions", "hcbc_actions_images")
HISTORY_VISION_MODES = ("exact", "cached")
SCHEDULERS = ("constant", "cosine")
# Cosine schedule: LeRobot scales warmup and decay to the run's --steps when that is shorter, so
# these describe the shape (2 % warmup, decay to a tenth) of a paper-length run (~100k steps).
COSINE_DECAY_STEPS = 100_000
COSINE_WARMUP_STEPS = 2_000
COSINE_FINAL_LR_FRACTION = 0.1
RECONSTRUCTION_LOSSES = ("l1", "mse")
SUPPORTED_BACKBONES = (
    "efficientnet_b0",
    "efficientnet_b1",
    "efficientnet_b2",
    "resnet18",
    "resnet34",
    "resnet50",
    "small_cnn",
)
# The names check_thresholds' message uses for the two gripper fields (to spell them as flags).
THRESHOLD_FIELDS = {"open_threshold": "gripper_open_threshold", "close_threshold": "gripper_close_threshold"}
# Backbones downsample by 32: smaller images leave an empty feature map.
MIN_IMAGE_SIDE = 32
ANNOTATION_FIELDS = ("reference_state_key", "reference_ee_pose_key", "steps_since_toggle_key")


@PreTrainedConfig.register_subclass("ghcbc")
@dataclass
class GHCBCConfig(PreTrainedConfig):
    """Configuration of GHCBC (Liang, Xie, Wang, Tan, Ma: "Constrained Behavior Cloning for Robotic
    Learning"). Defaults are the paper's Table 3; [code] marks values from the authors' code.

    Inputs and keys:
        image_keys: the cameras whose vision tokens the encoder sees (None: every image feature
            of the inputs); several cameras get a learned camera embedding each.
        history_image_key: the camera whose pooled features the HC history holds (None: the wrist
            camera ``observation.images.wrist`` if among the cameras, else the single camera).
        image_key: the earlier releases' single-camera field: set, the policy reads that camera
            alone (tokens and history); not combined with the two above (:mod:`.cameras`).
        state_key: joint pose a_t (7 joints + gripper state for the Sawyer).
        ee_pose_key: end-effector pose p_t (xyz, quaternion x y z w, gripper); None when
            ``pose_input`` does not use it.
        gripper_index: channel of the gripper in the state, the EE pose and the action (7).
        reference_state_key, reference_ee_pose_key, steps_since_toggle_key: per-frame annotations
            written by the recorder / ``lerobot-ghcbc-annotate`` (a_ref, p_ref, t − tau − 1), read
            in training only (inference computes the references online). A config.json of an
            earlier release names them ``ghcbc.*``; they are read as today's ``observation.ghcbc.*``.
        resize_shape: optional (H, W) resize of the image inside the policy (None: native size).
        action_feature_names: the dataset's action channel names, filled in by LeRobot's
            make_policy and saved in config.json, so ``lerobot-eval`` can tell an EE-pose
            checkpoint from a joint one before the first episode.

    Ablations (paper Table 2 rows 2-7; row 1 is LeRobot's ACT):
        pose_input: "joint" (a_t token), "ee" (p_t token), "joint+ee" (both raw), "gcbc"
            (f_arm = concat(Δa_t, a_t), f_ee = concat(Δp_t, p_t)).
        latent: "cvae" (ACT-style encoder over future actions, z = 0 at inference), "none",
            "hcbc_actions" (history of past actions), "hcbc_actions_images" (past actions and
            pooled past vision features: GHCBC).

    Architecture:
        vision_backbone: one of SUPPORTED_BACKBONES; "efficientnet_b0" is the paper's.
        pretrained_backbone_weights: torchvision weights name; "DEFAULT" (the paper's and LeRobot
            ACT's choice: the backbone's ImageNet weights, downloaded once into the torch hub
            cache) or e.g. "ResNet18_Weights.IMAGENET1K_V1"; None trains the trunk from scratch
            (small_cnn has no pretrained weights, so DEFAULT means None there).
            Loading a checkpoint never downloads them (model.safetensors holds the weights).
        backbone_norm: "frozen_batch_norm" (ImageNet statistics, as ACT), "group_norm" (trainable,
            for a trunk from scratch), or "auto" (the former with weights, the latter without;
            resolved when the config is built, so config.json records the concrete choice).
        dim_model, n_heads, dim_feedforward ([code] 3200), feedforward_activation, pre_norm, dropout:
            transformer sizes, as in ACT.
        n_encoder_layers, n_decoder_layers: Constrained Pose Transformer (4 / 7).
        n_latent_encoder_layers: HCBC (or CVAE) encoder layers (4).
        latent_dim: size of z (32).
        history_length: k, past steps in the HCBC encoder (20).
        chunk_size: actions per prediction (20). n_action_steps: actions executed per
            prediction when temporal ensembling is off.
        temporal_ensemble_coeff: m of Algorithm 2 (0.01 [code]); None executes plain chunks.
        latent_sample_at_inference: sample z ~ N(mu, sigma) at inference ([code], default True)
            instead of z = mu.
        latent_prior_at_inference: z = 0, the prior mean, at inference (overrides the above): a
            diagnostic; if success is unchanged, the HC latent carries nothing the policy uses.
        latent_empty_history_at_inference: z from an empty history at every step, as right after a
            toggle (a state the decoder is trained on, unlike z = 0 once the KL no longer holds z
            near the prior): a diagnostic; against the default it asks whether the history's
            content, not just the presence of a trained-looking z, changes what the policy does.

    History vision features (training cost):
        history_vision_mode: "exact" loads the k history frames and re-encodes them through the
            backbone with gradient (paper-faithful); "cached" loads only the current frame (as
            ACT does) and reads the pooled projected features of past frames (detached) from a
            per-dataset-frame cache written by every current-frame encoding; a past frame not in
            the cache yet (first epoch) is masked out of the vision history.
        feature_cache_refresh_steps: cached entries older than this many training steps are
            misses; None (default): entries never expire (each is rewritten about once per epoch).
        feature_cache_size: number of dataset frames the cache holds initially (None: taken from
            ``dataset_meta.total_frames`` at construction, else grown on demand).

    Gripper (applied to the unnormalised command):
        gripper_close_threshold, gripper_open_threshold: hysteresis for toggles (0.6 / 0.4).

    Loss and optimiser:
        reconstruction_loss: "l1" ([code], ACT) or "mse" (Algorithm 1). kl_weight: β (10).
        kl_free_nats: "free bits" per latent dimension (0: the paper's plain β KL). With β = 10 the
            HC posterior collapses to the prior within a few hundred steps (measured: no dimension
            above 0.01 nats), so the history carries nothing; a dimension's KL below this many
            nats costs nothing, which lets each dimension carry that much about the history
            while β still bounds the rest (Kingma et al. 2016).
        kl_warmup_steps: β rises linearly from 0 to ``kl_weight`` over this many training steps
            (0, the default: the full β from the first step), so the decoder can learn to read the
            latent before the KL prices it (Bowman et al. 2016). The step count is saved in the
            checkpoint and survives ``--resume``.
        optimizer_lr, optimizer_weight_decay, optimizer_lr_backbone: AdamW ([code] lr 1e-5).
        scheduler: "constant" ([code], ACT) or "cosine" (LeRobot's cosine decay with warmup over
            the run, to a tenth of the learning rate).
        freeze_backbone: False (default) trains the vision trunk with the rest; True keeps its
            weights as loaded and sends no gradient through it (its forward is all it costs), while
            the 1x1 input projection and everything after it train: the second stage of a
            two-stage recipe, started from a checkpoint with
            ``lerobot-train --policy.path=<checkpoint>/pretrained_model --policy.freeze_backbone=true``.
        ema_decay: 0 (default, [code]) or the decay in (0, 1) of an exponential moving average of
            the weights, updated after every optimiser step and used for inference (the raw
            weights keep training; a checkpoint holds both). On 400-step push_button runs it
            smoothed the curve but lagged weights still improving (docs/experiments.md).
    """

    n_obs_steps: int = 1
    chunk_size: int = 20
    n_action_steps: int = 1

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.MEAN_STD,
            "STATE": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    image_key: str | None = None
    image_keys: list[str] | None = None
    history_image_key: str | None = None
    state_key: str | None = OBS_STATE
    ee_pose_key: str | None = OBS_EE_POSE
    gripper_index: int | None = 7
    reference_state_key: str = REFERENCE_STATE
    reference_ee_pose_key: str = REFERENCE_EE_POSE
    steps_since_toggle_key: str = STEPS_SINCE_TOGGLE
    action_feature_names: list[str] | None = None
    resize_shape: tuple[int, int] | None = None

    pose_input: str = "gcbc"
    latent: str = "hcbc_actions_images"

    vision_backbone: str = "efficientnet_b0"
    pretrained_backbone_weights: str | None = "DEFAULT"
    backbone_norm: str = "auto"
    dim_model: int = 512
    n_heads: int = 8
    dim_feedforward: int = 3200
    feedforward_activation: str = "relu"
    pre_norm: bool = False
    dropout: float = 0.1
    n_encoder_layers: int = 4
    n_decoder_layers: int = 7
    n_latent_encoder_layers: int = 4
    latent_dim: int = 32
    history_length: int = 20

    temporal_ensemble_coeff: float | None = 0.01
    latent_sample_at_inference: bool = True
    latent_prior_at_inference: bool = False
    latent_empty_history_at_inference: bool = False

    history_vision_mode: str = "exact"
    feature_cache_refresh_steps: int | None = None
    feature_cache_size: int | None = None

    gripper_close_threshold: float = DEFAULT_CLOSE_THRESHOLD
    gripper_open_threshold: float = DEFAULT_OPEN_THRESHOLD

    reconstruction_loss: str = "l1"
    kl_weight: float = 10.0
    kl_free_nats: float = 0.0
    kl_warmup_steps: int = 0

    optimizer_lr: float = 1e-5
    optimizer_weight_decay: float = 1e-4
    optimizer_lr_backbone: float = 1e-5
    scheduler: str = "constant"
    freeze_backbone: bool = False
    ema_decay: float = 0.0

    @config_errors("policy", aliases=THRESHOLD_FIELDS)
    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ANNOTATION_FIELDS:  # checkpoints written before the rename name the old keys
            setattr(self, name, LEGACY_ANNOTATION_KEYS.get(getattr(self, name), getattr(self, name)))
        for name, allowed in (
            ("pose_input", POSE_INPUTS),
            ("latent", LATENTS),
            ("history_vision_mode", HISTORY_VISION_MODES),
            ("reconstruction_loss", RECONSTRUCTION_LOSSES),
            ("vision_backbone", SUPPORTED_BACKBONES),
            ("backbone_norm", BACKBONE_NORMS),
            ("scheduler", SCHEDULERS),
        ):
            value = getattr(self, name)
            if value not in allowed:
                raise ValueError(f"{name}={value!r} is not supported; use one of {allowed}.")
        if self.uses_history and self.history_length < 1:
            raise ValueError(
                f"history_length={self.history_length} with latent={self.latent!r}: the HCBC encoder "
                "needs k >= 1 past steps; set history_length >= 1 (paper: 20) or latent='cvae'/'none'."
            )
        for name in ("n_encoder_layers", "n_decoder_layers", "n_latent_encoder_layers"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)} must be >= 1 transformer layers.")
        for name, what in (("chunk_size", "actions per prediction"), ("n_action_steps", "actions executed")):
            if getattr(self, name) < 1:  # each named alone: the other one may be fine
                raise ValueError(f"{name}={getattr(self, name)} must be >= 1 {what} (paper: chunk_size=20).")
        if self.n_action_steps > self.chunk_size:
            raise ValueError(
                f"chunk_size={self.chunk_size} is smaller than n_action_steps={self.n_action_steps}: a "
                "prediction holds only chunk_size actions; raise chunk_size or lower n_action_steps."
            )
        if self.temporal_ensemble_coeff is not None and self.n_action_steps != 1:
            raise ValueError(
                f"n_action_steps={self.n_action_steps} with temporal_ensemble_coeff="
                f"{self.temporal_ensemble_coeff}: ensembling predicts every step; set n_action_steps=1 "
                "or temporal_ensemble_coeff=None for plain chunk execution."
            )
        if self.pose_input in ("ee", "joint+ee", "gcbc") and self.ee_pose_key is None:
            raise ValueError(
                f"ee_pose_key=None but pose_input={self.pose_input!r} needs the EE pose p_t; set "
                "ee_pose_key (default 'observation.ee_pose') or pose_input='joint'."
            )
        if self.pose_input in ("joint", "joint+ee", "gcbc") and self.state_key is None:
            raise ValueError(
                f"state_key=None but pose_input={self.pose_input!r} needs the joint pose a_t; set "
                "state_key (default 'observation.state') or pose_input='ee'."
            )
        if self.n_heads < 1 or self.dim_model % self.n_heads != 0 or self.dim_model % 2 != 0:
            raise ValueError(
                f"dim_model={self.dim_model} must be even and divisible by n_heads={self.n_heads}."
            )
        if self.resize_shape is not None:
            self.resize_shape = tuple(self.resize_shape)
            if len(self.resize_shape) != 2 or min(self.resize_shape) < MIN_IMAGE_SIDE:
                raise ValueError(
                    f"resize_shape={self.resize_shape} must be (H, W) with both >= {MIN_IMAGE_SIDE}, or None."
                )
        if self.feature_cache_refresh_steps is not None and self.feature_cache_refresh_steps < 1:
            raise ValueError(
                f"feature_cache_refresh_steps={self.feature_cache_refresh_steps} must be >= 1 training steps."
            )
        check_thresholds(self.gripper_close_threshold, self.gripper_open_threshold)
        check_camera_fields(self)
        if self.kl_weight < 0:  # a negative beta would reward the KL, pushing z away from the prior
            raise ValueError(
                f"kl_weight={self.kl_weight} must be >= 0 (beta; 0: no KL term, the default 10)."
            )
        if self.latent_empty_history_at_inference and not self.uses_history:
            raise ValueError(
                f"latent_empty_history_at_inference=true needs the HC latent (latent='hcbc_actions' or "
                f"'hcbc_actions_images'), got latent={self.latent!r}: drop the flag."
            )
        if self.latent_empty_history_at_inference and self.latent_prior_at_inference:
            raise ValueError(
                "latent_empty_history_at_inference=true and latent_prior_at_inference=true both set z: "
                "choose one."
            )
        if self.kl_free_nats < 0:
            raise ValueError(f"kl_free_nats={self.kl_free_nats} must be >= 0 nats per latent dimension.")
        if self.kl_warmup_steps < 0:
            raise ValueError(
                f"kl_warmup_steps={self.kl_warmup_steps} must be >= 0 training steps (0: no warm-up)."
            )
        if not 0 <= self.ema_decay < 1:
            raise ValueError(
                f"ema_decay={self.ema_decay} must be in [0, 1): 0 turns the weight average off, e.g. "
                "0.99 averages over ~100 optimiser steps."
            )
        if self.vision_backbone == "small_cnn" and self.pretrained_backbone_weights == "DEFAULT":
            self.pretrained_backbone_weights = None  # it has no pretrained weights: DEFAULT is none
        self.backbone_norm = resolve_norm(self.backbone_norm, self.pretrained_backbone_weights)
        if not self.input_features:
            # A fresh config, as lerobot-train parses it: its features will come from the dataset
            # after parsing, where an error would end in a traceback. So the dataset the command
            # line names is checked now (a no-op without one); the reading is the policy side's.
            from lerobot_ghcbc.policy.training_dataset import check_command_line_dataset

            check_command_line_dataset(self)

    # -- derived properties ------------------------------------------------------------------

    @property
    def uses_history(self) -> bool:
        """True when the latent is the HCBC encoder (past actions, maybe past frames)."""
        return self.latent in ("hcbc_actions", "hcbc_actions_images")

    @property
    def uses_history_images(self) -> bool:
        """True when the HCBC encoder also sees the pooled vision features of past frames."""
        return self.latent == "hcbc_actions_images"

    @property
    def latent_inference(self) -> str:
        """How z is drawn at inference: "prior" (z = 0), "sample" ([code]) or "mean" (z = mu)."""
        if self.latent_prior_at_inference:
            return "prior"
        return "sample" if self.latent_sample_at_inference else "mean"

    @property
    def uses_frame_window(self) -> bool:
        """True when the dataloader delivers the past frames (exact history mode)."""
        return self.uses_history_images and self.history_vision_mode == "exact"

    @property
    def n_history_steps(self) -> int:
        """k past steps in the action window (0 without the HCBC encoder)."""
        return self.history_length if self.uses_history else 0

    @property
    def uses_state(self) -> bool:
        """True when the joint pose a_t is an input."""
        return self.pose_input in ("joint", "joint+ee", "gcbc")

    @property
    def uses_ee_pose(self) -> bool:
        """True when the EE pose p_t is an input."""
        return self.pose_input in ("ee", "joint+ee", "gcbc")

    @property
    def n_vae_encoder_layers(self) -> int:
        """Alias read by ``lerobot.policies.act.modeling_act.ACTEncoder(is_vae_encoder=True)``."""
        return self.n_latent_encoder_layers

    @property
    def camera_keys(self) -> list[str]:
        """The cameras whose vision tokens the encoder sees, in token order (:mod:`.cameras`)."""
        return camera_keys(self)

    @property
    def resolved_history_image_key(self) -> str:
        """The camera whose pooled features the HC history (and the feature cache) holds."""
        return history_camera(self)

    @property
    def resolved_image_key(self) -> str:
        """The history camera (the one camera of earlier releases); kept for callers of that name."""
        return self.resolved_history_image_key

    @property
    def observation_delta_indices(self) -> list[int] | None:
        # Past frames t-k..t for the exact vision history; cached mode loads the current frame only.
        return list(range(-self.history_length, 1)) if self.uses_frame_window else None

    @property
    def action_delta_indices(self) -> list[int]:
        # Past actions u_{t-k}..u_{t-1} for the HCBC encoder, then the future chunk u_t..u_{t+c-1}.
        return list(range(-self.n_history_steps, self.chunk_size))

    @property
    def reward_delta_indices(self) -> None:
        return None

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(lr=self.optimizer_lr, weight_decay=self.optimizer_weight_decay)

    def get_scheduler_preset(self) -> CosineDecayWithWarmupSchedulerConfig | None:
        if self.scheduler == "constant":
            return None
        return CosineDecayWithWarmupSchedulerConfig(
            num_warmup_steps=COSINE_WARMUP_STEPS,
            num_decay_steps=COSINE_DECAY_STEPS,
            peak_lr=self.optimizer_lr,
            decay_lr=self.optimizer_lr * COSINE_FINAL_LR_FRACTION,
        )

    @config_errors("policy")
    def validate_features(self) -> None:
        """Check the configured keys against ``input_features`` / ``output_features``."""
        available = sorted(self.input_features)
        check_camera_features(self, MIN_IMAGE_SIDE)
        if self.action_feature is None:
            raise ValueError(f"no '{ACTION}' among output_features {sorted(self.output_features)}.")
        poses = [("state_key", self.state_key, self.uses_state or self.latent == "cvae")]
        poses.append(("ee_pose_key", self.ee_pose_key, self.uses_ee_pose))
        for field_name, key, needed in poses:
            if not needed or key is None:
                continue
            feature = self.input_features.get(key)
            if feature is None:
                raise ValueError(
                    f"{field_name}={key!r} is not among the dataset's inputs {available}; set "
                    f"--policy.{field_name} (pose_input={self.pose_input!r})."
                )
            if key in {*ANNOTATION_KEYS, *(getattr(self, name) for name in ANNOTATION_FIELDS)}:
                raise ValueError(
                    f"{field_name}={key!r} is a GHCBC annotation, not a pose; set --policy.{field_name} "
                    f"to the pose feature (default {OBS_STATE!r} / {OBS_EE_POSE!r})."
                )
            self._check_gripper_index(field_name, key, feature)
        self._check_gripper_index("action", ACTION, self.action_feature)

    def annotation_keys(self) -> list[str]:
        """The per-frame annotations this configuration trains on (recorder / annotator output)."""
        keys = [self.reference_state_key, self.reference_ee_pose_key] if self.pose_input == "gcbc" else []
        return [*keys, self.steps_since_toggle_key] if self.uses_history else keys

    @config_errors("policy")
    def check_dataset_annotations(
        self, dataset_features: dict[str, Any], *, annotation_info: dict | None, root: str | None
    ) -> None:
        """Before training: the dataset at ``root`` (its ``meta/info.json`` features and the
        segmentation its annotations record, ``meta/ghcbc_annotations.json``, or None) carries
        :meth:`annotation_keys`, segmented as this config segments inference."""
        root = root or "<dataset root>"
        legacy = sorted(set(LEGACY_ANNOTATION_KEYS) & set(dataset_features))
        if legacy and self.annotation_keys():
            raise ValueError(
                f"the dataset at {root} carries the GHCBC annotations under their earlier names {legacy}; "
                f"convert it once with `lerobot-ghcbc-annotate --root {root} --output-root {root}_ghcbc` "
                f"(it renames them to {list(ANNOTATION_KEYS)}), then train with --dataset.root={root}_ghcbc."
            )
        recorded_index = (annotation_info or {}).get("gripper_index")
        if self.annotation_keys() and recorded_index is not None and recorded_index != self.gripper_index:
            raise ValueError(
                f"gripper_index={self.gripper_index}, but the dataset at {root} was segmented on gripper "
                f"channel {recorded_index}: the policy would toggle on another channel than its training "
                f"references did; pass --policy.gripper_index={recorded_index}, or annotate the dataset it was made from "
                f"(without observation.ghcbc.*) with lerobot-ghcbc-annotate --gripper-index {self.gripper_index}."
            )
        if annotation_info is not None and self.annotation_keys():
            recorded = (
                annotation_info.get("gripper_close_threshold"),
                annotation_info.get("gripper_open_threshold"),
            )
            if recorded != (self.gripper_close_threshold, self.gripper_open_threshold):
                raise ValueError(
                    f"gripper_close_threshold={self.gripper_close_threshold}, gripper_open_threshold="
                    f"{self.gripper_open_threshold}, but the dataset at {root} was segmented at close "
                    f"{recorded[0]} / open {recorded[1]}: training segments would disagree with inference's; "
                    f"pass --policy.gripper_close_threshold={recorded[0]} --policy.gripper_open_threshold="
                    f"{recorded[1]}, or annotate the dataset it was made from (without observation.ghcbc.*) with "
                    "lerobot-ghcbc-annotate --gripper-close-threshold/"
                    "--gripper-open-threshold."
                )
        missing = [key for key in self.annotation_keys() if key not in dataset_features]
        if missing:
            raise ValueError(
                f"the dataset at {root} lacks the GHCBC annotations {missing} (pose_input={self.pose_input!r}, "
                f"latent={self.latent!r}); run `lerobot-ghcbc-annotate --root {root}` once (it writes "
                f"{root}_ghcbc), then train with --dataset.root={root}_ghcbc."
            )

    def _check_gripper_index(self, field_name: str, key: str, feature: PolicyFeature) -> None:
        if self.gripper_index is not None and not 0 <= self.gripper_index < feature.shape[-1]:
            raise ValueError(
                f"gripper_index={self.gripper_index} is out of range for {field_name} {key!r} of "
                f"dimension {feature.shape[-1]}; set --policy.gripper_index to the gripper channel."
            )

    def reference_features(self) -> dict[str, tuple[str, PolicyFeature]]:
        """Reference annotation key -> (the pose key whose statistics normalise it, that pose's
        feature): a_ref is subtracted from a_t, so both must be normalised identically."""
        pairs = {}
        for reference, pose in (
            (self.reference_state_key, self.state_key),
            (self.reference_ee_pose_key, self.ee_pose_key),
        ):
            if pose is not None and pose in self.input_features:
                pairs[reference] = (pose, self.input_features[pose])
        return pairs
