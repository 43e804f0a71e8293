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


class Recorder:
    """Logs one run to `path` (.rrd). Use as a context manager so Ctrl-C still closes the file."""

    def __init__(self, path: str | Path, name: str = "mapnav") -> None:
        import rerun as rr

        self.path = Path(path)
        if self.path.suffix != ".rrd":
            raise MapnavError(f"recording path must end in .rrd: {self.path}")
        parent = self.path.parent if str(self.path.parent) else Path(".")
        if not parent.is_dir():
            raise MapnavError(f"cannot write recording: directory {parent} does not exist")
        if not os.access(parent, os.W_OK):
            raise MapnavError(f"cannot write recording: directory {parent} is not writable")
        self._tmp = parent / f".{self.path.name}.{uuid.uuid4().hex[:8]}.tmp"
        self._rr = rr
        self.rec = rr.RecordingStream(application_id="mapnav", recording_id=uuid.uuid4())
        self.rec.save(str(self._tmp), default_blueprint=_blueprint())
        self.rec.send_recording_name(name)
        self._trajectory: list[tuple[float, float]] = []
        self._closed = False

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
