"""Decoders: shapes, AHD kernels are convex (sum to 1), and the fast AHD equals the paper's formula."""

import pytest
import torch
import torch.nn.functional as F

from mapnav.errors import MapnavError
from mapnav.robomap.decoder import DECODERS, DecoderConfig, build_decoder


@pytest.mark.parametrize("name", sorted(DECODERS))
def test_every_decoder_maps_16x16_features_to_224x224_logits(name):
    dec = build_decoder(32, DecoderConfig(name=name, bottleneck=16, cap_hidden=8))
    out = dec(torch.randn(2, 32, 16, 16))
    assert out.shape == (2, 1, 224, 224)
    assert out.abs().max() <= 15.0


def test_ahd_kernels_sum_to_one_per_output_pixel():
    dec = build_decoder(32, DecoderConfig(name="ahd", bottleneck=16))
    w = dec.kernels_full(torch.randn(2, 32, 16, 16) * 10)
    assert w.shape == (2, 9, 224, 224)
    assert torch.allclose(w.sum(dim=1), torch.ones(2, 224, 224), atol=1e-5)
    assert (w >= 0).all()


def test_fast_ahd_equals_pixelshuffle_softmax_and_unfold_upsample():
    torch.manual_seed(0)
    dec = build_decoder(32, DecoderConfig(name="ahd", bottleneck=16)).eval()
    f = torch.randn(1, 32, 16, 16)
    with torch.no_grad():
        fast = dec(f)
        # the paper's formula, computed the slow way at 224 x 224
        logits = F.pixel_shuffle(dec.akg(f), 14)  # [1, 9, 224, 224]
        w = torch.softmax(logits * 0.1, dim=1)
        m_low = dec.cap(f)
        neigh = F.unfold(m_low, 3, padding=1).view(1, 9, 16, 16)
        neigh = F.interpolate(neigh, scale_factor=14, mode="nearest")
        slow = (w * neigh).sum(dim=1, keepdim=True).clamp(-15, 15)
    assert torch.allclose(fast, slow, atol=1e-5)


def test_fast_ahd_trains_like_the_softmax_formula():
    """The forward's folded softmax gives the weights the same gradients as the plain formula."""
    torch.manual_seed(1)
    f = torch.randn(2, 32, 16, 16)
    grads = []
    for fast in (True, False):
        torch.manual_seed(2)
        dec = build_decoder(32, DecoderConfig(name="ahd", bottleneck=16))
        if fast:
            out = dec(f)
        else:
            w = dec.kernels_full(f)  # [2, 9, 224, 224], softmax over the taps
            neigh = F.interpolate(F.unfold(dec.cap(f), 3, padding=1).view(2, 9, 16, 16), scale_factor=14)
            out = (w * neigh).sum(dim=1, keepdim=True).clamp(-15, 15)
        (out ** 2).mean().backward()
        grads.append(torch.cat([p.grad.flatten() for p in dec.parameters()]))
    torch.testing.assert_close(grads[0], grads[1], atol=1e-6, rtol=1e-4)


def test_ahd_output_is_a_convex_combination_of_the_coarse_map():
    dec = build_decoder(32, DecoderConfig(name="ahd", bottleneck=16)).eval()
    f = torch.randn(1, 32, 16, 16)
    with torch.no_grad():
        m_low, out = dec.cap(f), dec(f)
    assert out.min() >= m_low.min() - 1e-5 and out.max() <= m_low.max() + 1e-5


def test_unknown_decoder_lists_valid_ones():
    with pytest.raises(MapnavError, match="valid decoders: ahd, bilinear, deconv, pixelshuffle"):
        build_decoder(32, DecoderConfig(name="carafe++"))
