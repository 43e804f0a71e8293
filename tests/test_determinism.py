"""Runs repeat exactly: the same world, seed, start, instruction and grounder give the same trajectory hash,
from `goto` run twice in fresh processes and from `eval` with 1 or 2 worker processes."""

from __future__ import annotations

import json
from pathlib import Path

from test_reliability_support import run_cli, suite_text

GOTO = ["goto", "stop in front of the sweeper", "--grounder", "oracle", "--start", "1.5,4.0,-0.35", "--json",
        "--max-time", "40"]


def _goto(tmp_path: Path, *extra: str) -> dict:
    p = run_cli([*GOTO, *extra], cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_goto_twice_gives_the_same_trajectory_hash(tmp_path: Path):
    a, b = _goto(tmp_path), _goto(tmp_path)
    assert len(a["trajectory_sha256"]) == 64 and a["path_length"] > 0.5
    assert a["trajectory_sha256"] == b["trajectory_sha256"]
    assert a["final_pose"] == b["final_pose"] and a["sim_time_s"] == b["sim_time_s"]
    # The hash is of the poses: another start gives another trajectory and another hash.
    c = _goto(tmp_path, "--start", "1.5,3.8,-0.35")
    assert c["trajectory_sha256"] != a["trajectory_sha256"]


def test_eval_rows_carry_the_same_hashes_with_one_or_two_workers(tmp_path: Path):
    suite = tmp_path / "pair.yaml"
    second = suite_text(id="e2", start="[1.5, 4.0, -0.35]", instruction="stop in front of the sweeper",
                        goal="{relation: in_front_of, objects: [sweeper]}").split("episodes:\n", 1)[1]
    suite.write_text(suite_text(id="e1") + second)
    hashes = {}
    for workers in ("1", "2"):
        out = tmp_path / f"w{workers}"
        p = run_cli(["eval", suite, "--grounder", "oracle", "--workers", workers, "--out", out, "--json"],
                    cwd=tmp_path)
        assert p.returncode == 0, p.stderr[-3000:]
        rows = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
        hashes[workers] = {r["id"]: r["trajectory_sha256"] for r in rows}
    assert sorted(hashes["1"]) == ["e1", "e2"]
    assert all(len(h) == 64 for h in hashes["1"].values())
    assert hashes["1"]["e1"] != hashes["1"]["e2"]
    assert hashes["1"] == hashes["2"]
