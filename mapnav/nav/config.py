"""The navigator's settings: one frozen `NavConfig` nesting each part's own config.

Each default is defined once, by the part that uses it: `CostmapConfig` (mapping.costmap),
`FollowerConfig` (control.follower), `GoalSelectionConfig` and the refusal settings `RefusalPolicy` (goals), the planner's
name (planners.DEFAULT_PLANNER). `configs/nav/default.yaml` documents every field; `load_nav_config`
reads such a file (any subset of the fields) with one line naming file and line for every mistake.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from planners.registry import DEFAULT_PLANNER, PLANNERS

from mapnav.control.follower import FollowerConfig
from mapnav.errors import MapnavError
from mapnav.goals import GoalSelectionConfig, RefusalPolicy
from mapnav.mapping.costmap import CostmapConfig


@dataclass(frozen=True)
class NavConfig:
    planner: str = DEFAULT_PLANNER  # a name in planners.PLANNERS
    planning_budget_s: float | None = None  # planners.plan's time_budget_s (rrtconnect: a watchdog; None: its default)
    # a plan that found no solution to a goal the map connects to the robot is searched again with this
    # many iterations per restart (planners bounded by iterations; None: never): rrtconnect's 5,000 miss
    # narrow passages (3 dev goals found an exact path with 50,000)
    replan_iterations: int | None = 50_000
    max_time_s: float = 120.0  # simulated seconds for the whole episode
    control_dt: float = 0.1  # s per control step (10 Hz)
    reground_every_s: float = 1.0  # re-observe and re-ground while driving
    map_half_extent_m: float = 32.0  # the costmap is a square of this half-size around the start
    # a goal is reached within this: a gap between two trees can be 0.2 m deep, and stopping 0.15 m short of
    # its middle along the approach left the robot outside it (dev: 3 of 8 between goals)
    goal_tolerance_m: float = 0.07
    refine_within_m: float = 2.5  # re-place the goal from the fused map when this close to it (closer views)
    max_refinements: int = 3  # per candidate (and twice as many re-placements of a goal the map blocked)
    max_fallbacks: int = 10
    fade_ratio: float = 0.6  # leave a goal whose fused score fell below threshold and this x its own (0: never)
    # a gap goal keeps its pair while the map still shows that pair's gap: it does not fade (the relation stream
    # never scored it: a right gap at 0.00 was left for a wrong peak), refinement re-places it within that gap,
    # and it moves to another pair's gap only once its own is gone (a lit fragment beside a chair or a tree
    # makes a tighter "gap" for a few views; dev: two right gaps were left for such)
    keep_gap: bool = True
    max_recoveries: int = 3  # per candidate, before falling back
    anchor_fraction: float = 0.5  # view-relative goals: the anchor view's cells >= this x its hottest ...
    anchor_margin_m: float = 1.0  # ... grown by this much are where the goal may be (CostMap.anchor)
    # view-relative relations whose goal layer takes only the views from where the instruction was given (the
    # first view and the look-around; the obstacle layer takes every view): "4 m along the path" re-grounded
    # from a closer look or while driving measures 4 m from there. Off by default: with robomap's calibrated
    # confidence "along" is accepted on the first view, and freezing that one view reached fewer dev goals
    anchor_frozen: tuple[str, ...] = ()
    # "along the path for d m": the anchored goal stands between these fractions of d in a straight line from
    # where the instruction was given (a path walked d m ends at most d m away, and a gentle bend keeps it near)
    along_band_min: float = 0.7
    along_band_max: float = 1.08
    seed: int = 0
    max_wall_s: float | None = 900.0  # wall-clock guard on top of max_time_s (None: off); a hung run fails
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    follower: FollowerConfig = field(default_factory=FollowerConfig)
    goals: GoalSelectionConfig = field(default_factory=GoalSelectionConfig)
    refusal: RefusalPolicy = field(default_factory=RefusalPolicy)  # threshold None: the grounder's own

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise MapnavError(f"unknown planner {self.planner!r}; valid planners: {', '.join(sorted(PLANNERS))}")
        if self.planning_budget_s is not None and not self.planning_budget_s > 0:
            raise MapnavError(f"navigation planning_budget_s must be > 0 or null, got {self.planning_budget_s}")
        for name in ("max_time_s", "control_dt", "reground_every_s", "map_half_extent_m",
                     "goal_tolerance_m", "refine_within_m"):
            value = getattr(self, name)
            if not (value > 0 and value < float("inf")):
                raise MapnavError(f"navigation {name} must be a positive number, got {value}")
        if self.replan_iterations is not None and not (isinstance(self.replan_iterations, int)
                                                       and self.replan_iterations >= 1):
            raise MapnavError(f"navigation replan_iterations must be a positive integer or null, got {self.replan_iterations!r}")
        for name in ("max_refinements", "max_fallbacks", "max_recoveries"):
            if getattr(self, name) < 0:
                raise MapnavError(f"navigation {name} must be >= 0, got {getattr(self, name)}")
        from mapnav.tasks.spec import RELATIONS

        object.__setattr__(self, "anchor_frozen", tuple(self.anchor_frozen))
        for name in self.anchor_frozen:
            if not (isinstance(name, str) and name in RELATIONS and RELATIONS[name].view_relative):
                valid = ", ".join(r for r, info in RELATIONS.items() if info.view_relative)
                raise MapnavError(f"navigation anchor_frozen: {name!r} is not a view-relative relation (valid: {valid})")
        if not 0.0 <= self.along_band_min < self.along_band_max:
            raise MapnavError(f"navigation along_band_min / along_band_max must satisfy 0 <= min < max, got "
                              f"{self.along_band_min} / {self.along_band_max}")
        if not 0.0 <= self.fade_ratio <= 1.0:
            raise MapnavError(f"navigation fade_ratio must be in [0, 1], got {self.fade_ratio}")
        if self.max_wall_s is not None and not self.max_wall_s > 0:
            raise MapnavError(f"navigation max_wall_s must be > 0 or null, got {self.max_wall_s}")


def load_nav_config(path: str | Path, base: NavConfig | None = None) -> NavConfig:
    """A NavConfig from a YAML file: the fields it gives over `base` (default: NavConfig()).

    Unknown key, wrong type, bad value, missing file: one MapnavError line naming file and line."""
    from mapnav.yamlfile import dataclass_from_data, read_yaml_file

    data, root, source = read_yaml_file(path, "navigation config")
    return dataclass_from_data(NavConfig, data, source, root, base=base)
