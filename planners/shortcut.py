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

SUBDIVIDE_MAX_POINTS = 100  # a round works on at most about this many vertices (bounds the O(N * kept) walks)
SUBDIVIDE_MIN_STEP_CELLS = 3.0  # ... spaced no closer than this many cells
MAX_ROUNDS = 4
HORIZON_VERTICES = 3  # rounds after the first try chords spanning at most this many pulled vertices
REL_TOL = 1e-3  # stop when a round improves J by less than this fraction


def subdivide(xy_world: np.ndarray, max_step_m: float) -> tuple[np.ndarray, list[int]]:
    """Polyline xy_world [N, 2] -> (dense [M, 2], vertex_index [N]): the same vertices (dense[
    vertex_index[k]] == xy_world[k]) plus evenly spaced points so that no piece exceeds max_step_m."""
    xy = np.asarray(xy_world, dtype=np.float64)
    pieces, vertex_index, count = [], [], 0
    for a, b in zip(xy[:-1], xy[1:]):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / max_step_m))
        pieces.append(a + (np.arange(n)[:, None] / n) * (b - a))
        vertex_index.append(count)
        count += n
    pieces.append(xy[-1:])
    vertex_index.append(count)
    return np.vstack(pieces), vertex_index


def string_pull(costmap: GridCostmap, xy_world: np.ndarray, cost_weight: float,
                horizon: list[int] | None = None) -> np.ndarray:
    """One greedy pass over the vertices of a free polyline xy_world [N, 2] -> a sub-sequence [M, 2]
    (same first and last point) whose J is not higher, each chord free. horizon[i] (optional) is
    the farthest vertex index tried from vertex i (default: the last one)."""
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
        for j in range(n - 1 if horizon is None else horizon[i], i + 1, -1):
            replaced = cum[j] - cum[i]
            chord = segment_cost(costmap, pts[i], pts[j], cost_weight)  # inf when blocked
            if chord <= replaced + 1e-9 * (1.0 + replaced):
                nxt = j
                break
        kept.append(nxt)
        i = nxt
    return np.array([pts[k] for k in kept], dtype=np.float64)


def shortcut_path(costmap: GridCostmap, xy_world: np.ndarray, cost_weight: float,
                  max_rounds: int = MAX_ROUNDS, first_round: int = 0, rel_tol: float = REL_TOL) -> np.ndarray:
    """String-pull a free polyline xy_world [N, 2] (world metres) to a locally taut one [M, 2].

    Round 0 pulls the given vertices forwards. Each further round subdivides the pulled path (at
    most SUBDIVIDE_MAX_POINTS points, no closer than SUBDIVIDE_MIN_STEP_CELLS cells) and pulls it in
    the other direction: a forward pull leaves a vertex where its chord grazes a corner, on the old
    path; the backward pull then moves it to about the corner itself. Rounds first_round ..
    max_rounds - 1 run (first_round > 0 continues an earlier call's work); stops early when a round
    after round 1 improves J by less than rel_tol. Deterministic; J never increases.
    """
    xy = np.asarray(xy_world, dtype=np.float64)
    j_prev = polyline_cost(costmap, xy, cost_weight)
    for r in range(first_round, max_rounds):
        if r == 0:
            pulled = string_pull(costmap, xy, cost_weight)
        else:
            length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
            step = max(SUBDIVIDE_MIN_STEP_CELLS * costmap.resolution, length / SUBDIVIDE_MAX_POINTS)
            dense, vertex_index = subdivide(xy, step)
            backward = r % 2 == 1
            if backward:
                dense = dense[::-1]
                vertex_index = [len(dense) - 1 - v for v in reversed(vertex_index)]
            pulled = string_pull(costmap, dense, cost_weight, _horizon(vertex_index, HORIZON_VERTICES))
            if backward:
                pulled = pulled[::-1]
        j_new = polyline_cost(costmap, pulled, cost_weight)
        if j_new > j_prev:  # cannot happen (each chord is accepted only if not costlier); be safe
            break
        improved = j_prev - j_new > rel_tol * j_prev
        xy, j_prev = pulled, j_new
        if r >= 2 and not improved:
            break
    return np.ascontiguousarray(xy)


