"""Headless entry points in a fresh interpreter: no nanobind leak warnings at exit, a working CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

_PLAN_ALL = """
import numpy as np
from planners import LETHAL, PLANNERS, GridCostmap, grid_astar, plan
cost = np.zeros((80, 80), np.uint8); cost[:60, 40] = LETHAL
cm = GridCostmap(cost, (0.0, 0.0), 0.05)
ok = [plan(cm, (0.5, 0.5, 0.0), (3.5, 0.5, None), planner=n,
           time_budget_s=None if PLANNERS[n].iterations else 1.0).success for n in PLANNERS]
ok.append(plan(cm, (0.5, 0.5, 0.0), (3.5, 0.5, 1.0), space="reeds_shepp").success)
ok.append(plan(cm, (0.5, 0.5, 0.0), (2.01, 0.5, None)).status == "invalid_goal")
ok.append(grid_astar(cm, (0.5, 0.5), (3.5, 0.5)).success)
print(sum(ok), len(ok))
"""


def _run(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=60)


def test_planning_then_exiting_prints_nothing_on_stderr() -> None:
    proc = _run(["-c", _PLAN_ALL])
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no "nanobind: leaked N instances", no OMPL log lines
    assert proc.stdout.split() == ["8", "8"]


def test_cli_plans_saves_the_path_and_rejects_bad_input(tmp_path: Path) -> None:
    cost = np.zeros((80, 80), np.uint8)
    cost[:60, 40] = 254
    np.save(tmp_path / "cm.npy", cost)
    out = tmp_path / "path.npy"
    base = ["-m", "planners", str(tmp_path / "cm.npy"), "--origin", "0,0", "--resolution", "0.05",
            "--start", "0.5,0.5,0"]
    proc = _run([*base, "--goal", "3.5,0.5", "--astar", "--out", str(out)])
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    summary = json.loads(proc.stdout)
    assert summary["success"] and summary["planner"] == "rrtconnect" and summary["astar"]["success"]
    path = np.load(out)
    assert path.shape[1] == 3 and np.allclose(path[-1, :2], (3.5, 0.5))
    assert summary["length_m"] < 1.1 * summary["astar"]["length_m"]

    proc = _run([*base, "--goal", "2.01,0.5,0"])
    assert proc.returncode == 1 and json.loads(proc.stdout)["status"] == "invalid_goal"
    proc = _run([*base, "--goal", "3.5,0.5", "--planner", "nope"])
    assert proc.returncode == 2 and proc.stderr.strip().startswith("error: unknown planner 'nope'; valid:")
