"""`mapnav eval` end to end on the smoke suite with the oracle grounder (real sim, planner, files)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mapnav.episodes.runner import WALL_CLOCK_FIELDS

MAPNAV = [sys.executable, "-m", "mapnav.cli"]


def _eval(out: Path, *extra: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--out", str(out), "--json", *extra],
                          capture_output=True, text=True, timeout=timeout)


def _rows(out: Path) -> dict[str, dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert len({r["id"] for r in rows}) == len(rows), "an episode ran twice"
    return {r["id"]: {k: v for k, v in r.items() if k not in WALL_CLOCK_FIELDS} for r in rows}


def test_smoke_suite_end_to_end_and_same_rows_with_two_workers(tmp_path: Path):
    one = _eval(tmp_path / "w1", "--workers", "1")
    assert one.returncode == 0, one.stderr
    summary = json.loads(one.stdout.strip().splitlines()[-1])
    o = summary["grounders"]["oracle"]["overall"]
    assert o["episodes"] == 3 and o["reach_success"] == 1.0
    assert o["refusal"]["recall"] == 1.0 and o["refusal"]["false_refusals"] == 0
    assert 0.5 < o["spl"] <= 1.0 and o["grounding_hit"] == 1.0
    rows = _rows(tmp_path / "w1")
    between = rows["smoke-between"]
    assert between["success"] and between["distance_to_region"] == 0.0 and between["collisions"] == 0
    # SPL = l / max(l, p) with the row's own l and p (success); l and p are stored rounded, so the last
    # digit may differ by one
    assert between["spl"] == pytest.approx(between["shortest_path_length"] / max(between["shortest_path_length"],
                                                                                 between["path_length"]), abs=2e-4)
    assert rows["smoke-refuse"]["outcome"] == "refused" and rows["smoke-refuse"]["spl"] is None
    for f in ("summary.json", "report.md", "plots/success_by_relation.png"):
        assert (tmp_path / "w1" / f).is_file(), f
    report = (tmp_path / "w1" / "report.md").read_text()
    assert "| between |" in report and "| indoor |" in report
    # what the grounder understood: in every row, and understanding accuracy per relation in the report
    assert between["understood"] == {"relation": "between", "objects": ["sweeper", "sweeper"], "confidence": 1.0}
    assert all(r["understood_right"] for r in rows.values()) and o["understood"] == 1.0
    assert summary["grounders"]["oracle"]["by_relation"]["between"]["understood"] == 1.0
    assert "understood %" in report
    # Same rows (minus wall-clock fields) with two worker processes.
    two = _eval(tmp_path / "w2", "--workers", "2")
    assert two.returncode == 0, two.stderr
    assert _rows(tmp_path / "w2") == rows
