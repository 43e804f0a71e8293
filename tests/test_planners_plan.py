"""plan() with every registry planner on a small maze of 1-cell walls (6 x 6 m, 0.05 m cells)."""

from __future__ import annotations

import numpy as np
import pytest

from planners import LETHAL, PLANNERS, GridCostmap, PlannerInputError, grid_astar, plan
from planners.traversal import polyline_is_free

RES = 0.05
WALL_A_X, GAP_A = 2.0, (5.0, 5.5)  # wall at x in [2.0, 2.05), open for y in [5.0, 5.5)
WALL_B_X, GAP_B = 4.0, (0.5, 1.0)
START, GOAL = (0.5, 3.0, 0.0), (5.5, 3.0, 0.0)


def _maze(enclose_goal: bool = False) -> GridCostmap:
    cost = np.zeros((120, 120), np.uint8)
    for wall_x, (lo, hi) in ((WALL_A_X, GAP_A), (WALL_B_X, GAP_B)):
        j = round(wall_x / RES)
        cost[:, j] = LETHAL
        cost[round(lo / RES):round(hi / RES), j] = 0
    if enclose_goal:  # a 1-cell ring around the goal, x, y in [5.0, 5.95] x [2.5, 3.5]
        i0, i1, j0, j1 = 50, 70, 100, 119
        cost[i0, j0:j1 + 1] = cost[i1, j0:j1 + 1] = LETHAL
        cost[i0:i1 + 1, j0] = cost[i0:i1 + 1, j1] = LETHAL
    return GridCostmap(cost, (0.0, 0.0), RES)


def _crossings_y(path_xy: np.ndarray, wall_x: float) -> np.ndarray:
    """y where the path crosses the vertical line x = wall_x + RES / 2 (the wall's centre)."""
    x = path_xy[:, 0] - (wall_x + RES / 2)
    k = np.nonzero(np.sign(x[:-1]) != np.sign(x[1:]))[0]
    t = x[k] / (x[k] - x[k + 1])
    return path_xy[k, 1] + t * (path_xy[k + 1, 1] - path_xy[k, 1])


def _search_bounds(name: str) -> dict:
    """Load-independent bounds where a planner has them: on wall time RRT* found no path here at load
    5 in 0.3 s and at load 25 in 1 s. 500 RRT* turns solve the maze (2.2 s at load 25: a loose
    watchdog); BIT* evaluates its condition per batch step (500 did not, 3,000 did)."""
    spec = PLANNERS[name]
    if not spec.counts_iterations:
        return {"time_budget_s": 1.0}  # prmstar: wall time only
    if not spec.anytime:
        return {}
    return {"iterations": 5000 if name == "bitstar" else 500, "time_budget_s": 30.0}


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_solves_the_maze_through_the_gaps(name: str) -> None:
    cm = _maze()
    r = plan(cm, START, GOAL, planner=name, seed=1, **_search_bounds(name))
    assert r.success, r.reason
    assert r.status == "solved" and r.planner == name
    xy = r.path[:, :2]
    assert np.allclose(r.path[0], START) and np.allclose(r.path[-1, :2], GOAL[:2], atol=0.05)
    assert np.max(np.hypot(*np.diff(xy, axis=0).T)) <= RES + 1e-9  # dense: about one cell apart
    assert polyline_is_free(cm, xy)
    assert all(cm.is_free(x, y) for x, y in xy)
    for wall_x, (lo, hi) in ((WALL_A_X, GAP_A), (WALL_B_X, GAP_B)):
        ys = _crossings_y(xy, wall_x)
        assert len(ys) >= 1 and np.all((ys >= lo) & (ys < hi)), (wall_x, ys)
    astar = grid_astar(cm, START[:2], GOAL[:2], cost_weight=1.0)
    assert r.length_m < 1.25 * astar.length_m  # shortcut, not a random walk
    assert r.length_m == pytest.approx(np.hypot(*np.diff(xy, axis=0).T).sum())


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_reports_an_enclosed_goal_as_failure(name: str) -> None:
    # rrtconnect spends its iterations (the default watchdog is far off); the others 0.15 s of search
    budget = None if PLANNERS[name].iterations else 0.15
    r = plan(_maze(enclose_goal=True), START, GOAL, planner=name, time_budget_s=budget, seed=0)
    assert not r.success and r.status == "no_solution" and len(r.path) == 0
    assert "no exact solution" in r.reason


