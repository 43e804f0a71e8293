"""Grid A*: optimal on the grid, respects walls, reports unreachable and invalid goals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners import LETHAL, GridCostmap, grid_astar
from planners.traversal import polyline_is_free


def test_astar_finds_the_octile_optimum_on_an_open_map() -> None:
    cm = GridCostmap(np.zeros((10, 12), np.uint8), (0.0, 0.0), 0.1)
    start, goal = cm.cell_to_world(np.array([0, 0])), cm.cell_to_world(np.array([5, 9]))
    r = grid_astar(cm, tuple(start), tuple(goal), cost_weight=0.0)
    assert r.success
    assert r.length_m == pytest.approx(0.1 * (5 * math.sqrt(2) + 4))
    assert np.allclose(r.path[0, :2], start) and np.allclose(r.path[-1, :2], goal)


def test_astar_detours_around_a_wall_and_reports_unreachable() -> None:
    cost = np.zeros((40, 40), np.uint8)
    cost[0:30, 20] = LETHAL
    cm = GridCostmap(cost, (0.0, 0.0), 0.1)
    r = grid_astar(cm, (0.5, 0.5), (3.5, 0.5), cost_weight=1.0)
    assert r.success and polyline_is_free(cm, r.path[:, :2])
    assert r.length_m > 2 * math.hypot(1.5, 2.5)  # over the wall's end at y = 3.0
    cost[30:, 20] = LETHAL
    r = grid_astar(GridCostmap(cost, (0.0, 0.0), 0.1), (0.5, 0.5), (3.5, 0.5))
    assert not r.success and r.status == "no_solution" and len(r.path) == 0
    r = grid_astar(GridCostmap(cost, (0.0, 0.0), 0.1), (0.5, 0.5), (2.05, 0.5))
    assert not r.success and r.status == "invalid_goal"
