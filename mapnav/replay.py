"""Recording a run for replay in rerun, and opening recordings.

One `Recorder` per episode writes a .rrd with everything a person needs to see why the robot did what
it did: camera RGB and depth, the heatmap over the image, costmap and affordance layers, candidate goals
with scores, planned paths, the trajectory, events as text, and scalars, on a `sim_time` timeline, with
a saved blueprint so the replay opens laid out. The file is written to a temporary name and renamed on
close, so an interrupted run never leaves a half-written file under the requested name.
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path

import numpy as np

from mapnav.errors import MapnavError
from mapnav.fileio import check_writable_file
from mapnav.observers import NavObserver

TIMELINE = "sim_time"

# Entity paths (named once; tests read them back).
CAMERA_RGB = "camera/rgb"
CAMERA_DEPTH = "camera/depth"
CAMERA_HEATMAP = "camera/heatmap"
CAMERA_OVERLAY = "camera/overlay"
MAP_COSTMAP = "map/costmap"
MAP_AFFORDANCE = "map/affordance"
MAP_CANDIDATES = "map/candidates"
MAP_PATH = "map/path"
MAP_TRAJECTORY = "map/trajectory"
MAP_ROBOT = "map/robot"
EVENTS = "events"
SCALAR_CONFIDENCE = "scalars/confidence"
SCALAR_SPEED = "scalars/speed"


def heatmap_overlay(rgb: np.ndarray, heat: np.ndarray, alpha: float = 0.55) -> np.ndarray:
    """uint8 [H, W, 3]: the heatmap (turbo colours, weighted by its value) blended over the image."""
    import cv2

    h, w = rgb.shape[:2]
    heat = np.clip(np.asarray(heat, dtype=np.float32), 0.0, 1.0)
    if heat.shape != (h, w):
        heat = cv2.resize(heat, (w, h), interpolation=cv2.INTER_LINEAR)
    colour = cv2.applyColorMap((heat * 255).astype(np.uint8), cv2.COLORMAP_TURBO)[..., ::-1]
    a = (alpha * heat)[..., None]
    return (rgb.astype(np.float32) * (1 - a) + colour.astype(np.float32) * a).astype(np.uint8)


def _blueprint():
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="heatmap over camera", origin=CAMERA_OVERLAY),
                rrb.Spatial2DView(name="depth", origin=CAMERA_DEPTH),
            ),
            rrb.Spatial3DView(name="map", origin="map"),
            rrb.Vertical(
                rrb.TimeSeriesView(name="scalars", origin="scalars"),
                rrb.TextLogView(name="events", origin=EVENTS),
            ),
            column_shares=[1, 2, 1],
        ),
        collapse_panels=True,
    )


class Recorder(NavObserver):
    """Logs one run to `path` (.rrd). Use as a context manager so Ctrl-C still closes the file.

    As a navigator observer it records what the `on_*` hooks report; the `log_*` methods write one
    entity each."""

    def __init__(self, path: str | Path, name: str = "mapnav") -> None:
        import rerun as rr

        self.path = Path(path)
        if self.path.suffix != ".rrd":
            raise MapnavError(f"recording path must end in .rrd: {self.path}")
        check_writable_file(self.path, "recording")
        parent = self.path.parent if str(self.path.parent) else Path(".")
        self._tmp = parent / f".{self.path.name}.{uuid.uuid4().hex[:8]}.tmp"
        self._rr = rr
        self.rec = rr.RecordingStream(application_id="mapnav", recording_id=uuid.uuid4())
        self.rec.save(str(self._tmp), default_blueprint=_blueprint())
        self.rec.send_recording_name(name)
        self._trajectory: list[tuple[float, float]] = []
        self._candidates: list = []  # the candidates shown now (GoalCandidate)
        self._closed = False

    # ---- navigator hooks (NavObserver) -----------------------------------------------------

    def on_frame(self, frame, heatmap) -> None:
        self.log_frame(frame, heatmap.values)

    def on_costmap(self, costmap) -> None:
        """The costmap's known part only (cells observed or with affordance), cropped to its bounding box."""
        from mapnav.mapping.costmap import NO_INFORMATION

        cm = costmap
        known = np.nonzero((cm.cost != NO_INFORMATION) | (cm.affordance_weight > 0))
        if len(known[0]) == 0:
            return
        i0, i1 = known[0].min(), known[0].max() + 1
        j0, j1 = known[1].min(), known[1].max() + 1
        origin = (cm.origin_xy[0] + j0 * cm.resolution, cm.origin_xy[1] + i0 * cm.resolution)
        self.log_costmap(np.asarray(cm.cost[i0:i1, j0:j1]), cm.affordance[i0:i1, j0:j1], origin, cm.resolution)

    def on_decision(self, decision) -> None:
        self.log_confidence(decision.confidence)
        self._candidates = list(decision.candidates)
        self.log_candidates(self._candidates)

    def on_plan(self, candidate, path) -> None:
        self.log_path(path)

    def on_pose(self, t, x, y, yaw, v, omega) -> None:
        self.log_pose(t, x, y, yaw, v)

    def on_event(self, t, text, level) -> None:
        self.set_time(t)
        self.log_event(text, level)

    def on_goal(self, t, candidate, fate) -> None:
        if fate in ("unreachable", "faded") and candidate is not None:
            self.set_time(t)
            self._candidates = [c for c in self._candidates if c.peak_xy != candidate.peak_xy]
            self.log_candidates(self._candidates)

    # ---- timeline --------------------------------------------------------------------------

    def set_time(self, t: float) -> None:
        self.rec.set_time(TIMELINE, duration=float(t))

    # ---- camera ----------------------------------------------------------------------------

    def log_frame(self, frame, heat: np.ndarray | None = None) -> None:
        rr = self._rr
        self.set_time(frame.time)
        self.rec.log(CAMERA_RGB, rr.Image(frame.rgb))
        depth = np.where(frame.hit, frame.depth, 0.0).astype(np.float32)
        self.rec.log(CAMERA_DEPTH, rr.DepthImage(depth, meter=1.0, colormap="turbo"))
        if heat is not None:
            self.rec.log(CAMERA_HEATMAP, rr.DepthImage(np.asarray(heat, np.float32), meter=1.0,
                                                       colormap="turbo", depth_range=(0.0, 1.0)))
            self.rec.log(CAMERA_OVERLAY, rr.Image(heatmap_overlay(frame.rgb, heat)))

    # ---- map -------------------------------------------------------------------------------

    def _grid(self, entity: str, grid_u8: np.ndarray, origin_xy, resolution: float, colormap) -> None:
        rr = self._rr
        h, w = grid_u8.shape
        self.rec.log(entity, rr.GridMap(
            data=np.ascontiguousarray(grid_u8, dtype=np.uint8).tobytes(),
            format=rr.components.ImageFormat(width=w, height=h, color_model="L", channel_datatype="U8"),
            cell_size=float(resolution),
            translation=[float(origin_xy[0]), float(origin_xy[1]), 0.0],
            colormap=colormap,
        ))

    def log_costmap(self, cost_u8: np.ndarray, affordance: np.ndarray, origin_xy, resolution: float) -> None:
        """cost_u8: Nav2 costs [H, W] (row = y); affordance: [H, W] in [0, 1]."""
        rr = self._rr
        # rerun's costmap colours follow ROS OccupancyGrid (0..100, 255 unknown): rescale Nav2 costs.
        occ = np.where(cost_u8 == 255, 255, (cost_u8.astype(np.float32) * (100.0 / 254.0))).astype(np.uint8)
        self._grid(MAP_COSTMAP, occ, origin_xy, resolution, rr.components.Colormap.RvizCostmap)
        aff = (np.clip(affordance, 0, 1) * 255).astype(np.uint8)
        self._grid(MAP_AFFORDANCE, aff, origin_xy, resolution, rr.components.Colormap.Turbo)

    def log_candidates(self, candidates) -> None:
        rr = self._rr
        if not candidates:
            self.rec.log(MAP_CANDIDATES, rr.Clear(recursive=False))
            return
        xyz = [[c.x, c.y, 0.05] for c in candidates]
        labels = [f"#{i} {c.score:.2f}" for i, c in enumerate(candidates)]
        self.rec.log(MAP_CANDIDATES, rr.Points3D(xyz, radii=0.12, labels=labels,
                                                  colors=[[255, 60, 200]] * len(xyz)))

    def log_path(self, path_xy: np.ndarray | None) -> None:
        rr = self._rr
        if path_xy is None or len(path_xy) < 2:
            self.rec.log(MAP_PATH, rr.Clear(recursive=False))
            return
        pts = np.c_[np.asarray(path_xy)[:, :2], np.full(len(path_xy), 0.03)]
        self.rec.log(MAP_PATH, rr.LineStrips3D([pts], radii=0.03, colors=[[40, 200, 255]]))

    def log_pose(self, t: float, x: float, y: float, yaw: float, v: float) -> None:
        rr = self._rr
        self.set_time(t)
        self._trajectory.append((x, y))
        self.rec.log(MAP_ROBOT, rr.Points3D([[x, y, 0.1]], radii=0.2, colors=[[255, 255, 255]]))
        if len(self._trajectory) >= 2:
            pts = np.c_[np.asarray(self._trajectory), np.full(len(self._trajectory), 0.02)]
            self.rec.log(MAP_TRAJECTORY, rr.LineStrips3D([pts], radii=0.02, colors=[[255, 200, 0]]))
        self.rec.log(SCALAR_SPEED, rr.Scalars(float(v)))

    def log_confidence(self, confidence: float) -> None:
        self.rec.log(SCALAR_CONFIDENCE, self._rr.Scalars(float(confidence)))

    def log_event(self, text: str, level: str = "INFO") -> None:
        self.rec.log(EVENTS, self._rr.TextLog(text, level=level))

    # ---- closing ---------------------------------------------------------------------------

    def close(self, keep: bool = True) -> None:
        """Flush and rename into place (keep=False discards the recording)."""
        if self._closed:
            return
        self._closed = True
        self.rec.flush()
        self.rec.disconnect()
        if keep:
            os.replace(self._tmp, self.path)
        else:
            self._tmp.unlink(missing_ok=True)

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        # An interrupted run (KeyboardInterrupt) keeps what it recorded; a crash discards it.
        self.close(keep=exc_type is None or issubclass(exc_type, KeyboardInterrupt))


