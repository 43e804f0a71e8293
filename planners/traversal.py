"""Exact cell traversal of straight segments over a GridCostmap (Amanatides-Woo grid walk).

Why not samples: a segment sampled every k metres can step over a wall thinner than k. The walk
visits every cell the segment enters, so a 1-cell wall is never crossed. A segment that passes
exactly through a cell corner does not enter the diagonal neighbours (measure zero).

Pure Python over the costmap's cost bytes and its 256-entry tables: a few microseconds per segment, cheaper
than numpy's per-call overhead for the short segments planners check (one call per motion).
"""

from __future__ import annotations

import math

import numpy as np

from planners.costmap import GridCostmap

_INF = float("inf")


def _walk(costmap: GridCostmap, ax: float, ay: float, bx: float, by: float, want_cost: bool) -> float:
    """Walk a->b. Returns inf when a cell is blocked or off-grid, else the cost integral
    sum(len_in_cell * cost_norm) (0.0 when want_cost is False)."""
    res = costmap.resolution
    x0, y0 = costmap.origin_xy
    h, w = costmap.cost.shape
    cells, trav, norm = costmap.cost_bytes, costmap.traversable_lut, costmap.cost_norm_lut
    gx, gy = (ax - x0) / res, (ay - y0) / res  # grid coordinates (cells)
    ex, ey = (bx - x0) / res, (by - y0) / res
    j, i = math.floor(gx), math.floor(gy)
    dx, dy = ex - gx, ey - gy
    length = math.hypot(bx - ax, by - ay)
    if dx > 0.0:
        sj, tdx, tmx = 1, 1.0 / dx, (j + 1 - gx) / dx
    elif dx < 0.0:
        sj, tdx, tmx = -1, -1.0 / dx, (gx - j) / -dx
    else:
        sj, tdx, tmx = 0, _INF, _INF
    if dy > 0.0:
        si, tdy, tmy = 1, 1.0 / dy, (i + 1 - gy) / dy
    elif dy < 0.0:
        si, tdy, tmy = -1, -1.0 / dy, (gy - i) / -dy
    else:
        si, tdy, tmy = 0, _INF, _INF
    # Two loops, one without the cost integral (the planners' feasibility checks, most calls) and one with
    # it, each testing the nearer crossing first; `row` is i * w kept up to date. The same steps and the same
    # floating-point operations in the same order as one loop with `if want_cost` inside: only faster.
    row, srow = i * w, si * w
    if not want_cost:
        while True:
            if i < 0 or i >= h or j < 0 or j >= w or not trav[cells[row + j]]:
                return _INF
            if tmx < tmy:
                if tmx >= 1.0:
                    return 0.0
                j += sj
                tmx += tdx
            elif tmy < tmx:
                if tmy >= 1.0:
                    return 0.0
                i += si
                row += srow
                tmy += tdy
            else:  # exactly through a corner: go diagonal, touching neither side cell
                if tmy >= 1.0:
                    return 0.0
                j += sj
                i += si
                row += srow
                tmx += tdx
                tmy += tdy
    total = 0.0
    t_prev = 0.0
    while True:
        if i < 0 or i >= h or j < 0 or j >= w:
            return _INF
        c = cells[row + j]
        if not trav[c]:
            return _INF
        if tmx < tmy:
            if tmx >= 1.0:
                return total + (1.0 - t_prev) * length * norm[c]
            total += (tmx - t_prev) * length * norm[c]
            t_prev = tmx
            j += sj
            tmx += tdx
        elif tmy < tmx:
            if tmy >= 1.0:
                return total + (1.0 - t_prev) * length * norm[c]
            total += (tmy - t_prev) * length * norm[c]
            t_prev = tmy
            i += si
            row += srow
            tmy += tdy
        else:  # exactly through a corner: go diagonal, touching neither side cell
            if tmy >= 1.0:
                return total + (1.0 - t_prev) * length * norm[c]
            total += (tmy - t_prev) * length * norm[c]
            t_prev = tmy
            j += sj
            i += si
            row += srow
            tmx += tdx
            tmy += tdy


def segment_is_free(costmap: GridCostmap, a_xy: tuple[float, float], b_xy: tuple[float, float]) -> bool:
    """True when every cell the straight segment a->b (world metres) enters is traversable."""
    return _walk(costmap, a_xy[0], a_xy[1], b_xy[0], b_xy[1], False) == 0.0


def segment_cost(costmap: GridCostmap, a_xy: tuple[float, float], b_xy: tuple[float, float],
                 cost_weight: float) -> float:
    """Integral of (1 + cost_weight * cost_norm) along a->b: length plus weighted cost; inf if blocked."""
    c = _walk(costmap, a_xy[0], a_xy[1], b_xy[0], b_xy[1], cost_weight != 0.0)
    return math.hypot(b_xy[0] - a_xy[0], b_xy[1] - a_xy[1]) + cost_weight * c


def polyline_is_free(costmap: GridCostmap, xy_world: np.ndarray) -> bool:
    """True when every segment of the polyline xy_world [N, 2] is free (a single point: its cell)."""
    xy = np.asarray(xy_world, dtype=np.float64).tolist()
    if len(xy) == 1:
        return costmap.is_free(*xy[0])
    return all(segment_is_free(costmap, a, b) for a, b in zip(xy[:-1], xy[1:]))


def polyline_cost(costmap: GridCostmap, xy_world: np.ndarray, cost_weight: float) -> float:
    """Objective value of the polyline xy_world [N, 2]: sum of segment_cost (inf if any is blocked)."""
    xy = np.asarray(xy_world, dtype=np.float64).tolist()
    return float(sum(segment_cost(costmap, a, b, cost_weight) for a, b in zip(xy[:-1], xy[1:])))