def test_invalid_goal_and_start_are_reported_not_moved() -> None:
    cm = _maze()
    r = plan(cm, START, (WALL_A_X + 0.01, 3.0, 0.0))
    assert not r.success and r.status == "invalid_goal" and "lethal" in r.reason and len(r.path) == 0
    r = plan(cm, START, (7.0, 3.0, None))
    assert not r.success and r.status == "invalid_goal" and "outside the map" in r.reason
    r = plan(cm, (WALL_B_X + 0.02, 0.1, 0.0), GOAL)
    assert not r.success and r.status == "invalid_start"


def test_unknown_names_list_the_valid_ones() -> None:
    with pytest.raises(PlannerInputError, match="valid: rrtconnect, rrtstar, informed_rrtstar, bitstar, prmstar"):
        plan(_maze(), START, GOAL, planner="astar9000")
    with pytest.raises(PlannerInputError, match="valid: se2, reeds_shepp, dubins"):
        plan(_maze(), START, GOAL, space="holonomic")
    with pytest.raises(PlannerInputError, match="symmetric"):
        plan(_maze(), START, GOAL, planner="prmstar", space="dubins")


def test_rrtconnect_is_deterministic_with_a_seed() -> None:
    cm = _maze()
    a = plan(cm, START, GOAL, seed=7)
    b = plan(cm, START, GOAL, seed=7)
    c = plan(cm, START, GOAL, seed=8)
    assert a.success and b.success and c.success
    assert np.array_equal(a.path, b.path)
    assert not np.array_equal(a.path, c.path)


@pytest.mark.parametrize("space", ["reeds_shepp", "dubins"])
@pytest.mark.parametrize("goal_yaw", [np.pi / 2, None])
def test_car_like_spaces_give_valid_paths(space: str, goal_yaw: float | None) -> None:
    cost = np.zeros((120, 120), np.uint8)
    cost[0:80, 60] = LETHAL  # one 1-cell wall to go around, open above y = 4 m
    cm = GridCostmap(cost, (0.0, 0.0), RES)
    r = plan(cm, (1.5, 1.0, 0.0), (4.5, 1.0, goal_yaw), space=space, turning_radius_m=0.4)
    assert r.success, r.reason
    assert polyline_is_free(cm, r.path[:, :2])
    assert np.allclose(r.path[-1, :2], (4.5, 1.0), atol=0.06)
    if goal_yaw is not None:
        assert abs(np.angle(np.exp(1j * (r.path[-1, 2] - goal_yaw)))) < 0.1
    assert np.max(_crossings_y(r.path[:, :2], 3.0)) >= 4.0  # went over the wall's end
    step = np.hypot(*np.diff(r.path[:, :2], axis=0).T)
    assert step.max() <= 2 * RES


def test_cost_weight_steers_the_path_out_of_a_costly_band() -> None:
    cost = np.zeros((120, 120), np.uint8)
    cost[0:90, 40:80] = 200  # a costly (not lethal) band x in [2, 4), y < 4.5; free above
    cm = GridCostmap(cost, (0.0, 0.0), RES)
    cheap = plan(cm, (1.0, 1.0, 0.0), (5.0, 1.0, None), planner="rrtstar", cost_weight=0.0, time_budget_s=0.4)
    careful = plan(cm, (1.0, 1.0, 0.0), (5.0, 1.0, None), planner="rrtstar", cost_weight=10.0, time_budget_s=0.4)
    assert cheap.success and careful.success
    assert cheap.length_m < 4.2  # straight through
    assert careful.path[:, 1].max() > 4.5  # around the band's top
    assert careful.cost < 0.6 * (4.0 + 10.0 * 2.0 * 200 / 252)  # far below the straight line's J


# --- load independence ------------------------------------------------------------------------------

def _block_map() -> GridCostmap:
    """10 x 10 m, a 2 x 2 m lethal block in the middle with a graded rim: two ways round, about equal."""
    n = 200
    c = (np.arange(n) + 0.5) * RES
    xx, yy = np.meshgrid(c, c)
    d = np.maximum(np.abs(xx - 5.0), np.abs(yy - 5.0)) - 1.0  # Chebyshev distance outside the block
    cost = np.where(d < 0, LETHAL, np.clip(200 * (1 - d / 0.6), 0, 200)).astype(np.uint8)
    return GridCostmap(cost, (0.0, 0.0), RES)


