"""RoboMapModel: forward shape, a few training steps lower the loss, checkpoint round trip and rejection."""

import json

import numpy as np
import pytest
import torch

from mapnav.errors import MapnavError
from mapnav.robomap.backbone import BackboneConfig
from mapnav.robomap.decoder import DecoderConfig
from mapnav.robomap.losses import get_loss, presence_loss
from mapnav.robomap.model import ModelConfig, build_model, fold_batch_norms, load_model, save_model

TINY = ModelConfig(backbone=BackboneConfig(stem_channels=16, channels=32, blocks=1, fusion="film_attention"),
                   decoder=DecoderConfig(bottleneck=16, cap_hidden=16))


def _batch():
    """Two instructions, two squares: the text must pick the square (left vs right)."""
    g = torch.Generator().manual_seed(0)
    img = torch.zeros(4, 3, 224, 224)
    img[:, 0, 90:130, 20:60] = 1.0  # red square on the left
    img[:, 2, 90:130, 160:200] = 1.0  # blue square on the right
    text = torch.randn(2, 384, generator=g)
    text = (text / text.norm(dim=1, keepdim=True))[torch.tensor([0, 1, 0, 1])]
    target = torch.zeros(4, 1, 224, 224)
    target[0::2, 0, 90:130, 20:60] = 1.0
    target[1::2, 0, 90:130, 160:200] = 1.0
    return img, text, target


# floor: the loss of a perfect prediction (softmax CE of a uniform 40x40 target = its entropy, log 1600)
@pytest.mark.parametrize("loss_name,floor", [("bce", 0.0), ("softmax_ce", float(np.log(1600)))])
def test_a_few_training_steps_lower_the_loss(loss_name, floor):
    torch.manual_seed(0)
    model = build_model(TINY).train()
    img, text, target = _batch()
    loss_fn = get_loss(loss_name)
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3, weight_decay=0.1)
    losses = []
    for _ in range(12):
        loss = loss_fn(model(img, text), target)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    assert losses[-1] - floor < 0.7 * (losses[0] - floor)


def test_softmax_ce_handles_absent_targets_with_bce():
    logits = torch.full((2, 1, 224, 224), -3.0)
    target = torch.zeros(2, 1, 224, 224)
    loss = get_loss("softmax_ce")(logits, target)
    assert torch.isfinite(loss)
    assert float(loss) == pytest.approx(float(get_loss("bce")(logits, target)), rel=1e-5)


def test_presence_loss_judges_the_peak_alone():
    """One bright pixel: nearly free under the per-pixel BCE of an absent target, not under the presence
    term; a present target costs little when the bright pixel is in its region, a lot when it is not."""
    logits = torch.full((2, 1, 224, 224), -8.0)
    logits[:, 0, 100, 100] = 6.0
    target = torch.zeros(2, 1, 224, 224)
    target[1, 0, 90:110, 90:110] = 1.0
    absent, present = presence_loss(logits[:1], target[:1]), presence_loss(logits[1:], target[1:])
    assert float(get_loss("bce")(logits[:1], target[:1])) < 0.001
    assert float(absent) == pytest.approx(6.0, abs=0.01)  # -log(1 - sigmoid(6))
    assert float(present) == pytest.approx(0.0025, abs=0.001)  # -log(sigmoid(6))
    elsewhere = torch.zeros(1, 1, 224, 224)
    elsewhere[0, 0, 150:170, 150:170] = 1.0  # the bright pixel lies outside this region
    assert float(presence_loss(logits[1:], elsewhere)) == pytest.approx(8.0, abs=0.01)  # -log(sigmoid(-8))
    both = presence_loss(logits, target)  # the batch mean
    assert float(both) == pytest.approx((float(absent) + float(present)) / 2, rel=1e-5)


def test_folding_the_batch_norms_keeps_the_heatmaps():
    torch.manual_seed(0)
    model = build_model(TINY).eval()
    for m in model.modules():  # batch statistics and affines away from the identity, as after training
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5), m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5), m.bias.data.uniform_(-0.2, 0.2)
    img, text, _ = _batch()
    with torch.no_grad():
        ref = model.heatmap(model(img, text))
        folded = fold_batch_norms(model)
        out = folded.heatmap(folded(img, text))
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in folded.modules())
    assert torch.allclose(out, ref, atol=1e-5)


