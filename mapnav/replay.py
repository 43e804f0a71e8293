"""Recording a run for replay in rerun, and opening recordings.

One `Recorder` per episode, a navigator observer, writes a .rrd that explains the run at a glance:
a summary (the instruction, what the grounder understood, the outcome and its full reason, every
goal's fate), the camera (RGB, the heatmap over it, depth), a top-down map (costmap under the
affordance layer, the current goal and every candidate labelled with its fate, every planned path,
the trajectory, the robot with its heading and camera field of view), per-view confidence against
the refusal threshold and the commanded speed and turn rate as time series, and the events, on a
`sim_time` timeline. The layout (blueprint) is written at close, when the map's extent is known, so
the map opens looking straight down at it. The file is written to a temporary name and renamed on
close, so an interrupted run never leaves a half-written file under the requested name.

Size: camera images are stored as JPEG, depth as 16-bit millimetres and the heatmap as 8 bits; each
map layer is cropped to what it draws, the affordance at twice the costmap's cell in 20 levels; the
trajectory is re-logged every `TRAJECTORY_EVERY` poses, not every pose.
"""

from __future__ import annotations

import math
import os
import uuid
from pathlib import Path

import numpy as np

from mapnav.errors import MapnavError
from mapnav.fileio import check_writable_file
from mapnav.observers import NavObserver

TIMELINE = "sim_time"

# Entity paths (named once; tests read them back).
SUMMARY = "summary"
LEGEND = "legend"
CAMERA_RGB = "camera/rgb"
CAMERA_DEPTH = "camera/depth"
CAMERA_HEATMAP = "camera/heatmap"
CAMERA_OVERLAY = "camera/overlay"
MAP_COSTMAP = "map/costmap"
MAP_AFFORDANCE = "map/affordance"
MAP_CANDIDATES = "map/candidates"
MAP_GOAL = "map/goal"
MAP_PATH = "map/path"
MAP_EARLIER_PATHS = "map/earlier_paths"
MAP_TRAJECTORY = "map/trajectory"
MAP_ROBOT = "map/robot"
MAP_ROBOT_BODY = "map/robot/body"
MAP_ROBOT_HEADING = "map/robot/heading"
MAP_ROBOT_FOV = "map/robot/fov"
EVENTS = "events"
SCALAR_CONFIDENCE = "scalars/confidence/view"
SCALAR_THRESHOLD = "scalars/confidence/threshold"
SCALAR_DECISION = "scalars/confidence/decision"
SCALAR_SPEED = "scalars/motion/speed"
SCALAR_TURN_RATE = "scalars/motion/turn_rate"

JPEG_QUALITY = 80
TRAJECTORY_EVERY = 5  # poses between re-logs of the driven line (each re-log holds the whole line)
FOV_RANGE_M = 2.5  # how far the drawn field-of-view wedge reaches

# Candidate fates (NavObserver.on_goal) and how the map shows them; "candidate": not tried yet.
FATE_COLOURS = {
    "candidate": (230, 120, 255),  # violet
    "chosen": (60, 220, 90),  # green
    "refined": (60, 220, 90),
    "reached": (120, 255, 120),
    "unreachable": (235, 50, 50),  # red
    "faded": (255, 150, 30),  # orange
    "refused": (150, 150, 170),  # grey
}

# Costmap colours (Nav2 values), drawn under the affordance layer; unknown cells are left transparent.
COST_FREE_RGB = (235, 235, 235)
COST_INFLATED_NEAR_RGB = (120, 125, 150)  # the inflated ramp runs from near-free to this, by cost
COST_INSCRIBED_RGB = (70, 70, 95)
COST_LETHAL_RGB = (15, 15, 15)
MAP_BACKGROUND_RGB = (95, 80, 70)  # shows through unknown cells
GRID_OPACITY = 0.99  # below 1, so the viewer blends the layers' per-cell alpha (at 1 it draws them opaque)
AFFORDANCE_MIN = 0.05  # affordance below this is not drawn
AFFORDANCE_LEVELS = 20  # drawn in steps of 1/20
AFFORDANCE_POOL = 2  # drawn at 2 x the costmap's cell size (max over each 2 x 2 block: peaks are kept)

