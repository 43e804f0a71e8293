"""The grounding benchmark: metric arithmetic on a hand-built dataset, thresholds, ablation rows, timing.

The metric tests use a RoboMapModel whose heatmap is the image's red channel / 255 (a fixed function
of the input, so the expected numbers can be worked out by hand); it tests the arithmetic only. The
threshold, ablation and timing tests use real (tiny) RoboMAP models saved with save_model.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from torch import nn

from mapnav.errors import MapnavError
from mapnav.grounding import DEFAULT_REFUSE_THRESHOLD, Grounder, Heatmap, View
from mapnav.robomap import benchmark as bm
from mapnav.robomap.backbone import BackboneConfig
from mapnav.robomap.dataset import KIND_BOX, KIND_EMPTY, KIND_MASK, Sample, write_shard
from mapnav.robomap.decoder import DecoderConfig
from mapnav.robomap.model import (IMAGE_MEAN, IMAGE_STD, ModelConfig, RoboMapModel, build_model, refuse_threshold,
                                  save_model)
from mapnav.robomap.text import TextEncoder

TINY = ModelConfig(backbone=BackboneConfig(stem_channels=8, channels=16, blocks=1),
                   decoder=DecoderConfig(bottleneck=8, cap_hidden=8))


def _box(r0, r1, c0, c1) -> np.ndarray:
    m = np.zeros((224, 224), bool)
    m[r0:r1, c0:c1] = True
    return m


A, A_TOP, B, C = _box(10, 20, 10, 20), _box(10, 15, 10, 20), _box(100, 110, 100, 110), _box(50, 60, 50, 60)


def _frames() -> np.ndarray:
    """Frame 0: A red 255 (heat 1.0), B red 51 (0.2). Frame 1: C red 102 (0.4). Frame 2: black (heat 0)."""
    rgb = np.zeros((3, 224, 224, 3), np.uint8)
    rgb[0][A, 0], rgb[0][B, 0], rgb[1][C, 0] = 255, 51, 102
    return rgb


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("bench-data")
    rgb = _frames()
    first = [
        Sample(0, "near the thing", "near", KIND_MASK, A, mask=A),  # hit, mass 100/120
        Sample(0, "near the other", "near", KIND_MASK, B, mask=B),  # miss, mass 20/120
        Sample(1, "between them", "between", KIND_MASK, C, mask=C),  # hit, mass 1, peak 0.4: false refusal
        Sample(1, "a unicorn", "absent", KIND_EMPTY, np.zeros((224, 224), bool)),  # peak 0.4: refused
    ]
    second = [  # a second shard with frames 0 and 2 (indices 0 and 1 in this shard)
        Sample(1, "between those", "between", KIND_MASK, A, mask=A),  # heat all 0: argmax (0,0) miss, mass 0
        Sample(0, "a dragon", "absent", KIND_EMPTY, np.zeros((224, 224), bool)),  # peak 1.0: not refused
        Sample(0, "the box", "near", KIND_BOX, A_TOP, box=(10, 10, 20, 15)),  # argmax (10,10) in A_TOP, mass 50/120
    ]
    write_shard(d, 50000, rgb[:2], first, split="val")
    write_shard(d, 50001, rgb[[0, 2]], second, split="val")
    return d


class RedChannelHeat(nn.Module):
    """'Backbone' that undoes the model's normalisation and returns logit(red / 255): heatmap == red / 255."""

    def forward(self, images: torch.Tensor, text_emb: torch.Tensor) -> torch.Tensor:
        red = images[:, :1] * IMAGE_STD[0] + IMAGE_MEAN[0]  # [B, 1, 224, 224] in [0, 1]
        return torch.logit(red.clamp(0.0, 1.0))


class RedGrounder(Grounder):
    """A Grounder (predict contract) with the same heatmap, for the per-sample path."""

    name = "red"
    refuse_threshold = 0.5

    def predict(self, view: View, instruction: str) -> Heatmap:
        return Heatmap(view.rgb[..., 0].astype(np.float32) / 255.0)


@pytest.fixture(scope="module")
def encoder() -> TextEncoder:
    return TextEncoder()


