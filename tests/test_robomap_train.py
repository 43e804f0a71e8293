"""`mapnav train` end to end on a tiny dataset: config errors, exact resume, validation, the grounders."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from mapnav.errors import MapnavError
from mapnav.grounding import make_grounder
from mapnav.robomap.dataset import KIND_EMPTY, KIND_MASK, Sample, write_shard
from mapnav.robomap.text import TextEncoder
from mapnav.robomap.train import TrainConfig, load_train_config, lr_at, reworded_ids, rewordings, train


@pytest.fixture(scope="module")
def encoder():
    return TextEncoder()


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("data")
    rgb = np.full((2, 224, 224, 3), 90, np.uint8)
    rgb[:, 90:130, 20:60] = (220, 30, 30)  # red cube left
    rgb[:, 90:130, 160:200] = (30, 30, 220)  # blue cube right
    left, right = np.zeros((224, 224), bool), np.zeros((224, 224), bool)
    left[90:130, 20:60] = True
    right[90:130, 160:200] = True
    samples = [Sample(0, "the red cube", "at", KIND_MASK, eval_mask=left, mask=left),
               Sample(1, "the blue cube", "at", KIND_MASK, eval_mask=right, mask=right),
               Sample(0, "the green giraffe", "absent", KIND_EMPTY, eval_mask=np.zeros((224, 224), bool))]
    write_shard(d, 0, rgb, samples)
    write_shard(d, 1, rgb, samples, split="val")
    return d


def _cfg(data_dir, out, **kw):
    base = dict(data=data_dir, out=out, steps=4, batch_size=3, lr=3e-3, warmup_steps=1, val_every=4,
                checkpoint_every=2, val_samples=3)
    return TrainConfig(**{**base, **kw})


def test_config_errors_name_file_and_field(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("data: d\nstepz: 3\n")
    with pytest.raises(MapnavError, match=r"c.yaml: field 'stepz'"):
        load_train_config(p)
    p.write_text("data: d\nsteps: -1\n")
    with pytest.raises(MapnavError, match=r"field 'steps'"):
        load_train_config(p)
    with pytest.raises(MapnavError, match="not found"):
        load_train_config(tmp_path / "none.yaml")


def test_shipped_recipe_is_the_one_the_shipped_model_was_trained_with():
    cfg = load_train_config("configs/train/sim-small.yaml")
    assert cfg.ship is not None and cfg.ship.name == "robomap-sim-small.safetensors"
    shipped = json.loads(Path("mapnav/robomap/weights/robomap-sim-small.json").read_text())["meta"]["train"]
    recipe = cfg.model_dump(mode="json")
    for key in ("data", "model", "decoder", "fusion", "loss", "steps", "batch_size", "lr", "warmup_steps",
                "min_lr_ratio", "weight_decay", "augment_strength", "relation_balance", "rephrase",
                "rephrase_per_spec", "presence_weight", "presence_from", "seed"):
        default = TrainConfig.model_fields[key].default
        assert recipe[key] == shipped.get(key, default), key


def test_far_finetune_recipe_starts_from_the_shipped_model_and_ships_nothing():
    cfg = load_train_config("configs/train/sim-small-far.yaml")
    assert cfg.init is not None and cfg.init.name == "robomap-sim-small.safetensors" and cfg.init.is_file()
    assert cfg.ship is None and cfg.bf16 and cfg.model == load_train_config("configs/train/sim-small.yaml").model


def test_rewordings_share_a_spec_and_swap_deterministically():
    from mapnav.tasks.phrasings import parse, split_of

    texts = ["go in front of the chair", "stop in front of the seat", "the red cube", "go to the chair"]
    extra, variants = rewordings(texts, per_spec=6, seed=0)
    again, variants_again = rewordings(texts, per_spec=6, seed=0)
    assert extra == again and all(np.array_equal(a, b) for a, b in zip(variants, variants_again))
    table = texts + extra
    assert variants[0].tolist() == variants[1].tolist()  # one spec, one set of rewordings
    assert len(variants[2]) == 0  # no template words "the red cube"
    assert 3 <= len(variants[0]) <= 6 and all(i >= len(texts) for i in variants[0])
    for i in variants[0]:
        assert parse(table[i]) in (None, parse(texts[0])) and split_of(table[i]) not in ("val", "test"), table[i]
    ids = torch.tensor([0, 1, 2, 3] * 8)
    a, b = reworded_ids(ids, variants, 0.5, seed=0, step=3), reworded_ids(ids, variants, 0.5, seed=0, step=3)
    assert torch.equal(a, b) and not torch.equal(a, reworded_ids(ids, variants, 0.5, seed=0, step=4))
    assert torch.equal(a[2::4], ids[2::4])  # nothing to swap to
    swapped = a[0::4] != 0
    assert 0 < int(swapped.sum()) < 8 and all(int(i) in variants[0] for i in a[0::4][swapped])
    assert torch.equal(reworded_ids(ids, variants, 0.0, seed=0, step=3), ids)


def test_warmup_then_cosine():
    cfg = TrainConfig(data="d", steps=100, warmup_steps=10, lr=1.0, min_lr_ratio=0.0)
    assert lr_at(0, cfg) == pytest.approx(0.1) and lr_at(9, cfg) == pytest.approx(1.0)
    assert lr_at(55, cfg) == pytest.approx(0.5) and lr_at(100, cfg) == pytest.approx(0.0, abs=1e-9)


def test_resume_continues_exactly_and_grounders_load_the_result(tmp_path, data_dir, encoder):
    straight = train(_cfg(data_dir, tmp_path / "a"), progress=False, text_encoder=encoder)
    assert 0.0 <= straight["val_acc"] <= 1.0
    train(_cfg(data_dir, tmp_path / "b"), progress=False, until=2, text_encoder=encoder)
    assert json.loads((tmp_path / "b" / "state.json").read_text())["step"] == 2
    assert not (tmp_path / "b" / "final.safetensors").exists()
    train(_cfg(data_dir, tmp_path / "b"), resume=True, progress=False, text_encoder=encoder)
    a, b = load_file(str(tmp_path / "a" / "last.safetensors")), load_file(str(tmp_path / "b" / "last.safetensors"))
    assert a.keys() == b.keys()
    for k in a:
        assert torch.allclose(a[k].float(), b[k].float(), atol=1e-6), k
    lines = [json.loads(x) for x in (tmp_path / "a" / "metrics.jsonl").read_text().splitlines()]
    assert [x["step"] for x in lines] == [1, 2, 3, 4] and "val_acc" in lines[-1]

    g = make_grounder("robomap", weights=tmp_path / "a" / "final.safetensors", text_encoder=encoder)
    rgb = np.zeros((120, 160, 3), np.uint8)
    heat = g.predict(rgb, "the red cube")
    assert heat.values.shape == (120, 160) and heat.values.dtype == np.float32
    assert 0.0 <= heat.values.min() and heat.values.max() <= 1.0
    p = make_grounder("point", weights=tmp_path / "a" / "final.safetensors", text_encoder=encoder)
    ph = p.predict(rgb, "the red cube")
    assert ph.confidence == pytest.approx(heat.confidence, abs=0.02)
    assert len(ph.peaks(k=5, threshold=0.01)) == 1
    with pytest.raises(MapnavError, match="instruction is empty"):
        g.predict(rgb, "   ")
    with pytest.raises(MapnavError, match="uint8"):
        g.predict(rgb.astype(np.float32), "the red cube")


def test_presence_weight_adds_the_peak_term_to_the_loss(tmp_path, data_dir, encoder):
    """The same first step (same seed, batch and weights) with and without the presence term: its loss
    is larger by the term, which is positive (no initial peak is exactly 0 or 1)."""
    first = {}
    for w in (0.0, 1.0):
        train(_cfg(data_dir, tmp_path / f"w{w}", steps=1, presence_weight=w, loss="softmax_ce"), progress=False,
              text_encoder=encoder)
        first[w] = json.loads((tmp_path / f"w{w}" / "metrics.jsonl").read_text().splitlines()[0])["loss"]
    assert first[1.0] > first[0.0] + 0.05


def test_presence_from_switches_the_term_on_at_that_step(tmp_path, data_dir, encoder):
    """Before `presence_from` the run is the plain one, step for step; from it on the term is added."""
    losses = {}
    for name, kw in (("plain", {}), ("late", {"presence_weight": 1.0, "presence_from": 1})):
        train(_cfg(data_dir, tmp_path / name, steps=2, loss="softmax_ce", **kw), progress=False, text_encoder=encoder)
        rows = (tmp_path / name / "metrics.jsonl").read_text().splitlines()
        losses[name] = [json.loads(r)["loss"] for r in rows]
    assert losses["late"][0] == pytest.approx(losses["plain"][0], abs=1e-6)
    assert losses["late"][1] > losses["plain"][1] + 0.05


def test_a_presence_head_adds_its_term_and_nothing_else(tmp_path, data_dir, encoder, monkeypatch):
    """The same first step (seed, batch, initial weights) with and without the head: the loss grows by
    the head's BCE, about log 2 at the start."""
    from dataclasses import replace

    from mapnav.robomap import model as model_module

    monkeypatch.setitem(model_module.MODEL_CONFIGS, "sim-small-head",
                        replace(model_module.MODEL_CONFIGS["sim-small"], presence_head=True))
    first = {}
    for name in ("sim-small", "sim-small-head"):
        train(_cfg(data_dir, tmp_path / name, steps=1, model=name), progress=False, text_encoder=encoder)
        first[name] = json.loads((tmp_path / name / "metrics.jsonl").read_text().splitlines()[0])["loss"]
    assert 0.3 < first["sim-small-head"] - first["sim-small"] < 1.5