LEGEND_MARKDOWN = """\
**Costmap** (under): *near-white* free · *grey-blue* inflated (darker = nearer an obstacle) · *dark slate* \
within the robot's radius · *black* obstacle · *brown* unknown. **Affordance** (over, in the heatmap's colours): \
*blue* low → *red* high, none below 0.05. **Candidates:** *violet* not tried · *green* chosen (big ring: the current \
goal) · *red* unreachable · *orange* faded · *grey* refused. **Paths:** *cyan* current plan · *blue* earlier plans · \
*yellow* driven. **Robot:** *white box*, *red arrow* its heading, *green wedge* its camera's field of view."""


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


def _cost_palette() -> np.ndarray:
    """uint8 [256, 4]: RGBA per Nav2 cost value."""
    from mapnav.mapping.costmap import INSCRIBED, LETHAL, MAX_INFLATED, NO_INFORMATION

    lut = np.zeros((256, 4), dtype=np.uint8)
    lut[0] = (*COST_FREE_RGB, 255)
    ramp = np.linspace(0.15, 1.0, MAX_INFLATED)[:, None]  # cost 1..252
    lut[1:MAX_INFLATED + 1, :3] = np.round(np.asarray(COST_FREE_RGB) * (1 - ramp)
                                           + np.asarray(COST_INFLATED_NEAR_RGB) * ramp)
    lut[1:MAX_INFLATED + 1, 3] = 255
    lut[INSCRIBED] = (*COST_INSCRIBED_RGB, 255)
    lut[LETHAL] = (*COST_LETHAL_RGB, 255)
    lut[NO_INFORMATION] = (0, 0, 0, 0)
    return lut


def costmap_rgba(cost_u8: np.ndarray) -> np.ndarray:
    """uint8 [H, W, 4]: Nav2 costs in the map's labelled colours (unknown transparent)."""
    return _cost_palette()[np.asarray(cost_u8, dtype=np.uint8)]


def affordance_rgba(affordance: np.ndarray, max_alpha: float = 0.85) -> np.ndarray:
    """uint8 [H, W, 4]: the fused affordance in turbo colours, opacity rising with the value, so the
    costmap underneath shows wherever the affordance is low."""
    import cv2

    # 20 levels: the eye cannot tell more apart, and the layer compresses better.
    a = np.round(np.clip(np.asarray(affordance, dtype=np.float32), 0.0, 1.0) * AFFORDANCE_LEVELS) / AFFORDANCE_LEVELS
    rgb = cv2.applyColorMap((a * 255).astype(np.uint8), cv2.COLORMAP_TURBO)[..., ::-1]
    alpha = np.where(a < AFFORDANCE_MIN, 0.0, max_alpha * np.sqrt(a))
    return np.concatenate([rgb, (alpha * 255).astype(np.uint8)[..., None]], axis=-1)


def _bbox(mask: np.ndarray) -> tuple[slice, slice] | None:
    """(rows, cols) bounding the True cells of `mask`; None if there are none."""
    rows, cols = np.nonzero(mask.any(axis=1))[0], np.nonzero(mask.any(axis=0))[0]
    if len(rows) == 0:
        return None
    return (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))


def _max_pool(a: np.ndarray, k: int) -> np.ndarray:
    """[ceil(H/k), ceil(W/k)]: the max of each k x k block (the edge blocks padded with zeros)."""
    h, w = a.shape
    hp, wp = -(-h // k) * k, -(-w // k) * k
    padded = np.zeros((hp, wp), dtype=a.dtype)
    padded[:h, :w] = a
    return padded.reshape(hp // k, k, wp // k, k).max(axis=(1, 3))


def _blueprint(eye=None):
    """The saved layout. eye: (centre_xy, half_extent_m) of the map, to look straight down at it."""
    import rerun.blueprint as rrb

    eye_controls = None
    if eye is not None:
        (cx, cy), half = eye
        # Straight down (z) with +y up the screen; the eye height frames the map in a ~60 degree fov.
        eye_controls = rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=[cx, cy - 0.001, 2.0 * half + 1.0],
                                         look_target=[cx, cy, 0.0], eye_up=[0.0, 1.0, 0.0])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="heatmap over camera", origin=CAMERA_OVERLAY),
                rrb.Spatial2DView(name="camera", origin=CAMERA_RGB),
                rrb.Spatial2DView(name="depth (m)", origin=CAMERA_DEPTH),
            ),
            rrb.Vertical(
                rrb.Spatial3DView(name="map (top-down, x right, y up, metres)", origin="map",
                                  background=list(MAP_BACKGROUND_RGB), line_grid=rrb.LineGrid3D(visible=False),
                                  eye_controls=eye_controls),
                rrb.TextDocumentView(name="map colours", origin=LEGEND),
                row_shares=[6, 1],
            ),
            rrb.Vertical(
                rrb.TextDocumentView(name="summary", origin=SUMMARY),
                rrb.TimeSeriesView(name="confidence (0-1): per view, threshold, decision", origin="scalars/confidence",
                                   axis_y=rrb.ScalarAxis(range=(0.0, 1.0), zoom_lock=True),
                                   plot_legend=rrb.PlotLegend(corner=rrb.Corner2D.LeftTop)),
                rrb.TimeSeriesView(name="commanded speed (m/s) and turn rate (rad/s)", origin="scalars/motion",
                                   axis_y=rrb.ScalarAxis(range=(-1.6, 1.6), zoom_lock=True),
                                   plot_legend=rrb.PlotLegend(corner=rrb.Corner2D.LeftTop)),
                rrb.TextLogView(name="events", origin=EVENTS,
                                columns=rrb.TextLogColumns(timeline_columns=[TIMELINE],
                                                           text_log_columns=["loglevel", "body"])),
                row_shares=[5, 2, 2, 3],
            ),
            column_shares=[1, 2, 1.4],
        ),
        rrb.TimePanel(state="collapsed", timeline=TIMELINE, play_state="following"),  # opens at the end: all drawn
        collapse_panels=True,
    )


