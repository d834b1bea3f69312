"""GHCBC: geometrically and historically constrained behavior cloning, as a LeRobot policy.

Paper: W. Liang, J. Xie, Z. Wang, J. Tan, X. Ma, "Constrained Behavior Cloning for Robotic
Learning". Authors' code: https://github.com/Boxjod/RLBench_RPT (this implementation feeds real
past frames to the history, unlike that code's loader; see docs/policy.md).

Layout (as LeRobot's ACT): the `PreTrainedPolicy` wrapper (history buffers, select_action,
forward/loss), then the core `GHCBC` nn.Module, then helpers. The transformer layers, the 2-D
sine embedding and the temporal ensembler are LeRobot's ACT building blocks.
"""

from collections import deque
from itertools import chain
from typing import Any

import torch
import torch.nn.functional as F
from huggingface_hub import ModelCard
from lerobot.configs import NormalizationMode
from lerobot.policies.act.modeling_act import (
    ACTDecoder,
    ACTEncoder,
    ACTSinusoidalPositionEmbedding2d,
    ACTTemporalEnsembler,
    create_sinusoidal_pos_embedding,
)
from lerobot.policies.pretrained import PreTrainedPolicy
from safetensors import SafetensorError
from safetensors.torch import load_file
from torch import Tensor, nn

from lerobot_ghcbc.constants import ACTION
from lerobot_ghcbc.policy.backbones import build_backbone
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.feature_cache import VisionFeatureCache
from lerobot_ghcbc.policy.gripper import gripper_hysteresis
from lerobot_ghcbc.policy.history import HistoryBuffer, history_valid_mask
from lerobot_ghcbc.policy.pose_vectors import pose_vector, pose_vector_dim

PAPER_CARD_TEXT = (
    "This is a **GHCBC** policy: geometrically and historically constrained behavior cloning from "
    '"Constrained Behavior Cloning for Robotic Learning" (Liang, Xie, Wang, Tan, Ma; code: '
    "https://github.com/Boxjod/RLBench_RPT), implemented as a LeRobot plugin (`lerobot_policy_ghcbc`). "
    "It extends ACT with pose vectors relative to the pose at the last gripper toggle (GCBC) and a "
    "KL-regularised history encoder over past wrist-camera features and actions (HCBC)."
)