def test_init_starts_from_trained_weights_and_refuses_another_architecture(tmp_path, data_dir, encoder):
    """A fine-tune's first step starts from the init weights: its loss is the trained model's, below a
    fresh model's; weights of another model are one clear error."""
    train(_cfg(data_dir, tmp_path / "base", steps=12, loss="softmax_ce"), progress=False, text_encoder=encoder)
    first = {}
    for name, kw in (("fresh", {}), ("tuned", {"init": tmp_path / "base" / "final.safetensors"})):
        train(_cfg(data_dir, tmp_path / name, steps=1, loss="softmax_ce", seed=5, **kw), progress=False,
              text_encoder=encoder)
        first[name] = json.loads((tmp_path / name / "metrics.jsonl").read_text().splitlines()[0])["loss"]
    assert first["tuned"] < first["fresh"] - 0.1
    with pytest.raises(MapnavError, match="does not match the model being trained"):
        train(_cfg(data_dir, tmp_path / "other", steps=1, model="sim-small-tokens2",
                   init=tmp_path / "base" / "final.safetensors"), progress=False, text_encoder=encoder)
    with pytest.raises(MapnavError, match="init weights not found"):
        train(_cfg(data_dir, tmp_path / "none", steps=1, init=tmp_path / "none.safetensors"), progress=False,
              text_encoder=encoder)