BLOCK_START, BLOCK_GOAL = (1.0, 5.1, 0.0), (9.0, 4.9, None)
SEEDS = range(3)


def _paths(cm: GridCostmap) -> list[np.ndarray]:
    out = []
    for seed in SEEDS:
        r = plan(cm, BLOCK_START, BLOCK_GOAL, seed=seed)
        assert r.success, r.reason
        out.append(r.path)
    return out


def _slowed(monkeypatch: pytest.MonkeyPatch, shortcut_delay_s: float, motion_delay_s: float) -> None:
    """What a loaded machine does to plan(): every shortcut pass and every motion check takes longer."""
    import importlib
    import time

    plan_module = importlib.import_module("planners.plan")  # the package's `plan` attribute is the function
    validity = importlib.import_module("planners.validity")

    shortcut, segment_is_free = plan_module.shortcut_path, validity.segment_is_free

    def slow_shortcut(*args, **kwargs):
        time.sleep(shortcut_delay_s)
        return shortcut(*args, **kwargs)

    def slow_motion(*args, **kwargs):
        time.sleep(motion_delay_s)
        return segment_is_free(*args, **kwargs)

    monkeypatch.setattr(plan_module, "shortcut_path", slow_shortcut)
    monkeypatch.setattr(validity, "segment_is_free", slow_motion)


def test_the_restarts_matter_on_the_block_map(monkeypatch: pytest.MonkeyPatch) -> None:
    """The guard for the tests below: a restart cut off (the old wall-clock best-of) changes paths."""
    import dataclasses

    import planners.registry as registry

    cm = _block_map()
    full = _paths(cm)
    monkeypatch.setitem(registry.PLANNERS, "rrtconnect", dataclasses.replace(PLANNERS["rrtconnect"], best_of=1))
    first_only = _paths(cm)
    above = [bool(np.mean(p[:, 1]) > 5.0) for p in full]
    assert 0 < sum(above) < len(above)  # seeds go round both sides: the sides are a real choice
    assert above != [bool(np.mean(p[:, 1]) > 5.0) for p in first_only]  # and a later restart changes one


def test_rrtconnect_gives_the_same_paths_when_every_step_is_slow(monkeypatch: pytest.MonkeyPatch) -> None:
    cm = _block_map()
    idle = _paths(cm)
    # 0.3 s per shortcut pass exceeded the old 0.5 s budget after one restart; 1 ms per motion check
    # makes the search several times slower
    _slowed(monkeypatch, shortcut_delay_s=0.3, motion_delay_s=0.001)
    for seed, a, b in zip(SEEDS, idle, _paths(cm)):
        assert np.array_equal(a, b), seed


def test_rrtconnect_gives_the_same_paths_beside_busy_processes() -> None:
    import subprocess
    import sys

    cm = _block_map()
    idle = _paths(cm)
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded = _paths(cm)
    finally:
        for p in busy:
            p.kill()
            p.wait()
    for seed, a, b in zip(SEEDS, idle, loaded):
        assert np.array_equal(a, b), seed


def test_the_watchdog_fails_the_call_with_an_explicit_status(monkeypatch: pytest.MonkeyPatch) -> None:
    _slowed(monkeypatch, shortcut_delay_s=0.0, motion_delay_s=0.01)
    r = plan(_block_map(), BLOCK_START, BLOCK_GOAL, time_budget_s=0.05)
    assert not r.success and r.status == "budget_exceeded" and len(r.path) == 0
    assert r.reason.startswith("planning budget exceeded: the search ran past the 0.05 s watchdog")


def test_iterations_bound_the_search_and_make_an_anytime_planner_repeatable() -> None:
    cm = _maze()
    a = plan(cm, START, GOAL, planner="bitstar", iterations=3000, seed=3)
    b = plan(cm, START, GOAL, planner="bitstar", iterations=3000, seed=3)
    assert a.success and np.array_equal(a.path, b.path)
    r = plan(_maze(enclose_goal=True), START, GOAL, iterations=50)
    assert r.status == "no_solution" and "within 50 iterations" in r.reason
    with pytest.raises(PlannerInputError, match="only be bounded by wall time"):
        plan(cm, START, GOAL, planner="prmstar", iterations=100)
    with pytest.raises(PlannerInputError, match="positive integer"):
        plan(cm, START, GOAL, iterations=0)
