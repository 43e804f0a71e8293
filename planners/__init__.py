"""OMPL motion planning over a 2-D Nav2-style costmap (numpy + ompl only; knows nothing of mapnav).

    from planners import GridCostmap, plan, grid_astar
    cm = GridCostmap(cost_uint8_hw, origin_xy=(x0, y0), resolution=0.05)
    result = plan(cm, start=(x, y, yaw), goal=(x, y, None), planner="rrtconnect")
"""

from planners.astar import grid_astar
from planners.costmap import FREE, INSCRIBED, LETHAL, MAX_INFLATED, UNKNOWN, GridCostmap
from planners.errors import PlannerInputError
from planners.plan import plan
from planners.registry import DEFAULT_PLANNER, PLANNERS, PlannerSpec, get_planner_spec
from planners.result import PlanResult
from planners.spaces import SPACES, get_space_spec

__all__ = [
    "DEFAULT_PLANNER", "FREE", "INSCRIBED", "LETHAL", "MAX_INFLATED", "PLANNERS", "SPACES", "UNKNOWN",
    "GridCostmap", "PlanResult", "PlannerInputError", "PlannerSpec", "get_planner_spec", "get_space_spec",
    "grid_astar", "plan",
]
