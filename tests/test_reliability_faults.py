"""Faults during a run: no plan, a stuck or tipped robot, time limits, Ctrl-C during goto and eval.

Real simulator, real planner, the oracle grounder (the shipped model is not needed); faults are real
physics (a fixed constraint holding the robot, a base flipped on its side), not mocks.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

from mapnav.grounding import Grounder, make_grounder
from mapnav.navigator import FAILED, NavConfig, Navigator
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world
from test_reliability_support import MAPNAV, run_cli, snapshot

PEN_ONLY = """# One rug, fenced in by low walls the camera sees over: every candidate is unreachable.
name: pen_only
kind: indoor
bounds: [0, 0, 8, 8]
perimeter: {height: 1.2}
walls:
  - {start: [3.2, 0.6], end: [6.8, 0.6], thickness: 0.1, height: 0.2}
  - {start: [3.2, 4.4], end: [6.8, 4.4], thickness: 0.1, height: 0.2}
  - {start: [3.2, 0.6], end: [3.2, 4.4], thickness: 0.1, height: 0.2}
  - {start: [6.8, 0.6], end: [6.8, 4.4], thickness: 0.1, height: 0.2}
objects:
  - {id: rug_pen, category: rug, pose: [5.0, 2.5, 0.0], size: [1.4, 1.4, 0.01]}