def test_the_presence_head_sets_the_peak_and_leaves_the_heatmap_path_alone(tmp_path):
    from dataclasses import replace

    torch.manual_seed(0)
    plain = build_model(TINY)
    torch.manual_seed(0)
    headed = build_model(replace(TINY, presence_head=True))
    shared = plain.state_dict()
    assert all(torch.equal(v, headed.state_dict()[k]) for k, v in shared.items())  # the same draw, plus the head
    assert {k for k in headed.state_dict() if k not in shared} == {k for k in headed.state_dict() if k.startswith("presence.")}
    img, text, target = _batch()
    headed.eval()
    with torch.no_grad():
        raw, presence = headed.logits_and_presence(img, text)
        shifted = headed(img, text)
    # the peak's height is the head's presence; the heatmap is the decoder's, scaled
    assert torch.allclose(headed.heatmap(shifted).flatten(1).amax(1), torch.sigmoid(presence), atol=1e-6)
    ratio = headed.heatmap(shifted) / headed.heatmap(raw)
    assert torch.allclose(ratio, ratio.amax(dim=(2, 3), keepdim=True), rtol=1e-3)
    assert torch.equal(shifted.flatten(1).argmax(1), raw.flatten(1).argmax(1))
    # the head's loss reaches the head only
    headed.train()
    raw, presence = headed.logits_and_presence(img, text)
    torch.nn.functional.binary_cross_entropy_with_logits(presence, torch.tensor([1.0, 0.0, 1.0, 0.0])).backward()
    grads = {k: p.grad for k, p in headed.named_parameters()}
    assert all(g is None for k, g in grads.items() if not k.startswith("presence."))
    assert all(g is not None and float(g.abs().sum()) > 0 for k, g in grads.items() if k.startswith("presence."))
    save_model(headed.eval(), tmp_path / "h.safetensors", half=False)
    loaded, doc = load_model(tmp_path / "h.safetensors")
    assert doc["model"]["presence_head"] is True and loaded.presence is not None
    with torch.no_grad():
        assert torch.allclose(loaded(img, text), headed(img, text), atol=1e-6)


def test_a_sure_presence_keeps_a_single_peak():
    """A presence logit of 25 (sigmoid exactly 1 in float32) still leaves one brightest pixel, the
    decoder's: clipped, and scaled rather than shifted, no plateau of ties forms around it."""
    from mapnav.robomap.model import PRESENCE_CLIP, presence_scaled

    logits = torch.zeros(1, 1, 224, 224)
    logits[0, 0, 100:140, 30:70] = torch.linspace(2.0, 6.0, 1600).reshape(40, 40)
    heat = torch.sigmoid(presence_scaled(logits, torch.tensor([25.0])))
    assert int((heat == heat.max()).sum()) == 1 and int(heat.flatten().argmax()) == int(logits.flatten().argmax())
    assert float(heat.max()) == pytest.approx(1.0 - PRESENCE_CLIP, abs=1e-6)
    assert float(torch.sigmoid(presence_scaled(logits, torch.tensor([-30.0]))).max()) == pytest.approx(PRESENCE_CLIP, rel=1e-3)


def test_checkpoint_round_trip_fp16_and_fp32(tmp_path):
    model = build_model(TINY).eval()
    img, text, _ = _batch()
    with torch.no_grad():
        ref = model.heatmap(model(img[:1], text[:1]))
    for half in (False, True):
        path = tmp_path / f"m{int(half)}.safetensors"
        save_model(model, path, half=half, meta={"note": "test"})
        loaded, doc = load_model(path)
        assert doc["meta"]["note"] == "test" and doc["model"]["backbone"]["fusion"] == "film_attention"
        with torch.no_grad():
            got = loaded.heatmap(loaded(img[:1], text[:1]))
        assert float((got - ref).abs().max()) < (5e-3 if half else 1e-6)


