"""Killing `mapnav eval` midway (SIGTERM to its process group) and re-running finishes the rest once."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

from test_eval_cli import MAPNAV, _eval, _rows  # the eval-CLI helpers, shared


def test_interrupted_eval_resumes_without_repeating(tmp_path: Path):
    out = tmp_path / "out"
    proc = subprocess.Popen(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--out", str(out), "--workers", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    results = out / "episodes.jsonl"
    try:
        t_end = time.monotonic() + 90
        while time.monotonic() < t_end and not (results.is_file() and results.read_text().count("\n") >= 1):
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    first = _rows(out)
    assert 1 <= len(first) < 3, "kill came too late to test resuming"
    assert not (out / "summary.json").exists()
    again = _eval(out, "--workers", "1")
    assert again.returncode == 0, again.stderr
    assert "already in" in again.stderr
    summary = json.loads(again.stdout.strip().splitlines()[-1])
    assert summary["ran"] == 3 - len(first)
    rows = _rows(out)
    assert len(rows) == 3
    assert all(rows[k] == v for k, v in first.items())  # finished rows kept as they were