class Recorder(NavObserver):
    """Logs one run to `path` (.rrd) from the navigator's hooks. Use as a context manager so Ctrl-C
    still closes the file. `instruction` and `understood` (what the grounder read in the words, e.g.
    `Understanding.describe()`) head the summary."""

    def __init__(self, path: str | Path, name: str = "mapnav", instruction: str | None = None,
                 understood: str | None = None) -> None:
        import rerun as rr

        self.path = Path(path)
        if self.path.suffix != ".rrd":
            raise MapnavError(f"recording path must end in .rrd: {self.path}")
        check_writable_file(self.path, "recording")
        parent = self.path.parent if str(self.path.parent) else Path(".")
        self._tmp = parent / f".{self.path.name}.{uuid.uuid4().hex[:8]}.tmp"
        self._rr = rr
        self.rec = rr.RecordingStream(application_id="mapnav", recording_id=uuid.uuid4())
        self.rec.save(str(self._tmp))
        self.rec.send_recording_name(name)
        self.instruction = instruction
        self.understood = understood or "unknown"
        self._threshold: float | None = None
        self._decision: str | None = None
        self._outcome: tuple[str, str] | None = None
        self._fallbacks: list[dict] = []
        self._goal_lines: list[str] = []
        self._trajectory: list[tuple[float, float]] = []
        self._candidates: list[dict] = []  # {"cand": GoalCandidate, "fate": str}, in order first seen
        self._goal_entry: dict | None = None  # the one being driven to
        self._paths: list[np.ndarray] = []  # xy [N, 2] of every plan, the current one last
        self._extent: list[tuple[float, float, float, float]] = []  # (x0, y0, x1, y1) of what was drawn
        self._fov_logged = False
        self._closed = False
        self._log_static_styles()
        self.rec.log(LEGEND, rr.TextDocument(LEGEND_MARKDOWN, media_type="text/markdown"), static=True)
        self._log_summary()

    # ---- timeline --------------------------------------------------------------------------

    def set_time(self, t: float) -> None:
        self.rec.set_time(TIMELINE, duration=float(t))

    def _log_static_styles(self) -> None:
        rr = self._rr
        series = [(SCALAR_CONFIDENCE, "view confidence", (255, 200, 0)), (SCALAR_THRESHOLD, "refusal threshold", (235, 50, 50)),
                  (SCALAR_SPEED, "speed (m/s)", (40, 200, 255)), (SCALAR_TURN_RATE, "turn rate (rad/s)", (255, 120, 200))]
        for entity, label, colour in series:
            self.rec.log(entity, rr.SeriesLines(names=label, colors=[colour], widths=2.0), static=True)
        self.rec.log(SCALAR_DECISION, rr.SeriesPoints(names="decision", colors=[(120, 255, 120)], markers="diamond",
                                                     marker_sizes=6.0), static=True)
        # The robot in its own frame (x forward); map/robot's transform carries it along.
        from mapnav.sim.world import ROBOT_RADIUS

        r = ROBOT_RADIUS
        self.rec.log(MAP_ROBOT_BODY, rr.Boxes3D(half_sizes=[[r, 0.8 * r, 0.1]], centers=[[0.0, 0.0, 0.1]],
                                                colors=[(255, 255, 255)], fill_mode="solid"), static=True)
        self.rec.log(MAP_ROBOT_HEADING, rr.Arrows3D(origins=[[0.0, 0.0, 0.25]], vectors=[[0.9, 0.0, 0.0]],
                                                    radii=0.05, colors=[(255, 60, 60)]), static=True)

    # ---- navigator hooks (NavObserver) -----------------------------------------------------

    def on_frame(self, frame, heatmap) -> None:
        rr = self._rr
        self.set_time(frame.time)
        self.rec.log(CAMERA_RGB, rr.Image(frame.rgb).compress(jpeg_quality=JPEG_QUALITY))
        depth_mm = np.where(frame.hit, np.clip(frame.depth, 0.0, 65.0) * 1000.0, 0.0).astype(np.uint16)
        self.rec.log(CAMERA_DEPTH, rr.DepthImage(depth_mm, meter=1000.0, colormap="turbo"))
        heat = np.clip(np.asarray(heatmap.values, np.float32), 0.0, 1.0)
        self.rec.log(CAMERA_HEATMAP, rr.DepthImage((heat * 255).round().astype(np.uint8), meter=255.0,
                                                   colormap="turbo", depth_range=(0.0, 255.0)))
        self.rec.log(CAMERA_OVERLAY, rr.Image(heatmap_overlay(frame.rgb, heat)).compress(jpeg_quality=JPEG_QUALITY))
        self.rec.log(SCALAR_CONFIDENCE, rr.Scalars(float(heatmap.confidence)))
        if self._threshold is not None:
            self.rec.log(SCALAR_THRESHOLD, rr.Scalars(self._threshold))
        if not self._fov_logged:
            self._log_fov(frame)

    def _log_fov(self, frame) -> None:
        """The camera's horizontal field of view as a wedge in the robot's frame (static)."""
        self._fov_logged = True
        h, w = frame.shape
        half = math.atan((w / 2.0) / float(frame.K[0, 0]))
        T = np.asarray(frame.T_world_cam, dtype=np.float64)
        p = frame.robot_pose
        c, s = math.cos(-p.yaw), math.sin(-p.yaw)
        dx, dy = T[0, 3] - p.x, T[1, 3] - p.y
        ox, oy = c * dx - s * dy, s * dx + c * dy  # camera position in the robot frame
        axis = math.atan2(T[1, 2], T[0, 2]) - p.yaw  # optical axis (camera z) heading in the robot frame
        arc = [(ox + FOV_RANGE_M * math.cos(axis + a), oy + FOV_RANGE_M * math.sin(axis + a), 0.06)
               for a in np.linspace(-half, half, 9)]
        wedge = [(ox, oy, 0.06), *arc, (ox, oy, 0.06)]
        self.rec.log(MAP_ROBOT_FOV, self._rr.LineStrips3D([wedge], radii=0.025, colors=[(80, 255, 120)]), static=True)

    def on_costmap(self, costmap) -> None:
        """Each layer cropped to its own drawn part: the costmap to its known cells, the affordance to
        the cells at or above AFFORDANCE_MIN (the rest is transparent anyway)."""
        from mapnav.mapping.costmap import NO_INFORMATION

        cm = costmap
        cost = cm.cost
        box = _bbox(cost != NO_INFORMATION)
        if box is not None:
            self._grid(MAP_COSTMAP, costmap_rgba(cost[box]), cm, box, 0.0, 0.0)
        win = cm.observed_window
        if win is not None:
            aff = cm.affordance_in(win)
            sub = _bbox(aff >= AFFORDANCE_MIN)
            if sub is None:
                self.rec.log(MAP_AFFORDANCE, self._rr.Clear(recursive=False))  # nothing left to draw
            else:
                box = (slice(win[0].start + sub[0].start, win[0].start + sub[0].stop),
                       slice(win[1].start + sub[1].start, win[1].start + sub[1].stop))
                self._grid(MAP_AFFORDANCE, affordance_rgba(_max_pool(aff[sub], AFFORDANCE_POOL)), cm, box, 0.01, 1.0,
                           scale=AFFORDANCE_POOL)

    def on_decision(self, decision) -> None:
        self._threshold = float(decision.threshold)
        self.rec.log(SCALAR_THRESHOLD, self._rr.Scalars(self._threshold))
        self.rec.log(SCALAR_DECISION, self._rr.Scalars(float(decision.confidence)))
        self._decision = (f"{decision.action}: best view confidence {decision.confidence:.2f} against the "
                          f"threshold {decision.threshold:.2f}, {len(decision.candidates)} candidate(s)")
        for c in decision.candidates:
            self._entry(c)
        self._log_candidates()
        self._log_summary()

    def on_plan(self, candidate, path) -> None:
        if path is None or len(path) < 2:
            return
        self._paths.append(np.asarray(path, dtype=np.float64)[:, :2].copy())
        self._log_paths()

    def on_pose(self, t, x, y, yaw, v, omega) -> None:
        rr = self._rr
        self.set_time(t)
        self._trajectory.append((float(x), float(y)))
        self.rec.log(MAP_ROBOT, rr.Transform3D(translation=[x, y, 0.0],
                                               rotation_axis_angle=rr.RotationAxisAngle(axis=[0, 0, 1], radians=float(yaw))))
        if len(self._trajectory) % TRAJECTORY_EVERY == 0:
            self._log_trajectory()
        self.rec.log(SCALAR_SPEED, rr.Scalars(float(v)))
        self.rec.log(SCALAR_TURN_RATE, rr.Scalars(float(omega)))

    def on_event(self, t, text, level) -> None:
        self.set_time(t)
        self.rec.log(EVENTS, self._rr.TextLog(text, level=level))

    def on_goal(self, t, candidate, fate) -> None:
        self.set_time(t)
        if candidate is None:
            return
        # A refinement re-places the goal being driven to, however far: it stays one candidate.
        current = self._goal_entry
        if fate in ("refined", "reached", "unreachable", "faded") and current is not None:
            current["cand"] = candidate
            entry = current
        else:
            entry = self._entry(candidate)
        entry["fate"] = fate
        if fate == "refused" and current is not None:
            current["fate"] = "refused"  # the goal of a closer look, given up with the refusal
        self._goal_entry = entry if fate in ("chosen", "refined") else None
        self._goal_lines.append(f"t={t:.1f} s: candidate #{candidate.rank} at ({candidate.x:.2f}, {candidate.y:.2f}), "
                                f"score {candidate.score:.2f}: **{fate}**")
        self._log_candidates()
        rr = self._rr
        if fate in ("chosen", "refined", "reached"):
            self.rec.log(MAP_GOAL, rr.Points3D([[candidate.x, candidate.y, 0.08]], radii=0.3, colors=[FATE_COLOURS[fate]],
                                               labels=[f"goal #{candidate.rank} ({fate})"], show_labels=True))
        else:
            self.rec.log(MAP_GOAL, rr.Clear(recursive=False))
        self._log_summary()

    def on_end(self, result) -> None:
        self._outcome = (result.outcome, result.reason)
        self._fallbacks = list(result.fallbacks)
        self.set_time(result.sim_time_s)
        self._log_trajectory()
        self._log_summary()

    # ---- drawing ---------------------------------------------------------------------------

    def _grid(self, entity: str, rgba: np.ndarray, cm, box: tuple[slice, slice], z: float, order: float,
              scale: int = 1) -> None:
        """rgba [H, W, 4] (row = y) drawn over the costmap `cm`'s cells `box`, one pixel per `scale` cells."""
        rr = self._rr
        h, w = rgba.shape[:2]
        cell = cm.resolution * scale
        x0 = cm.origin_xy[0] + box[1].start * cm.resolution
        y0 = cm.origin_xy[1] + box[0].start * cm.resolution
        self.rec.log(entity, rr.GridMap(
            data=np.ascontiguousarray(rgba, dtype=np.uint8).tobytes(),
            format=rr.components.ImageFormat(width=w, height=h, color_model="RGBA", channel_datatype="U8"),
            cell_size=float(cell), translation=[float(x0), float(y0), z], draw_order=order,
            opacity=GRID_OPACITY,
        ))
        self._extent.append((x0, y0, x0 + w * cell, y0 + h * cell))

    def _entry(self, cand) -> dict:
        """The record of `cand`'s peak (a candidate re-placed near the same peak is the same one)."""
        for e in self._candidates:
            px, py = e["cand"].peak_xy
            if math.hypot(px - cand.peak_xy[0], py - cand.peak_xy[1]) < 0.5:
                e["cand"] = cand
                return e
        e = {"cand": cand, "fate": "candidate"}
        self._candidates.append(e)
        return e

    def _log_candidates(self) -> None:
        rr = self._rr
        if not self._candidates:
            return
        cands = [e["cand"] for e in self._candidates]
        self.rec.log(MAP_CANDIDATES, rr.Points3D(
            [[c.x, c.y, 0.1] for c in cands], radii=0.13,
            colors=[FATE_COLOURS.get(e["fate"], FATE_COLOURS["candidate"]) for e in self._candidates],
            labels=[f"#{e['cand'].rank} {e['cand'].score:.2f}" + ("" if e["fate"] == "candidate" else f" {e['fate']}")
                    for e in self._candidates], show_labels=True))

    def _log_paths(self) -> None:
        rr = self._rr
        current = self._paths[-1]
        self.rec.log(MAP_PATH, rr.LineStrips3D([np.c_[current, np.full(len(current), 0.04)]], radii=0.035,
                                               colors=[(40, 220, 255)]))
        if len(self._paths) > 1:
            earlier = [np.c_[p, np.full(len(p), 0.03)] for p in self._paths[:-1]]
            self.rec.log(MAP_EARLIER_PATHS, rr.LineStrips3D(earlier, radii=0.02, colors=[(60, 90, 230)] * len(earlier)))

    def _log_trajectory(self) -> None:
        if len(self._trajectory) < 2:
            return
        pts = np.c_[np.asarray(self._trajectory), np.full(len(self._trajectory), 0.07)]  # above the plans
        self.rec.log(MAP_TRAJECTORY, self._rr.LineStrips3D([pts], radii=0.03, colors=[(255, 210, 0)]))

    def _log_summary(self) -> None:
        """The text panel (static: the whole story whatever the time cursor)."""
        lines = [f"### “{self.instruction}”" if self.instruction else "### (no instruction recorded)",
                 f"**understood:** {self.understood}"]
        if self._outcome is None:
            lines.append("**outcome:** (the run did not finish)" if self._closed else "**outcome:** (running)")
        else:
            outcome, reason = self._outcome
            lines.append(f"**outcome: {outcome}** — {reason}")
        if self._decision is not None:
            lines.append(f"**decision:** {self._decision}")
        if self._goal_lines:
            lines.append("**goals:**\n" + "\n".join(f"- {g}" for g in self._goal_lines))
        if self._fallbacks:
            lines.append("**fallbacks:**\n" + "\n".join(
                f"- candidate #{f['rank']} at ({f['goal_xy'][0]:.2f}, {f['goal_xy'][1]:.2f}): {f['reason']}"
                for f in self._fallbacks))
        self.rec.log(SUMMARY, self._rr.TextDocument("\n\n".join(lines), media_type="text/markdown"), static=True)

    def _eye(self):
        """(centre_xy, half extent) covering the map, the candidates and the trajectory; None if empty."""
        boxes = list(self._extent)
        pts = list(self._trajectory) + [(e["cand"].x, e["cand"].y) for e in self._candidates]
        if pts:
            a = np.asarray(pts)
            boxes.append((a[:, 0].min(), a[:, 1].min(), a[:, 0].max(), a[:, 1].max()))
        if not boxes:
            return None
        b = np.asarray(boxes)
        x0, y0, x1, y1 = b[:, 0].min(), b[:, 1].min(), b[:, 2].max(), b[:, 3].max()
        return ((float(x0 + x1) / 2, float(y0 + y1) / 2), max(2.0, float(max(x1 - x0, y1 - y0)) / 2))

    # ---- closing ---------------------------------------------------------------------------

    def close(self, keep: bool = True) -> None:
        """Write the layout, flush and rename into place (keep=False discards the recording)."""
        if self._closed:
            return
        self._closed = True
        if self._outcome is None:
            self._log_summary()
        self.rec.send_blueprint(_blueprint(self._eye()), make_active=True, make_default=True)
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


def replay_url(web_port: int) -> str:
    """The one address that opens the recording (the bare viewer address opens rerun's welcome page)."""
    return f"http://127.0.0.1:{web_port}/?url=rerun%2Bhttp://127.0.0.1:{web_port + 1}/proxy"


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
            log(f"replay: serving {path} ({n} chunks); open {replay_url(web_port)}")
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
