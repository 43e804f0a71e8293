"""When following is done, and when it is stuck (Nav2's SimpleGoalChecker / SimpleProgressChecker)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D, wrap_angle


@dataclass(frozen=True)
class GoalChecker:
    """Reached when within `xy_tolerance` metres (and, if set, `yaw_tolerance` radians) of the goal."""

    xy_tolerance: float = 0.25
    yaw_tolerance: float | None = None

    def __post_init__(self) -> None:
        if not self.xy_tolerance > 0:
            raise MapnavError(f"goal xy_tolerance must be > 0, got {self.xy_tolerance}")

    def is_reached(self, pose: Pose2D, goal: Pose2D | tuple[float, ...]) -> bool:
        g = goal.as_tuple() if isinstance(goal, Pose2D) else tuple(float(a) for a in goal)
        gx, gy = g[0], g[1]
        if math.hypot(pose.x - gx, pose.y - gy) > self.xy_tolerance:
            return False
        if self.yaw_tolerance is None:
            return True
        if len(g) < 3:
            raise ValueError("a yaw tolerance needs a goal with a yaw")
        return abs(wrap_angle(pose.yaw - g[2])) <= self.yaw_tolerance


@dataclass
class ProgressChecker:
    """Stuck when the base has not moved `required_movement` metres from where it last did, within
    `time_allowance` seconds. Turning in place is not progress: reset() around deliberate spins."""

    required_movement: float = 0.1
    time_allowance: float = 5.0
    _anchor: tuple[float, float] | None = field(default=None, init=False)
    _anchor_time: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        if not (self.required_movement > 0 and self.time_allowance > 0):
            raise MapnavError("progress checker needs required_movement > 0 and time_allowance > 0")

    def reset(self) -> None:
        self._anchor = None

    def is_stuck(self, pose: Pose2D, time: float) -> bool:
        """Feed the current pose and time (s); True once no progress was made for time_allowance."""
        if self._anchor is None or math.hypot(pose.x - self._anchor[0], pose.y - self._anchor[1]) >= self.required_movement:
            self._anchor, self._anchor_time = (pose.x, pose.y), float(time)
            return False
        return float(time) - self._anchor_time > self.time_allowance
