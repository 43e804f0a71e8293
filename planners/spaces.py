"""State spaces by name, bounded by the costmap's extent.

- `se2`: (x, y, yaw) with straight-line motions. The diff-drive base turns in place, so yaw does not
  constrain the path; the returned path's yaw is the travel heading.
- `reeds_shepp`: car-like curves of a minimum turning radius, forwards and backwards.
- `dubins`: car-like curves, forwards only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planners.costmap import GridCostmap
from planners.errors import PlannerInputError


@dataclass(frozen=True)
class SpaceSpec:
    name: str
    curved: bool  # motions are curves (validated by OMPL's own motion validator at cell resolution)
    symmetric: bool  # distance(a, b) == distance(b, a) and the motion b->a retraces a->b
    build: Callable[[float], object]  # turning_radius_m -> ob.StateSpace (unbounded)
    description: str


def _se2(_: float):
    import ompl.base as ob
    return ob.SE2StateSpace()


def _reeds_shepp(turning_radius_m: float):
    import ompl.base as ob
    return ob.ReedsSheppStateSpace(turning_radius_m)


def _dubins(turning_radius_m: float):
    import ompl.base as ob
    return ob.DubinsStateSpace(turning_radius_m)


SPACES: dict[str, SpaceSpec] = {
    s.name: s for s in (
        SpaceSpec("se2", False, True, _se2, "x, y, yaw; straight motions; the base turns in place"),
        SpaceSpec("reeds_shepp", True, True, _reeds_shepp, "car-like, forwards and backwards, min turning radius"),
        SpaceSpec("dubins", True, False, _dubins, "car-like, forwards only, min turning radius"),
    )
}


def get_space_spec(name: str) -> SpaceSpec:
    try:
        return SPACES[name]
    except KeyError:
        raise PlannerInputError(f"unknown state space {name!r}; valid: {', '.join(SPACES)}") from None


def make_space(name: str, costmap: GridCostmap, turning_radius_m: float = 0.5):
    """Build the named OMPL state space with x/y bounds equal to the costmap's extent."""
    import ompl.base as ob

    spec = get_space_spec(name)
    if spec.curved and not turning_radius_m > 0:
        raise PlannerInputError(f"turning_radius_m must be > 0 for {name}, got {turning_radius_m}")
    space = spec.build(turning_radius_m)
    x_min, x_max, y_min, y_max = costmap.extent_xy
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x_min)
    bounds.setHigh(0, x_max)
    bounds.setLow(1, y_min)
    bounds.setHigh(1, y_max)
    space.setBounds(bounds)
    return space