def _horizon(vertex_index: list[int], ahead: int) -> list[int]:
    """Per dense index i on piece k (between vertices k and k + 1): the dense index of vertex k + ahead.
    After round 1 the long shortcuts are taken; later rounds only move vertices near corners."""
    last = len(vertex_index) - 1
    out = []
    for k in range(last):
        out.extend([vertex_index[min(k + ahead, last)]] * (vertex_index[k + 1] - vertex_index[k]))
    out.append(vertex_index[last])
    return out


RELAX_START_CELLS = 4.0  # first vertex move, in cells; halved down to RELAX_END_CELLS
RELAX_END_CELLS = 1.0
RELAX_ARM_M = 1.0  # a vertex moves between two fixed points this far along its segments (short walks)
RELAX_MAX_SWEEPS = 4  # sweeps over the vertices per step size
_DIRECTIONS = [(math.cos(a), math.sin(a)) for a in (k * math.pi / 4 for k in range(8))]


def relax_vertices(costmap: GridCostmap, xy_world: np.ndarray, cost_weight: float) -> np.ndarray:
    """Move each interior corner of xy_world [N, 2] where J drops (pattern search: 8 directions, step
    halved from RELAX_START_CELLS to RELAX_END_CELLS cells) -> [M, 2].

    String pulling leaves corners on inflated obstacle corners (shortest, not cheapest) and up to
    one subdivision step short of the true corner; this backs them off into cheaper cells when
    cost_weight > 0 and moves them the last cells onto the corner. Each corner moves between two
    anchor points RELAX_ARM_M along its segments (inserted into the path), so every trial walks
    only about 2 * RELAX_ARM_M of cells. Deterministic; J never increases; endpoints stay.
    """
    xy = np.asarray(xy_world, dtype=np.float64)
    if len(xy) <= 2:
        return xy.reshape(-1, 2).copy()
    out = [tuple(xy[0])]
    for k in range(1, len(xy) - 1):
        a, v, b = xy[k - 1], xy[k], xy[k + 1]
        p = v + (a - v) * min(RELAX_ARM_M / max(float(np.hypot(*(a - v))), 1e-12), 0.5)
        q = v + (b - v) * min(RELAX_ARM_M / max(float(np.hypot(*(b - v))), 1e-12), 0.5)
        out.append(_relax_corner(costmap, tuple(p), tuple(v), tuple(q), cost_weight))
    out.append(tuple(xy[-1]))
    # out = [start, c1, c2, ...]: rebuild start, p1, c1', q1, p2, c2', q2, ..., goal
    pts = [out[0]]
    for p, c, q in out[1:-1]:
        pts.extend([p, c, q])
    pts.append(out[-1])
    return np.array(pts, dtype=np.float64)


def _relax_corner(costmap: GridCostmap, p: tuple, v: tuple, q: tuple, cost_weight: float) -> tuple:
    """(p, v', q): v moved by pattern search to lower J(p -> v') + J(v' -> q); p and q stay."""
    here = segment_cost(costmap, p, v, cost_weight) + segment_cost(costmap, v, q, cost_weight)
    step = RELAX_START_CELLS * costmap.resolution
    end = RELAX_END_CELLS * costmap.resolution * (1.0 - 1e-9)
    while step >= end:
        for _ in range(RELAX_MAX_SWEEPS):
            moved = False
            for dx, dy in _DIRECTIONS:
                c = (v[0] + step * dx, v[1] + step * dy)
                there = segment_cost(costmap, p, c, cost_weight) + segment_cost(costmap, c, q, cost_weight)
                if there < here - 1e-9:
                    v, here, moved = c, there, True
            if not moved:
                break
        step *= 0.5
    return p, v, q