def _check_expected(m: dict) -> None:
    approx = lambda x: pytest.approx(x, abs=1e-5)  # noqa: E731
    near, between, o = m["per_relation"]["near"], m["per_relation"]["between"], m["overall"]
    assert near["n"] == 3 and between["n"] == 2 and o["n"] == 5 and m["absent"]["n"] == 2
    assert near["peak_in_region"] == approx(2 / 3) and between["peak_in_region"] == approx(1 / 2)
    assert near["mass_in_region"] == approx((100 / 120 + 20 / 120 + 50 / 120) / 3)
    assert between["mass_in_region"] == approx((1.0 + 0.0) / 2)
    assert near["false_refusal"] == 0.0 and between["false_refusal"] == 1.0
    assert o["peak_in_region"] == approx(3 / 5) and o["false_refusal"] == approx(2 / 5)
    assert o["mass_in_region"] == approx((100 / 120 + 20 / 120 + 50 / 120 + 1.0 + 0.0) / 5)
    assert o["relation_mean_peak_in_region"] == approx((2 / 3 + 1 / 2) / 2)
    assert m["absent"]["refusal_acc"] == approx(1 / 2)
    assert m["accuracy"] == approx((3 + 1) / 7) and m["samples"] == 7


def test_metrics_match_hand_computed_numbers_batched(tiny_data, encoder):
    model = RoboMapModel(RedChannelHeat(), nn.Identity())
    m = bm.evaluate_grounding(model, tiny_data, threshold=0.5, text_encoder=encoder, batch_size=2)
    _check_expected(m)
    assert m["threshold"] == 0.5 and m["threshold_source"] == "given"


def test_per_sample_grounder_path_gives_the_same_numbers(tiny_data):
    m = bm.evaluate_grounding(RedGrounder(), tiny_data)  # the grounder's own threshold
    _check_expected(m)
    assert m["threshold"] == 0.5 and m["threshold_source"] == "the red grounder's"


def test_threshold_moves_refusals(tiny_data):
    m = bm.evaluate_grounding(RedGrounder(), tiny_data, threshold=0.3)
    assert m["overall"]["false_refusal"] == pytest.approx(1 / 5)  # only the all-black frame
    assert m["absent"]["refusal_acc"] == 0.0  # 0.4 and 1.0 peaks both clear 0.3
    with pytest.raises(Exception, match="threshold"):
        bm.evaluate_grounding(RedGrounder(), tiny_data, threshold=1.5)


def test_max_samples_takes_an_even_subset(tiny_data):
    m = bm.evaluate_grounding(RedGrounder(), tiny_data, threshold=0.5, max_samples=3)
    assert m["samples"] == 3  # indices 0, 3, 6: near hit, absent refused, box hit
    assert m["overall"]["n"] == 2 and m["overall"]["peak_in_region"] == 1.0 and m["absent"]["refusal_acc"] == 1.0


class RecordingGrounder(RedGrounder):
    def __init__(self) -> None:
        self.heard: list[str] = []

    def predict(self, view: View, instruction: str) -> Heatmap:
        self.heard.append(instruction)
        return super().predict(view, instruction)


def test_train_wording_rewords_every_parsable_instruction_with_a_train_template(tmp_path):
    from mapnav.tasks.phrasings import parse, split_of

    held = ["position yourself before the chair", "the near side of the bench", "stop just behind the table"]
    assert all(split_of(t) == "test" for t in held)
    samples = [Sample(i % 3, t, "in_front_of", KIND_MASK, A, mask=A) for i, t in enumerate(held + ["a unicorn"])]
    write_shard(tmp_path, 0, _frames(), samples, split="val")
    g = RecordingGrounder()
    m = bm.evaluate_grounding(g, tmp_path, threshold=0.5, wording="train")
    assert m["wording"] == "train" and len(g.heard) == 4
    for original, heard in zip(held, g.heard):
        assert split_of(heard) == "train" and parse(heard) == parse(original), (original, heard)
    assert g.heard[3] == "a unicorn"  # no template words it: scored as it is
    assert bm.train_wordings(held) == bm.train_wordings(held)  # deterministic
    with pytest.raises(MapnavError, match="unknown wording"):
        bm.evaluate_grounding(g, tmp_path, wording="poetic")