# ---- opening recordings (mapnav replay) ---------------------------------------------------------


def verify_recording(path: str | Path) -> int:
    """Number of chunks in a readable .rrd; MapnavError (one line) if missing, empty or corrupt.

    `rerun rrd verify` exits 0 on a file that is not an RRD at all, so the file is read with
    rerun's own reader instead."""
    import warnings

    path = Path(path)
    if not path.is_file():
        raise MapnavError(f"recording {path} does not exist")
    try:
        from rerun.chunk import RrdReader

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            n = sum(1 for _ in RrdReader(str(path)).stream().to_chunks())
    except Exception as exc:  # rerun raises RuntimeError with the decoder's message
        detail = " ".join(str(exc).split()).removeprefix(f"Failed to read RRD file at {path}: ")
        raise MapnavError(f"{path} is not a readable rerun recording: {detail}") from None
    if n == 0:
        raise MapnavError(f"{path} is a rerun recording with no data")
    return n


def rerun_executable() -> str:
    """The `rerun` launcher that belongs to this Python environment (else the one on PATH)."""
    import shutil
    import sys

    beside = Path(sys.executable).with_name("rerun")
    found = str(beside) if beside.is_file() else shutil.which("rerun")
    if not found:
        raise MapnavError("the rerun viewer is not installed (pip install rerun-sdk)")
    return found


