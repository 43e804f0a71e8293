"""The planning objective: path length plus integrated cost.

    J(path) = integral over the xy trace of (1 + cost_weight * c(x, y)) ds

with c = cell cost / 252 in [0, 1] (unknown cells, when allowed, count as 1). cost_weight = 0 is plain
path length; cost_weight = 1 makes a metre through the most inflated cells cost two metres.

`CostmapObjective` implements J for OMPL as a Python OptimizationObjective (overriding motionCost;
a Python StateCostIntegralObjective subclass is silently ignored by these bindings). It is exact
for straight motions (cell-by-cell lengths) and evaluated on a half-cell-spaced polyline of the
curve for curved spaces. `motionCostHeuristic` is the xy distance (admissible since J >= length).
"""

from __future__ import annotations

import math

import ompl.base as ob

from planners.costmap import GridCostmap
from planners.traversal import segment_cost


class CostmapObjective(ob.OptimizationObjective):
    def __init__(self, si, costmap: GridCostmap, cost_weight: float, space=None) -> None:
        super().__init__(si)
        self.costmap = costmap
        self.cost_weight = float(cost_weight)
        self.space = space  # only for curved spaces (interpolation along the curve); None for se2

    def stateCost(self, s):
        return ob.Cost(0.0)

    def motionCost(self, a, b):
        if self.space is None:
            return ob.Cost(segment_cost(self.costmap, (a.getX(), a.getY()), (b.getX(), b.getY()), self.cost_weight))
        return ob.Cost(self._curve_cost(a, b))

    def motionCostHeuristic(self, a, b):
        if self.space is None:
            return ob.Cost(math.hypot(a.getX() - b.getX(), a.getY() - b.getY()))
        return ob.Cost(self.space.distance(a, b))

    def _curve_cost(self, a, b) -> float:
        space = self.space
        n = max(1, math.ceil(space.distance(a, b) / (0.5 * self.costmap.resolution)))
        tmp = space.allocState()
        prev = (a.getX(), a.getY())
        total = 0.0
        for k in range(1, n + 1):
            space.interpolate(a, b, k / n, tmp)
            cur = (tmp.getX(), tmp.getY())
            total += segment_cost(self.costmap, prev, cur, self.cost_weight)
            prev = cur
        return total