def _save_tiny(path: Path, meta: dict) -> Path:
    torch.manual_seed(0)
    save_model(build_model(TINY, pretrained_trunk=False), path, meta=meta)
    return path


def test_threshold_comes_from_the_checkpoint(tmp_path, tiny_data, encoder):
    from mapnav.robomap.grounder import RobomapGrounder
    from mapnav.robomap.model import load_model

    w = _save_tiny(tmp_path / "t.safetensors", {"train": {"refuse_threshold": 0.3, "loss": "bce"}})
    assert refuse_threshold(load_model(w)[1]) == (0.3, "checkpoint train config")
    assert refuse_threshold({"meta": {"step": 5}})[0] == DEFAULT_REFUSE_THRESHOLD
    assert refuse_threshold(None) == (DEFAULT_REFUSE_THRESHOLD, "default (the checkpoint stores none)")
    m = bm.evaluate_grounding(RobomapGrounder(weights=w, text_encoder=encoder), tiny_data)
    assert m["threshold"] == 0.3 and m["threshold_source"] == "checkpoint train config" and m["samples"] == 7
    assert 0.0 <= m["overall"]["mass_in_region"] <= 1.0


def test_ablation_rows_prefer_final_and_note_last(tmp_path, tiny_data, encoder):
    runs = tmp_path / "runs"
    _save_tiny(runs / "done" / "final.safetensors", {"train": {"loss": "softmax_ce", "refuse_threshold": 0.5}})
    _save_tiny(runs / "going" / "last.safetensors", {"step": 4})
    (runs / "going" / "state.json").write_text(json.dumps({"step": 4, "config": {"steps": 10, "loss": "bce"}}))
    (runs / "empty").mkdir()
    dirs = bm.run_dirs_under(runs)
    assert [d.name for d in dirs] == ["done", "going"]
    rows = bm.ablation_table(dirs + [runs / "empty"], data_dir=tiny_data, text_encoder=encoder, repeats=2)
    done, going, empty = rows
    assert (done["decoder"], done["loss"], done["fusion"], done["note"]) == ("ahd", "softmax_ce", "film", "final")
    assert going["loss"] == "bce" and going["note"] == "last checkpoint (step 4/10, not final)"
    assert (done["label"], going["label"]) == ("final", "last 4/10")
    assert empty["checkpoint"] is None and empty["note"] == "no checkpoint"
    for r in (done, going):
        assert r["samples"] == 7 and 0.0 <= r["peak_in_region"] <= 1.0 and r["forward_ms"] > 0


def test_timing_reports_positive_figures_and_their_ratios():
    torch.manual_seed(0)
    t = bm.timing(build_model(TINY, pretrained_trunk=False), repeats=3)
    for k in ("forward_ms", "render_ms", "backbone_ms", "ahd_decoder_ms", "bilinear_decoder_ms"):
        assert t[k] > 0, k
    assert t["forward_over_render"] == pytest.approx(t["forward_ms"] / t["render_ms"])
    assert t["ahd_over_bilinear"] == pytest.approx(t["ahd_decoder_ms"] / t["bilinear_decoder_ms"])
    assert torch.get_num_threads() >= 1
    assert "stream_ms" not in t  # no ground stream given, none timed
    assert t["image_bf16"] is False and t["stream_bf16"] is None  # the image model ships fp32


def test_timing_records_how_the_openmp_threads_waited(monkeypatch):
    monkeypatch.setenv("GOMP_SPINCOUNT", "1000")
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    assert bm.openmp_wait() == "GOMP_SPINCOUNT=1000"
    monkeypatch.delenv("GOMP_SPINCOUNT")
    monkeypatch.setenv("OMP_WAIT_POLICY", "PASSIVE")
    assert bm.openmp_wait() == "OMP_WAIT_POLICY=PASSIVE"
    monkeypatch.delenv("OMP_WAIT_POLICY")
    assert bm.openmp_wait() == "the OpenMP runtime's default"


