"""GHCBC: geometrically and historically constrained behavior cloning, as a LeRobot policy.

Paper: W. Liang, J. Xie, Z. Wang, J. Tan, X. Ma, "Constrained Behavior Cloning for Robotic
Learning". Authors' code: https://github.com/Boxjod/RLBench_RPT (this implementation feeds real
past frames to the history, unlike that code's loader; see docs/policy.md).

Layout (as LeRobot's ACT): the `PreTrainedPolicy` wrapper (history buffers, select_action,
forward/loss), then the core `GHCBC` nn.Module. Input assembly (dataset windows, FIFOs, the
feature cache) lives in :mod:`lerobot_ghcbc.policy.inputs`. The transformer layers, the 2-D sine
embedding and the temporal ensembler are LeRobot's ACT building blocks.
"""

from collections import deque
from itertools import chain
from pathlib import Path
from typing import Any

import torch
import torch.nn.functional as F
from huggingface_hub import ModelCard
from lerobot.policies.act.modeling_act import (
    ACTDecoder,
    ACTEncoder,
    ACTSinusoidalPositionEmbedding2d,
    ACTTemporalEnsembler,
    create_sinusoidal_pos_embedding,
)
from lerobot.policies.pretrained import PreTrainedPolicy
from safetensors import SafetensorError
from torch import Tensor, nn
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from lerobot_ghcbc.policy.backbones import build_backbone, weights_from_checkpoint
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.feature_cache import VisionFeatureCache
from lerobot_ghcbc.policy.gripper import gripper_hysteresis
from lerobot_ghcbc.policy.history import HistoryBuffer
from lerobot_ghcbc.policy.inputs import ModelInputs, current_poses, inference_inputs, training_inputs
from lerobot_ghcbc.policy.latent_encoder import cls_output
from lerobot_ghcbc.policy.normalization import gripper_denormalisation
from lerobot_ghcbc.policy.pose_vectors import pose_vector_dim
from lerobot_ghcbc.policy.processor_ghcbc import legacy_steps  # noqa: F401  (loads old checkpoints' pipelines)
from lerobot_ghcbc.policy.training_dataset import check_training_dataset

PAPER_CARD_TEXT = (
    "This is a **GHCBC** policy: geometrically and historically constrained behavior cloning from "
    '"Constrained Behavior Cloning for Robotic Learning" (Liang, Xie, Wang, Tan, Ma; code: '
    "https://github.com/Boxjod/RLBench_RPT), implemented as a LeRobot plugin (`lerobot_policy_ghcbc`). "
    "It extends ACT with pose vectors relative to the pose at the last gripper toggle (GCBC) and a "
    "KL-regularised history encoder over past wrist-camera features and actions (HCBC)."
)
# A latent dimension whose batch-mean KL to the prior is below this (nats) carries ~nothing.
ACTIVE_LATENT_KL = 0.01


