"""What one episode gives: `EpisodeResult`, its outcomes, and the summary of its trajectory."""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass, field

import numpy as np

REACHED, REFUSED, FAILED = "reached", "refused", "failed"


@dataclass
class EpisodeResult:
    outcome: str  # reached | refused | failed
    reason: str
    grounder: str
    confidence: float  # the grounder's peak confidence at the decision (max over the views looked at), [0, 1]
    goal_xy: tuple[float, float] | None
    fallbacks: list[dict] = field(default_factory=list)
    path_length: float = 0.0  # metres driven
    planned_length: float = 0.0  # metres of the first successful plan
    collisions: int = 0
    decision_ms: float = 0.0  # first decision: grounding + map update + candidates + plan (wall ms)
    wall_s: float = 0.0
    sim_time_s: float = 0.0
    looked_around: bool = False
    looked_closer: bool = False
    explored: int = 0  # explorations before the decision (RefusalPolicy.explorations)
    candidates: list[dict] = field(default_factory=list)  # at the first decision
    trajectory: list[tuple[float, float, float, float]] = field(default_factory=list, repr=False)  # (t, x, y, yaw)
    first_peak_uv: tuple[int, int] | None = None  # the first heatmap's peak pixel (grounding_hit)
    events: list[str] = field(default_factory=list)

    @property
    def trajectory_sha256(self) -> str:
        """Hash of the pose sequence (rounded to 0.1 mm / 1e-4 rad): equal runs give equal hashes."""
        arr = np.round(np.asarray(self.trajectory, dtype=np.float64).reshape(-1, 4), 4)
        return hashlib.sha256(arr.tobytes()).hexdigest()

    def to_json(self) -> dict:
        d = asdict(self)
        d.pop("trajectory")
        d["trajectory_sha256"] = self.trajectory_sha256
        d["final_pose"] = list(self.trajectory[-1][1:]) if self.trajectory else None
        return d


def driven_length(trajectory: list[tuple[float, float, float, float]]) -> float:
    """Metres along the (t, x, y, yaw) poses' xy polyline."""
    xy = np.asarray(trajectory)[:, 1:3]
    return float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0


def candidate_rows(cands) -> list[dict]:
    """The candidates as the result stores them (rounded)."""
    return [{"rank": c.rank, "x": round(c.x, 3), "y": round(c.y, 3), "score": round(c.score, 4)} for c in cands]


def fallback_row(cand, reason: str) -> dict:
    return {"rank": cand.rank, "goal_xy": [round(cand.x, 3), round(cand.y, 3)], "score": round(cand.score, 4),
            "reason": reason}


def no_goal_reason(tried: int) -> str:
    """Why the episode failed when no candidate is left."""
    return (f"no reachable goal: all {tried} candidate(s) failed" if tried
            else "no candidate goal could be placed on free space")