def test_timing_puts_the_ground_stream_beside_the_forward():
    from mapnav.robomap.ground_stream import RelationStream, StreamConfig

    torch.manual_seed(0)
    t = bm.timing(build_model(TINY, pretrained_trunk=False), repeats=3,
                  stream=RelationStream(StreamConfig(width=8, blocks=1, floor_colour=True)))
    assert t["stream_ms"] > 0 and t["stream_min_ms"] <= t["stream_ms"]
    assert t["forward_with_stream_over_render"] == pytest.approx((t["forward_ms"] + t["stream_ms"]) / t["render_ms"])
    from mapnav.robomap.ground_stream import inference_bf16

    assert t["stream_bf16"] is inference_bf16()


def test_heldout_set_matches_the_bench_settings_and_reuses_the_cache(tmp_path, monkeypatch):
    from mapnav.robomap.datagen import HELDOUT_SEED_BASE, VAL_SHARD_BASE

    cfg = bm.heldout_config()
    assert (cfg.worlds, cfg.views_per_world, cfg.seed_base, cfg.phrasing_split, cfg.split, cfg.use) == (
        40, 10, HELDOUT_SEED_BASE + 1000, "test", "val", "benchmark")
    monkeypatch.setenv("MAPNAV_CACHE", str(tmp_path))
    cached = tmp_path / bm.BENCH_CACHE_NAME
    cached.mkdir()
    shards = [{"file": f"shard_{VAL_SHARD_BASE + k:05d}.npz", "split": "val", "frames": 1, "samples": 1}
              for k in range(10)]
    (cached / "manifest.json").write_text(json.dumps({"format": "mapnav-grounding-shards", "version": 1,
                                                      "image_size": 224, "shards": shards}))
    assert bm.heldout_data_dir(progress=False) == cached  # complete: reused, nothing generated
    assert sorted(p.name for p in cached.iterdir()) == ["manifest.json"]


def test_bench_cli_prints_tables_and_json_last(tmp_path, tiny_data, capsys):
    from mapnav.cli import main

    meta = {"train": {"loss": "bce", "refuse_threshold": 0.45}}
    w = _save_tiny(tmp_path / "runs" / "one" / "final.safetensors", meta)
    main(["bench", "grounding", "--data", str(tiny_data), "--weights", str(w), "--ablation", str(tmp_path / "runs"),
          "--json", "--repeats", "2", "--text-samples", "300"])
    out = capsys.readouterr().out
    doc = json.loads(out.strip().splitlines()[-1])
    # text-only understanding on TEST-worded sentences, per relation
    assert "Text-only understanding on 300 TEST-worded" in " ".join(out.split())
    u = doc["understanding"]
    assert u["samples"] == 300 and 0.9 <= u["relation"] <= 1.0 and 0.9 <= u["referent"] <= 1.0
    assert set(u["per_relation"]) >= {"behind", "in_front_of", "absent"}
    assert doc["metrics"]["samples"] == 7 and doc["metrics"]["threshold"] == 0.45
    assert doc["metrics"]["threshold_source"] == "checkpoint train config" and "threshold 0.45" in out
    assert doc["timing"]["render_ms"] > 0 and [r["run"] for r in doc["ablation"]] == ["one"]
    assert "overall (present)" in out and "AHD / bilinear" in out and "ablation" in out
    main(["bench"])  # no subcommand: the sub-app's help
    assert "grounding" in capsys.readouterr().out


def test_bench_cli_text_only_prints_the_understanding_and_scores_no_image(tmp_path, capsys):
    from mapnav.cli import main

    main(["bench", "grounding", "--text-only", "--text-samples", "200", "--json",
          "--data", str(tmp_path / "never-read")])
    out = capsys.readouterr().out
    doc = json.loads(out.strip().splitlines()[-1])
    assert "Text-only understanding on 200 TEST-worded" in " ".join(out.split())
    assert "overall (present)" not in out and "metrics" not in doc and not (tmp_path / "never-read").exists()
    assert doc["understanding"]["samples"] == 200 and doc["understanding"]["relation"] >= 0.9