start: [1.0, 4.0, -0.5]
"""


class _Faulting(Grounder):
    """Forwards to the oracle; `fault(env)` runs once, after the first heatmap (mid-run, before driving)."""

    def __init__(self, inner, env, fault) -> None:
        self.inner, self.env, self.fault, self.name = inner, env, fault, "oracle"
        self.calls = 0

    def predict(self, view, instruction):
        heat = self.inner.predict(view, instruction)
        self.calls += 1
        if self.calls == 1:
            self.fault(self.env)
        return heat


def _run_with_fault(world, instruction, fault, config):
    with SimEnv(world) as env:
        env.reset()
        oracle = make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe)
        return Navigator(env, _Faulting(oracle, env, fault), config).run(instruction)


def test_no_reachable_goal_falls_back_then_fails_with_exit_4(tmp_path: Path):
    world = tmp_path / "pen_only.yaml"
    world.write_text(PEN_ONLY)
    p = run_cli(["goto", "go to the rug", "--grounder", "oracle", "--world", world, "--json", "--max-time", "40"],
                cwd=tmp_path)
    assert p.returncode == 4, p.stderr[-3000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["outcome"] == "failed" and out["reason"].startswith("no reachable goal: all")
    assert len(out["fallbacks"]) >= 1 and all(f["reason"] for f in out["fallbacks"])
    assert "Traceback" not in p.stderr


def test_tipped_robot_is_detected_and_fails_with_reason():
    def tip(env):  # the base on its side, as after driving off a ledge
        p, rid = env._p, env.robot.body_id
        pos, _ = p.getBasePositionAndOrientation(rid, physicsClientId=env.client_id)
        p.resetBasePositionAndOrientation(rid, [pos[0], pos[1], 0.3], p.getQuaternionFromEuler([math.pi / 2, 0, 0]),
                                          physicsClientId=env.client_id)

    r = _run_with_fault(load_world("sweepers"), "free space between the sweepers", tip, NavConfig(max_time_s=30))
    assert r.outcome == FAILED and r.reason == "the robot tipped over"
    assert r.sim_time_s < 5.0  # detected at once, not after the time limit


def test_stuck_robot_recovers_then_gives_the_candidate_up():
    def hold(env):  # a fixed joint to the world: the wheels turn, the robot does not move
        p = env._p
        p.createConstraint(env.robot.body_id, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                           list(p.getBasePositionAndOrientation(env.robot.body_id, physicsClientId=env.client_id)[0]),
                           physicsClientId=env.client_id)

    r = _run_with_fault(load_world("sweepers"), "free space between the sweepers", hold,
                        NavConfig(max_time_s=30, max_recoveries=1))
    assert r.outcome == FAILED
    assert any("looking around stopped" in e for e in r.events), r.events  # a stalled turn ends the turn
    assert r.sim_time_s < 25.0  # not the whole time limit spent turning on the spot
    assert any("recovery" in e for e in r.events), r.events
    assert any(f["reason"] == "stuck after 1 recoveries" for f in r.fallbacks), r.fallbacks
    assert r.path_length < 0.3


def test_time_limit_and_wall_clock_guard_stop_an_episode(tmp_path: Path):
    p = run_cli(["goto", "free space between the sweepers", "--grounder", "oracle", "--max-time", "1.5", "--json"],
                cwd=tmp_path)
    assert p.returncode == 4, p.stderr[-3000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["reason"] == "time limit of 2 s reached before the goal" and out["sim_time_s"] <= 1.6
    # The wall-clock guard: simulated time alone cannot keep an episode running.
    r = _run_with_fault(load_world("sweepers"), "free space between the sweepers", lambda env: time.sleep(0.3),
                        NavConfig(max_time_s=60, max_wall_s=0.2))
    assert r.outcome == FAILED and r.reason.startswith("wall-clock limit of 0 s reached"), r.reason


def _wait_for(pred, timeout: float = 90.0) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(0.02)
    return False


def test_ctrl_c_during_goto_leaves_a_valid_closed_recording(tmp_path: Path):
    from mapnav.replay import verify_recording

    rrd = tmp_path / "x.rrd"
    log = tmp_path / "stdout.txt"
    with log.open("w") as fh:
        proc = subprocess.Popen(MAPNAV + ["goto", "free space between the sweepers", "--grounder", "oracle",
                                          "--record", str(rrd), "--max-time", "60"], cwd=tmp_path, stdout=fh,
                                stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        try:
            assert _wait_for(lambda: "planned" in log.read_text()), log.read_text()
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert proc.returncode == 130, err
    assert [ln for ln in err.splitlines() if ln.strip()] == ["mapnav: interrupted"]
    assert "reached" not in log.read_text().splitlines()[-1]  # it was stopped while driving
    assert verify_recording(rrd) > 5
    assert sorted(x.name for x in tmp_path.iterdir()) == ["stdout.txt", "x.rrd"]  # no temp file left


def test_ctrl_c_during_eval_keeps_finished_episodes_and_resumes(tmp_path: Path):
    out = tmp_path / "out"
    results = out / "episodes.jsonl"
    proc = subprocess.Popen(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--out", str(out)], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: results.is_file() and results.read_text().count("\n") >= 1)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and err.strip().splitlines()[-1] == "mapnav: interrupted", err
    first = [json.loads(x) for x in results.read_text().splitlines()]
    assert 1 <= len(first) < 3, "the interrupt came too late to test resuming"
    assert not (out / "summary.json").exists()
    assert not [x for x in snapshot(out) if x.endswith(".tmp")]
    again = run_cli(["eval", "smoke", "--grounder", "oracle", "--out", out, "--json"], cwd=tmp_path)
    assert again.returncode == 0, again.stderr[-3000:]
    summary = json.loads(again.stdout.strip().splitlines()[-1])
    assert summary["ran"] == 3 - len(first)
    rows = [json.loads(x) for x in results.read_text().splitlines()]
    ids = [r["id"] for r in rows]
    assert sorted(ids) == ["smoke-between", "smoke-front", "smoke-refuse"]  # none lost, none twice
    assert rows[: len(first)] == first  # the finished rows are kept as they were


def _spawned_workers(pid: int) -> list[int]:
    """Pids of the multiprocessing spawn workers under `pid` (Linux /proc; not the resource tracker)."""
    kids = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids += [int(c) for c in (task / "children").read_text().split()]
    out = []
    for k in kids:
        try:
            cmd = Path(f"/proc/{k}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if "spawn_main" in cmd:
            out.append(k)
    return out


def test_a_killed_eval_worker_is_reported_and_the_run_resumes(tmp_path: Path):
    out = tmp_path / "out"
    results = out / "episodes.jsonl"
    proc = subprocess.Popen(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--out", str(out), "--workers", "2"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: len(_spawned_workers(proc.pid)) == 2)
        assert _wait_for(lambda: results.is_file() and results.read_text().count("\n") >= 1)
        os.kill(_spawned_workers(proc.pid)[0], signal.SIGKILL)
        _, err = proc.communicate(timeout=60)  # before: multiprocessing.Pool waited forever here
    finally:
        if proc.poll() is None:
            proc.kill()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    first = [json.loads(x) for x in results.read_text().splitlines()]
    if proc.returncode == 0:  # the killed worker had already finished the last episode
        assert len(first) == 3
        return
    assert proc.returncode == 1 and lines[-1].startswith("mapnav: error: an eval worker process died"), err
    assert "Traceback" not in err
    again = run_cli(["eval", "smoke", "--grounder", "oracle", "--out", out, "--json"], cwd=tmp_path)
    assert again.returncode == 0, again.stderr[-3000:]
    rows = [json.loads(x) for x in results.read_text().splitlines()]
    assert sorted(r["id"] for r in rows) == ["smoke-between", "smoke-front", "smoke-refuse"]
    assert rows[: len(first)] == first
