"""Shared helpers for the reliability tests (imported by test_reliability_*.py): run the real CLI,
snapshot directories, make bad inputs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

MAPNAV = [sys.executable, "-m", "mapnav.cli"]
LONG = "go to the chair " * 40  # 640 characters: over the 500-character limit


def run_cli(args: list[str], cwd: Path, timeout: float = 180, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(MAPNAV + [str(a) for a in args], capture_output=True, text=True, timeout=timeout,
                          cwd=cwd, env={**os.environ, **(env or {})})


def snapshot(*dirs: Path) -> set[str]:
    """Every path (files, dirs, hidden temp files) under `dirs`."""
    out: set[str] = set()
    for d in dirs:
        for root, subdirs, files in os.walk(d):
            out.update(os.path.join(root, n) for n in subdirs + files)
    return out


def assert_one_line_error(p: subprocess.CompletedProcess, needle: str) -> None:
    """Exit 2, exactly one non-empty line on stderr (starting `mapnav: error:`), containing `needle`, no traceback."""
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2, (p.returncode, p.stderr[-3000:])
    assert "Traceback" not in p.stderr, p.stderr[-3000:]
    assert len(lines) == 1, p.stderr[-3000:]
    assert lines[0].startswith("mapnav: error: "), lines[0]
    assert needle.lower() in lines[0].lower(), (needle, lines[0])


def write_tiny_checkpoints(d: Path) -> dict[str, Path]:
    """A valid tiny RoboMAP checkpoint (random weights) and broken variants of it, in `d`."""
    import torch
    from safetensors.torch import save_file

    from mapnav.robomap.model import build_model, save_model

    d.mkdir(parents=True, exist_ok=True)
    tiny = d / "tiny.safetensors"
    torch.manual_seed(0)
    save_model(build_model("sim-small", pretrained_trunk=False), tiny)
    raw, doc = tiny.read_bytes(), (d / "tiny.json").read_text()
    paths = {"tiny": tiny}
    (d / "trunc.safetensors").write_bytes(raw[: len(raw) // 2])
    (d / "trunc.json").write_text(doc)
    paths["trunc"] = d / "trunc.safetensors"
    save_file({"foo": torch.zeros(3)}, str(d / "foreign.safetensors"))
    (d / "foreign.json").write_text(doc)
    paths["foreign"] = d / "foreign.safetensors"
    (d / "nojson.safetensors").write_bytes(raw)
    paths["nojson"] = d / "nojson.safetensors"
    (d / "garbage.safetensors").write_bytes(b"\x00" * 100)
    (d / "garbage.json").write_text(doc)
    paths["garbage"] = d / "garbage.safetensors"
    return paths


EPISODE = """  - id: {id}
    world: {world}
    seed: 0
    start: {start}
    instruction: {instruction}
    goal: {goal}
    expect: {expect}
"""


def suite_text(**fields) -> str:
    base = dict(id="e1", world="sweepers", start="[1.5, 4.0, 0.0]", instruction="the space between both sweepers",
                goal="{relation: between, objects: [sweeper, sweeper]}", expect="reach")
    base.update(fields)
    return "max_time: 40\nepisodes:\n" + EPISODE.format(**base)


WORLD_MALFORMED = "name: bad\nkind: indoor\nbounds: [0, 0, 8\n"
WORLD_SCHEMA = ("name: bad\nkind: indoor\nbounds: [0, 0, 8, 8]\nstart: [1, 1, 0]\nobjects:\n"
                "  - {category: chair, pose: [2, 2, 0], colour: red}\n")
WORLD_UNKNOWN_KEY = "name: bad\nkind: indoor\nbounds: [0, 0, 8, 8]\nstart: [1, 1, 0]\nfloor: lava\n"


def make_inputs(d: Path) -> Path:
    """Bad world, suite and recording files in `d`."""
    (d / "world_malformed.yaml").write_text(WORLD_MALFORMED)
    (d / "world_schema.yaml").write_text(WORLD_SCHEMA)
    (d / "world_unknown_key.yaml").write_text(WORLD_UNKNOWN_KEY)
    (d / "world_binary.yaml").write_bytes(b"\xff\xfe\x00name")
    (d / "suite_malformed.yaml").write_text("episodes:\n  - {id: e1, world: sweepers, start: [1.5, 4.0, 0.0\n")
    (d / "suite_unknown_key.yaml").write_text(suite_text() + "    speed: 3\n")
    (d / "suite_nan.yaml").write_text(suite_text(start="[.nan, 4.0, 0.0]"))
    (d / "suite_off.yaml").write_text(suite_text(start="[100, 4.0, 0.0]"))
    (d / "suite_obstacle.yaml").write_text(suite_text(start="[0.0, 0.0, 0.0]"))
    (d / "suite_world.yaml").write_text(suite_text(world="atlantis"))
    (d / "suite_blank.yaml").write_text(suite_text(instruction='"   "'))
    (d / "suite_long.yaml").write_text(suite_text(instruction=f'"{LONG.strip()}"'))
    (d / "suite_relation.yaml").write_text(suite_text(goal="{relation: hover, objects: [sweeper]}"))
    (d / "suite_dup.yaml").write_text(suite_text() + suite_text().split("episodes:\n", 1)[1])
    (d / "suite_empty.yaml").write_text("episodes: []\n")
    (d / "corrupt.rrd").write_bytes(bytes(range(256)) * 4)
    (d / "empty.rrd").write_bytes(b"")
    return d


def run_bad_input_case(args: list, needle: str, F: Path, tmp_path: Path) -> None:
    """Run one bad-input case in a fresh working directory W; assert one line, exit 2, nothing left behind.

    Arguments "F/..." name inputs in F, "W/..." paths in W (which holds a regular file `regular`)."""
    W = tmp_path / "work"
    W.mkdir()
    (W / "regular").write_text("a regular file\n")
    args = [a.replace("F/", f"{F}/", 1).replace("W/", f"{W}/", 1) if a.startswith(("F/", "W/")) else
            (str(F) if a == "F" else a) for a in map(str, args)]
    before = snapshot(F, W)
    p = run_cli(args, cwd=W)
    assert_one_line_error(p, needle)
    assert snapshot(F, W) == before, sorted(snapshot(F, W) - before)


def test_snapshot_sees_hidden_temp_files(tmp_path: Path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / ".x.rrd.1234.tmp").write_text("")
    assert snapshot(tmp_path) == {str(tmp_path / "a"), str(tmp_path / "a" / ".x.rrd.1234.tmp")}