def test_resume_without_checkpoint_and_missing_weights(tmp_path, data_dir, encoder):
    with pytest.raises(MapnavError, match="nothing to resume"):
        train(_cfg(data_dir, tmp_path / "c"), resume=True, progress=False, text_encoder=encoder)
    with pytest.raises(MapnavError, match="weights not found"):
        make_grounder("robomap", weights=tmp_path / "missing.safetensors", text_encoder=encoder)


def test_cli_reports_bad_config_in_one_line(tmp_path, capsys):
    from mapnav.cli import main

    p = tmp_path / "bad.yaml"
    p.write_text("data: d\nlr: fast\n")
    with pytest.raises(SystemExit) as exc:
        main(["train", str(p)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "field 'lr'" in err and "\n" not in err


def test_calibrate_only_rechooses_the_conditioning_for_a_new_image_model(tmp_path, data_dir, encoder):
    """`mapnav train text.yaml --calibrate-only` keys the text side's conditioning to the image model it
    is given and leaves the text side's weights as they were."""
    import shutil

    from mapnav.cli import main
    from mapnav.robomap.understanding import SHIPPED_TEXT, conditioning_for

    train(_cfg(data_dir, tmp_path / "img"), progress=False, text_encoder=encoder)
    image = tmp_path / "img" / "final.safetensors"
    text = tmp_path / "text.safetensors"
    shutil.copy(SHIPPED_TEXT, text)
    shutil.copy(SHIPPED_TEXT.with_suffix(".json"), text.with_suffix(".json"))
    weights_before = text.read_bytes()
    assert conditioning_for(json.loads(text.with_suffix(".json").read_text()), image) is None
    cfg = tmp_path / "text.yaml"
    cfg.write_text(f"kind: text\nout: {text}\ncalibrate_image: {image}\ncalibrate_data: {data_dir}\n"
                   "min_confidence_candidates: [0.9, 0.0]\n")
    main(["train", str(cfg), "--calibrate-only"])
    doc = json.loads(text.with_suffix(".json").read_text())
    cond = doc["meta"]["conditioning"]
    assert set(cond["val_peak_in_region"]) == {"as_worded", "0.9", "0"} and cond["val_samples"] == 3
    if cond["chosen"] is not None:  # kept only when it beat the words as said on val
        assert conditioning_for(doc, image) == cond
    assert doc["meta"]["train_config"] and text.read_bytes() == weights_before
    (tmp_path / "none.yaml").write_text(f"kind: text\nout: {tmp_path / 'none.safetensors'}\n"
                                        f"calibrate_image: {image}\ncalibrate_data: {data_dir}\n")
    with pytest.raises(SystemExit) as exc:
        main(["train", str(tmp_path / "none.yaml"), "--calibrate-only"])
    assert exc.value.code == 2
