"""Training losses on logits [B, 1, 224, 224] against target heatmaps [B, 1, 224, 224] in [0, 1], by name.

- `bce` (the paper): mean over pixels of BCE(sigmoid(logit), M*).
- `softmax_ce` (the public code): spatial-softmax cross-entropy over all 224*224 pixels against the
  target normalised to a distribution, -sum_u (M*(u) / sum M*) log softmax(logits)(u), plus a BCE term.
  An all-zero (absent) target has no distribution, so its CE is undefined: such samples get the BCE term
  only (which pushes every pixel, hence the peak, towards 0 = refuse). The BCE term (weight `bce_weight`)
  is kept for every sample so sigmoid(logits) stays a calibrated confidence; softmax CE alone is shift
  invariant and says nothing about the peak's absolute value.
- `presence_loss` (added to either with `presence_weight`, from step `presence_from` on): multiple-instance BCE on the peak, which the
  refusal decides on and the per-pixel BCE barely sees (one bright pixel of an absent target costs
  1 / 50,176 of that mean). An absent target's peak anywhere is pushed down; a present target's peak
  within its region is pushed up. Not its global peak: raising that rewards a peak in the wrong place
  (on val, peak-in-region fell from 0.61 to 0.30 that way, while refusal rose from 0.71 to 0.98).
"""

from __future__ import annotations

from typing import Callable

import torch
import torch.nn.functional as F

from mapnav.errors import MapnavError


def bce_loss(logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    return F.binary_cross_entropy_with_logits(logits.float(), target.float())


def softmax_ce_loss(logits: torch.Tensor, target: torch.Tensor, bce_weight: float = 1.0) -> torch.Tensor:
    b = logits.shape[0]
    flat_logits = logits.float().reshape(b, -1)  # [B, H*W]
    flat_target = target.float().reshape(b, -1)
    mass = flat_target.sum(dim=1)  # [B]
    present = mass > 1e-6
    bce = F.binary_cross_entropy_with_logits(flat_logits, flat_target, reduction="none").mean(dim=1)  # [B]
    loss = bce_weight * bce
    if present.any():
        dist = flat_target[present] / mass[present, None]
        ce = -(dist * F.log_softmax(flat_logits[present], dim=1)).sum(dim=1)
        loss = loss + torch.zeros_like(loss).masked_scatter(present, ce)
    return loss.mean()


def target_present(target: torch.Tensor) -> torch.Tensor:
    """bool [B]: whether each target heatmap [B, 1, H, W] marks a region (False: the target is absent)."""
    return (target.float().flatten(1) > 1e-6).any(dim=1)


def presence_head_loss(presence: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """BCE of the presence head's logit [B] against whether the target is in the image."""
    return F.binary_cross_entropy_with_logits(presence.float(), target_present(target).float())


def presence_loss(logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    b = logits.shape[0]
    flat_logits = logits.float().reshape(b, -1)
    region = target.float().reshape(b, -1) > 1e-6  # [B, H*W]
    present = target_present(target)  # [B]
    # the peak within the region for a present target, anywhere for an absent one
    peak = torch.where(region | ~present[:, None], flat_logits, torch.finfo(flat_logits.dtype).min).amax(dim=1)
    return F.binary_cross_entropy_with_logits(peak, present.float())


LOSSES: dict[str, Callable[[torch.Tensor, torch.Tensor], torch.Tensor]] = {
    "bce": bce_loss,
    "softmax_ce": softmax_ce_loss,
}


def get_loss(name: str) -> Callable[[torch.Tensor, torch.Tensor], torch.Tensor]:
    if name not in LOSSES:
        raise MapnavError(f"unknown loss {name!r}; valid losses: {', '.join(sorted(LOSSES))}")
    return LOSSES[name]
