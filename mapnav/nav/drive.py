"""The drive to one goal candidate: its rules on plain values (scores, distances, costs).

While following a path the navigator re-observes; each new view may
- fade the goal: its peak's fused score fell below the refusal threshold and below `fade_ratio` x the
  best score it had, while another peak (not given up before) still clears the threshold
  (`is_fading`): the first view sees most regions from afar, where a heatmap's false peak is as
  hot as a true one; closer views weigh more in the fused layer, so a false peak cools on the way;
- refine the goal: re-place it by the same peak on the closer map, when near it or when the map puts
  it on an obstacle (`should_refine`);
- replan when the map changed under the path.
No progress for a while runs a recovery and replans; too many recoveries give the candidate up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mapnav.goals import GoalCandidate
from mapnav.mapping.costmap import INSCRIBED, NO_INFORMATION


class Fallback(Exception):
    """The current candidate is given up; the reason goes into the result."""

    def __init__(self, reason: str, fate: str = "unreachable") -> None:
        super().__init__(reason)
        self.fate = fate  # the candidate's fate for observers: unreachable | faded


@dataclass
class Leg:
    """The state of driving to one candidate: the goal (refined on the way), its path and counters."""

    cand: GoalCandidate
    path: np.ndarray  # [N, 3] (x, y, yaw), world frame
    support: float  # the best fused score the goal's peak had
    refinements: int = 0  # re-placements near the goal
    moves: int = 0  # re-placements of any kind (off obstacles too)
    recoveries: int = 0
    exclude: list[tuple[float, float]] = field(default_factory=list)  # peaks given up before


def goal_blocked(goal_cost: int) -> bool:
    """Whether the map puts the goal on an obstacle (inscribed or lethal; unknown is not blocked)."""
    return INSCRIBED <= goal_cost < NO_INFORMATION


def should_refine(blocked: bool, near: bool, leg: Leg, max_refinements: int) -> bool:
    """A blocked goal may be re-placed 2 x max_refinements times, a near one max_refinements times."""
    return (blocked and leg.moves < 2 * max_refinements) or (near and leg.refinements < max_refinements)


def is_fading(now: float, support: float, threshold: float, ratio: float) -> bool:
    """The goal's peak scores `now`, below the threshold and below `ratio` x its best `support` (ratio 0: never)."""
    return ratio > 0 and now < threshold and now < ratio * support


def fade_reason(now: float, support: float, best_other: GoalCandidate) -> str:
    """Why a fading goal is left for `best_other` (the best other peak that clears the threshold)."""
    return (f"its peak faded from {support:.2f} to {now:.2f} on closer views, while the peak at "
            f"({best_other.peak_xy[0]:.2f}, {best_other.peak_xy[1]:.2f}) scores {best_other.score:.2f}")


def moved_m(a: GoalCandidate, b: GoalCandidate) -> float:
    return math.hypot(b.x - a.x, b.y - a.y)
