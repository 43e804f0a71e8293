"""Eval resume is keyed on the grounder, its weights' sha256 and each episode's content: a results
directory from another run stops `mapnav eval` with exit 2 naming the row; --fresh starts over;
summary.json covers every grounder in episodes.jsonl."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from test_eval_cli import MAPNAV

from mapnav.commands.eval import run_eval
from mapnav.episodes.resume import episode_sha256, weights_sha256
from mapnav.episodes.suite import load_suite
from mapnav.errors import MapnavError

SUITE = """description: one absent target (a quick refusal)
max_time: 30
episodes:
  - id: absent-piano
    world: sweepers
    seed: 0
    start: [1.5, 4.0, 0.0]
    instruction: {instruction}
    goal: {{relation: at, objects: [grand_piano]}}
    expect: refuse
"""


def _suite(tmp_path: Path, instruction: str = "go to the grand piano") -> Path:
    path = tmp_path / "one.yaml"
    path.write_text(SUITE.format(instruction=instruction))
    return path


def _eval(suite: Path, out: Path, grounder: str, fresh: bool = False) -> dict:
    return run_eval(str(suite), grounder, out=out, progress=False, log=lambda m: None, fresh=fresh)


def _lines(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]


def test_resume_checks_weights_and_episode_content_and_fresh_starts_over(tmp_path: Path) -> None:
    suite, out = _suite(tmp_path), tmp_path / "out"
    _eval(suite, out, "oracle")
    (row,) = _lines(out)
    s = load_suite(str(suite))
    assert row["episode_sha256"] == episode_sha256(s.episodes[0], 30.0) and row["weights_sha256"] is None

    # Rows of another grounder are kept, and the summary covers them (nothing runs: oracle is done).
    robomap_row = {**row, "grounder": "robomap", "weights_sha256": weights_sha256("robomap", None)}
    with (out / "episodes.jsonl").open("a") as fh:
        fh.write(json.dumps(robomap_row, sort_keys=True) + "\n")
    summary = _eval(suite, out, "oracle")
    assert summary["ran"] == 0 and set(summary["grounders"]) == {"oracle", "robomap"}
    assert set(json.loads((out / "summary.json").read_text())["grounders"]) == {"oracle", "robomap"}
    assert summary["weights_sha256"] == {"oracle": None, "robomap": robomap_row["weights_sha256"]}

    # The robomap row's weights are not the shipped ones: a robomap run into this directory exits 2.
    text = (out / "episodes.jsonl").read_text()
    (out / "episodes.jsonl").write_text(text.replace(robomap_row["weights_sha256"], "0" * 64))
    before = (out / "episodes.jsonl").read_text()
    other = subprocess.run(MAPNAV + ["eval", str(suite), "--out", str(out), "--grounder", "robomap"],
                           capture_output=True, text=True, timeout=120)
    assert other.returncode == 2 and len(other.stderr.strip().splitlines()) == 1, other.stderr
    assert "row robomap/absent-piano was run with other robomap weights (sha256 000000000000" in other.stderr
    assert "--fresh" in other.stderr and (out / "episodes.jsonl").read_text() == before

    # An edited episode stops any run, naming the row; so does a row without fingerprints.
    edited = _suite(tmp_path, "drive to the grand piano")
    with pytest.raises(MapnavError, match="row oracle/absent-piano: episode 'absent-piano' changed since the row"):
        _eval(edited, out, "oracle")
    assert (out / "episodes.jsonl").read_text() == before
    bare = {k: v for k, v in row.items() if k not in ("episode_sha256", "weights_sha256")}
    (out / "episodes.jsonl").write_text(json.dumps(bare) + "\n")
    with pytest.raises(MapnavError, match="without resume fingerprints"):
        _eval(suite, out, "oracle")

    # --fresh starts over: one row, of the edited episode, and only the grounders of this run.
    summary = _eval(edited, out, "oracle", fresh=True)
    (new,) = _lines(out)
    assert new["grounder"] == "oracle" and new["instruction"] == "drive to the grand piano"
    assert new["episode_sha256"] == episode_sha256(load_suite(str(edited)).episodes[0], 30.0)
    assert set(summary["grounders"]) == {"oracle"} and summary["ran"] == 1


def test_the_weights_fingerprint_covers_every_file_the_grounder_decides_with(tmp_path):
    """robomap decides with its image checkpoint, text side, ground stream and confidence calibration:
    a change to any of them is another fingerprint (rows from before do not resume); the image-only
    grounders read the checkpoint and the text side."""
    import shutil

    from mapnav.robomap.grounder import SHIPPED_WEIGHTS, grounder_files

    assert set(grounder_files("robomap")) == {"image", "text_side", "stream", "stream_config", "confidence"}
    assert set(grounder_files("robomap-image")) == set(grounder_files("point")) == {"image", "text_side"}
    copy = tmp_path / "w.safetensors"
    shutil.copyfile(SHIPPED_WEIGHTS, copy)
    assert weights_sha256("robomap", copy) == weights_sha256("robomap", None)
    assert weights_sha256("robomap", None) != weights_sha256("robomap-image", None)
    with copy.open("r+b") as fh:
        fh.seek(-1, 2)
        last = fh.read(1)
        fh.seek(-1, 2)
        fh.write(bytes([last[0] ^ 1]))
    assert weights_sha256("robomap", copy) != weights_sha256("robomap", None)
    assert weights_sha256("oracle", None) is None
