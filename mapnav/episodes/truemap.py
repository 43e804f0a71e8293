"""Shortest collision-free path lengths on the TRUE map, for SPL and SoftSPL.

The world's `free_space` (centre positions clear of obstacles inflated by ROBOT_RADIUS) is
rasterised at `resolution`; a multi-source geodesic distance field is grown from every region cell
(8-connected, diagonal steps may not cut a blocked corner) by vectorised Bellman-Ford relaxation
until it stops changing. One field per episode answers both the shortest path length from the start
(l = d_0) and the geodesic distance from the final pose (d_T). Grid paths over-estimate straight
lines by at most ~8 % (the octile bound), which makes SPL slightly lenient, never harsh.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_CELLS = 250_000  # the resolution coarsens for big outdoor worlds to stay near this many cells
BASE_RESOLUTION = 0.1  # m per cell


@dataclass(frozen=True)
class GeodesicField:
    """dist float64 [H, W]: metres from each free cell's centre to the region (inf: unreachable)."""

    dist: np.ndarray
    free: np.ndarray  # bool [H, W]
    origin_xy: tuple[float, float]  # world metres of cell (0, 0)'s lower-left corner
    resolution: float

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row i = y, column j = x) of the cell holding (x, y), clamped to the grid."""
        h, w = self.dist.shape
        j = int(np.clip(math.floor((x - self.origin_xy[0]) / self.resolution), 0, w - 1))
        i = int(np.clip(math.floor((y - self.origin_xy[1]) / self.resolution), 0, h - 1))
        return i, j

    def distance_from(self, x: float, y: float) -> float:
        """Geodesic metres from (x, y) to the region: via the nearest free cell within 2 cells."""
        i, j = self.cell_of(x, y)
        h, w = self.dist.shape
        best = math.inf
        r = self.resolution
        for di in range(-2, 3):
            for dj in range(-2, 3):
                a, b = i + di, j + dj
                if 0 <= a < h and 0 <= b < w and self.free[a, b] and math.isfinite(self.dist[a, b]):
                    cx = self.origin_xy[0] + (b + 0.5) * r
                    cy = self.origin_xy[1] + (a + 0.5) * r
                    best = min(best, self.dist[a, b] + math.hypot(cx - x, cy - y))
        return best


def resolution_for(bounds: tuple[float, float, float, float]) -> float:
    area = (bounds[2] - bounds[0]) * (bounds[3] - bounds[1])
    return max(BASE_RESOLUTION, round(math.sqrt(area / MAX_CELLS), 3))


def rasterise(geometry, bounds, resolution: float) -> tuple[np.ndarray, tuple[float, float]]:
    """bool [H, W]: cells whose centre lies in `geometry` (shapely, world metres); and the origin."""
    import shapely

    x0, y0, x1, y1 = bounds
    w = max(1, int(math.ceil((x1 - x0) / resolution)))
    h = max(1, int(math.ceil((y1 - y0) / resolution)))
    xs = x0 + (np.arange(w) + 0.5) * resolution
    ys = y0 + (np.arange(h) + 0.5) * resolution
    gx, gy = np.meshgrid(xs, ys)  # [H, W]
    if geometry.is_empty:
        return np.zeros((h, w), dtype=bool), (x0, y0)
    shapely.prepare(geometry)
    return shapely.contains_xy(geometry, gx, gy), (x0, y0)


def geodesic_field(free: np.ndarray, sources: np.ndarray, resolution: float) -> np.ndarray:
    """float64 [H, W]: 8-connected shortest distance (metres) through `free` cells to any source cell."""
    h, w = free.shape
    inf = np.inf
    dist = np.where(sources & free, 0.0, inf)
    diag = resolution * math.sqrt(2.0)
    steps = [(-1, 0, resolution), (1, 0, resolution), (0, -1, resolution), (0, 1, resolution),
             (-1, -1, diag), (-1, 1, diag), (1, -1, diag), (1, 1, diag)]
    pad_free = np.pad(free, 1, constant_values=False)
    # A diagonal move from (i, j) to (i+di, j+dj) needs both side cells free (no corner cutting).
    allowed = {}
    for di, dj, _ in steps:
        ok = pad_free[1 + di:1 + di + h, 1 + dj:1 + dj + w] & free  # neighbour free, self free
        if di and dj:
            ok = ok & pad_free[1 + di:1 + di + h, 1:1 + w] & pad_free[1:1 + h, 1 + dj:1 + dj + w]
        allowed[(di, dj)] = ok
    for _ in range(4 * (h + w)):
        pad = np.pad(dist, 1, constant_values=inf)
        new = dist
        for di, dj, step in steps:
            nb = pad[1 + di:1 + di + h, 1 + dj:1 + dj + w] + step  # via the neighbour at (i+di, j+dj)
            new = np.minimum(new, np.where(allowed[(di, dj)], nb, inf))
        if np.array_equal(new, dist):
            break
        dist = new
    return dist


def region_field(world, region, resolution: float | None = None) -> GeodesicField:
    """The geodesic field to `region` (mapnav.tasks.regions.Region) on `world`'s true free space."""
    import shapely

    res = resolution or resolution_for(world.bounds)
    free, origin = rasterise(world.free_space, world.bounds, res)
    sources, _ = rasterise(region.geometry, world.bounds, res)
    sources &= free
    if not sources.any() and not region.geometry.is_empty:
        # A region thinner than a cell: take the free cells whose centres are within half a diagonal.
        h, w = free.shape
        gx, gy = np.meshgrid(origin[0] + (np.arange(w) + 0.5) * res, origin[1] + (np.arange(h) + 0.5) * res)
        sources = shapely.dwithin(region.geometry, shapely.points(gx, gy), res * 0.71) & free
    return GeodesicField(geodesic_field(free, sources, res), free, origin, res)
