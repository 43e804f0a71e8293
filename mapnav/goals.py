"""Goal candidates from the fused affordance layer, and the refusal policy.

`select_goals` finds peaks of the (lightly smoothed) affordance layer, keeps the best k at least
`min_separation_m` apart, and turns each into a goal pose the base can stand on: the peak's
high-probability mass (the heat-weighted centroid of cells above half the peak value, within half
the separation) if that cell is free, else the nearest acceptable cell to it, preferring the side
facing the robot (heat on a chair's footprint puts the goal in front of the chair, not behind it).
Acceptable: cost < `max_goal_cost` (200: about 8 cm beyond the padded inscribed radius, so an "at the
shelf" goal can stand within the 0.6 m the words allow), and, by default, unknown cells too (a goal "in the distance"
lies beyond the mapped range; the navigator replans as the map fills in), at a distance penalty so
known-free cells win when about as close. Every candidate records both its peak and its goal pose;
nothing is moved silently. Peaks with no acceptable cell within `search_radius_m` are dropped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D, wrap_angle
from mapnav.grounding import DEFAULT_REFUSE_THRESHOLD
from mapnav.mapping.costmap import INSCRIBED, NO_INFORMATION, CostMap


@dataclass(frozen=True)
class GoalCandidate:
    x: float  # goal pose, world metres
    y: float
    yaw: float  # radians, facing the peak (or along the approach when standing on it)
    score: float  # fused affordance at the peak, a confidence in [0, 1]
    peak_xy: tuple[float, float]  # where the affordance peaks (world)
    rank: int  # 0 = best
    mass_xy: tuple[float, float] = (0.0, 0.0)  # centroid of the peak's high-probability mass
    goal_cost: int = 0  # costmap value at the goal cell (255 = unknown)
    offset_m: float = 0.0  # how far the goal was moved from the mass centroid
    source: str = "peak"  # peak: an affordance peak (select_goals); gap: a perceived pair's gap (between_goal);
    # instance: beside the perceived instance a nearest / farthest names (instance_goal); side: in the side box
    # of the perceived instances (side_goal); explore: a point to see further from (exploration_goals)

    @property
    def pose(self) -> Pose2D:
        return Pose2D(self.x, self.y, self.yaw)


def _local_peaks(smooth: np.ndarray, sep_cells: float, min_score: float, k: int) -> list[tuple[int, int]]:
    """Greedy NMS: local maxima of smooth [H, W], best first, at least sep_cells apart."""
    import cv2

    r = max(1, int(math.floor(sep_cells / 2)))
    dil = cv2.dilate(smooth, cv2.getStructuringElement(cv2.MORPH_RECT, (2 * r + 1, 2 * r + 1)))
    # flat indices, then row and column: the same cells in the same (row-major) order as np.nonzero,
    # which on a 2-D mask of this size with few cells set took 1.6 ms against 0.09
    ii, jj = np.divmod(np.flatnonzero((smooth >= dil) & (smooth >= min_score)), smooth.shape[1])
    order = np.argsort(-smooth[ii, jj], kind="stable")
    kept: list[tuple[int, int]] = []
    for n in order:
        i, j = int(ii[n]), int(jj[n])
        if all((i - a) ** 2 + (j - b) ** 2 >= sep_cells**2 for a, b in kept):
            kept.append((i, j))
            if len(kept) == k:
                break
    return kept


@dataclass(frozen=True)
class GoalSelectionConfig:
    """What `select_goals` takes.

    Peaks are found on the affordance smoothed by `smooth_sigma_m` (a lone hot cell smooths away
    below `min_score`; a region keeps its peak); score is the fused affordance at the peak cell.
    behind_penalty: metres added per metre a cell lies beyond the mass centroid as seen from the robot
    (prefers the side facing the robot). interior_weight: metres added per metre a cell lies less than
    `interior_margin_m` inside the region's core (cells at least `core_fraction` of the peak), so goals
    sit inside regions rather than on their rim: a heatmap falls off past a region's edge (a mask
    target's Gaussian tail), so its half-peak set is wider than the region, by metres where the ground
    is seen at a glancing angle.
    """

    k: int = 8  # candidates kept, best first
    min_separation_m: float = 1.0  # NMS between candidate peaks
    smooth_sigma_m: float = 0.1
    min_score: float = 0.05
    max_goal_cost: int = 200
    allow_unknown: bool = True
    unknown_penalty_m: float = 0.3
    search_radius_m: float = 1.5
    behind_penalty: float = 1.0
    interior_margin_m: float = 0.35
    interior_weight: float = 3.0
    core_fraction: float = 0.8
    goals_from_referents: bool = True  # between / nearest / farthest goals from the map's perceived instances
    beside_m: float = 0.45  # an instance goal stands within this of the perceived footprint
    side_from_map: bool = False  # left/right of, in front of, behind: the goal in the side box of the map's instances
    side_snap_m: float = 0.5  # ... or (side_from_map off) a goal this near such a box moves into it (0: never)
    referent_min_evidence: float = 0.45  # fused heat an obstacle cell needs to count as a named object
    referent_min_cells: int = 5  # and a perceived instance this many such cells (fewer: a lit fragment)

    def __post_init__(self) -> None:
        if self.k < 1:
            raise MapnavError(f"goal selection k must be >= 1, got {self.k}")
        for name in ("min_separation_m", "search_radius_m"):
            if not getattr(self, name) > 0:
                raise MapnavError(f"goal selection {name} must be > 0, got {getattr(self, name)}")
        if self.side_snap_m < 0:
            raise MapnavError(f"goal selection side_snap_m must be >= 0, got {self.side_snap_m}")
        if not 0.0 < self.core_fraction <= 1.0:
            raise MapnavError(f"goal selection core_fraction must be in (0, 1], got {self.core_fraction}")


def select_goals(costmap: CostMap, robot_pose: Pose2D,
                 config: GoalSelectionConfig | None = None) -> list[GoalCandidate]:
    """Up to `config.k` ranked goal candidates from `costmap.affordance` (see the module docstring)."""
    import cv2

    cfg = config or GoalSelectionConfig()
    k, min_separation_m, search_radius_m = cfg.k, cfg.min_separation_m, cfg.search_radius_m
    smooth_sigma_m, min_score, max_goal_cost = cfg.smooth_sigma_m, cfg.min_score, cfg.max_goal_cost
    allow_unknown, unknown_penalty_m, behind_penalty = cfg.allow_unknown, cfg.unknown_penalty_m, cfg.behind_penalty
    interior_margin_m, interior_weight, core_fraction = cfg.interior_margin_m, cfg.interior_weight, cfg.core_fraction
    res = costmap.resolution
    sigma = smooth_sigma_m / res
    win = costmap.observed_window
    if min_score <= 0:  # unobserved (zero) cells can be peaks too: search the whole grid
        win = (slice(0, costmap.height), slice(0, costmap.width))
    elif win is None:
        return []
    # Smoothing and peak finding only near the observed cells (the layer is 0 elsewhere): the crop's
    # margin covers the blur kernel and the NMS dilation, so the result equals the whole-grid one.
    # Every later read goes through `near` (zero outside the crop), so no whole-grid array is built.
    margin = int(math.ceil(4 * sigma)) + 2 + max(1, int(math.floor(min_separation_m / res / 2))) + 1
    c_i0, c_i1 = max(win[0].start - margin, 0), min(win[0].stop + margin, costmap.height)
    c_j0, c_j1 = max(win[1].start - margin, 0), min(win[1].stop + margin, costmap.width)
    aff = costmap.affordance_in((slice(c_i0, c_i1), slice(c_j0, c_j1)))  # [h, w] crop of the fused layer
    smooth = cv2.GaussianBlur(aff, (0, 0), sigma) if sigma > 0.3 else aff

    def near(a: np.ndarray, i0: int, i1: int, j0: int, j1: int) -> np.ndarray:
        """Grid rows i0:i1, columns j0:j1 of the crop `a` (zero outside it)."""
        out = np.zeros((i1 - i0, j1 - j0), dtype=a.dtype)
        r0, r1, q0, q1 = max(i0, c_i0), min(i1, c_i1), max(j0, c_j0), min(j1, c_j1)
        if r1 > r0 and q1 > q0:
            out[r0 - i0 : r1 - i0, q0 - j0 : q1 - j0] = a[r0 - c_i0 : r1 - c_i0, q0 - c_j0 : q1 - c_j0]
        return out

    peaks = [(i + c_i0, j + c_j0) for i, j in _local_peaks(smooth, min_separation_m / res, min_score, k)]
    cost = costmap.cost
    robot_xy = robot_pose.xy
    out: list[GoalCandidate] = []
    for i, j in peaks:
        score = float(np.clip(aff[i - c_i0, j - c_j0], 0.0, 1.0))
        peak_smooth = smooth[i - c_i0, j - c_j0]
        peak_xy = costmap.cell_to_world((i, j))
        # High-probability mass: cells above half the peak within half the separation.
        r = int(math.ceil(0.5 * min_separation_m / res))
        i0, i1 = max(i - r, 0), min(i + r + 1, costmap.height)
        j0, j1 = max(j - r, 0), min(j + r + 1, costmap.width)
        patch = near(smooth, i0, i1, j0, j1)
        pi, pj = np.nonzero(patch >= 0.5 * peak_smooth)
        wts = patch[pi, pj].astype(np.float64)
        mass_xy = costmap.cell_to_world(np.stack([pi + i0, pj + j0], 1)).T @ wts / wts.sum()
        # Acceptable cells near the mass; pick the closest, penalising unknown and far-side cells.
        s = int(math.ceil(search_radius_m / res))
        c = costmap.world_to_cell(mass_xy)
        a0, a1 = max(c[0] - s, 0), min(c[0] + s + 1, costmap.height)
        b0, b1 = max(c[1] - s, 0), min(c[1] + s + 1, costmap.width)
        sub = cost[a0:a1, b0:b1]
        ok = sub < max_goal_cost
        if allow_unknown:
            ok |= sub == NO_INFORMATION
        ci, cj = np.nonzero(ok)
        if len(ci) == 0:
            continue
        xy = costmap.cell_to_world(np.stack([ci + a0, cj + b0], 1))  # [M, 2]
        d = np.hypot(*(xy - mass_xy).T)
        away = mass_xy - robot_xy
        away = away / max(float(np.linalg.norm(away)), 1e-9)
        beyond = np.maximum((xy - mass_xy) @ away, 0.0)
        # Depth inside the region's core: a goal on the rim would let the robot stop, within the goal
        # tolerance, just outside it.
        hot = (near(smooth, a0, a1, b0, b1) >= core_fraction * peak_smooth).astype(np.uint8)
        depth = cv2.distanceTransform(np.pad(hot, 1), cv2.DIST_L2, 3)[1:-1, 1:-1] * res
        shallow = np.maximum(interior_margin_m - depth[ci, cj], 0.0)
        penalty = (d + behind_penalty * beyond + interior_weight * shallow
                   + np.where(sub[ci, cj] == NO_INFORMATION, unknown_penalty_m, 0.0))
        penalty = np.where(d <= search_radius_m, penalty, np.inf)
        best = int(np.argmin(penalty))
        if not np.isfinite(penalty[best]):
            continue
        gx, gy = xy[best]
        to_peak = peak_xy - xy[best]
        approach = np.array([gx - robot_pose.x, gy - robot_pose.y])
        if np.linalg.norm(to_peak) > 3 * res:
            yaw = math.atan2(to_peak[1], to_peak[0])
        elif np.linalg.norm(approach) > res:  # standing on the peak: keep the approach heading
            yaw = math.atan2(approach[1], approach[0])
        else:
            yaw = robot_pose.yaw
        out.append(GoalCandidate(
            x=float(gx), y=float(gy), yaw=float(wrap_angle(yaw)), score=score,
            peak_xy=(float(peak_xy[0]), float(peak_xy[1])), rank=len(out),
            mass_xy=(float(mass_xy[0]), float(mass_xy[1])), goal_cost=int(sub[ci[best], cj[best]]),
            offset_m=float(d[best]),
        ))
    return out


def _cells_in(costmap: CostMap, bounds, pad: tuple[int, int]):
    """The map cells of a world box (x0, y0, x1, y1) grown by pad = (cells before, cells after), clipped
    to the map: (lo [2], ii [h, w], jj [h, w], cell centres xy [h * w, 2]), or None when nothing is left."""
    x0, y0, x1, y1 = bounds
    lo = np.maximum(costmap.world_to_cell(np.array([x0, y0])) - pad[0], 0)
    hi = np.minimum(costmap.world_to_cell(np.array([x1, y1])) + pad[1], costmap.shape)
    if (hi <= lo).any():
        return None
    ii, jj = np.mgrid[lo[0]:hi[0], lo[1]:hi[1]]
    return lo, ii, jj, costmap.cell_to_world(np.stack([ii.ravel(), jj.ravel()], axis=1))


def _score_at(costmap: CostMap, x: float, y: float, cfg: GoalSelectionConfig) -> float:
    """A placed goal's score: the fused affordance near it, as `Navigator._peak_score_now` reads a peak's."""
    return float(np.clip(costmap.affordance_near((x, y), 0.5 * cfg.min_separation_m), 0.0, 1.0))


def between_goal(costmap: CostMap, referents, categories: tuple[str, str], robot_pose: Pose2D,
                 config: GoalSelectionConfig | None = None, stop_short_m: float = 0.0) -> GoalCandidate | None:
    """The goal of "between A and B" in the gap of two instances the map perceived (`ReferentLayer`),
    or None when the map does not hold two of them with a usable gap (`between_goals`' first)."""
    return next(between_goals(costmap, referents, categories, robot_pose, config, stop_short_m), None)


def between_goals(costmap: CostMap, referents, categories: tuple[str, str], robot_pose: Pose2D,
                  config: GoalSelectionConfig | None = None, stop_short_m: float = 0.0):
    """The goal in the gap of every pair of perceived instances with a usable gap, in the goal specs'
    order (a generator: the first is `between_goal`'s).

    The pair and its gap follow the goal specs' rule (`mapnav.tasks.regions`): the tightest gap whose
    strip (`strip_between` of the perceived footprints) has room for the robot's centre (cells below
    INSCRIBED, MIN_BETWEEN_AREA of them), ties by the midpoint nearest the robot. The goal is the cell
    of that room deepest inside the strip, least inflated (the middle of the gap), nearest its centre,
    moved on along the robot's approach by `stop_short_m` where the room allows: the robot stops as soon
    as it is within its goal tolerance, i.e. that far short, and a gap between two trunks is 0.24 m deep. Why: the relation model places "between" from one view,
    within a few tenths of a metre, which misses a strip as narrow as a tree trunk, and it cannot pair
    objects no single view showed together; the map holds them at 5 cm.
    """
    from itertools import combinations

    import cv2
    import shapely
    from shapely.geometry import Point

    from mapnav.tasks.regions import MIN_BETWEEN_AREA, strip_between

    cfg = config or GoalSelectionConfig()
    a, b = categories
    inst_a = referents.instances(a, cfg.referent_min_evidence, cfg.referent_min_cells, whole=True)
    inst_b = inst_a if a == b else referents.instances(b, cfg.referent_min_evidence, cfg.referent_min_cells, whole=True)
    pairs = list(combinations(inst_a, 2)) if a == b else [(p, q) for p in inst_a for q in inst_b]
    robot = Point(robot_pose.x, robot_pose.y)

    def key(pq):
        fa, fb = pq[0].footprint, pq[1].footprint
        mid = Point((fa.centroid.x + fb.centroid.x) / 2, (fa.centroid.y + fb.centroid.y) / 2)
        return (round(fa.distance(fb), 3), mid.distance(robot))

    res = costmap.resolution
    cost = costmap.cost
    for p, q in sorted(pairs, key=key):
        strip = strip_between(p.footprint, q.footprint)
        cells = None if strip.is_empty else _cells_in(costmap, strip.bounds, (1, 2))
        if cells is None:
            continue
        lo, ii, jj, xy = cells
        inside = shapely.contains_xy(strip, xy[:, 0], xy[:, 1]).reshape(ii.shape)
        sub = cost[lo[0]:lo[0] + ii.shape[0], lo[1]:lo[1] + ii.shape[1]]
        unknown = (sub == NO_INFORMATION) & cfg.allow_unknown
        fits = inside & ((sub < INSCRIBED) | unknown)  # the robot's centre fits: the goal specs' free space
        if fits.sum() * res * res < MIN_BETWEEN_AREA:
            continue
        depth = cv2.distanceTransform(np.pad(inside.astype(np.uint8), 1), cv2.DIST_L2, 3)[1:-1, 1:-1]
        depth = np.where(fits, depth, -1.0)
        c = np.array([strip.centroid.x, strip.centroid.y])
        # deep in the strip, then the least inflated cell (the middle of a gap between trunks), then central
        key = np.where(fits & (depth >= 0.8 * depth.max()), np.where(unknown, 0, sub).astype(np.float64), np.inf)
        key = (key + 100.0 * np.hypot(*(xy - c).T).reshape(key.shape)).ravel()
        gx, gy = xy[int(np.argmin(key))]
        if stop_short_m > 0:
            ahead = np.array([gx - robot_pose.x, gy - robot_pose.y])
            ahead = ahead / max(float(np.linalg.norm(ahead)), 1e-9)
            for step in np.arange(stop_short_m, 0.0, -res):  # the farthest on that still has room
                ti, tj = costmap.world_to_cell(np.array([gx, gy]) + step * ahead) - lo
                if 0 <= ti < fits.shape[0] and 0 <= tj < fits.shape[1] and fits[ti, tj]:
                    gx, gy = costmap.cell_to_world(np.array([ti, tj]) + lo)
                    break
        mid = (np.asarray(p.footprint.centroid.coords[0]) + np.asarray(q.footprint.centroid.coords[0])) / 2
        gi, gj = costmap.world_to_cell(np.array([gx, gy]))
        yield GoalCandidate(x=float(gx), y=float(gy), yaw=float(wrap_angle(math.atan2(gy - robot_pose.y, gx - robot_pose.x))),
                            score=_score_at(costmap, gx, gy, cfg),
                            peak_xy=(float(gx), float(gy)), rank=0, mass_xy=(float(mid[0]), float(mid[1])),
                            goal_cost=int(cost[gi, gj]), offset_m=float(np.hypot(gx - mid[0], gy - mid[1])),
                            source="gap")


def instance_goal(costmap: CostMap, instance, robot_pose: Pose2D,
                  config: GoalSelectionConfig | None = None) -> GoalCandidate | None:
    """A goal beside one perceived instance (`ReferentLayer.instances`): the acceptable cell within
    `beside_m` of its footprint nearest the robot, or None. Why: "the farthest crate" names one instance
    the map can hold (from views the relation model saw one at a time); the seen face lies on the
    object's footprint, so a cell this near it is within the 0.6 m an `at` goal allows."""
    import shapely

    cfg = config or GoalSelectionConfig()
    cells = _cells_in(costmap, instance.footprint.buffer(cfg.beside_m).bounds, (0, 1))
    if cells is None:
        return None
    lo, ii, jj, xy = cells
    sub = costmap.cost[lo[0]:lo[0] + ii.shape[0], lo[1]:lo[1] + ii.shape[1]].ravel()
    ok = (sub < cfg.max_goal_cost) | ((sub == NO_INFORMATION) & cfg.allow_unknown)
    ok &= shapely.dwithin(instance.footprint, shapely.points(xy), cfg.beside_m)
    if not ok.any():
        return None
    d = np.where(ok, np.hypot(xy[:, 0] - robot_pose.x, xy[:, 1] - robot_pose.y)
                 + np.where(sub == NO_INFORMATION, cfg.unknown_penalty_m, 0.0), np.inf)
    best = int(np.argmin(d))
    gx, gy = xy[best]
    c = instance.footprint.centroid
    return GoalCandidate(x=float(gx), y=float(gy), yaw=float(wrap_angle(math.atan2(c.y - gy, c.x - gx))),
                         score=_score_at(costmap, gx, gy, cfg), peak_xy=(float(gx), float(gy)),
                         rank=0, mass_xy=(float(c.x), float(c.y)), goal_cost=int(sub[best]),
                         offset_m=float(np.hypot(gx - c.x, gy - c.y)), source="instance")


def side_boxes(referents, side: str, category: str, start: Pose2D, cfg: GoalSelectionConfig) -> list:
    """The goal specs' side boxes (`regions.side_box`) of the map's perceived instances of `category`,
    their footprints completed behind the seen face (`referents.completed_footprint`), seen from `start`."""
    from mapnav.mapping.referents import completed_footprint
    from mapnav.tasks.regions import side_box

    found = referents.instances(category, cfg.referent_min_evidence, cfg.referent_min_cells)
    boxes = [side_box(completed_footprint(i, start.xy), start, side) for i in found]
    return [b for b in boxes if not b.is_empty]


def _deep_cells(costmap: CostMap, region, cfg: GoalSelectionConfig):
    """The acceptable goal cells of a region: (lo, ii, jj, xy, deep [h, w]), deep the cells at least
    `interior_margin_m` inside it (else its deepest); None when it has none."""
    import cv2
    import shapely

    cells = _cells_in(costmap, region.bounds, (1, 2))
    if cells is None:
        return None
    lo, ii, jj, xy = cells
    hi = lo + np.array(ii.shape)
    inside = shapely.contains_xy(region, xy[:, 0], xy[:, 1]).reshape(ii.shape)
    sub = costmap.cost[lo[0]:hi[0], lo[1]:hi[1]]
    ok = inside & ((sub < cfg.max_goal_cost) | ((sub == NO_INFORMATION) & cfg.allow_unknown))
    if not ok.any():
        return None
    depth = cv2.distanceTransform(np.pad(inside.astype(np.uint8), 1), cv2.DIST_L2, 3)[1:-1, 1:-1] * costmap.resolution
    deep = ok & (depth >= min(cfg.interior_margin_m, float(depth[ok].max())))
    return lo, ii, jj, xy, deep


def side_goal(costmap: CostMap, referents, side: str, category: str, start: Pose2D, robot_pose: Pose2D,
              config: GoalSelectionConfig | None = None) -> GoalCandidate | None:
    """A goal for "left of / right of / in front of / behind C" in the side boxes of the perceived
    instances of C (`side_boxes`): of the boxes' deep cells (`_deep_cells`), the one where the fused
    affordance, lightly smoothed, is highest; None when the map holds no instance. Why: the relation
    stream places a side goal from one view, and one a few centimetres outside the box is a miss."""
    import cv2
    from shapely.ops import unary_union

    cfg = config or GoalSelectionConfig()
    boxes = side_boxes(referents, side, category, start, cfg)
    region = unary_union(boxes) if boxes else None
    cells = None if region is None else _deep_cells(costmap, region, cfg)
    if cells is None:
        return None
    lo, ii, jj, xy, deep = cells
    hi = lo + np.array(ii.shape)
    aff = costmap.affordance_in((slice(int(lo[0]), int(hi[0])), slice(int(lo[1]), int(hi[1]))))
    sigma = cfg.smooth_sigma_m / costmap.resolution
    smooth = cv2.GaussianBlur(aff, (0, 0), sigma) if sigma > 0.3 else aff
    d = np.hypot(xy[:, 0] - robot_pose.x, xy[:, 1] - robot_pose.y).reshape(ii.shape)
    key = np.where(deep, smooth - 1e-3 * d, -np.inf).ravel()
    best = int(np.argmax(key))
    gx, gy = xy[best]
    gi, gj = int(ii.ravel()[best]), int(jj.ravel()[best])
    c = region.centroid
    return GoalCandidate(x=float(gx), y=float(gy), yaw=float(wrap_angle(math.atan2(gy - robot_pose.y, gx - robot_pose.x))),
                         score=float(np.clip(aff.ravel()[best], 0.0, 1.0)), peak_xy=(float(gx), float(gy)), rank=0,
                         mass_xy=(float(c.x), float(c.y)), goal_cost=int(costmap.cost[gi, gj]),
                         offset_m=float(np.hypot(gx - c.x, gy - c.y)), source="side")


def side_snap(costmap: CostMap, boxes: list, cand: GoalCandidate,
              config: GoalSelectionConfig | None = None) -> GoalCandidate:
    """`cand` moved into one of the perceived instances' side `boxes` (`side_boxes`) when it lies within
    `side_snap_m` of one (the nearest): to that box's deep cell (`_deep_cells`) nearest it; else unchanged.
    Why: the relation stream chooses the side and the instance well, but places the goal from 0.2 m
    cells and one view, and the goal specs' side box of a chair is as wide as the chair: the map's
    footprint says where its edges are to a few centimetres."""
    from shapely.geometry import Point

    cfg = config or GoalSelectionConfig()
    if cfg.side_snap_m <= 0:
        return cand
    here = Point(cand.x, cand.y)
    boxes = [(b.distance(here), b) for b in boxes]
    boxes = [db for db in boxes if db[0] <= cfg.side_snap_m]
    if not boxes:
        return cand
    cells = _deep_cells(costmap, min(boxes, key=lambda db: db[0])[1], cfg)
    if cells is None:
        return cand
    lo, ii, jj, xy, deep = cells
    d = np.where(deep.ravel(), np.hypot(xy[:, 0] - cand.x, xy[:, 1] - cand.y), np.inf)
    best = int(np.argmin(d))
    gx, gy = xy[best]
    return replace(cand, x=float(gx), y=float(gy), goal_cost=int(costmap.cost[int(ii.ravel()[best]), int(jj.ravel()[best])]),
                   offset_m=float(cand.offset_m + d[best]), source="side")


EXPLORE_OFFSETS_RAD = (0.0, 0.3, -0.3, 0.6, -0.6)  # headings tried around the best view's, in order
EXPLORE_MIN_M = 1.5  # an exploration shorter than this is not worth the drive


def exploration_goals(costmap: CostMap, robot_pose: Pose2D, yaw: float, distance_m: float,
                      max_goal_cost: int) -> list[GoalCandidate]:
    """Where to drive to see further in the direction `yaw`: per heading near it (EXPLORE_OFFSETS_RAD),
    the farthest point up to `distance_m` along the ray before the map's first obstacle (lethal or
    inscribed; unknown cells pass), on a cell below `max_goal_cost` (or unknown), half a metre short
    of the obstacle. Longest first (ties: nearest the heading); none shorter than EXPLORE_MIN_M."""
    res = costmap.resolution
    steps = np.arange(res, distance_m + 1e-9, res)
    found: list[tuple[float, int, float, float, float, int]] = []
    for k, off in enumerate(EXPLORE_OFFSETS_RAD):
        h = wrap_angle(yaw + off)
        xy = np.stack([robot_pose.x + steps * math.cos(h), robot_pose.y + steps * math.sin(h)], 1)
        ij = costmap.world_to_cell(xy)
        inside = costmap.in_bounds(ij)
        n = int(np.argmin(inside)) if not inside.all() else len(steps)
        cost = costmap.cost[ij[:n, 0], ij[:n, 1]].astype(np.int32)
        wall = (cost >= INSCRIBED) & (cost != NO_INFORMATION)
        if wall.any():
            n = max(int(np.argmax(wall)) - int(round(0.5 / res)), 0)  # stop short of what blocks the ray
        ok = np.nonzero((cost[:n] < max_goal_cost) | (cost[:n] == NO_INFORMATION))[0]
        if not len(ok) or steps[ok[-1]] < EXPLORE_MIN_M:
            continue
        m = int(ok[-1])
        found.append((float(steps[m]), k, float(xy[m, 0]), float(xy[m, 1]), h, int(cost[m])))
    found.sort(key=lambda f: (-f[0], f[1]))
    return [GoalCandidate(x=x, y=y, yaw=float(h), score=0.0, peak_xy=(x, y), rank=r, mass_xy=(x, y), goal_cost=c,
                          source="explore") for r, (_, _, x, y, h, c) in enumerate(found)]


Action = Literal["accept", "look_around", "look_closer", "explore", "find", "refuse"]
ACCEPT: Action = "accept"
LOOK_AROUND: Action = "look_around"
LOOK_CLOSER: Action = "look_closer"
EXPLORE: Action = "explore"
FIND: Action = "find"  # explore for the object the goal is placed by: confident, but the map does not hold it
REFUSE: Action = "refuse"


@dataclass(frozen=True)
class Refusal:
    reason: str  # one line a user can read
    confidence: float  # the best score seen, in [0, 1]


@dataclass(frozen=True)
class Decision:
    action: Action
    best_score: float
    refusal: Refusal | None = None


@dataclass(frozen=True)
class RefusalPolicy:
    """Accept when the best candidate scores >= threshold; otherwise look around once, then (if
    `closer_look_ratio` > 0 and the best is at least that fraction of the threshold) take a closer look
    at it once, then explore up to `explorations` times (drive `explore_m` towards the view that
    matched best, and look around there; not when no view matched at all), then refuse. These are also the refusal settings of `NavConfig`.

    threshold: None in a config means the grounder's own (`Grounder.refuse_threshold`); the navigator
    decides with a policy whose threshold is resolved.
    look_around_views: views in the full turn, the current one included (so views - 1 rotations).
    closer_look_m: the closer look drives until a view clears the threshold or the goal is this near.
    look_around_first: look around before accepting even a confident first view, so the map holds
    every direction before a goal is chosen (an instance behind the robot can be the one meant); the
    navigator does not for a relation whose meaning is the way the robot faces (along: "ahead").
    Why a closer look: a learned grounder is least sure of what it sees from afar (a small object, a
    region at a glancing angle); driving towards its best guess and grounding again tells a far true
    target (confidence rises) from a false one (it does not), where a lower threshold would only trade
    false refusals for false acceptances.
    Why explore: outdoors a named object can stand 15-25 m off, a dozen pixels in the view that shows
    it; too few for a confident match, or for a heatmap peak to say where it is, but that view is still
    the one that matched best. Driving that way and looking again makes the object big enough to ground.
    Twice by default. The many views on the way also give false matches a chance to clear the threshold,
    so most goals accepted after exploring are wrong (dev / dev-b: 1 of 8 right). With the text side's
    absent reading refusing the nouns no world has before any view counts, exploring no longer costs
    refusals (dev / dev-b: 11 of 12 refused, with or without), and it stops 8 false refusals there.
    find_named: a confident match whose goal is placed by a named object ("left of the trash can") that
    the map of named objects does not hold after the look around is explored for the same way, within
    the same `explorations`, until the map holds it; then (or when the explorations are spent) the goal
    is chosen. Why: the view's confidence can rest on something else the image model takes for the
    object, and the fused peaks then put the goal where no such object stands (dev: "go left of the
    garbage can" 4.4 m from the only one, which stood 10.7 m off).
    """

    threshold: float | None = None
    look_around_views: int = 6
    closer_look_ratio: float = 0.5
    closer_look_m: float = 1.5
    look_around_first: bool = True
    explorations: int = 2
    explore_m: float = 8.0
    find_named: bool = True

    def __post_init__(self) -> None:
        if self.threshold is not None and not 0.0 <= self.threshold <= 1.0:
            raise MapnavError(f"refusal threshold must be in [0, 1], got {self.threshold}")
        if not self.closer_look_m > 0:
            raise MapnavError(f"refusal closer_look_m must be > 0, got {self.closer_look_m}")
        if self.look_around_views < 0:
            raise MapnavError(f"look_around_views must be >= 0, got {self.look_around_views}")
        if not 0.0 <= self.closer_look_ratio <= 1.0:
            raise MapnavError(f"closer_look_ratio must be in [0, 1], got {self.closer_look_ratio}")
        if self.explorations < 0:
            raise MapnavError(f"refusal explorations must be >= 0, got {self.explorations}")
        if not self.explore_m > 0:
            raise MapnavError(f"refusal explore_m must be > 0, got {self.explore_m}")

    def resolved(self, grounder_threshold: float = DEFAULT_REFUSE_THRESHOLD) -> "RefusalPolicy":
        """This policy with its threshold set: its own, else `grounder_threshold`."""
        return self if self.threshold is not None else replace(self, threshold=float(grounder_threshold))

    def decide(self, best_score: float | None, looked_around: bool, looked_closer: bool = False,
               explored: int = 0, may_explore: bool = True, named_mapped: bool = True) -> Decision:
        """explored: explorations made so far; may_explore False: no more (the time left is too short);
        named_mapped False: the map does not hold the named object the goal is placed by (`find_named`)."""
        if self.threshold is None:
            raise MapnavError("the refusal policy decides with a threshold: resolve it first (RefusalPolicy.resolved)")
        score = 0.0 if best_score is None else float(best_score)
        if not looked_around and self.look_around_views > 1 and (self.look_around_first or score < self.threshold):
            return Decision(LOOK_AROUND, score)
        if score >= self.threshold:
            if (self.find_named and not named_mapped and looked_around and may_explore
                    and explored < self.explorations):
                return Decision(FIND, score)
            return Decision(ACCEPT, score)
        if (not looked_closer and best_score is not None and self.closer_look_ratio > 0
                and score >= self.closer_look_ratio * self.threshold):
            return Decision(LOOK_CLOSER, score)
        if looked_around and may_explore and best_score is not None and explored < self.explorations:
            return Decision(EXPLORE, score)
        where = f"after looking around ({self.look_around_views} views)" if looked_around else "in view"
        if looked_closer:
            where += " and a closer look"
        if explored:
            times = {1: "once", 2: "twice"}.get(explored, f"{explored} times")
            where += f"{', ' if looked_closer else ' and '}exploring {times}"
        if best_score is None:
            reason = f"nothing matches the instruction {where}"
        else:
            reason = f"best match confidence {score:.2f} is below the threshold {self.threshold:.2f} {where}"
        return Decision(REFUSE, score, Refusal(reason, score))

    def look_around_yaws(self, start_yaw: float) -> list[float]:
        """Yaws to turn to in place, in order, covering 360 deg in equal steps (start not repeated)."""
        n = self.look_around_views
        return [wrap_angle(start_yaw + 2.0 * math.pi * m / n) for m in range(1, n)]
