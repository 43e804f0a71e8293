"""The outcome of one planning call, as plain floats (no OMPL objects survive a call)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# PlanResult.status values
SOLVED = "solved"
INVALID_START = "invalid_start"
INVALID_GOAL = "invalid_goal"
NO_SOLUTION = "no_solution"  # the search ended without an exact solution (approximate ones included)
BUDGET_EXCEEDED = "budget_exceeded"  # the wall-clock watchdog stopped the search (a machine far slower than usual)
INVALID_PATH = "invalid_path"  # the dense re-validation of the final path failed


@dataclass(frozen=True)
class PlanResult:
    """success is True only for an exact, re-validated path from start to goal.

    path_xyyaw [N, 3] world metres / radians, spaced about one costmap cell apart; empty [0, 3] on
    failure. length_m is the xy polyline length; cost the objective value (see planners.objective);
    planning_ms the wall time of the whole call (checks, solve, simplification, validation).
    """

    success: bool
    path: np.ndarray = field(repr=False)  # float64 [N, 3] (x, y, yaw)
    length_m: float
    cost: float
    planning_ms: float
    status: str
    reason: str
    planner: str = ""

    @staticmethod
    def failure(status: str, reason: str, planning_ms: float, planner: str = "") -> PlanResult:
        return PlanResult(False, np.zeros((0, 3)), float("nan"), float("inf"), planning_ms, status, reason, planner)

    def summary(self) -> dict[str, object]:
        """JSON-ready figures (no path)."""
        return {"success": self.success, "planner": self.planner, "status": self.status, "reason": self.reason,
                "length_m": round(self.length_m, 4) if self.success else None,
                "cost": round(self.cost, 4) if self.success else None,
                "planning_ms": round(self.planning_ms, 2), "waypoints": int(len(self.path))}
