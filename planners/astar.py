"""Grid A* on the same costmap and objective: the reference baseline for planner benchmarks.

8-connected over cell centres, edge cost = step length * (1 + cost_weight * mean(c_a, c_b)), the
grid version of planners.objective's J; diagonal steps may not cut a blocked cell's corner. The
heuristic is the octile distance (admissible: J >= length), so the result is optimal on the grid.
The returned length_m and cost are re-measured on the polyline with the exact cell integral, so they
compare directly with plan()'s.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from planners.costmap import GridCostmap
from planners.plan import _densify_se2
from planners.result import INVALID_GOAL, INVALID_START, NO_SOLUTION, SOLVED, PlanResult
from planners.traversal import polyline_cost

_SQRT2 = math.sqrt(2.0)


def grid_astar(costmap: GridCostmap, start_xy: tuple[float, float], goal_xy: tuple[float, float],
               cost_weight: float = 1.0) -> PlanResult:
    """Optimal 8-connected grid path from start_xy to goal_xy (world metres); path yaw = heading."""
    t0 = time.perf_counter()
    ms = lambda: (time.perf_counter() - t0) * 1e3  # noqa: E731
    sx, sy = float(start_xy[0]), float(start_xy[1])
    gx, gy = float(goal_xy[0]), float(goal_xy[1])
    if not costmap.is_free(sx, sy):
        return PlanResult.failure(INVALID_START, f"start ({sx:.2f}, {sy:.2f}) is in {costmap.describe_cell(sx, sy)}",
                                  ms(), "grid_astar")
    if not costmap.is_free(gx, gy):
        return PlanResult.failure(INVALID_GOAL, f"goal ({gx:.2f}, {gy:.2f}) is in {costmap.describe_cell(gx, gy)}",
                                  ms(), "grid_astar")
    h, w = costmap.shape
    res = costmap.resolution
    cells, norm = costmap.cost_bytes, costmap.cost_norm_lut
    trav = cells.translate(costmap.traversable_lut)  # H*W bytes, 1 = traversable (read per neighbour)
    (si, sj), (gi, gj) = costmap.world_to_cell(np.array([[sx, sy], [gx, gy]])).tolist()
    start, goal = si * w + sj, gi * w + gj
    inf = math.inf
    g_best = [inf] * (h * w)
    parent = [-1] * (h * w)
    closed = bytearray(h * w)
    g_best[start] = 0.0
    diag_extra = (_SQRT2 - 2.0) * res

    def heuristic(k: int) -> float:
        di, dj = abs(k // w - gi), abs(k % w - gj)
        return res * (di + dj) + diag_extra * min(di, dj)

    moves = [(-1, 0, res), (1, 0, res), (0, -1, res), (0, 1, res),
             (-1, -1, res * _SQRT2), (-1, 1, res * _SQRT2), (1, -1, res * _SQRT2), (1, 1, res * _SQRT2)]
    open_heap = [(heuristic(start), 0.0, start)]
    while open_heap:
        _, g, k = heapq.heappop(open_heap)
        if closed[k]:
            continue
        if k == goal:
            break
        closed[k] = 1
        i, j = divmod(k, w)
        ck = norm[cells[k]]
        for di, dj, step in moves:
            ni, nj = i + di, j + dj
            if ni < 0 or ni >= h or nj < 0 or nj >= w:
                continue
            nk = ni * w + nj
            if closed[nk] or not trav[nk]:
                continue
            if di and dj and not (trav[i * w + nj] and trav[ni * w + j]):
                continue  # no corner cutting
            ng = g + step * (1.0 + cost_weight * 0.5 * (ck + norm[cells[nk]]))
            if ng < g_best[nk]:
                g_best[nk] = ng
                parent[nk] = k
                heapq.heappush(open_heap, (ng + heuristic(nk), ng, nk))
    if g_best[goal] == inf:
        return PlanResult.failure(NO_SOLUTION, "goal is not reachable on the grid", ms(), "grid_astar")
    cells = [goal]
    while cells[-1] != start:
        cells.append(parent[cells[-1]])
    ij = np.array([divmod(k, w) for k in reversed(cells)], dtype=np.int64)  # [M, 2]
    centres = costmap.cell_to_world(ij)
    xy = np.vstack([[sx, sy], centres[1:-1], [gx, gy]]) if len(centres) > 1 else np.array([[sx, sy], [gx, gy]])
    xyyaw = _densify_se2(xy, res, math.atan2(gy - sy, gx - sx) if len(xy) > 1 else 0.0, None)
    xyyaw[0, 2] = xyyaw[1, 2] if len(xyyaw) > 1 else 0.0
    length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    return PlanResult(True, xyyaw, length, polyline_cost(costmap, xy, cost_weight), ms(), SOLVED,
                      f"grid optimum {g_best[goal]:.3f}", "grid_astar")
