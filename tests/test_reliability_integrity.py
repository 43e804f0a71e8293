"""Integrity: pinned sha256 for the shipped weights and the text encoder's files; no pickle anywhere.

A tampered copy of a model file is refused at load (one MapnavError line); the shipped checkpoint must
be pinned in mapnav/robomap/weights/pins.json; the source tree never unpickles (no pickle imports,
np.load with allow_pickle=False, a single torch.load with weights_only=True on the EfficientNet wheel's
own file).
"""

from __future__ import annotations

import ast
import json
import shutil
from pathlib import Path

import pytest

from mapnav.errors import MapnavError
from mapnav.robomap import model as model_mod
from mapnav.robomap.model import PINS_FILE, load_model, pin_weights, verify_pinned
from test_reliability_support import write_tiny_checkpoints

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ckpt(tmp_path_factory) -> Path:
    return write_tiny_checkpoints(tmp_path_factory.mktemp("ckpt"))["tiny"]


def _copy(ckpt: Path, d: Path) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    for suffix in (".safetensors", ".json"):
        shutil.copy(ckpt.with_suffix(suffix), d / f"m{suffix}")
    return d / "m.safetensors"


def _flip_last_byte(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[-1] ^= 0x01
    path.write_bytes(bytes(data))


def test_pinned_checkpoint_loads_and_a_tampered_copy_is_refused(ckpt: Path, tmp_path: Path):
    w = _copy(ckpt, tmp_path / "a")
    pins = pin_weights(w)
    assert set(pins) == {"m.safetensors", "m.json"} and all(len(v) == 64 for v in pins.values())
    assert json.loads((w.parent / PINS_FILE).read_text()) == pins
    load_model(w)  # pinned and intact
    _flip_last_byte(w)
    with pytest.raises(MapnavError, match="m.safetensors has sha256 .* was changed or corrupted"):
        load_model(w)
    w2 = _copy(ckpt, tmp_path / "b")
    pin_weights(w2)
    doc = json.loads(w2.with_suffix(".json").read_text())
    doc["meta"]["refuse_threshold"] = 0.01  # a quietly edited config is as bad as edited weights
    w2.with_suffix(".json").write_text(json.dumps(doc))
    with pytest.raises(MapnavError, match="m.json has sha256"):
        load_model(w2)


@pytest.mark.parametrize("content, needle", [
    (b"{not json", r"m\.json is not valid JSON: Expecting property name"),
    (b"[1, 2]", r"m\.json is not a mapnav RoboMAP checkpoint config$"),
    (b'{"format": "mapnav-text-side"}', r"m\.json is not a mapnav RoboMAP checkpoint config$"),
    (b"\xff\xfe{}", r"m\.json: not a UTF-8 text file$"),
])
def test_a_damaged_checkpoint_config_is_one_line(ckpt: Path, tmp_path: Path, content: bytes, needle: str):
    w = _copy(ckpt, tmp_path / "c")
    w.with_suffix(".json").write_bytes(content)
    with pytest.raises(MapnavError, match=needle) as err:
        load_model(w)
    assert "\n" not in str(err.value)


def test_shipped_directory_requires_a_pin(ckpt: Path, tmp_path: Path, monkeypatch):
    shipped = tmp_path / "weights"
    w = _copy(ckpt, shipped)
    monkeypatch.setattr(model_mod, "SHIPPED_DIR", shipped)
    assert model_mod.is_shipped(w)
    with pytest.raises(MapnavError, match="no pinned sha256 for the shipped file .*python -m mapnav.robomap.model pin"):
        load_model(w)
    pin_weights(w)
    load_model(w)
    (shipped / PINS_FILE).write_text("{not json")
    with pytest.raises(MapnavError, match="pins.json is not valid JSON"):
        verify_pinned(w, required=True)


def test_the_shipped_weights_match_their_pins():
    from mapnav.robomap.grounder import SHIPPED_WEIGHTS

    if not SHIPPED_WEIGHTS.is_file():
        pytest.skip(f"{SHIPPED_WEIGHTS.name} is not shipped yet")
    pins = json.loads((SHIPPED_WEIGHTS.parent / PINS_FILE).read_text())
    assert SHIPPED_WEIGHTS.name in pins and SHIPPED_WEIGHTS.with_suffix(".json").name in pins
    verify_pinned(SHIPPED_WEIGHTS, required=True)


def test_text_encoder_files_are_pinned_and_a_changed_vocabulary_is_refused(tmp_path: Path):
    from mapnav.robomap.text import MINILM_FILES_SHA256, TextEncoder, default_model_dir, verify_files

    src = default_model_dir()
    verify_files(src, MINILM_FILES_SHA256)  # the installed files match
    assert {"tokenizer.json", "vocab.txt", "config.json"} <= set(MINILM_FILES_SHA256)
    copy = tmp_path / "minilm"
    for f in src.rglob("*"):  # links to the real files, except the one we change
        if f.is_file():
            dst = copy / f.relative_to(src)
            dst.parent.mkdir(parents=True, exist_ok=True)
            dst.symlink_to(f)
    (copy / "vocab.txt").unlink()
    (copy / "vocab.txt").write_text((src / "vocab.txt").read_text().replace("chair", "table", 1))
    with pytest.raises(MapnavError, match="vocab.txt has sha256"):
        TextEncoder(model_dir=copy).encode(["go to the chair"])
    (copy / "tokenizer.json").unlink()
    with pytest.raises(MapnavError, match="tokenizer.json is missing"):
        verify_files(copy, MINILM_FILES_SHA256)


def _calls(tree: ast.AST, dotted: str):
    mod, _, fn = dotted.rpartition(".")
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == fn \
                and isinstance(node.func.value, ast.Name) and node.func.value.id == mod:
            yield node


def _kw(call: ast.Call, name: str):
    return next((k.value for k in call.keywords if k.arg == name), None)


def test_no_pickle_loading_in_the_source_tree():
    torch_loads, np_loads = [], []
    for path in sorted((ROOT / "mapnav").rglob("*.py")) + sorted((ROOT / "planners").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for n in names:
                assert n.split(".")[0] not in {"pickle", "cPickle", "dill", "joblib", "cloudpickle", "shelve"}, \
                    f"{path}: imports {n}"
        torch_loads += [(path, c) for c in _calls(tree, "torch.load")]
        np_loads += [(path, c) for c in _calls(tree, "np.load")]
    assert [p.name for p, _ in torch_loads] == ["backbone.py"]  # the EfficientNet wheel's own file only
    (_, call), = torch_loads
    flag = _kw(call, "weights_only")
    assert isinstance(flag, ast.Constant) and flag.value is True
    assert np_loads, "expected the dataset reader's np.load calls"
    for path, call in np_loads:
        flag = _kw(call, "allow_pickle")
        assert isinstance(flag, ast.Constant) and flag.value is False, f"{path}:{call.lineno}"
