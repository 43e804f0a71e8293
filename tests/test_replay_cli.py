"""`mapnav replay`: missing/corrupt files and no display are exit 2; --web serves and dies cleanly."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

MAPNAV = [sys.executable, "-m", "mapnav.cli"]


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    from mapnav.replay import Recorder

    path = tmp_path_factory.mktemp("rrd") / "run.rrd"
    with Recorder(path, name="test", instruction="go to the chair") as rec:
        rec.on_event(0.0, "start", "INFO")
        rec.on_plan(None, np.array([[0.0, 0.0], [1.0, 1.0]]))
    return path


def _replay(*args, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(MAPNAV + ["replay", *args], capture_output=True, text=True, timeout=60, env=env)


@pytest.mark.parametrize("content", [None, b"", b"not a recording at all", "truncated"])
def test_missing_or_corrupt_file_is_exit_2(tmp_path: Path, recording: Path, content):
    f = tmp_path / "x.rrd"
    if content == "truncated":
        f.write_bytes(recording.read_bytes()[:200])
    elif content is not None:
        f.write_bytes(content)
    r = _replay(str(f), "--web")
    assert r.returncode == 2, r
    assert len(r.stderr.strip().splitlines()) == 1 and str(f) in r.stderr


def test_no_display_says_so(recording: Path):
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    r = _replay(str(recording), env=env)
    assert r.returncode == 2 and "--web" in r.stderr and "DISPLAY" in r.stderr


def _free_port_pair() -> int:
    for _ in range(50):
        with socket.socket() as a, socket.socket() as b:
            a.bind(("127.0.0.1", 0))
            port = a.getsockname()[1]
            try:
                b.bind(("127.0.0.1", port + 1))
            except OSError:
                continue
            if port < 65000:
                return port
    raise RuntimeError("no free port pair")


def test_web_serves_http_200_and_stops_with_its_group(recording: Path):
    port = _free_port_pair()
    proc = subprocess.Popen(MAPNAV + ["replay", str(recording), "--web", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        line = ""
        t_end = time.monotonic() + 40
        while time.monotonic() < t_end and "http://" not in line:
            line = proc.stdout.readline()
            if not line and proc.poll() is not None:
                break
        # One address, the one that opens the recording (the bare viewer address opens a welcome page).
        urls = re.findall(r"http://\S+", line)
        assert urls == [f"http://127.0.0.1:{port}/?url=rerun%2Bhttp://127.0.0.1:{port + 1}/proxy"], \
            (line, proc.stderr.read() if proc.poll() is not None else "")
        m = re.match(r"(http://127\.0\.0\.1:\d+)/", urls[0])
        with urllib.request.urlopen(urls[0], timeout=5) as resp:
            assert resp.status == 200
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=15)
        # The viewer ran in its own group (the wrapper's Rust child included): all of it is gone.
        time.sleep(0.5)
        with pytest.raises(OSError):
            urllib.request.urlopen(m.group(1), timeout=2)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
