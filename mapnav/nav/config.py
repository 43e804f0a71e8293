"""The navigator's settings: one frozen `NavConfig`."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NavConfig:
    planner: str = "rrtconnect"
    planning_budget_s: float | None = None  # planners.plan's time_budget_s (rrtconnect: a watchdog; None: its default)
    max_time_s: float = 120.0  # simulated seconds for the whole episode
    control_dt: float = 0.1  # s per control step (10 Hz)
    reground_every_s: float = 1.0  # re-observe and re-ground while driving
    map_half_extent_m: float = 32.0  # the costmap is a square of this half-size around the start
    k_candidates: int = 8
    min_separation_m: float = 1.0  # NMS between candidate peaks
    refusal_threshold: float | None = None  # None: the grounder's own (`Grounder.refuse_threshold`)
    look_around_views: int = 6
    closer_look_ratio: float = 0.5  # below threshold after looking around, but >= this x it: drive closer first
    closer_look_m: float = 1.5  # ... until a view clears the threshold or the goal is this near
    goal_tolerance_m: float = 0.15
    refine_within_m: float = 2.5  # re-place the goal from the fused map when this close to it (closer views)
    max_refinements: int = 3  # per candidate (and twice as many re-placements of a goal the map blocked)
    max_fallbacks: int = 10
    fade_ratio: float = 0.6  # leave a goal whose fused score fell below threshold and this x its own (0: never)
    max_recoveries: int = 3  # per candidate, before falling back
    anchor_fraction: float = 0.5  # view-relative goals: the anchor view's cells >= this x its hottest ...
    anchor_margin_m: float = 1.0  # ... grown by this much are where the goal may be (CostMap.anchor)
    seed: int = 0
    max_wall_s: float | None = 900.0  # wall-clock guard on top of max_time_s (None: off); a hung run fails
