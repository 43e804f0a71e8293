"""Heatmap decoders: F_low [B, C, 16, 16] -> logits [B, 1, 224, 224], picked by name from `DECODERS`.

`ahd` is the paper's Adaptive Heatmap Decoder (CARAFE-style content-aware upsampling):
  CAP:  F_low -> M_low [B, 1, 16, 16] logits (coarse affordance)
  AKG:  F_low -> 1x1 bottleneck (128) -> conv -> k*k*r*r channels at 16 x 16, i.e. one k x k kernel per
        output pixel (r = 14); kernel logits * 0.1, softmax over the k*k taps
  M_hat(i, j) = sum_pq W(i, j)_pq * M_low(i' + p, j' + q),  (i', j') = (i // r, j // r);  clamp [-15, 15]
Fast form: the k x k neighbourhoods are unfolded on the 16 x 16 map (9 x 256 values), never at 224 x 224,
and broadcast against kernels laid out [B, k*k, r, r, 16, 16]; one permute makes the 224 x 224 map. This
is the same sum as pixel-shuffling the kernels and nearest-upsampling the unfolded map.

Ablation decoders with the same interface: `bilinear` (CAP + bilinear upsampling), `deconv` (transposed
convolution, one global kernel), `pixelshuffle` (r*r channels rearranged).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import torch
import torch.nn.functional as F
from torch import nn

from mapnav.errors import MapnavError

LOGIT_CLAMP = 15.0
UP_RATIO = 14  # 16 x 16 -> 224 x 224


@dataclass(frozen=True)
class DecoderConfig:
    name: str = "ahd"
    kernel_size: int = 3  # k: AKG kernel taps per side
    bottleneck: int = 128  # AKG 1x1 bottleneck channels
    encoder_kernel: int = 1  # AKG conv after the bottleneck (3 costs ~9x the FLOPs: measured in the report)
    kernel_scale: float = 0.1  # kernel logits scale before the softmax
    cap_hidden: int = 64


class CoarseAffordancePredictor(nn.Module):
    """CAP: F_low [B, C, 16, 16] -> M_low logits [B, 1, 16, 16]."""

    def __init__(self, channels: int, hidden: int) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(channels, hidden, 3, padding=1), nn.ReLU(inplace=True),
                                 nn.Conv2d(hidden, 1, 1))

    def forward(self, f_low: torch.Tensor) -> torch.Tensor:
        return self.net(f_low)


class AdaptiveHeatmapDecoder(nn.Module):
    def __init__(self, channels: int, cfg: DecoderConfig) -> None:
        super().__init__()
        k, r = cfg.kernel_size, UP_RATIO
        if k % 2 != 1 or k < 1:
            raise MapnavError(f"AHD kernel_size must be odd and positive, got {k}")
        self.k, self.r, self.scale = k, r, float(cfg.kernel_scale)
        self.cap = CoarseAffordancePredictor(channels, cfg.cap_hidden)
        self.akg = nn.Sequential(
            nn.Conv2d(channels, cfg.bottleneck, 1), nn.ReLU(inplace=True),
            nn.Conv2d(cfg.bottleneck, k * k * r * r, cfg.encoder_kernel, padding=cfg.encoder_kernel // 2))

    def _scaled_kernel_logits(self, f_low: torch.Tensor) -> torch.Tensor:
        """AKG logits * kernel_scale, [B, k*k*r*r, h*w] (channel = tap*r*r + dy*r + dx).

        Why matmuls and not the Conv2d modules themselves (whose weights they use): on CPU the 1x1
        convolution to k*k*r*r = 1764 channels takes a slow path (1.7-1.9 ms at best, 2 threads) where
        the same product as one GEMM takes ~0.5 ms; the scale is folded into the GEMM's epilogue.
        """
        reduce, expand = self.akg[0], self.akg[2]
        b, c, h, w = f_low.shape
        if expand.kernel_size != (1, 1):  # encoder_kernel > 1: a real spatial conv
            return (self.akg(f_low) * self.scale).reshape(b, -1, h * w)
        x = f_low.reshape(b, c, h * w)
        hidden = torch.relu(torch.matmul(reduce.weight.view(reduce.out_channels, c), x) + reduce.bias[:, None])
        n = expand.out_channels
        return torch.baddbmm(expand.bias.view(1, n, 1).expand(b, n, h * w),
                             expand.weight.view(1, n, -1).expand(b, n, -1), hidden, beta=self.scale, alpha=self.scale)

    def kernels(self, f_low: torch.Tensor) -> torch.Tensor:
        """Per-output-pixel kernels W [B, k*k, r, r, h, w], softmax over the k*k taps (sums to 1)."""
        b, _, h, w = f_low.shape
        logits = self._scaled_kernel_logits(f_low).view(b, self.k * self.k, self.r, self.r, h, w)
        return torch.softmax(logits, dim=1)

    def kernels_full(self, f_low: torch.Tensor) -> torch.Tensor:
        """W as [B, k*k, 224, 224] (for inspection and tests)."""
        w = self.kernels(f_low)
        b, kk, r, _, h, wd = w.shape
        return w.permute(0, 1, 4, 2, 5, 3).reshape(b, kk, h * r, wd * r)

    def forward(self, f_low: torch.Tensor) -> torch.Tensor:
        b, _, h, w = f_low.shape
        m_low = self.cap(f_low)  # [B, 1, h, w]
        k2 = self.k * self.k
        neigh = F.unfold(m_low, self.k, padding=self.k // 2).view(b, k2, 1, 1, h, w)
        # The softmax over the taps folded into the sum: sum_t e_t * M_t / sum_t e_t with
        # e = exp(logits - max over taps), in place on the fresh logits (the shift is a constant:
        # detached); the kernels are never normalised on their own (`kernels` does that for inspection).
        e = self._scaled_kernel_logits(f_low).view(b, k2, self.r, self.r, h, w)
        e = e.sub_(e.detach().amax(dim=1, keepdim=True)).exp_()  # [B, k*k, r, r, h, w]
        # sum over taps accumulated in place (no [B, k*k, r, r, h, w] product temporary)
        out = e[:, 0] * neigh[:, 0]  # [B, r, r, h, w]
        for t in range(1, k2):
            out.addcmul_(e[:, t], neigh[:, t])
        out = out.div_(e.sum(dim=1)).clamp_(-LOGIT_CLAMP, LOGIT_CLAMP)  # elementwise, so before the layout change
        return out.permute(0, 3, 1, 4, 2).reshape(b, 1, h * self.r, w * self.r)  # [B, 1, 224, 224]


class BilinearDecoder(nn.Module):
    def __init__(self, channels: int, cfg: DecoderConfig) -> None:
        super().__init__()
        self.cap = CoarseAffordancePredictor(channels, cfg.cap_hidden)

    def forward(self, f_low: torch.Tensor) -> torch.Tensor:
        h, w = f_low.shape[-2:]
        out = F.interpolate(self.cap(f_low), size=(h * UP_RATIO, w * UP_RATIO), mode="bilinear", align_corners=False)
        return out.clamp(-LOGIT_CLAMP, LOGIT_CLAMP)


class DeconvDecoder(nn.Module):
    """Transposed conv k=28, s=14, p=7: 16 -> (16 - 1) * 14 - 14 + 28 = 224."""

    def __init__(self, channels: int, cfg: DecoderConfig) -> None:
        super().__init__()
        self.reduce = nn.Sequential(nn.Conv2d(channels, cfg.cap_hidden, 3, padding=1), nn.ReLU(inplace=True))
        self.up = nn.ConvTranspose2d(cfg.cap_hidden, 1, 2 * UP_RATIO, stride=UP_RATIO, padding=UP_RATIO // 2)

    def forward(self, f_low: torch.Tensor) -> torch.Tensor:
        return self.up(self.reduce(f_low)).clamp(-LOGIT_CLAMP, LOGIT_CLAMP)


class PixelShuffleDecoder(nn.Module):
    def __init__(self, channels: int, cfg: DecoderConfig) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(channels, cfg.bottleneck, 1), nn.ReLU(inplace=True),
                                 nn.Conv2d(cfg.bottleneck, UP_RATIO * UP_RATIO, 3, padding=1))

    def forward(self, f_low: torch.Tensor) -> torch.Tensor:
        return F.pixel_shuffle(self.net(f_low), UP_RATIO).clamp(-LOGIT_CLAMP, LOGIT_CLAMP)


DECODERS: dict[str, Callable[[int, DecoderConfig], nn.Module]] = {
    "ahd": AdaptiveHeatmapDecoder,
    "bilinear": BilinearDecoder,
    "deconv": DeconvDecoder,
    "pixelshuffle": PixelShuffleDecoder,
}


def build_decoder(channels: int, cfg: DecoderConfig) -> nn.Module:
    if cfg.name not in DECODERS:
        raise MapnavError(f"unknown decoder {cfg.name!r}; valid decoders: {', '.join(sorted(DECODERS))}")
    return DECODERS[cfg.name](channels, cfg)
