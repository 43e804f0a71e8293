"""The paper's backbone: PaliGemma's language-conditioned image tokens as F_low, feeding the same AHD.

`PaliGemmaBackbone` runs image + prompt through PaliGemmaForConditionalGeneration, takes the last hidden
state at the image-token positions (256 of them for 224 px / patch 14) and reshapes them row-major into
F_low [B, D, 16, 16]. Weights come only from a local directory the user names
(`from_pretrained(path, local_files_only=True)`); nothing is downloaded. transformers is an optional
extra: `pip install mapnav[paligemma]`.
"""

from __future__ import annotations

import math
from pathlib import Path

import torch
from torch import nn

from mapnav.errors import MapnavError


def _transformers():
    try:
        import transformers
    except ModuleNotFoundError as exc:
        raise MapnavError("the PaliGemma backbone needs transformers: pip install 'mapnav[paligemma]'") from exc
    return transformers


class PaliGemmaBackbone(nn.Module):
    """(pixel_values [B, 3, 224, 224], input_ids [B, L] with the image tokens, attention_mask) -> F_low [B, D, g, g]."""

    def __init__(self, model: nn.Module, processor=None) -> None:
        super().__init__()
        self.model = model
        self.processor = processor
        cfg = model.config
        self.image_token_id = int(getattr(cfg, "image_token_id", None) or cfg.image_token_index)
        self.out_channels = int(cfg.text_config.hidden_size)

    @classmethod
    def from_local(cls, path: Path | str, dtype: torch.dtype = torch.float32) -> "PaliGemmaBackbone":
        path = Path(path)
        if not path.is_dir():
            raise MapnavError(f"PaliGemma directory not found: {path}")
        tf = _transformers()
        try:
            model = tf.PaliGemmaForConditionalGeneration.from_pretrained(str(path), local_files_only=True,
                                                                         dtype=dtype, use_safetensors=True)
            processor = tf.AutoProcessor.from_pretrained(str(path), local_files_only=True)
        except OSError as exc:
            raise MapnavError(f"cannot load PaliGemma from {path}: {exc}") from exc
        return cls(model.eval(), processor)

    def encode_prompt(self, images, prompts: list[str]) -> dict[str, torch.Tensor]:
        """uint8 images + prompts -> processor tensors (needs the processor loaded by `from_local`)."""
        if self.processor is None:
            raise MapnavError("this PaliGemma backbone has no processor; build inputs yourself")
        return dict(self.processor(text=[f"<image>{p}" for p in prompts], images=images, return_tensors="pt"))

    def forward(self, pixel_values: torch.Tensor, input_ids: torch.Tensor,
                attention_mask: torch.Tensor | None = None) -> torch.Tensor:
        if attention_mask is None:
            attention_mask = torch.ones_like(input_ids)
        out = self.model(input_ids=input_ids, pixel_values=pixel_values, attention_mask=attention_mask,
                         output_hidden_states=True, use_cache=False)
        hidden = out.hidden_states[-1]  # [B, L, D]
        is_image = input_ids == self.image_token_id  # [B, L]
        counts = is_image.sum(dim=1)
        n = int(counts[0])
        g = math.isqrt(n)
        if g * g != n or not bool((counts == n).all()):
            raise MapnavError(f"expected a square number of image tokens per sample, got {counts.tolist()}")
        tokens = hidden[is_image].view(hidden.shape[0], n, hidden.shape[-1])  # [B, g*g, D], row-major patches
        return tokens.transpose(1, 2).reshape(hidden.shape[0], -1, g, g).float()  # [B, D, g, g]


class PaliGemmaRoboMap(nn.Module):
    """PaliGemma backbone + a heatmap decoder from decoder.py: the paper's RoboMAP."""

    def __init__(self, backbone: PaliGemmaBackbone, decoder: nn.Module) -> None:
        super().__init__()
        self.backbone = backbone
        self.decoder = decoder

    def forward(self, pixel_values: torch.Tensor, input_ids: torch.Tensor,
                attention_mask: torch.Tensor | None = None) -> torch.Tensor:
        """-> logits [B, 1, 16*14, 16*14]."""
        return self.decoder(self.backbone(pixel_values, input_ids, attention_mask))