def test_foreign_truncated_and_mismatched_checkpoints_are_rejected(tmp_path):
    model = build_model(TINY)
    path = tmp_path / "m.safetensors"
    save_model(model, path)
    data = path.read_bytes()
    truncated = tmp_path / "t.safetensors"
    truncated.write_bytes(data[: len(data) // 2])
    (tmp_path / "t.json").write_text((tmp_path / "m.json").read_text())
    with pytest.raises(MapnavError, match="not a readable safetensors"):
        load_model(truncated)
    foreign = tmp_path / "f.safetensors"
    from safetensors.torch import save_file

    save_file({"some.other.weight": torch.zeros(3)}, str(foreign))
    (tmp_path / "f.json").write_text((tmp_path / "m.json").read_text())
    with pytest.raises(MapnavError, match="does not match its model config"):
        load_model(foreign)
    junk = tmp_path / "j.safetensors"
    junk.write_bytes(b"\x00" * 100)
    (tmp_path / "j.json").write_text((tmp_path / "m.json").read_text())
    with pytest.raises(MapnavError) as exc:
        load_model(junk)
    assert "\n" not in str(exc.value)
    bad_cfg = tmp_path / "b.safetensors"
    bad_cfg.write_bytes(data)
    (tmp_path / "b.json").write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(MapnavError, match="not a mapnav RoboMAP checkpoint"):
        load_model(bad_cfg)
    # shape mismatch: a checkpoint of another width under this config
    other = build_model(ModelConfig(backbone=BackboneConfig(stem_channels=16, channels=48, blocks=1,
                                                            fusion="film_attention"),
                                    decoder=DecoderConfig(bottleneck=16, cap_hidden=16)))
    save_model(other, tmp_path / "o.safetensors")
    (tmp_path / "o.json").write_text((tmp_path / "m.json").read_text())
    with pytest.raises(MapnavError, match="has shape"):
        load_model(tmp_path / "o.safetensors")


def test_default_sim_small_shapes():
    model = build_model("sim-small").eval()
    with torch.no_grad():
        out = model(torch.randn(1, 3, 224, 224), torch.randn(1, 384))
    assert out.shape == (1, 1, 224, 224)
    with pytest.raises(MapnavError, match="valid models"):
        build_model("sim-huge")


def test_token_fusion_ignores_padding_and_needs_token_features():
    cfg = ModelConfig(backbone=BackboneConfig(stem_channels=16, channels=32, blocks=1, fusion="film_attention",
                                              text_tokens=24),
                      decoder=DecoderConfig(bottleneck=16, cap_hidden=16))
    model = build_model(cfg).eval()
    assert model.text_tokens == 24
    g = torch.Generator().manual_seed(0)
    img = torch.randn(1, 3, 224, 224, generator=g)
    text = torch.zeros(1, 25, 384)
    text[:, :9] = torch.randn(1, 9, 384, generator=g)  # sentence vector + 8 tokens, 16 padding rows
    with torch.no_grad():
        full = model(img, text)
        short = model(img, text[:, :9])  # the same tokens without padding
        other = text.clone()
        other[:, 5] = torch.randn(384, generator=g)  # one word changed
        changed = model(img, other)
    torch.testing.assert_close(full, short, atol=1e-5, rtol=1e-5)
    assert (changed - full).abs().max() > 1e-4
    with pytest.raises(MapnavError, match="token-level"):
        model(img, torch.randn(1, 384))


def test_the_grounders_in_place_pre_and_post_processing_equals_the_models_own_bit_for_bit(monkeypatch):
    import mapnav.robomap.model as model_module
    from mapnav.robomap.grounder import SHIPPED_WEIGHTS, RobomapGrounder

    monkeypatch.setattr(model_module, "INFERENCE_BF16", False)  # the same precision as the model's own call
    g = RobomapGrounder(SHIPPED_WEIGHTS)
    rgb = np.random.default_rng(3).integers(0, 256, (224, 224, 3), dtype=np.uint8)
    text = "free space between the sweepers"
    got = g.heatmap_224(rgb, text)
    m = g.model
    with torch.inference_mode():
        img = torch.from_numpy(np.ascontiguousarray(rgb.transpose(2, 0, 1)))[None]
        want = m.heatmap(m(m.normalise(img), g._text_embedding(text)))[0, 0].numpy()
    assert got.dtype == np.float32 and got.shape == (224, 224)
    assert np.array_equal(got, want)
    assert np.array_equal(g.predict(rgb, text).values, want)  # a 224 x 224 image needs no resize either way


def test_inference_takes_a_batch_of_images_or_one_shared_and_bf16_keeps_the_heatmaps():
    """infer_heatmaps on B images equals the model's own forward bit for bit in fp32 (the benchmark
    scores batches through it); one image is shared by every text; bf16 autocast (what a CPU with bf16
    units runs) moves no value by more than a few thousandths and keeps the float32 output."""
    model = build_model(TINY).eval()
    gen = torch.Generator().manual_seed(5)
    img = torch.randint(0, 256, (3, 3, 224, 224), dtype=torch.uint8, generator=gen)
    text = torch.nn.functional.normalize(torch.randn(3, TINY.backbone.text_dim, generator=gen), dim=1)
    with torch.inference_mode():
        want = model.heatmap(model(model.normalise(img), text))[:, 0]
        shared = model.heatmap(model(model.normalise(img[:1]).expand(3, -1, -1, -1), text))[:, 0]
    got = model.infer_heatmaps(img, text, bf16=False)
    assert got.dtype == torch.float32 and got.shape == (3, 224, 224)
    assert torch.equal(got, want)
    assert torch.equal(model.infer_heatmaps(img[:1], text, bf16=False), shared)
    low = model.infer_heatmaps(img, text, bf16=True)
    assert low.dtype == torch.float32
    assert float((low - want).abs().max()) < 0.02
