"""What the navigator tells those who watch it: `NavObserver` hooks, all no-ops by default.

Recording (mapnav.replay.Recorder), eval's path and heatmap capture and benchmarks subclass
`NavObserver` and override the hooks they need; the navigator calls every observer's hook in order
and never checks who is listening. Hooks must not change what the navigator sees or decides.

Goal fates (`on_goal`): "chosen" (planned to and driven towards), "refined" (re-placed from a closer
map), "unreachable" (given up: enclosed, planning failed, stuck, occupied), "faded" (its peak cooled on
closer views while another still clears the threshold), "refused" (the best candidate at a refusal),
"reached".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    import numpy as np

    from mapnav.goals import GoalCandidate
    from mapnav.grounding import Heatmap
    from mapnav.mapping.costmap import CostMap
    from mapnav.nav.decision import NavDecision
    from mapnav.nav.result import EpisodeResult
    from mapnav.sim.frame import Frame

GoalFate = Literal["chosen", "refined", "unreachable", "faded", "refused", "reached"]
GOAL_FATES: tuple[str, ...] = ("chosen", "refined", "unreachable", "faded", "refused", "reached")


class NavObserver:
    """Base class of the navigator's observers; override what you need."""

    def on_frame(self, frame: "Frame", heatmap: "Heatmap") -> None:
        """A new view and the grounder's heatmap of it (before the costmap takes it)."""

    def on_costmap(self, costmap: "CostMap") -> None:
        """The costmap after it took a new view."""

    def on_decision(self, decision: "NavDecision") -> None:
        """The refusal policy's verdict, with the candidates it was made on."""

    def on_plan(self, candidate: "GoalCandidate", path: "np.ndarray") -> None:
        """A successful plan to `candidate`: path [N, 3] (x, y, yaw), world frame."""

    def on_pose(self, t: float, x: float, y: float, yaw: float, v: float, omega: float) -> None:
        """The robot's pose after a control step, and the command (m/s, rad/s) that led there."""

    def on_event(self, t: float, text: str, level: str) -> None:
        """One line of the episode's story (level INFO or WARN)."""

    def on_goal(self, t: float, candidate: "GoalCandidate | None", fate: GoalFate) -> None:
        """What became of a goal candidate (see the module docstring)."""

    def on_end(self, result: "EpisodeResult") -> None:
        """The episode is over."""
