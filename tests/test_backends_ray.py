"""The Ray backend on a local Ray (2 CPUs) started by this module: the same rows and shards as the local
backend, a failing task retried once then reported, cancellation, and the one-line errors.

Ray is the `ray` extra, which CI installs: without it this module fails at import, it does not skip.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import closing
from dataclasses import replace
from pathlib import Path

import pytest
import ray

from mapnav.backends import LocalBackend, RayBackend, TaskFailed, TasksFailed, shared_cache_root
from mapnav.episodes.evaluate import raise_if_failed, run_suite
from mapnav.episodes.runner import WALL_CLOCK_FIELDS
from mapnav.episodes.suite import load_suite
from mapnav.robomap.datagen import DatagenConfig, generate

MAPNAV = [sys.executable, "-m", "mapnav.cli"]
CPUS = 2


@pytest.fixture(scope="module")
def cluster():
    """A local Ray with 2 CPUs for the whole module; its address lets a CLI subprocess join it."""
    # The helpers below travel to the workers by value: the workers cannot import this test module.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    backend = RayBackend(num_cpus=CPUS)  # a Ray started in this process, as the CLI starts one
    yield ray.get_runtime_context().gcs_address
    backend.close()
    ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def _quiet(message: str) -> None:
    pass


def _rows(out: Path) -> dict[str, dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert len({(r["grounder"], r["id"]) for r in rows}) == len(rows), "an episode ran twice"
    return {f"{r['grounder']}/{r['id']}": {k: v for k, v in r.items() if k not in WALL_CLOCK_FIELDS + ("plot",)}
            for r in rows}


def test_eval_on_ray_gives_the_local_rows(cluster, tmp_path: Path):
    """The smoke suite with the oracle, and one episode with the shipped model (its weights and the text
    encoder reach the workers through the object store): the same rows, hashes and outcomes."""
    suite = load_suite("smoke")
    one = replace(suite, episodes=suite.episodes[:1])
    local = run_suite(suite, ["oracle"], tmp_path / "local", backend=LocalBackend(2), progress=False, log=_quiet)
    on_ray = run_suite(suite, ["oracle"], tmp_path / "ray", backend=RayBackend(), progress=False, log=_quiet)
    assert on_ray["backend"] == "ray" and on_ray["ran"] == 3 and on_ray["task_failures"] == []
    assert _rows(tmp_path / "ray") == _rows(tmp_path / "local")
    assert [r["outcome"] for r in _rows(tmp_path / "ray").values()].count("reached") == 2
    assert local["grounders"]["oracle"]["overall"]["success"] == on_ray["grounders"]["oracle"]["overall"]["success"] == 1.0

    run_suite(one, ["robomap"], tmp_path / "local-model", backend=LocalBackend(2), progress=False, log=_quiet)
    run_suite(one, ["robomap"], tmp_path / "ray-model", backend=RayBackend(), progress=False, log=_quiet)
    model_rows = _rows(tmp_path / "ray-model")
    assert model_rows == _rows(tmp_path / "local-model") and len(model_rows) == 1
    # The workers loaded the files from the unpacked copy of the object store's bytes.
    unpacked = [d for d in shared_cache_root().iterdir() if not d.name.startswith(".")]
    shipped = Path(__file__).resolve().parents[1] / "mapnav/robomap/weights/robomap-sim-small.safetensors"
    digest = hashlib.sha256(shipped.read_bytes()).hexdigest()
    assert any(hashlib.sha256((d / "weights" / shipped.name).read_bytes()).hexdigest() == digest
               for d in unpacked if (d / "weights" / shipped.name).is_file())


def _shard_digests(out: Path) -> dict[str, str]:
    """file -> sha256 of its bytes, for the shards and the manifest (numpy writes fixed zip timestamps)."""
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(out.iterdir())
            if p.name.startswith("shard_") or p.name == "manifest.json"}


def test_datagen_on_ray_writes_the_local_shards(cluster, tmp_path: Path):
    cfg = DatagenConfig(worlds=2, views_per_world=2, samples_per_view=2, worlds_per_shard=1)
    local = generate(tmp_path / "local", cfg, workers=1, progress=False)
    on_ray = generate(tmp_path / "ray", cfg, backend=RayBackend(), progress=False)
    assert on_ray["failed"] == [] and on_ray["shards"] == local["shards"] == 4
    assert (on_ray["frames"], on_ray["samples"]) == (local["frames"], local["samples"]) and local["samples"] > 0
    a, b = _shard_digests(tmp_path / "local"), _shard_digests(tmp_path / "ray")
    assert a == b and len(a) == 5  # four shards and the manifest, byte for byte


def _raylets() -> set[int]:
    out = set()
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if b"raylet" in (p / "cmdline").read_bytes().split(b"\0")[0]:
                    out.add(int(p.name))
            except OSError:
                continue
    return out


def test_datagen_cli_on_a_ray_started_in_process_matches_and_leaves_nothing_running(cluster, tmp_path: Path):
    before = _raylets()
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    args = ["--worlds", "1", "--views", "2", "--samples-per-view", "2"]
    for name, extra in (("local", ["--workers", "1"]), ("ray", ["--backend", "ray", "--workers", "2"])):
        p = subprocess.run(MAPNAV + ["datagen", str(tmp_path / name), *args, *extra], capture_output=True, text=True,
                           timeout=300, env=env)
        assert p.returncode == 0, p.stderr[-3000:]
        assert "Traceback" not in p.stderr
    assert _shard_digests(tmp_path / "ray") == _shard_digests(tmp_path / "local") != {}
    assert _raylets() == before  # the Ray the command started stopped with it


def _attempt(marker: Path, mode: str, value: int) -> int:
    """A task: 'ok' returns, 'flaky' raises on its first try, 'crash' kills its worker on the first try,
    'broken' always raises. Every try leaves a line in marker (tasks run in other processes)."""
    tries = len(marker.read_text().splitlines()) if marker.exists() else 0
    with marker.open("a") as f:
        f.write(f"try {tries + 1}\n")
    if mode == "broken" or (mode == "flaky" and tries == 0):
        raise RuntimeError(f"task {value} failed on try {tries + 1}")
    if mode == "crash" and tries == 0:
        os._exit(1)
    return value * 10


def _task(item, files):
    marker, mode, value = item
    return _attempt(Path(marker), mode, value)


def _niceness(item, files):
    return os.nice(0)


def test_ray_workers_run_at_the_drivers_priority(cluster):
    """Ray's default would run them 15 nice levels lower: slower than local workers on a busy machine."""
    assert dict(RayBackend().map(_niceness, [0, 1])) == {0: os.nice(0), 1: os.nice(0)}


