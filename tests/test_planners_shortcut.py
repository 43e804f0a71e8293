"""Near-shortest paths: string pulling removes detours, restarts avoid bad homotopy classes.

The repro-like map copies the integration failure: a map mostly unknown (cost 255, traversable but
charged the highest cost) with a small observed free wedge in front of the start, and a goal in
plain sight. rrtconnect used to return a path 10x the straight line there.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners import LETHAL, PLANNERS, UNKNOWN, GridCostmap, grid_astar, plan
from planners.shortcut import relax_vertices, shortcut_path, string_pull, subdivide
from planners.traversal import polyline_cost, polyline_is_free, segment_is_free

RES = 0.05


def _wedge_map() -> GridCostmap:
    """24 x 24 m, unknown except a free 70-degree wedge of radius 7 m ahead (+x) of the origin."""
    n = 480
    origin = (-12.0, -12.0)
    x = origin[0] + (np.arange(n) + 0.5) * RES
    xx, yy = np.meshgrid(x, x)  # [H, W] cell centres; rows = y
    wedge = (xx > -0.5) & (np.abs(yy) < 0.7 * (xx + 0.5)) & (np.hypot(xx, yy) < 7.0)
    cost = np.full((n, n), UNKNOWN, np.uint8)
    cost[wedge] = 0
    cost[(np.abs(yy - 2.5) < 0.3) & (np.abs(xx - 5.0) < 0.3)] = LETHAL  # a post off to the side
    return GridCostmap(cost, origin, RES)


WEDGE_START, WEDGE_GOAL = (0.0, 0.1, 0.0), (2.925, -0.125, None)


def _bounds(name: str) -> dict:
    """Load-independent where the planner allows: RRT* on wall time found no path here in 0.3 s at load
    60; 100 turns found the straight line (1.8 s at load 60: a loose watchdog). prmstar: wall time only."""
    spec = PLANNERS[name]
    if not spec.counts_iterations:
        return {"time_budget_s": 0.3}
    return {"iterations": 100, "time_budget_s": 30.0} if spec.anytime else {}


@pytest.mark.parametrize("name", list(PLANNERS))
def test_goal_in_plain_sight_gives_about_the_straight_line_for_every_planner(name: str) -> None:
    cm = _wedge_map()
    straight = math.dist(WEDGE_START[:2], WEDGE_GOAL[:2])
    assert segment_is_free(cm, WEDGE_START[:2], WEDGE_GOAL[:2])
    for seed in (0, 1):
        r = plan(cm, WEDGE_START, WEDGE_GOAL, planner=name, seed=seed, **_bounds(name))
        assert r.success, r.reason
        assert r.length_m < 1.10 * straight, (seed, r.length_m, straight)
        assert r.cost < 1.10 * straight  # J = length in free cells: no excursion into unknown
        assert polyline_is_free(cm, r.path[:, :2])
        assert np.allclose(r.path[-1, :2], WEDGE_GOAL[:2], atol=0.05)


def _box_map() -> GridCostmap:
    """20 x 20 m, five lethal boxes with Nav2-like inflation (253 within 0.2 m, decaying to 0.6 m)."""
    n = 400
    c = (np.arange(n) + 0.5) * RES
    xx, yy = np.meshgrid(c, c)
    dist = np.full((n, n), np.inf)
    for x0, y0, x1, y1 in [(4, 3, 6, 12), (9, 8, 11, 20), (13, 0, 15, 11), (6, 14, 8, 17), (16, 13, 18, 15)]:
        dx = np.maximum(np.maximum(x0 - xx, 0.0), xx - x1)
        dy = np.maximum(np.maximum(y0 - yy, 0.0), yy - y1)
        dist = np.minimum(dist, np.hypot(dx, dy))
    cost = np.zeros((n, n), np.uint8)
    band = (dist > 0.2) & (dist < 0.6)
    cost[band] = (252 * np.exp(-6.0 * (dist[band] - 0.2))).astype(np.uint8)
    cost[dist <= 0.2] = 253
    cost[dist == 0.0] = LETHAL
    return GridCostmap(cost, (0.0, 0.0), RES)


@pytest.fixture(scope="module")
def box_map() -> GridCostmap:
    return _box_map()


@pytest.mark.parametrize("start, goal", [((1.0, 19.0), (19.0, 1.0)), ((1.0, 1.0), (19.0, 19.0))])
def test_rrtconnect_stays_within_15_percent_of_astar_among_boxes(box_map, start, goal) -> None:
    astar = grid_astar(box_map, start, goal, cost_weight=1.0)
    assert astar.success
    for seed in range(5):
        r = plan(box_map, (*start, 0.0), (*goal, None), planner="rrtconnect", seed=seed)
        assert r.success, r.reason
        assert r.length_m < 1.15 * astar.length_m, (seed, r.length_m, astar.length_m)
        assert r.cost < 1.15 * astar.cost, (seed, r.cost, astar.cost)
        assert polyline_is_free(box_map, r.path[:, :2])


def test_string_pull_takes_the_longest_free_chord_and_never_raises_j() -> None:
    cost = np.zeros((100, 100), np.uint8)
    cost[0:60, 50] = LETHAL  # wall x in [2.5, 2.55), y < 3
    cm = GridCostmap(cost, (0.0, 0.0), 0.05)
    zigzag = np.array([[0.5, 0.5], [1.0, 2.0], [1.5, 0.5], [2.0, 3.5], [3.0, 4.0], [4.5, 0.5]])
    assert polyline_is_free(cm, zigzag)
    pulled = string_pull(cm, zigzag, 1.0)
    assert np.array_equal(pulled, zigzag[[0, 4, 5]])  # (0.5, 0.5) sees (3, 4) over the wall, not the goal
    taut = shortcut_path(cm, zigzag, 1.0)
    assert polyline_is_free(cm, taut)
    assert np.allclose(taut[[0, -1]], zigzag[[0, -1]])
    j_zigzag, j_pulled, j_taut = (polyline_cost(cm, p, 1.0) for p in (zigzag, pulled, taut))
    assert j_taut <= j_pulled <= j_zigzag
    optimum = math.dist((0.5, 0.5), (2.5, 3.0)) + RES + math.dist((2.55, 3.0), (4.5, 0.5))  # over the wall's end
    assert j_taut < 1.05 * optimum  # vertices at the subdivision points, within a step of the corner
    relaxed = relax_vertices(cm, taut, 1.0)  # ... the last cells onto it
    assert polyline_is_free(cm, relaxed)
    assert polyline_cost(cm, relaxed, 1.0) < 1.02 * optimum
    assert np.array_equal(shortcut_path(cm, zigzag, 1.0), taut)  # deterministic


def test_string_pull_keeps_a_detour_around_costly_cells_when_they_are_weighted() -> None:
    cost = np.zeros((100, 100), np.uint8)
    cost[0:70, 40:60] = 200  # costly, not lethal: x in [2, 3), y < 3.5
    cm = GridCostmap(cost, (0.0, 0.0), 0.05)
    detour, _ = subdivide(np.array([[0.5, 0.5], [2.0, 4.0], [3.0, 4.0], [4.5, 0.5]]), 0.25)
    straight = shortcut_path(cm, detour, 0.0)  # length only: straight through the band
    assert len(straight) == 2
    careful = relax_vertices(cm, shortcut_path(cm, detour, 10.0), 10.0)
    assert careful[:, 1].max() >= 3.5  # still over the band
    assert polyline_cost(cm, careful, 10.0) < 0.7 * polyline_cost(cm, straight, 10.0)  # 7.8 vs 11.9
    assert polyline_cost(cm, careful, 10.0) <= polyline_cost(cm, detour, 10.0)


def test_relax_vertices_backs_a_corner_off_into_cheaper_cells() -> None:
    cost = np.zeros((100, 100), np.uint8)
    yy, xx = np.mgrid[0:100, 0:100]
    d = np.hypot(np.maximum(0, 50 - xx), np.maximum(0, yy - 50))  # distance (cells) from a block x>=2.5, y<=2.5
    cost[d < 12] = (252 * (1 - d[d < 12] / 12)).astype(np.uint8)
    cost[(xx >= 50) & (yy <= 50)] = LETHAL
    cm = GridCostmap(cost, (0.0, 0.0), 0.05)
    hug = np.array([[0.5, 0.5], [2.45, 2.6], [4.5, 4.0]])  # vertex on the block's corner
    assert polyline_is_free(cm, hug)
    relaxed = relax_vertices(cm, hug, 1.0)
    assert np.array_equal(relaxed[[0, -1]], hug[[0, -1]])
    assert polyline_cost(cm, relaxed, 1.0) < polyline_cost(cm, hug, 1.0) - 0.05
    assert math.hypot(*(relaxed[1] - (2.5, 2.5))) > math.hypot(*(hug[1] - (2.5, 2.5)))  # moved away
    assert polyline_is_free(cm, relaxed)