class GHCBCPolicy(PreTrainedPolicy):
    """GHCBC policy (Liang et al., "Constrained Behavior Cloning for Robotic Learning").

    Inference (paper Algorithm 2): the current frame is encoded once; the HC token comes from FIFOs
    of past pooled vision features and executed actions, the GC tokens from the current poses and
    the references a_ref, p_ref; the predicted chunks are temporally ensembled; after executing
    u_t, a gripper toggle clears the FIFOs and moves the references to the current poses.
    """

    config_class = GHCBCConfig
    name = "ghcbc"

    def __init__(
        self,
        config: GHCBCConfig,
        dataset_stats: dict[str, dict[str, Any]] | None = None,
        dataset_meta: Any | None = None,
        **kwargs: Any,
    ) -> None:
        """
        Args:
            config: the policy configuration (features filled in).
            dataset_stats: dataset statistics; the action normalisation of the gripper channel is
                kept in a persistent buffer so thresholds apply to the unnormalised command.
            dataset_meta: LeRobotDatasetMetadata; sizes the feature cache (``total_frames``).
        """
        if not isinstance(config, GHCBCConfig):
            raise TypeError(
                f"This checkpoint is a {getattr(config, 'type', type(config).__name__)!r} policy, not "
                "'ghcbc'; load it with its own policy class (e.g. --policy.path with that type)."
            )
        super().__init__(config)
        config.validate_features()
        if getattr(dataset_meta, "features", None) is not None:  # training: fail before the first step
            check_training_dataset(config, dataset_meta.features, getattr(dataset_meta, "root", None))
        self.config = config
        self.model = GHCBC(config)
        # The weight average for inference (config.ema_decay), torch's own; updated by update().
        self.ema_model: AveragedModel | None = None
        if config.ema_decay > 0:
            self.ema_model = AveragedModel(
                self.model, multi_avg_fn=get_ema_multi_avg_fn(config.ema_decay), use_buffers=True
            )
            self.ema_model.requires_grad_(False)
            self.ema_model.module.config = config  # one config: inference flags set later reach both

        # raw gripper command = normalised * scale + offset (see policy/normalization.py).
        scale, offset = gripper_denormalisation(config, dataset_stats)
        self.register_buffer("gripper_action_scale", torch.tensor(scale, dtype=torch.float32))
        self.register_buffer("gripper_action_offset", torch.tensor(offset, dtype=torch.float32))

        self.feature_cache: VisionFeatureCache | None = None
        if config.uses_history_images and config.history_vision_mode == "cached":
            size = config.feature_cache_size or getattr(dataset_meta, "total_frames", None) or 1
            self.feature_cache = VisionFeatureCache(
                config.dim_model, int(size), config.feature_cache_refresh_steps
            )
        self.training_step = 0  # counts training forwards: the cache's clock
        if config.kl_warmup_steps > 0:
            # β's warm-up clock: a persistent buffer, so it is saved with the weights and --resume
            # goes on where it stopped; absent without a warm-up, so older checkpoints load as they were.
            self.register_buffer("kl_warmup_step", torch.zeros((), dtype=torch.long))

        if config.temporal_ensemble_coeff is not None:
            self.temporal_ensembler = ACTTemporalEnsembler(config.temporal_ensemble_coeff, config.chunk_size)
        self.history = HistoryBuffer(config.history_length)
        self.reset()

    # -- LeRobot interface -------------------------------------------------------------------

    def get_optim_params(self) -> list[dict]:
        backbone = [
            p for n, p in self.named_parameters() if n.startswith("model.backbone") and p.requires_grad
        ]
        rest = [
            p for n, p in self.named_parameters() if not n.startswith("model.backbone") and p.requires_grad
        ]
        if not backbone:  # freeze_backbone: no group of its own rather than an empty one
            return [{"params": rest}]
        return [{"params": rest}, {"params": backbone, "lr": self.config.optimizer_lr_backbone}]

    def update(self) -> None:
        """After each optimiser step (LeRobot's train loop calls it): one step of the weight average."""
        if self.ema_model is not None:
            self.ema_model.update_parameters(self.model)

    @property
    def inference_model(self) -> "GHCBC":
        """The network that acts: the weight average when config.ema_decay > 0, else the weights."""
        return self.model if self.ema_model is None else self.ema_model.module

    def reset(self) -> None:
        """Episode start: empty FIFOs, references taken from the next observation, g_ref = 0."""
        if self.config.temporal_ensemble_coeff is not None:
            self.temporal_ensembler.reset()
        self._action_queue: deque[Tensor] = deque(maxlen=self.config.n_action_steps)
        self.history.reset()
        self._reference_state: Tensor | None = None  # a_ref (B, Ds), normalised
        self._reference_ee_pose: Tensor | None = None  # p_ref (B, De), normalised
        self._gripper_state: Tensor | None = None  # g_ref (B,)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """Chunk (B, chunk_size, A) for the current observation and history (FIFOs unchanged)."""
        self.eval()
        inputs, _ = self.build_inference_inputs(batch)
        return self.inference_model(inputs)[0]

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs: Any) -> Tensor:
        """The normalised action u_t (B, A) to execute now; updates FIFOs, references, ensembler."""
        self.eval()
        ensembling = self.config.temporal_ensemble_coeff is not None
        must_predict = ensembling or len(self._action_queue) == 0
        pooled = None
        if must_predict or self.config.uses_history_images:
            inputs, pooled = self.build_inference_inputs(batch)
        if ensembling:
            action = self.temporal_ensembler.update(self.inference_model(inputs)[0])
        else:
            if must_predict:
                chunk = self.inference_model(inputs)[0][:, : self.config.n_action_steps]
                self._action_queue.extend(chunk.transpose(0, 1))
            action = self._action_queue.popleft()
        self._after_execution(batch, action, pooled)
        return action

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict[str, float]]:
        """Training loss (paper Algorithm 1): reconstruction over real future steps + β KL."""
        inputs, loss_dict = self._training_inputs(batch)
        actions_hat, (mu, log_sigma_x2) = self.model(inputs)
        target = inputs["future_actions"]  # (B, chunk, A)
        valid = ~inputs["future_is_pad"].unsqueeze(-1)  # (B, chunk, 1)
        if self.config.reconstruction_loss == "l1":
            error = F.l1_loss(actions_hat, target, reduction="none")
        else:
            error = F.mse_loss(actions_hat, target, reduction="none")
        reconstruction = (error * valid).sum() / (valid.sum() * error.shape[-1]).clamp_min(1)
        loss_dict["reconstruction_loss"] = reconstruction.item()
        loss = reconstruction
        if mu is not None:
            # KL(N(mu, sigma) || N(0, I)) per latent dimension, averaged over the batch; summed
            # over the latent as ACT does. A dimension near 0 nats carries nothing about its input.
            kld_per_dim = (-0.5 * (1 + log_sigma_x2 - mu.pow(2) - log_sigma_x2.exp())).mean(0)
            kld = kld_per_dim.sum()
            loss_dict["kld_loss"] = kld.item()
            loss_dict["kld_active_dims"] = int((kld_per_dim > ACTIVE_LATENT_KL).sum())
            if self.config.kl_free_nats > 0:  # free bits: no pressure below the allowance
                kld = kld_per_dim.clamp_min(self.config.kl_free_nats).sum()
            beta = self.kl_weight_now()
            loss_dict["kl_weight"] = beta
            loss = loss + beta * kld
            if self.training and self.config.kl_warmup_steps > 0:
                self.kl_warmup_step += 1
        return loss, loss_dict

    def kl_weight_now(self) -> float:
        """β for this training step: ``kl_weight``, ramped linearly from 0 over ``kl_warmup_steps``."""
        if self.config.kl_warmup_steps <= 0:
            return self.config.kl_weight
        return self.config.kl_weight * min(1.0, int(self.kl_warmup_step) / self.config.kl_warmup_steps)

    # -- building the model inputs (policy/inputs.py) ----------------------------------------

    def _training_inputs(self, batch: dict[str, Tensor]) -> tuple[ModelInputs, dict[str, float]]:
        """Training inputs; advances the feature cache's clock on a training forward."""
        writes = self.feature_cache is not None and self.training
        if writes:
            self.training_step += 1
        return training_inputs(self.config, self.model, batch, self.feature_cache, self.training_step, writes)

    def build_training_inputs(self, batch: dict[str, Tensor]) -> ModelInputs:
        """Model inputs from a (preprocessed) dataset batch with the config's delta indices."""
        return self._training_inputs(batch)[0]

    def build_inference_inputs(self, batch: dict[str, Tensor]) -> tuple[ModelInputs, Tensor]:
        """Model inputs for the current observation from the FIFOs and references, and the
        current frame's pooled feature (B, D). The first call after ``reset()`` sets the
        references to the current poses."""
        if self._gripper_state is None:
            state, ee_pose = current_poses(self.config, batch)
            self._reference_state = None if state is None else state.clone()
            self._reference_ee_pose = None if ee_pose is None else ee_pose.clone()
            some_pose = state if state is not None else ee_pose
            self._gripper_state = torch.zeros(some_pose.shape[0], device=some_pose.device)
        references = (self._reference_state, self._reference_ee_pose)
        return inference_inputs(self.config, self.inference_model, batch, references, self.history)

    def _after_execution(self, batch: dict[str, Tensor], action: Tensor, pooled: Tensor | None) -> None:
        """Algorithm 2 steps 4-5: push u_t and this frame's feature, then apply a gripper toggle."""
        config = self.config
        if config.uses_history:
            self.history.push(action, pooled if config.uses_history_images else None)
        if config.gripper_index is None:
            return
        command = action[:, config.gripper_index] * self.gripper_action_scale + self.gripper_action_offset
        gripper_state = gripper_hysteresis(
            command, self._gripper_state, config.gripper_close_threshold, config.gripper_open_threshold
        )
        toggled = gripper_state != self._gripper_state  # (B,)
        if bool(toggled.any()):
            self.history.clear(toggled)
            state, ee_pose = current_poses(config, batch)
            if self._reference_state is not None:
                self._reference_state = torch.where(toggled[:, None], state, self._reference_state)
            if self._reference_ee_pose is not None:
                self._reference_ee_pose = torch.where(toggled[:, None], ee_pose, self._reference_ee_pose)
        self._gripper_state = gripper_state

    # -- checkpoints and Hub -----------------------------------------------------------------

    @classmethod
    def from_pretrained(cls, pretrained_name_or_path: str | Path, *, strict: bool = True, **kwargs: Any):
        """LeRobot's loader, strict by default (a foreign or truncated model.safetensors raises
        instead of leaving a half-initialised policy), and without downloading backbone weights
        that model.safetensors holds anyway."""
        try:
            with weights_from_checkpoint():
                return super().from_pretrained(pretrained_name_or_path, strict=strict, **kwargs)
        except SafetensorError as error:
            raise ValueError(
                f"{pretrained_name_or_path}: model.safetensors is not a readable safetensors file ({error})."
            ) from error
        except RuntimeError as error:
            if "state_dict" not in str(error):
                raise
            raise ValueError(
                f"{pretrained_name_or_path}: model.safetensors does not hold the weights of this GHCBC "
                f"configuration: {error}"
            ) from error

    def generate_model_card(self, *args: Any, **kwargs: Any) -> ModelCard:
        """LeRobot's model card with a paragraph naming the GHCBC paper."""
        card = super().generate_model_card(*args, **kwargs)
        card.text = f"\n{PAPER_CARD_TEXT}\n\n{card.text}"
        return card