def test_a_failing_task_is_retried_once_then_reported(cluster, tmp_path: Path):
    modes = ["ok", "flaky", "crash", "broken"]
    items = [(str(tmp_path / f"{m}.tries"), m, i) for i, m in enumerate(modes)]
    results = dict(RayBackend().map(_task, items))
    assert results[0] == 0 and results[1] == 10 and results[2] == 20
    assert isinstance(results[3], TaskFailed) and "task 3 failed on try 2" in results[3].error
    tries = {m: len((tmp_path / f"{m}.tries").read_text().splitlines()) for m in modes}
    assert tries == {"ok": 1, "flaky": 2, "crash": 2, "broken": 2}


def test_a_failed_episode_is_reported_in_the_summary_and_the_rest_written(cluster, tmp_path: Path):
    suite = load_suite("smoke")
    good = suite.episodes[0]
    broken = good.model_copy(update={"id": "broken", "world": "no-such-world"})
    two = replace(suite, episodes=(broken, good))
    summary = run_suite(two, ["oracle"], tmp_path, backend=RayBackend(), progress=False, log=_quiet)
    assert summary["ran"] == 1 and [(f["grounder"], f["id"]) for f in summary["task_failures"]] == [("oracle", "broken")]
    assert "no-such-world" in summary["task_failures"][0]["error"]
    assert list(_rows(tmp_path)) == [f"oracle/{good.id}"]
    assert "oracle/broken: " in (tmp_path / "report.md").read_text()
    with pytest.raises(TasksFailed, match="1 episode task"):
        raise_if_failed(summary)


def _sleep_task(item, files):
    time.sleep(item)
    return item