def web_viewer_command(path: str | Path, web_port: int, grpc_port: int) -> list[str]:
    return [rerun_executable(), "--web-viewer", str(path), "--web-viewer-port", str(web_port),
            "--port", str(grpc_port), "--bind", "127.0.0.1"]


def _stop_group(proc) -> None:
    """Stop the viewer's whole process group: `rerun` is a Python wrapper around a Rust binary, and
    killing only the wrapper leaves the binary running."""
    import signal
    import subprocess

    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=3)
    except ProcessLookupError:
        return
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def open_replay(path: str | Path, web: bool = False, web_port: int = 9090, log=print) -> int:
    """Open a recording in the native viewer (needs $DISPLAY) or serve it on loopback (web=True).

    Blocks until the viewer exits (or Ctrl-C / SIGTERM for the web server); returns the exit code."""
    import signal
    import subprocess

    n = verify_recording(path)
    if not web and not os.environ.get("DISPLAY"):
        raise MapnavError("the rerun viewer needs a display ($DISPLAY is not set); use --web to serve the web "
                          "viewer and open its address in a browser")
    if not (1024 <= web_port <= 65534):
        raise MapnavError(f"--port must be in 1024..65534, got {web_port}")
    cmd = web_viewer_command(path, web_port, web_port + 1) if web else [rerun_executable(), str(path)]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    previous = signal.getsignal(signal.SIGTERM)

    def on_term(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_term)
    try:
        if web:
            url = f"http://127.0.0.1:{web_port}"
            _wait_http(url, proc)
            log(f"replay: serving {path} ({n} chunks) at {url}/?url=rerun%2Bhttp://127.0.0.1:{web_port + 1}/proxy")
            log(f"address: {url}")
        proc.wait()
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        signal.signal(signal.SIGTERM, previous)
        _stop_group(proc)


def _wait_http(url: str, proc, timeout_s: float = 20.0) -> None:
    import time
    import urllib.request

    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if proc.poll() is not None:
            raise MapnavError(f"the rerun web viewer exited at start (code {proc.returncode}); is port "
                              f"{url.rsplit(':', 1)[1]} or the next one in use?")
        try:
            with urllib.request.urlopen(url, timeout=1.0):
                return
        except OSError:
            time.sleep(0.2)
    raise MapnavError(f"the rerun web viewer did not answer at {url} within {timeout_s:.0f} s")
