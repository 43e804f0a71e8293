"""`mapnav ground` on a frame rendered by PyBullet, with a tiny saved RoboMAP model: overlay + peaks, bad input."""

from __future__ import annotations

import json
import re
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from mapnav.cli import main
from mapnav.robomap.backbone import BackboneConfig
from mapnav.robomap.decoder import DecoderConfig
from mapnav.robomap.model import ModelConfig, build_model, save_model

TINY = ModelConfig(backbone=BackboneConfig(stem_channels=8, channels=16, blocks=1),
                   decoder=DecoderConfig(bottleneck=8, cap_hidden=8))
W, H = 320, 240  # not the model's 224 x 224: the heatmap must come back at the image's size


@pytest.fixture(scope="module")
def view_png(tmp_path_factory) -> Path:
    from mapnav.sim.camera import CameraConfig
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    path = tmp_path_factory.mktemp("view") / "view.png"
    with SimEnv(load_world("sweepers"), camera=CameraConfig(width=W, height=H)) as env:
        assert cv2.imwrite(str(path), env.observe().rgb[..., ::-1])
    return path


@pytest.fixture(scope="module")
def weights(tmp_path_factory) -> Path:
    torch.manual_seed(0)
    path = tmp_path_factory.mktemp("w") / "tiny.safetensors"
    save_model(build_model(TINY, pretrained_trunk=False), path, meta={"train": {"refuse_threshold": 0.4}})
    return path


def _run(capsys, *args: str) -> tuple[int, str, str]:
    try:
        main(["ground", *args])
        code = 0
    except SystemExit as exc:
        code = int(exc.code)
    out, err = capsys.readouterr()
    return code, out, err


def test_ground_writes_the_overlay_and_prints_the_peaks(tmp_path, capsys, view_png, weights):
    out = tmp_path / "overlay.png"
    code, stdout, err = _run(capsys, str(view_png), "free space between the sweepers", "--out", str(out),
                             "--weights", str(weights), "--top", "3", "--json")
    assert code == 0, err
    overlay = cv2.imread(str(out))
    src = cv2.imread(str(view_png))
    assert overlay.shape == (H, W, 3) and np.abs(overlay.astype(int) - src).mean() > 1.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["overlay.png"]  # no temporary left behind
    peaks = re.findall(r"^peak (\d): u=(\d+) v=(\d+) confidence=([0-9.]+)$", stdout, re.M)
    assert [p[0] for p in peaks] == ["1", "2", "3"]
    doc = json.loads(stdout.strip().splitlines()[-1])
    assert [(p["u"], p["v"]) for p in doc["peaks"]] == [(int(p[1]), int(p[2])) for p in peaks]
    confs = [p["confidence"] for p in doc["peaks"]]
    assert confs == sorted(confs, reverse=True) and all(0 <= u < W and 0 <= v < H
                                                        for u, v in ((p["u"], p["v"]) for p in doc["peaks"]))
    assert doc["threshold"] == 0.4 and doc["threshold_source"] == "checkpoint train config"
    assert doc["refuse"] == (doc["confidence"] < 0.4) and doc["confidence"] == confs[0]
    assert re.search(r"^refuse: (yes|no) \(confidence", stdout, re.M)
    # what the text side understood, printed and in --json
    said = re.search(r"^understood: (.+) ([0-9.]+)$", stdout, re.M)
    assert said and said.group(1) == "between(sweeper, sweeper)", stdout
    assert doc["understood"]["relation"] == "between" and doc["understood"]["objects"] == ["sweeper", "sweeper"]
    # The printed peak is the heatmap's argmax, as the library grounder computes it.
    from mapnav.robomap.grounder import RobomapGrounder

    heat = RobomapGrounder(weights=weights).predict(cv2.imread(str(view_png))[..., ::-1].copy(),
                                                    "free space between the sweepers")
    assert heat.values.shape == (H, W) and (heat.peak.u, heat.peak.v) == (doc["peaks"][0]["u"], doc["peaks"][0]["v"])


def test_point_grounder_marks_the_same_best_peak(tmp_path, capsys, view_png, weights):
    code, stdout, err = _run(capsys, str(view_png), "free space between the sweepers", "--out",
                             str(tmp_path / "p.png"), "--weights", str(weights), "--grounder", "point", "--json")
    assert code == 0, err
    doc = json.loads(stdout.strip().splitlines()[-1])
    code, stdout2, _ = _run(capsys, str(view_png), "free space between the sweepers", "--out",
                            str(tmp_path / "r.png"), "--weights", str(weights), "--json")
    dense = json.loads(stdout2.strip().splitlines()[-1])
    p, q = doc["peaks"][0], dense["peaks"][0]
    assert abs(p["u"] - q["u"]) <= 3 and abs(p["v"] - q["v"]) <= 3  # 224 -> 320 x 240 resize rounding
    assert p["confidence"] == pytest.approx(q["confidence"], abs=0.02)


@pytest.mark.parametrize("case, words", [
    ("missing", "image not found"),
    ("not_image", "is not an image"),
    ("empty_instruction", "instruction is empty"),
    ("bad_out", "no image writer"),
    ("oracle", "unknown grounder"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, view_png, weights, case, words):
    image, text, out, extra = str(view_png), "the sweeper", str(tmp_path / "o.png"), []
    if case == "missing":
        image = str(tmp_path / "nope.png")
    elif case == "not_image":
        image = str(tmp_path / "fake.png")
        Path(image).write_text("not a png")
    elif case == "empty_instruction":
        text = "   "
    elif case == "bad_out":
        out = str(tmp_path / "o.notanimage")
    elif case == "oracle":
        extra = ["--grounder", "oracle"]
    code, stdout, err = _run(capsys, image, text, "--out", out, "--weights", str(weights), *extra)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mapnav: error:") and words in lines[0], err
    assert not Path(out).exists()
