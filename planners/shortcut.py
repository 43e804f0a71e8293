"""Deterministic, objective-respecting shortcutting of a straight-segment (se2) path: string pulling.

Why our own pass: OMPL's `PathSimplifier.partialShortcutPath` tries only `getStateCount()` random
shortcuts per call (maxSteps = 0 means "number of states"), each between two points at most
rangeRatio = 0.33 of the path length apart. RRTConnect's range is 0.2 of the space's extent (18 m on a
64 m map), so its first solution has 3-5 states: 3-5 random tries per call, most of them wasted on two
points of the same segment, and never a shortcut across the whole path. A 38.9 m detour to a goal
2.9 m away in plain sight survived six rounds unchanged.

The pass here is greedy string pulling on the path's vertices: from each kept vertex, jump to the
farthest later vertex whose straight chord is free and whose objective cost J (planners.traversal.
segment_cost, the same J that plan() optimises) is not higher than that of the sub-path it replaces.
J never increases, so with cost_weight > 0 a chord through inflated cost is refused while a detour
around it is kept. Rounds alternate with subdivision, so that later rounds can also cut across the
middle of long segments, and stop once a round improves J by less than a relative tolerance.
"""

from __future__ import annotations

import math

import numpy as np

from planners.costmap import GridCostmap
from planners.traversal import polyline_cost, segment_cost

SUBDIVIDE_MAX_POINTS = 160  # a round works on at most about this many vertices (bounds the O(N * kept) walks)
SUBDIVIDE_MIN_STEP_CELLS = 3.0  # ... spaced no closer than this many cells
MAX_ROUNDS = 4
REL_TOL = 1e-3  # stop when a round improves J by less than this fraction


def subdivide(xy_world: np.ndarray, max_step_m: float) -> np.ndarray:
    """Polyline xy_world [N, 2] -> [M, 2] with the same vertices plus evenly spaced points on each
    segment so that no piece is longer than max_step_m."""
    xy = np.asarray(xy_world, dtype=np.float64)
    pieces = []
    for a, b in zip(xy[:-1], xy[1:]):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / max_step_m))
        pieces.append(a + (np.arange(n)[:, None] / n) * (b - a))
    pieces.append(xy[-1:])
    return np.vstack(pieces)


def string_pull(costmap: GridCostmap, xy_world: np.ndarray, cost_weight: float) -> np.ndarray:
    """One greedy pass over the vertices of a free polyline xy_world [N, 2] -> a sub-sequence [M, 2]
    (same first and last point) whose J is not higher, each chord free."""
    pts = [tuple(p) for p in np.asarray(xy_world, dtype=np.float64).tolist()]
    n = len(pts)
    if n <= 2:
        return np.array(pts, dtype=np.float64).reshape(-1, 2)
    cum = [0.0] * n  # cum[k]: J of the input path from pts[0] to pts[k]
    for k in range(1, n):
        cum[k] = cum[k - 1] + segment_cost(costmap, pts[k - 1], pts[k], cost_weight)
    kept = [0]
    i = 0
    while i < n - 1:
        nxt = i + 1  # the path's own edge is always acceptable
        for j in range(n - 1, i + 1, -1):
            replaced = cum[j] - cum[i]
            chord = segment_cost(costmap, pts[i], pts[j], cost_weight)  # inf when blocked
            if chord <= replaced + 1e-9 * (1.0 + replaced):
                nxt = j
                break
        kept.append(nxt)
        i = nxt
    return np.array([pts[k] for k in kept], dtype=np.float64)


def shortcut_path(costmap: GridCostmap, xy_world: np.ndarray, cost_weight: float,
                  max_rounds: int = MAX_ROUNDS, rel_tol: float = REL_TOL) -> np.ndarray:
    """String-pull a free polyline xy_world [N, 2] (world metres) to a locally taut one [M, 2].

    Round 1 pulls the given vertices forwards. Each further round subdivides the pulled path (at
    most SUBDIVIDE_MAX_POINTS points, no closer than SUBDIVIDE_MIN_STEP_CELLS cells) and pulls it in
    the other direction: a forward pull leaves a vertex where its chord grazes a corner, on the old
    path; the backward pull then moves it to about the corner itself. Stops when a round (after the
    second) improves J by less than rel_tol. Deterministic; J never increases.
    """
    xy = string_pull(costmap, xy_world, cost_weight)
    j_prev = polyline_cost(costmap, xy, cost_weight)
    for r in range(1, max_rounds):
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
        step = max(SUBDIVIDE_MIN_STEP_CELLS * costmap.resolution, length / SUBDIVIDE_MAX_POINTS)
        dense = subdivide(xy, step)
        pulled = string_pull(costmap, dense[::-1], cost_weight)[::-1] if r % 2 else string_pull(costmap, dense, cost_weight)
        j_new = polyline_cost(costmap, pulled, cost_weight)
        if j_new > j_prev:  # cannot happen (each chord is accepted only if not costlier); be safe
            break
        improved = j_prev - j_new > rel_tol * j_prev
        xy, j_prev = pulled, j_new
        if r >= 2 and not improved:
            break
    return np.ascontiguousarray(xy)