class GHCBC(nn.Module):
    """The core network: backbone -> vision tokens; GC tokens; HC (or CVAE) latent token;
    Constrained Pose Transformer (encoder over [latent, GC arm, GC EE, vision tokens]; decoder with
    ``chunk_size`` learned queries) -> chunk of actions.

    The encoder/decoder layers are LeRobot's ACT layers: same post-norm blocks, here with 7
    decoder layers (LeRobot's ACTDecoder runs every layer, unlike the original ACT code).
    """

    def __init__(self, config: GHCBCConfig) -> None:
        super().__init__()
        self.config = config
        dim = config.dim_model
        action_dim = config.action_feature.shape[0]
        self.backbone = build_backbone(
            config.vision_backbone, config.pretrained_backbone_weights, config.backbone_norm
        )
        if config.freeze_backbone:
            self.backbone.requires_grad_(False)
        self.vision_input_proj = nn.Conv2d(self.backbone.out_channels, dim, kernel_size=1)  # 1280 -> 512
        self.vision_pos_embed = ACTSinusoidalPositionEmbedding2d(dim // 2)
        self._pos_cache: Tensor | None = None
        self._pos_cache_key: tuple | None = None
        # Several cameras: a learned embedding per camera on top of the shared 2-D sine embedding
        # (one camera has none, so single-camera checkpoints keep their exact state dict).
        n_cameras = len(config.camera_keys)
        self.vision_camera_embed = nn.Embedding(n_cameras, dim) if n_cameras > 1 else None
        self.history_camera = (
            config.camera_keys.index(config.resolved_history_image_key) if config.uses_history_images else 0
        )

        # GC tokens: one linear layer per pose token (15 -> 512 for f_arm and f_ee).
        self.gc_input_projs = nn.ModuleList(nn.Linear(width, dim) for width in self._gc_widths(config))

        self.latent_encoder: ACTEncoder | None = None
        if config.latent != "none":
            # HCBC encoder over [CLS, k vision features, k actions], or ACT's CVAE encoder over
            # [CLS, a_t, future actions]; both end in the 32-d KL latent.
            self.latent_encoder = ACTEncoder(config, is_vae_encoder=True)
            self.latent_cls_embed = nn.Embedding(1, dim)
            self.latent_action_proj = nn.Linear(action_dim, dim)  # k x 8 -> k x 512
            self.latent_output_proj = nn.Linear(dim, 2 * config.latent_dim)  # -> mu, 2 log sigma
            self.latent_input_proj = nn.Linear(config.latent_dim, dim)  # z -> HC token
            if config.latent == "cvae":
                self.cvae_state_proj = (
                    nn.Linear(config.input_features[config.state_key].shape[0], dim)
                    if self._cvae_uses_state(config)
                    else None
                )
                n_latent_tokens = 1 + int(self.cvae_state_proj is not None) + config.chunk_size
            else:
                n_latent_tokens = 1 + config.history_length * (2 if config.uses_history_images else 1)
            self.register_buffer(
                "latent_pos_embed",
                create_sinusoidal_pos_embedding(n_latent_tokens, dim).unsqueeze(0),  # (1, S, D)
                persistent=False,
            )

        self.encoder = ACTEncoder(config)
        self.decoder = ACTDecoder(config)
        n_1d_tokens = int(config.latent != "none") + len(self.gc_input_projs)
        self.encoder_1d_pos_embed = nn.Embedding(n_1d_tokens, dim)
        self.decoder_pos_embed = nn.Embedding(config.chunk_size, dim)
        self.action_head = nn.Linear(dim, action_dim)
        for p in chain(self.encoder.parameters(), self.decoder.parameters()):
            if p.dim() > 1:
                nn.init.xavier_uniform_(p)  # as ACT / DETR

    @staticmethod
    def _gc_widths(config: GHCBCConfig) -> list[int]:
        state_dim = config.input_features[config.state_key].shape[0] if config.uses_state else 0
        ee_dim = config.input_features[config.ee_pose_key].shape[0] if config.uses_ee_pose else 0
        if config.pose_input == "gcbc":
            return [
                pose_vector_dim(state_dim, config.gripper_index),
                pose_vector_dim(ee_dim, config.gripper_index),
            ]
        return {"joint": [state_dim], "ee": [ee_dim], "joint+ee": [state_dim, ee_dim]}[config.pose_input]

    @staticmethod
    def _cvae_uses_state(config: GHCBCConfig) -> bool:
        return config.state_key is not None and config.state_key in config.input_features

    def encode_frames(self, images: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """Frames (N, 3, H, W) -> vision tokens (N, h w, D), their 2-D sine embedding (1, h w, D)
        and the pooled feature (N, D) = mean over the h w tokens (the history's per-frame vector)."""
        # A frozen trunk builds no graph: its backward, about 2/3 of its cost, is never run.
        with torch.set_grad_enabled(torch.is_grad_enabled() and not self.config.freeze_backbone):
            feature_map = self.backbone(images)  # (N, C, h, w)
        tokens = self.vision_input_proj(feature_map).flatten(2).transpose(1, 2)  # (N, h w, D)
        return tokens, self._vision_pos(feature_map), tokens.mean(dim=1)

    def encode_cameras(self, images: list[Tensor]) -> tuple[Tensor, Tensor, Tensor]:
        """One frame per camera (``config.camera_keys`` order), each (B, 3, H, W) -> the vision
        tokens of all cameras (B, sum h w, D), their embedding (1, sum h w, D) and the pooled
        feature (B, D) of the history camera. Camera i's embedding is the sine embedding plus
        ``vision_camera_embed[i]``; the cameras may differ in size."""
        if self.vision_camera_embed is None:
            return self.encode_frames(images[0])
        tokens, positions, pooled = [], [], None
        for i, image in enumerate(images):
            camera_tokens, pos, camera_pooled = self.encode_frames(image)
            tokens.append(camera_tokens)
            positions.append(pos + self.vision_camera_embed.weight[i].to(pos.dtype))
            if i == self.history_camera:
                pooled = camera_pooled
        return torch.cat(tokens, dim=1), torch.cat(positions, dim=1), pooled

    def _vision_pos(self, feature_map: Tensor) -> Tensor:
        """The 2-D sine embedding (1, h w, D); it depends only on (h, w), so it is computed once
        per size instead of every step (its sin/cos were ~2 % of select_action)."""
        key = (*feature_map.shape[-2:], feature_map.dtype, feature_map.device)
        if self._pos_cache_key != key:
            pos = self.vision_pos_embed(feature_map[:1]).to(feature_map.dtype)  # (1, D, h, w)
            self._pos_cache, self._pos_cache_key = pos.flatten(2).transpose(1, 2), key
        return self._pos_cache

    def forward(self, inputs: ModelInputs) -> tuple[Tensor, tuple[Tensor | None, Tensor | None]]:
        """Chunk (B, chunk_size, A) and the latent's (mu, 2 log sigma) (B, latent_dim) or Nones."""
        tokens = inputs["vision_tokens"]
        batch_size = tokens.shape[0]
        mu = log_sigma_x2 = None
        encoder_tokens = [proj(x) for proj, x in zip(self.gc_input_projs, inputs["gc_inputs"], strict=True)]
        if self.latent_encoder is not None:
            z, mu, log_sigma_x2 = self._latent(inputs, batch_size)
            encoder_tokens.insert(0, self.latent_input_proj(z))
        one_d = torch.stack(encoder_tokens, dim=1)  # (B, n_1d, D)
        encoder_in = torch.cat([one_d, tokens], dim=1).transpose(0, 1)  # (S, B, D)
        pos = torch.cat([self.encoder_1d_pos_embed.weight.unsqueeze(0), inputs["vision_pos"]], dim=1)
        pos = pos.transpose(0, 1)  # (S, 1, D)
        encoder_out = self.encoder(encoder_in, pos_embed=pos)
        decoder_in = torch.zeros(
            self.config.chunk_size, batch_size, self.config.dim_model, dtype=pos.dtype, device=pos.device
        )
        decoder_out = self.decoder(
            decoder_in,
            encoder_out,
            encoder_pos_embed=pos,
            decoder_pos_embed=self.decoder_pos_embed.weight.unsqueeze(1),
        )
        return self.action_head(decoder_out.transpose(0, 1)), (mu, log_sigma_x2)

    def _latent(self, inputs: ModelInputs, batch_size: int) -> tuple[Tensor, Tensor | None, Tensor | None]:
        """z (B, latent_dim): HCBC from the history; CVAE from future actions (training only)."""
        config = self.config
        device = inputs["vision_tokens"].device
        cls = self.latent_cls_embed.weight.expand(batch_size, -1).unsqueeze(1)  # (B, 1, D)
        if config.latent == "cvae":
            if not (self.training and inputs.get("future_actions") is not None):
                return torch.zeros(batch_size, config.latent_dim, device=device), None, None  # ACT: z = 0
            parts = [cls]
            if self.cvae_state_proj is not None:
                parts.append(self.cvae_state_proj(inputs["state"]).unsqueeze(1))
            parts.append(self.latent_action_proj(inputs["future_actions"]))
            keep = torch.zeros(batch_size, len(parts) - 1, dtype=torch.bool, device=device)
            padding = torch.cat([keep, inputs["future_is_pad"]], dim=1)
        else:
            parts = [cls]
            masks = [torch.zeros(batch_size, 1, dtype=torch.bool, device=device)]
            if config.uses_history_images:
                parts.append(inputs["history_vision"])  # (B, k, D) pooled past vision features
                masks.append(~inputs["history_vision_valid"])  # also masks cache misses
            parts.append(self.latent_action_proj(inputs["history_actions"]))  # (B, k, D)
            masks.append(~inputs["history_valid"])
            padding = torch.cat(masks, dim=1)  # (B, S) True = padding
            if config.latent_empty_history_at_inference and not self.training:
                padding = padding.clone()
                padding[:, 1:] = True  # only the CLS token: z as right after a toggle (a diagnostic)
        latent_in = torch.cat(parts, dim=1).transpose(0, 1)  # (S, B, D)
        pos = self.latent_pos_embed.transpose(0, 1)  # (S, 1, D)
        # Tokens that are padding for every sample cannot be attended to: dropping them leaves the
        # CLS output unchanged (each token keeps its own position embedding) and spares most of the
        # encoder right after a toggle, when the history is short.
        keep = ~padding.all(dim=0)  # (S,)
        if not bool(keep.all()):
            latent_in, pos, padding = latent_in[keep], pos[keep], padding[:, keep]
        cls_out = cls_output(self.latent_encoder, latent_in, pos, padding)  # (B, D)
        params = self.latent_output_proj(cls_out)
        mu, log_sigma_x2 = params[:, : config.latent_dim], params[:, config.latent_dim :]
        if self.training or config.latent_inference == "sample":
            z = mu + (log_sigma_x2 / 2).exp() * torch.randn_like(mu)  # reparameterisation
        elif config.latent_inference == "prior":
            z = torch.zeros_like(mu)  # diagnostic: the HC token without any history information
        else:
            z = mu
        return z, mu, log_sigma_x2
