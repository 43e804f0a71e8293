"""`mapnav show` through the real CLI: PNGs for good worlds, exit 2 and one line for bad files or paths."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _show(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mapnav.cli", "show", *args], capture_output=True, text=True,
                          timeout=120)


def test_show_default_world_writes_a_png(tmp_path: Path):
    out = tmp_path / "x.png"
    res = _show("sweepers", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert out.read_bytes()[:8] == PNG_MAGIC and out.stat().st_size > 20_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.png"]  # no temporary left behind


def test_show_generated_world_with_seed(tmp_path: Path):
    out = tmp_path / "gen.png"
    res = _show("random-outdoor", "--seed", "4", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert out.read_bytes()[:8] == PNG_MAGIC and "random-outdoor-4" in res.stdout


GOOD = """name: bad
kind: indoor
bounds: [0, 0, 6, 6]
perimeter: {}
start: [1.0, 3.0, 0.0]
objects:
  - {category: chair, pose: [3.0, 3.0, 0.0]}
"""


@pytest.mark.parametrize(
    "text, line, words",
    [
        (GOOD.replace("perimeter: {}", "perimeter: {}\nwindows: 3"), 5, "unknown key"),
        (GOOD.replace("bounds: [0, 0, 6, 6]", "bounds: [0, 0, 6, 6"), None, "malformed YAML"),
        (GOOD.replace("category: chair", "category: piano"), 7, "unknown category"),
    ],
)
def test_bad_world_files_exit_2_with_one_line(tmp_path: Path, text: str, line: int | None, words: str):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    out = tmp_path / "never.png"
    res = _show(str(bad), "--out", str(out))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert str(bad) in lines[0] and words in lines[0]
    if line is not None:
        assert f"{bad}:{line}:" in lines[0]
    else:
        assert f"{bad}:" in lines[0]  # the YAML error carries a line too
    assert not out.exists()


def test_unknown_world_and_unwritable_path_exit_2(tmp_path: Path):
    res = _show("no_such_world", "--out", str(tmp_path / "a.png"))
    assert res.returncode == 2 and "unknown world" in res.stderr and "sweepers" in res.stderr
    res = _show("sweepers", "--out", str(tmp_path / "missing_dir" / "a.png"))
    assert res.returncode == 2 and "does not exist" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