# Names of the tensors the training and inference paths build for the core model (the parity
# test compares them key by key).
ModelInputs = dict[str, Tensor | list[Tensor] | None]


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
        self.config = config
        self.image_key = config.resolved_image_key
        self.model = GHCBC(config)

        # raw gripper command = normalised * scale + offset (see _gripper_denormalisation).
        scale, offset = _gripper_denormalisation(config, dataset_stats)
        self.register_buffer("gripper_action_scale", torch.tensor(scale, dtype=torch.float32))
        self.register_buffer("gripper_action_offset", torch.tensor(offset, dtype=torch.float32))

        self.feature_cache: VisionFeatureCache | None = None
        if config.uses_history_images and config.history_vision_mode == "cached":
            size = config.feature_cache_size or getattr(dataset_meta, "total_frames", None) or 1
            self.feature_cache = VisionFeatureCache(
                config.dim_model, int(size), config.feature_cache_refresh_steps
            )
        self.training_step = 0  # counts training forwards: the cache's clock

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
        return [{"params": rest}, {"params": backbone, "lr": self.config.optimizer_lr_backbone}]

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
        return self.model(inputs)[0]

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
            action = self.temporal_ensembler.update(self.model(inputs)[0])
        else:
            if must_predict:
                chunk = self.model(inputs)[0][:, : self.config.n_action_steps]
                self._action_queue.extend(chunk.transpose(0, 1))
            action = self._action_queue.popleft()
        self._after_execution(batch, action, pooled)
        return action

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict[str, float]]:
        """Training loss (paper Algorithm 1): reconstruction over real future steps + β KL."""
        inputs = self.build_training_inputs(batch)
        actions_hat, (mu, log_sigma_x2) = self.model(inputs)
        target = inputs["future_actions"]  # (B, chunk, A)
        valid = ~inputs["future_is_pad"].unsqueeze(-1)  # (B, chunk, 1)
        if self.config.reconstruction_loss == "l1":
            error = F.l1_loss(actions_hat, target, reduction="none")
        else:
            error = F.mse_loss(actions_hat, target, reduction="none")
        reconstruction = (error * valid).sum() / (valid.sum() * error.shape[-1]).clamp_min(1)
        loss_dict = {"reconstruction_loss": reconstruction.item()}
        loss = reconstruction
        if mu is not None:
            # KL(N(mu, sigma) || N(0, I)), summed over the latent, averaged over the batch (as ACT).
            kld = (-0.5 * (1 + log_sigma_x2 - mu.pow(2) - log_sigma_x2.exp())).sum(-1).mean()
            loss_dict["kld_loss"] = kld.item()
            loss = loss + self.config.kl_weight * kld
        if "cache_hit_rate" in inputs:
            loss_dict["feature_cache_hit_rate"] = float(inputs["cache_hit_rate"])
        return loss, loss_dict

    # -- building the model inputs -----------------------------------------------------------

    def build_training_inputs(self, batch: dict[str, Tensor]) -> ModelInputs:
        """Model inputs from a (preprocessed) dataset batch with the config's delta indices.

        History slots come from the real past frames and actions of the window, masked by
        ``steps_since_toggle`` and ``*_is_pad`` (see :mod:`lerobot_ghcbc.policy.history`).
        """
        config = self.config
        self._check_annotations(batch)
        images = batch[self.image_key]
        current_image = images[:, -1] if config.uses_history_images else images  # (B, 3, H, W)
        tokens, pos, pooled = self.model.encode_frames(self._prepare_images(current_image))
        if self.feature_cache is not None and self.training:
            self.training_step += 1

        state = _current(batch.get(config.state_key), config.uses_history_images)
        ee_pose = _current(batch.get(config.ee_pose_key), config.uses_history_images)
        inputs: ModelInputs = {
            "vision_tokens": tokens,
            "vision_pos": pos,
            "gc_inputs": self._gc_inputs(
                state, ee_pose, batch.get(config.reference_state_key), batch.get(config.reference_ee_pose_key)
            ),
            "state": state,
        }
        actions, actions_is_pad = batch[ACTION], batch[f"{ACTION}_is_pad"]  # (B, S, A), (B, S)
        k = config.history_length if config.uses_history else 0
        inputs["future_actions"], inputs["future_is_pad"] = actions[:, k:], actions_is_pad[:, k:]
        if not config.uses_history:
            return inputs

        history_is_pad = actions_is_pad[:, :k]
        if config.uses_history_images:
            history_is_pad = history_is_pad | batch[f"{self.image_key}_is_pad"][:, :k]
        valid = history_valid_mask(batch[config.steps_since_toggle_key], history_is_pad, k)  # (B, k)
        inputs["history_valid"] = valid
        inputs["history_actions"] = actions[:, :k] * valid.unsqueeze(-1)  # (B, k, A)
        if config.uses_history_images:
            inputs["history_vision"] = self._history_vision(batch, images[:, :k], valid, pooled, inputs)
        return inputs

    def build_inference_inputs(self, batch: dict[str, Tensor]) -> tuple[ModelInputs, Tensor]:
        """Model inputs for the current observation from the FIFOs and references.

        Returns the inputs and the current frame's pooled vision feature (B, D). On the first
        call after ``reset()`` the references are set to the current poses.
        """
        config = self.config
        tokens, pos, pooled = self.model.encode_frames(self._prepare_images(batch[self.image_key]))
        state = _batched(batch.get(config.state_key) if config.state_key else None)
        ee_pose = _batched(batch.get(config.ee_pose_key) if config.ee_pose_key else None)
        if self._gripper_state is None:
            self._reference_state = None if state is None else state.clone()
            self._reference_ee_pose = None if ee_pose is None else ee_pose.clone()
            self._gripper_state = torch.zeros(tokens.shape[0], device=tokens.device)
        inputs: ModelInputs = {
            "vision_tokens": tokens,
            "vision_pos": pos,
            "gc_inputs": self._gc_inputs(state, ee_pose, self._reference_state, self._reference_ee_pose),
            "state": state,
        }
        if config.uses_history:
            action_dim = config.action_feature.shape[0]
            feature_dim = config.dim_model if config.uses_history_images else None
            actions, vision, valid = self.history.window(tokens.shape[0], action_dim, feature_dim, tokens)
            inputs["history_actions"], inputs["history_vision"], inputs["history_valid"] = (
                actions,
                vision,
                valid,
            )
        return inputs, pooled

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
            if self._reference_state is not None:
                current = _batched(batch[config.state_key])
                self._reference_state = torch.where(toggled[:, None], current, self._reference_state)
            if self._reference_ee_pose is not None:
                current = _batched(batch[config.ee_pose_key])
                self._reference_ee_pose = torch.where(toggled[:, None], current, self._reference_ee_pose)
        self._gripper_state = gripper_state

    def _gc_inputs(
        self,
        state: Tensor | None,
        ee_pose: Tensor | None,
        reference_state: Tensor | None,
        reference_ee_pose: Tensor | None,
    ) -> list[Tensor]:
        """Inputs of the GC tokens: [f_arm, f_ee] (gcbc), or the raw poses for the other rows."""
        pose_input, gripper_index = self.config.pose_input, self.config.gripper_index
        if pose_input == "gcbc":
            return [
                pose_vector(state, reference_state, gripper_index),  # concat(Δa_t, a_t) (B, 2Ds-1)
                pose_vector(ee_pose, reference_ee_pose, gripper_index),  # concat(Δp_t, p_t) (B, 2De-1)
            ]
        return {"joint": [state], "ee": [ee_pose], "joint+ee": [state, ee_pose]}[pose_input]

    def _history_vision(
        self,
        batch: dict[str, Tensor],
        history_images: Tensor,
        valid: Tensor,
        pooled: Tensor,
        inputs: ModelInputs,
    ) -> Tensor:
        """Pooled vision features of the valid history slots (B, k, D); zeros elsewhere.

        exact: the history frames go through the backbone with gradient. cached: features come
        from the per-frame cache; misses are encoded without gradient and written back.
        """
        batch_size, k = valid.shape
        features = pooled.new_zeros(batch_size, k, pooled.shape[-1])
        if self.feature_cache is None:
            if bool(valid.any()):
                features[valid] = self.model.encode_frames(self._prepare_images(history_images[valid]))[2]
            return features

        if "index" not in batch:
            raise ValueError("history_vision_mode='cached' needs the dataset's 'index' in the batch.")
        index = batch["index"].reshape(-1).long()  # (B,) global dataset frame index of o_t
        step = self.training_step
        if self.training:
            self.feature_cache.write(index, pooled, step)
        if not bool(valid.any()):
            inputs["cache_hit_rate"] = torch.tensor(1.0)
            return features
        frame_index = index[:, None] - torch.arange(k, 0, -1, device=index.device)  # (B, k): t-k..t-1
        cached, hit = self.feature_cache.lookup(frame_index[valid], step)
        miss = ~hit
        if bool(miss.any()):
            with torch.no_grad():
                encoded = self.model.encode_frames(self._prepare_images(history_images[valid][miss]))[2]
            cached = cached.clone()
            cached[miss] = encoded
            if self.training:
                self.feature_cache.write(frame_index[valid][miss], encoded, step)
        features[valid] = cached.to(features.dtype)
        inputs["cache_hit_rate"] = hit.float().mean()
        return features

    def _prepare_images(self, images: Tensor) -> Tensor:
        """Optional in-policy resize to ``resize_shape`` (N, 3, H, W) -> (N, 3, H', W')."""
        if self.config.resize_shape is None or tuple(images.shape[-2:]) == tuple(self.config.resize_shape):
            return images
        return F.interpolate(
            images, size=tuple(self.config.resize_shape), mode="bilinear", align_corners=False
        )

    def _check_annotations(self, batch: dict[str, Tensor]) -> None:
        config = self.config
        needed = []
        if config.pose_input == "gcbc":
            needed += [config.reference_state_key, config.reference_ee_pose_key]
        if config.uses_history:
            needed.append(config.steps_since_toggle_key)
        missing = [key for key in needed if key not in batch]
        if missing:
            raise ValueError(
                f"The training batch lacks the GHCBC annotations {missing} (pose_input={config.pose_input!r}, "
                f"latent={config.latent!r}). Annotate the dataset once with "
                "`lerobot-ghcbc-annotate --root <dataset root>` (it writes reference poses and "
                "steps since the last gripper toggle), then train again."
            )

    # -- checkpoints and Hub -----------------------------------------------------------------

    @classmethod
    def _load_as_safetensor(cls, model: "GHCBCPolicy", model_file: str, map_location: str, strict: bool):
        """Load strictly: a corrupted or foreign model.safetensors raises instead of leaving a
        half-initialised policy (LeRobot's default only logs missing keys)."""
        try:
            state_dict = load_file(model_file, device="cpu")
        except (SafetensorError, OSError) as error:
            raise ValueError(f"{model_file} is not a readable safetensors file ({error}).") from error
        try:
            model.load_state_dict(state_dict, strict=True)
        except RuntimeError as error:
            raise ValueError(
                f"{model_file} does not hold the weights of this GHCBC configuration: {error}"
            ) from error
        return model.to(map_location)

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
        self.backbone = build_backbone(config.vision_backbone, config.pretrained_backbone_weights)
        self.vision_input_proj = nn.Conv2d(self.backbone.out_channels, dim, kernel_size=1)  # 1280 -> 512
        self.vision_pos_embed = ACTSinusoidalPositionEmbedding2d(dim // 2)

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
        feature_map = self.backbone(images)  # (N, C, h, w)
        pos = self.vision_pos_embed(feature_map).to(feature_map.dtype)  # (1, D, h, w)
        tokens = self.vision_input_proj(feature_map).flatten(2).transpose(1, 2)  # (N, h w, D)
        return tokens, pos.flatten(2).transpose(1, 2), tokens.mean(dim=1)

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
            if config.uses_history_images:
                parts.append(inputs["history_vision"])  # (B, k, D) pooled past vision features
            parts.append(self.latent_action_proj(inputs["history_actions"]))  # (B, k, D)
            invalid = ~inputs["history_valid"]
            masks = [torch.zeros(batch_size, 1, dtype=torch.bool, device=device)]
            masks += [invalid] * (len(parts) - 1)
            padding = torch.cat(masks, dim=1)  # (B, S) True = padding
        latent_in = torch.cat(parts, dim=1).transpose(0, 1)  # (S, B, D)
        cls_out = self.latent_encoder(
            latent_in, pos_embed=self.latent_pos_embed.transpose(0, 1), key_padding_mask=padding
        )[0]  # (B, D)
        params = self.latent_output_proj(cls_out)
        mu, log_sigma_x2 = params[:, : config.latent_dim], params[:, config.latent_dim :]
        if self.training or config.latent_sample_at_inference:
            z = mu + (log_sigma_x2 / 2).exp() * torch.randn_like(mu)  # reparameterisation
        else:
            z = mu
        return z, mu, log_sigma_x2


def _current(pose: Tensor | None, windowed: bool) -> Tensor | None:
    """The current step of a pose that may carry the observation window (B, k+1, D) -> (B, D)."""
    if pose is None or not windowed:
        return pose
    return pose[:, -1]


def _batched(pose: Tensor | None) -> Tensor | None:
    """(D,) -> (1, D): LeRobot's AddBatchDimension step batches only ``observation.state``."""
    return pose.unsqueeze(0) if pose is not None and pose.dim() == 1 else pose


def _gripper_denormalisation(
    config: GHCBCConfig, dataset_stats: dict[str, dict[str, Any]] | None
) -> tuple[float, float]:
    """(scale, offset) with raw gripper command = normalised * scale + offset, matching LeRobot's
    UnnormalizerProcessorStep for the ACTION mode; (1, 0) without statistics (overwritten by
    from_pretrained from model.safetensors)."""
    index = config.gripper_index
    stats = (dataset_stats or {}).get(ACTION)
    mode = config.normalization_mapping.get("ACTION", NormalizationMode.IDENTITY)
    if index is None or stats is None or mode is NormalizationMode.IDENTITY:
        return 1.0, 0.0

    def channel(name: str) -> float:
        return float(torch.as_tensor(stats[name]).reshape(-1)[index])

    if mode is NormalizationMode.MEAN_STD:
        return channel("std"), channel("mean")
    low, high = {
        NormalizationMode.MIN_MAX: ("min", "max"),
        NormalizationMode.QUANTILES: ("q01", "q99"),
        NormalizationMode.QUANTILE10: ("q10", "q90"),
    }[mode]
    span = channel(high) - channel(low)
    span = span if span != 0 else 1e-8  # LeRobot substitutes eps for a zero range
    return span / 2, channel(low) + span / 2
