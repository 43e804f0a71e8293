"""Regulated pure pursuit for the differential-drive base, modelled on Nav2's RPP controller.

Per call: find the path point closest to the robot (searching forward from the last one, so loops
and U-turns are not short-cut), take the lookahead point at distance L along the path (L scaled with
speed, clamped), and steer on the arc through it: curvature = 2 y / d^2 in the robot frame. When the
heading error to the lookahead point exceeds `rotate_to_heading_min_angle`, rotate in place first.
Linear speed is regulated down (Nav2's three rules): on tight arcs (radius below
`regulated_min_radius`), near obstacles (distance below `cost_scaling_dist`), and when approaching the
goal (within `approach_dist`). At the end of a path with yaw [N, 3], the base turns to the final yaw.
Limits `max_v`, `max_omega` are parameters (the robot's, passed in by the caller).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D, wrap_angle


@dataclass(frozen=True)
class FollowerConfig:
    desired_v: float = 0.5  # m/s cruise speed (capped by max_v)
    lookahead_dist: float = 0.6  # m, used when not velocity scaled
    min_lookahead: float = 0.3
    max_lookahead: float = 0.9
    lookahead_time: float = 1.5  # s; L = v * lookahead_time when velocity scaled
    use_velocity_scaled_lookahead: bool = True
    rotate_to_heading_min_angle: float = 0.785  # rad
    rotate_to_heading_omega: float = 1.2  # rad/s (capped by max_omega)
    regulated_min_radius: float = 0.9  # m; tighter arcs slow down
    regulated_min_speed: float = 0.15  # m/s floor for curvature / obstacle regulation
    cost_scaling_dist: float = 0.6  # m; closer obstacles slow down
    cost_scaling_gain: float = 1.0
    approach_dist: float = 0.6  # m; slow down within this of the goal
    min_approach_v: float = 0.05  # m/s
    goal_xy_tolerance: float = 0.05  # m; within it, only the final heading is corrected (inside the goal tolerance)
    goal_yaw_gain: float = 2.0  # 1/s, proportional turn to the final yaw

    def __post_init__(self) -> None:
        for name in ("desired_v", "min_lookahead", "max_lookahead", "lookahead_dist", "rotate_to_heading_omega"):
            if not getattr(self, name) > 0:
                raise MapnavError(f"follower {name} must be > 0, got {getattr(self, name)}")
        if self.min_lookahead > self.max_lookahead:
            raise MapnavError("follower min_lookahead must be <= max_lookahead")


class RegulatedPurePursuit:
    """Stateful only in its progress along the current path (reset when the path changes)."""

    def __init__(self, max_v: float, max_omega: float, config: FollowerConfig | None = None) -> None:
        if not (max_v > 0 and max_omega > 0):
            raise MapnavError(f"follower limits must be positive, got max_v={max_v} max_omega={max_omega}")
        self.max_v, self.max_omega = float(max_v), float(max_omega)
        self.config = config or FollowerConfig()
        self._path_key: tuple | None = None
        self._closest = 0
        self._last_v = 0.0

    def reset(self) -> None:
        self._path_key, self._closest, self._last_v = None, 0, 0.0

    def lookahead_distance(self) -> float:
        c = self.config
        if not c.use_velocity_scaled_lookahead:
            return c.lookahead_dist
        return float(np.clip(abs(self._last_v) * c.lookahead_time, c.min_lookahead, c.max_lookahead))

    def compute_command(self, pose: Pose2D, path: np.ndarray,
                        obstacle_distance: float | None = None) -> tuple[float, float]:
        """(v m/s, omega rad/s) to follow path float [N, 2] (x, y) or [N, 3] (x, y, yaw), world frame.

        obstacle_distance: metres from the robot to the nearest obstacle (e.g. CostMap.obstacle_distance);
        None skips the obstacle regulation.
        """
        c = self.config
        path = np.asarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[0] < 1 or path.shape[1] not in (2, 3):
            raise ValueError(f"path must be [N, 2] or [N, 3], got shape {path.shape}")
        key = (path.shape, path[0].tobytes(), path[-1].tobytes())
        new_path = key != self._path_key
        if new_path:
            self._path_key, self._closest = key, 0
        xy = path[:, :2]
        robot = np.array([pose.x, pose.y])
        goal = xy[-1]
        dist_goal = float(np.linalg.norm(goal - robot))

        if dist_goal <= c.goal_xy_tolerance:
            self._last_v = 0.0
            if path.shape[1] == 3:  # final heading
                err = wrap_angle(float(path[-1, 2]) - pose.yaw)
                return 0.0, float(np.clip(c.goal_yaw_gain * err, -self.max_omega, self.max_omega))
            return 0.0, 0.0

        # Closest point: over the whole path when it is new, then searched forward from the last
        # one within two lookaheads (so loops and U-turns are not short-cut).
        L = self.lookahead_distance()
        seg = np.linalg.norm(np.diff(xy, axis=0), axis=1) if len(xy) > 1 else np.zeros(0)
        along = np.concatenate([[0.0], np.cumsum(seg)])  # [N] arc length
        if new_path:
            window = np.arange(len(xy))
        else:
            window = np.nonzero(along <= along[self._closest] + 2 * max(L, c.max_lookahead))[0]
            window = window[window >= self._closest]
        d = np.linalg.norm(xy[window] - robot, axis=1)
        self._closest = int(window[int(np.argmin(d))])

        target = self._lookahead_point(xy, robot, L)
        dx, dy = target - robot
        cy, sy = math.cos(pose.yaw), math.sin(pose.yaw)
        x_r, y_r = cy * dx + sy * dy, -sy * dx + cy * dy  # target in the robot frame
        heading_err = math.atan2(y_r, x_r)
        omega_rot = min(c.rotate_to_heading_omega, self.max_omega)
        if abs(heading_err) > c.rotate_to_heading_min_angle:
            self._last_v = 0.0
            return 0.0, math.copysign(omega_rot, heading_err)

        d2 = x_r * x_r + y_r * y_r
        curvature = 2.0 * y_r / d2 if d2 > 1e-9 else 0.0
        v = min(c.desired_v, self.max_v)
        # Regulation 1: tight arcs.
        if abs(curvature) > 1e-9 and 1.0 / abs(curvature) < c.regulated_min_radius:
            v = max(v * (1.0 / abs(curvature)) / c.regulated_min_radius, min(c.regulated_min_speed, v))
        # Regulation 2: near obstacles.
        if obstacle_distance is not None and obstacle_distance < c.cost_scaling_dist:
            v = max(v * c.cost_scaling_gain * obstacle_distance / c.cost_scaling_dist, min(c.regulated_min_speed, v))
        # Regulation 3: approaching the goal (by remaining path length).
        remaining = float(along[-1] - along[self._closest] + np.linalg.norm(xy[self._closest] - robot))
        if remaining < c.approach_dist:
            v = max(v * remaining / c.approach_dist, c.min_approach_v)
        omega = v * curvature
        if abs(omega) > self.max_omega:  # keep the arc, slow down
            v *= self.max_omega / abs(omega)
            omega = math.copysign(self.max_omega, omega)
        self._last_v = v
        return float(v), float(omega)

    def _lookahead_point(self, xy: np.ndarray, robot: np.ndarray, L: float) -> np.ndarray:
        """The first point at distance L from the robot along the path after the closest point,
        interpolated on its segment (circle-segment intersection); the path end if it is nearer."""
        pts = xy[self._closest :]
        dist = np.linalg.norm(pts - robot, axis=1)
        beyond = np.nonzero(dist >= L)[0]
        if len(beyond) == 0:
            return xy[-1]
        k = int(beyond[0])
        if k == 0:
            return pts[0]
        p, q = pts[k - 1], pts[k]
        d = q - p
        f = p - robot
        a, b, cc = d @ d, 2 * f @ d, f @ f - L * L
        disc = max(b * b - 4 * a * cc, 0.0)
        t = (-b + math.sqrt(disc)) / (2 * a) if a > 1e-12 else 1.0
        return p + np.clip(t, 0.0, 1.0) * d
