"""Bad input to `ground`, `train`, `datagen` and `bench` through the real CLI: exit 2, one line, no leftovers.

Checkpoints are tiny random RoboMAP models saved with `save_model` (the shipped weights are not needed):
missing, truncated, foreign (a safetensors file with other tensors), garbage, without its .json, and
a tampered copy of a pinned file. See test_reliability_support.run_bad_input_case.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from test_reliability_support import LONG, make_inputs, run_bad_input_case, run_cli, write_tiny_checkpoints


@pytest.fixture(scope="module")
def F(tmp_path_factory) -> Path:
    from mapnav.robomap.model import pin_weights

    d = make_inputs(tmp_path_factory.mktemp("inputs"))
    write_tiny_checkpoints(d)
    pinned = d / "pinned"
    pinned.mkdir()
    for suffix in (".safetensors", ".json"):
        shutil.copy(d / f"tiny{suffix}", pinned / f"tiny{suffix}")
    pin_weights(pinned / "tiny.safetensors")
    data = bytearray((pinned / "tiny.safetensors").read_bytes())
    data[-1] ^= 0x01  # one bit of one weight
    (pinned / "tiny.safetensors").write_bytes(bytes(data))
    import cv2
    import numpy as np

    cv2.imwrite(str(d / "img.png"), (np.random.default_rng(0).random((60, 80, 3)) * 255).astype(np.uint8))
    (d / "train_malformed.yaml").write_text("data: /tmp\nsteps: [3\n")
    (d / "train_unknown_key.yaml").write_text("data: /tmp\nstepz: 3\n")
    (d / "train_model.yaml").write_text("data: /tmp\nmodel: huge\n")
    (d / "train_decoder.yaml").write_text("data: /tmp\ndecoder: magic\n")
    (d / "train_nodata.yaml").write_text("data: F/nodata\nsteps: 3\nout: W/run\n")
    return d


G = ["ground", "F/img.png"]
T = "go to the chair"
CASES = [
    ("ground-image-missing", ["ground", "F/none.png", T, "--out", "W/o.png", "--weights", "F/tiny.safetensors"],
     "image not found"),
    ("ground-not-an-image", ["ground", "F/corrupt.rrd", T, "--out", "W/o.png", "--weights", "F/tiny.safetensors"],
     "not an image OpenCV can read"),
    ("ground-empty", [*G, "  ", "--out", "W/o.png", "--weights", "F/tiny.safetensors"], "instruction is empty"),
    ("ground-too-long", [*G, LONG, "--out", "W/o.png", "--weights", "F/tiny.safetensors"], "at most 500"),
    ("ground-unknown-grounder", [*G, T, "--out", "W/o.png", "--grounder", "oracle"], "valid: robomap, point"),
    ("ground-weights-missing", [*G, T, "--out", "W/o.png", "--weights", "F/none.safetensors"], "weights not found"),
    ("ground-weights-truncated", [*G, T, "--out", "W/o.png", "--weights", "F/trunc.safetensors"],
     "not a readable safetensors file"),
    ("ground-weights-foreign", [*G, T, "--out", "W/o.png", "--weights", "F/foreign.safetensors"],
     "does not match its model config"),
    ("ground-weights-no-json", [*G, T, "--out", "W/o.png", "--weights", "F/nojson.safetensors"],
     "checkpoint config not found"),
    ("ground-weights-tampered", [*G, T, "--out", "W/o.png", "--weights", "F/pinned/tiny.safetensors"],
     "was changed or corrupted"),
    ("ground-out-under-file", [*G, T, "--out", "W/regular/o.png", "--weights", "F/tiny.safetensors"], "cannot write"),
    ("ground-out-extension", [*G, T, "--out", "W/o.xyz", "--weights", "F/tiny.safetensors"], "no image writer"),
    ("train-config-missing", ["train", "F/none.yaml"], "training config not found"),
    ("train-malformed", ["train", "F/train_malformed.yaml"], "train_malformed.yaml:3: malformed YAML"),
    ("train-unknown-key", ["train", "F/train_unknown_key.yaml"], "field 'stepz': unknown key (line 2)"),
    ("train-unknown-model", ["train", "F/train_model.yaml"], "valid models: effnet-lite0"),
    ("train-unknown-decoder", ["train", "F/train_decoder.yaml"], "valid decoders: ahd"),
    ("train-no-data", ["train", "F/train_nodata.yaml"], "not a dataset written by `mapnav datagen`"),
    ("datagen-out-under-file", ["datagen", "W/regular/d", "--worlds", "1", "--views", "1"],
     "cannot create output directory"),
    ("datagen-workers-0", ["datagen", "W/d", "--workers", "0"], "--workers"),
    ("bench-data-missing", ["bench", "grounding", "--data", "F/nodata", "--weights", "F/tiny.safetensors"],
     "benchmark data directory not found"),
    ("bench-weights-truncated", ["bench", "grounding", "--data", "F", "--weights", "F/trunc.safetensors"],
     "not a readable safetensors file"),
    ("bench-weights-foreign", ["bench", "grounding", "--data", "F", "--weights", "F/foreign.safetensors"],
     "does not match its model config"),
    ("bench-weights-tampered", ["bench", "grounding", "--data", "F", "--weights", "F/pinned/tiny.safetensors"],
     "was changed or corrupted"),
    ("bench-data-not-a-dataset", ["bench", "grounding", "--data", "F", "--weights", "F/tiny.safetensors"],
     "no manifest.json"),
]


@pytest.mark.parametrize("args, needle", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(args, needle, F: Path, tmp_path: Path):
    if args[:2] == ["train", "F/train_nodata.yaml"]:  # the config names paths in this case's W
        cfg = tmp_path / "train_nodata.yaml"
        cfg.write_text(f"data: {F}/nodata\nsteps: 3\nout: {tmp_path}/work/run\n")
        args = ["train", cfg, *args[2:]]
    run_bad_input_case(args, needle, F, tmp_path)


@pytest.mark.parametrize("text", ["去椅子那里 🪑 gehe zum Stuhl"])
def test_ground_non_ascii_instruction_works(text, F: Path, tmp_path: Path):
    out = tmp_path / "overlay.png"
    p = run_cli(["ground", F / "img.png", text, "--out", out, "--weights", F / "tiny.safetensors", "--json"],
                cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stderr.strip() == ""  # no progress bars or warnings on a clean run
    assert out.is_file() and sorted(x.name for x in tmp_path.iterdir()) == ["overlay.png"]
    assert text in p.stdout
