"""The PaliGemma adapter on a tiny random config (no download): image tokens -> a 16 x 16 F_low -> AHD."""

import pytest
import torch

transformers = pytest.importorskip("transformers")

from mapnav.robomap.decoder import DecoderConfig, build_decoder  # noqa: E402
from mapnav.robomap.paligemma import PaliGemmaBackbone, PaliGemmaRoboMap  # noqa: E402

IMAGE_TOKEN = 257


def tiny_paligemma():
    torch.manual_seed(0)
    cfg = transformers.PaliGemmaConfig(
        vision_config=dict(hidden_size=32, intermediate_size=64, num_hidden_layers=1, num_attention_heads=2,
                           image_size=224, patch_size=14),
        text_config=dict(hidden_size=32, intermediate_size=64, num_hidden_layers=1, num_attention_heads=2,
                         num_key_value_heads=1, head_dim=16, vocab_size=300),
        image_token_index=IMAGE_TOKEN, projection_dim=32)
    return transformers.PaliGemmaForConditionalGeneration(cfg).eval()


def test_image_tokens_become_a_16x16_grid_that_the_ahd_decodes():
    backbone = PaliGemmaBackbone(tiny_paligemma())
    ids = torch.cat([torch.full((2, 256), IMAGE_TOKEN), torch.tensor([[2, 5, 6, 7, 1], [2, 9, 8, 7, 1]])], 1)
    pixels = torch.randn(2, 3, 224, 224)
    with torch.no_grad():
        f_low = backbone(pixels, ids)
        out = backbone.model(input_ids=ids, pixel_values=pixels, attention_mask=torch.ones_like(ids),
                             output_hidden_states=True)
    assert f_low.shape == (2, 32, 16, 16)
    # row-major: grid cell (r, c) is image token r * 16 + c of the last hidden state
    assert torch.allclose(f_low[1, :, 3, 5], out.hidden_states[-1][1, 3 * 16 + 5], atol=1e-5)
    model = PaliGemmaRoboMap(backbone, build_decoder(32, DecoderConfig(name="ahd", bottleneck=16)))
    with torch.no_grad():
        assert model(pixels, ids).shape == (2, 1, 224, 224)
    # language conditioning reaches the image tokens: another prompt changes F_low
    with torch.no_grad():
        other = backbone(pixels[:1], torch.cat([torch.full((1, 256), IMAGE_TOKEN), torch.tensor([[2, 44, 45, 46, 1]])], 1))
    assert not torch.allclose(other[0], f_low[0])
