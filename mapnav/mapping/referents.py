"""Where the named objects are on the map: fused per-category evidence on the obstacle cells.

A per-view relation model reasons about what one view shows, but "between the two crates" often
needs two objects that no single view holds (one ahead, one beside the robot). The map holds both:
every view's heatmap of each named category (the grounder's `referent_heatmaps`) is carried onto
the map cells its object pixels hit (the obstacle layer's rays, out to the affordance layer's
range, so an object too far to be marked as an obstacle is still placed), and fused per cell as a
range-weighted mean over the views that saw an object there (closer views weigh more, as in the
affordance layer). `instances` groups the object cells whose evidence for a category is high
into perceived instances, each with a footprint polygon: the seen part of the object, which is
what the goal rules (`mapnav.tasks.regions`) can then be applied to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mapnav.mapping.costmap import CostMap
from mapnav.mapping.projection import pixel_rays, resize_to_frame

MERGE_CELLS = 2  # groups this many cells apart are one object (its faces seen from several places)
# object cells this many cells apart are one body (the rays hit a far object a few cells apart; two objects of
# a world stand at least 0.6 m = 12 cells apart)
BODY_CELLS = 3
# lit groups on one body are one instance when together they fit the category's solid footprint, this much
# larger (sizes vary by 15 %) plus this many metres (the seen cells' spread)
FIT_SCALE, FIT_MARGIN_M = 1.15, 0.15


@dataclass(frozen=True)
class PerceivedInstance:
    """One perceived object of a category: its footprint (shapely Polygon, world metres) and the
    mean evidence of its cells."""

    category: str
    footprint: object
    evidence: float
    cells: int


class ReferentLayer:
    """Fused evidence, per named category, that an obstacle cell belongs to an instance of it."""

    def __init__(self, costmap: CostMap, categories) -> None:
        self.costmap = costmap
        self.categories = tuple(dict.fromkeys(categories))
        self._sum = {c: np.zeros(costmap.shape, dtype=np.float32) for c in self.categories}
        self._weight = np.zeros(costmap.shape, dtype=np.float32)  # shared: object pixels seen there
        self._box: tuple[int, int, int, int] | None = None  # rows, cols (half-open) holding every seen cell

    def add(self, frame, heats: dict[str, np.ndarray]) -> None:
        """Fold one view in: heats[category] float [H, W] in [0, 1] (any resolution) for the view's
        object pixels; categories the view has no heatmap for count as 0 where it saw objects."""
        cm, cfg = self.costmap, self.costmap.config
        h, w = frame.shape
        s = cfg.ray_stride
        vv, uu = np.mgrid[s // 2 : h : s, s // 2 : w : s]
        vv, uu = vv.ravel(), uu.ravel()
        rays = pixel_rays(frame, vv, uu)
        z = rays.xyz_hit[:, 2]
        rng = np.hypot(*(rays.xy_ground - rays.origin_world[:2]).T)
        with np.errstate(invalid="ignore"):  # out to the affordance layer's range: a far object is named too
            obj = (rays.hit & (z >= cfg.obstacle_min_height) & (z <= cfg.obstacle_max_height)
                   & (rng <= cfg.affordance_max_range))
        ij = cm.world_to_cell(rays.xy_ground[obj])
        inside = cm.in_bounds(ij)
        if not inside.any():
            return
        flat = ij[inside, 0] * cm.width + ij[inside, 1]
        cells, inv = np.unique(flat, return_inverse=True)
        weight = np.zeros(len(cells), dtype=np.float32)  # per cell: the view's best (nearest) pixel weight
        np.maximum.at(weight, inv, (1.0 / (1.0 + (rng[obj][inside] / cfg.affordance_range_scale) ** 2)).astype(np.float32))
        self._weight.reshape(-1)[cells] += weight
        i, j = np.divmod(cells, cm.width)
        box = (int(i.min()), int(i.max()) + 1, int(j.min()), int(j.max()) + 1)
        old = self._box or box
        self._box = (min(old[0], box[0]), max(old[1], box[1]), min(old[2], box[2]), max(old[3], box[3]))
        for cat in self.categories:
            if cat not in heats:
                continue
            vals = resize_to_frame(heats[cat], frame)[vv[obj][inside], uu[obj][inside]]
            best = np.zeros(len(cells), dtype=np.float32)  # per cell: the view's hottest pixel
            np.maximum.at(best, inv, np.clip(vals, 0.0, 1.0).astype(np.float32))
            self._sum[cat].reshape(-1)[cells] += weight * best

    def evidence(self, category: str, window: tuple[slice, slice]) -> np.ndarray:
        """float32 [h, w] over `window`: the fused evidence for `category` (0 where no object was seen)."""
        wsum = self._weight[window]
        return np.where(wsum > 0, self._sum[category][window] / np.maximum(wsum, 1e-9), 0.0).astype(np.float32)

    def instances(self, category: str, min_evidence: float, min_cells: int = 3,
                  whole: bool = False) -> list[PerceivedInstance]:
        """The perceived instances of `category`: groups of object cells whose evidence is at least
        `min_evidence` (and half the category's best), MERGE_CELLS apart at most, with `min_cells` or more.
        `whole`: the groups on one body of object cells that together fit the category's footprint are one
        instance (`_one_per_body`): a whole object, not the faces a view lit (the side rules complete a face)."""
        import cv2
        from shapely.geometry import MultiPoint

        cm = self.costmap
        if self._box is None:
            return []
        win = (slice(self._box[0], self._box[1]), slice(self._box[2], self._box[3]))
        ev = self.evidence(category, win)
        occupied = self._weight[win] > 0  # seen as an object (the obstacle layer marks only within max_range)
        peak = float(ev[occupied].max()) if occupied.any() else 0.0
        if peak < min_evidence:
            return []
        mask = (occupied & (ev >= max(min_evidence, 0.5 * peak))).astype(np.uint8)
        # the faces of one object seen from several places lie a cell or two apart: join them first
        k = 2 * MERGE_CELLS + 1
        joined = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
        n, labels = cv2.connectedComponents(joined, connectivity=8)
        labels = np.where(mask > 0, labels, 0)
        res = cm.resolution
        out = []
        groups = [g for g in (np.nonzero(labels == k) for k in range(1, n)) if len(g[0])]
        for ii, jj in (_one_per_body(groups, occupied, category, res) if whole else groups):
            if len(ii) < min_cells:
                continue
            xy = cm.cell_to_world(np.stack([ii + win[0].start, jj + win[1].start], axis=1))
            footprint = MultiPoint([tuple(p) for p in xy]).convex_hull.buffer(res / 2.0, join_style="mitre")
            out.append(PerceivedInstance(category, footprint, float(ev[ii, jj].mean()), int(len(ii))))
        return out


def _solid_fit(category: str) -> tuple[float, float]:
    """(long, short) metres the lit cells of one instance of `category` can span."""
    from mapnav.sim.categories import CATEGORIES

    cat = CATEGORIES[category]
    if cat.footprint == "circle":
        d = cat.solid_scale * max(cat.size[0], cat.size[1])
        dims = (d, d)
    else:
        dims = (max(cat.size[0], cat.size[1]), min(cat.size[0], cat.size[1]))
    return tuple(FIT_SCALE * d + FIT_MARGIN_M for d in dims)


def _one_per_body(groups: list, occupied: np.ndarray, category: str, res: float) -> list:
    """The cells (ii, jj) of each instance: the lit `groups` (ii, jj) on one body of object cells joined
    while together they fit the category's footprint. Why: a crate seen from two sides lights two faces a
    few cells apart, and the "gap" between them was the tightest of the map's pairs; two objects stand apart
    (free floor between them), so they are never one body."""
    import cv2
    from shapely.geometry import MultiPoint

    if len(groups) < 2:
        return groups
    k = 2 * BODY_CELLS + 1
    body = cv2.morphologyEx(occupied.astype(np.uint8), cv2.MORPH_CLOSE,
                            cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    _, bodies = cv2.connectedComponents(body, connectivity=8)
    long_max, short_max = _solid_fit(category)

    def fits(ii, jj) -> bool:
        rect = MultiPoint(np.stack([ii, jj], axis=1).astype(np.float64) * res).minimum_rotated_rectangle
        if rect.geom_type == "Polygon":
            short, long = sorted(np.hypot(*np.diff(np.asarray(rect.exterior.coords)[:3], axis=0).T))
        else:  # the cells lie on a line (or are one cell)
            short, long = 0.0, float(rect.length)
        return long <= long_max + 1e-9 and short <= short_max + 1e-9

    merged: list[tuple[int, np.ndarray, np.ndarray]] = []  # (body, ii, jj), biggest groups first
    for ii, jj in sorted(groups, key=lambda g: -len(g[0])):
        b = int(bodies[ii[0], jj[0]])
        for m, (mb, mi, mj) in enumerate(merged):
            if mb == b and fits(np.concatenate([mi, ii]), np.concatenate([mj, jj])):
                merged[m] = (mb, np.concatenate([mi, ii]), np.concatenate([mj, jj]))
                break
        else:
            merged.append((b, ii, jj))
    return [(ii, jj) for _, ii, jj in merged]


def completed_footprint(instance: PerceivedInstance, from_xy) -> object:
    """The instance's footprint with the depth its seen face hides, seen from `from_xy`: a round object
    is a disc of its category's solid radius behind the face, a box as deep as the category's shorter
    side, as wide as the face. Why: "behind the chair" starts at the chair's far side, which no view
    from the start shows (the composed grounder completes a view's footprints the same way)."""
    from shapely import affinity
    from shapely.geometry import Point, box

    from mapnav.sim.categories import CATEGORIES

    cat = CATEGORIES[instance.category]
    fp = instance.footprint
    c = np.array([fp.centroid.x, fp.centroid.y])
    ray = c - np.asarray(from_xy, dtype=np.float64)
    ray = ray / max(float(np.linalg.norm(ray)), 1e-9)
    across = np.array([-ray[1], ray[0]])
    xy = np.asarray(fp.exterior.coords)
    near = float(((xy - c) @ ray).min())
    if cat.footprint == "circle":
        r = cat.solid_scale * max(cat.size[0], cat.size[1]) / 2.0
        centre = c + ray * (near + r)
        return Point(*centre).buffer(r, quad_segs=16).union(fp).convex_hull
    depth = min(cat.size[0], cat.size[1])
    t = (xy - c) @ across
    centre = c + ray * (near + depth / 2.0) + across * float((t.max() + t.min()) / 2.0)
    rect = box(-depth / 2.0, -float(np.ptp(t)) / 2.0, depth / 2.0, float(np.ptp(t)) / 2.0)
    rect = affinity.rotate(rect, float(np.arctan2(ray[1], ray[0])), origin=(0, 0), use_radians=True)
    return affinity.translate(rect, *centre).union(fp).convex_hull