def test_closing_the_results_cancels_the_outstanding_tasks(cluster):
    """A driver that stops reading (Ctrl-C, an error) cancels what is queued and running: the cluster's
    CPUs are free again long before the 300 s tasks would end."""
    results = RayBackend().map(_sleep_task, [0.1] + [300.0] * 5)
    with closing(results):
        first = next(results)
        assert first == (0, 0.1)
        deadline = time.monotonic() + 30
        while ray.available_resources().get("CPU", 0) > 0 and time.monotonic() < deadline:
            time.sleep(0.2)  # wait until two 60 s tasks are running
        assert ray.available_resources().get("CPU", 0) == 0
    t0 = time.monotonic()
    while ray.available_resources().get("CPU", 0) < CPUS and time.monotonic() - t0 < 90:
        time.sleep(0.2)
    freed_s = time.monotonic() - t0
    assert ray.available_resources().get("CPU", 0) == CPUS, "the cancelled tasks still hold the CPUs"
    assert freed_s < 90


def _wait_for(cond, timeout: float = 180.0) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.1)
    return False


def test_ctrl_c_on_ray_keeps_finished_rows_and_the_run_resumes(cluster, tmp_path: Path):
    out = tmp_path / "out"
    results = out / "episodes.jsonl"
    proc = subprocess.Popen(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--out", str(out), "--backend", "ray",
                                      "--address", cluster], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: results.is_file() and results.read_text().count("\n") >= 1)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and err.strip().splitlines()[-1] == "mapnav: interrupted", err
    assert "Traceback" not in err
    first = [json.loads(x) for x in results.read_text().splitlines()]
    assert 1 <= len(first) < 3, "the interrupt came too late to test resuming"
    assert not (out / "summary.json").exists()
    assert _wait_for(lambda: ray.available_resources().get("CPU", 0) == CPUS, 30), "tasks left running"
    again = subprocess.run(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--out", str(out), "--json"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-3000:]
    assert json.loads(again.stdout.strip().splitlines()[-1])["ran"] == 3 - len(first)
    rows = [json.loads(x) for x in results.read_text().splitlines()]
    assert sorted(r["id"] for r in rows) == ["smoke-between", "smoke-front", "smoke-refuse"]
    assert rows[: len(first)] == first


def _one_line_exit_2(proc: subprocess.CompletedProcess) -> str:
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and lines[0].startswith("mapnav: error: "), proc.stderr
    return lines[0]


def test_an_unreachable_address_exits_2_with_one_line(tmp_path: Path):
    t0 = time.monotonic()
    p = subprocess.run(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--backend", "ray", "--address",
                                 "127.0.0.1:1", "--out", str(tmp_path / "a")], capture_output=True, text=True,
                       timeout=120)
    assert "cannot reach a Ray cluster at 127.0.0.1:1" in _one_line_exit_2(p)
    env = {**os.environ, "RAY_ADDRESS": "127.0.0.1:1"}  # the default address
    p = subprocess.run(MAPNAV + ["datagen", str(tmp_path / "d"), "--worlds", "1", "--backend", "ray"],
                       capture_output=True, text=True, timeout=120, env=env)
    assert "cannot reach a Ray cluster at 127.0.0.1:1" in _one_line_exit_2(p)
    assert time.monotonic() - t0 < 60
    p = subprocess.run(MAPNAV + ["eval", "smoke", "--grounder", "oracle", "--address", "127.0.0.1:1",
                                 "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=120)
    assert "--address is for --backend ray" in _one_line_exit_2(p)
    assert not (tmp_path / "a" / "episodes.jsonl").exists()


def test_without_ray_the_ray_backend_exits_2_saying_how_to_install_it(tmp_path: Path):
    for args in (["eval", "smoke", "--grounder", "oracle", "--out", str(tmp_path / "e")],
                 ["datagen", str(tmp_path / "d"), "--worlds", "1"]):
        code = ("import sys; sys.modules['ray'] = None  # as if Ray were not installed\n"
                f"from mapnav.cli import main; main({args + ['--backend', 'ray']!r})")
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
        assert "pip install 'mapnav[ray]'" in _one_line_exit_2(p)
