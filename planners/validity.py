"""State and motion validity over a GridCostmap, for OMPL.

States: a Python callable (x, y) -> the cell's cost byte through the traversability table, returning a real `bool` (OMPL
2.x's nanobind bindings raise std::bad_cast on numpy bools). Straight motions (se2): a
MotionValidator that walks every cell the segment enters (planners.traversal), one Python call
per motion instead of one per interpolated state, and thin walls are never stepped over. Curved
motions (reeds_shepp, dubins): OMPL's own C++ curve validator, with the validity checking
resolution set so that states are checked every half cell along the curve.
"""

from __future__ import annotations

import math

import ompl.base as ob

from planners.costmap import GridCostmap
from planners.traversal import segment_is_free

CURVE_CHECK_STEP_CELLS = 0.5  # curved motions: states checked every half cell of arc length


def make_state_validity_fn(costmap: GridCostmap):
    """A closure state -> bool; captures only plain Python data (no OMPL object: no leak loops)."""
    x0, y0 = costmap.origin_xy
    inv_res = 1.0 / costmap.resolution
    h, w = costmap.cost.shape
    cost, trav = costmap.cost_bytes, costmap.traversable_lut
    floor = math.floor

    def is_valid(state) -> bool:
        j = floor((state.getX() - x0) * inv_res)
        i = floor((state.getY() - y0) * inv_res)
        return 0 <= i < h and 0 <= j < w and trav[cost[i * w + j]] == 1

    return is_valid


class StraightMotionValidator(ob.MotionValidator):
    """checkMotion(a, b) for straight xy segments (SE2 interpolates x, y linearly)."""

    def __init__(self, si, costmap: GridCostmap) -> None:
        super().__init__(si)  # the C++ side keeps a raw pointer to si: no reference loop
        self.costmap = costmap

    def checkMotion(self, a, b) -> bool:
        return segment_is_free(self.costmap, (a.getX(), a.getY()), (b.getX(), b.getY()))


def install_validity(si, costmap: GridCostmap, curved: bool) -> None:
    """Set the state checker and the motion validation on `si` (before setup)."""
    si.setStateValidityChecker(make_state_validity_fn(costmap))
    if curved:
        step_m = CURVE_CHECK_STEP_CELLS * costmap.resolution
        si.setStateValidityCheckingResolution(step_m / si.getMaximumExtent())
    else:
        si.setMotionValidator(StraightMotionValidator(si, costmap))
