"""The view's ground frame and a grid on it: where ground heatmaps live.

Ground frame of a view: origin = the camera centre dropped to the floor, x = the camera heading
projected on the floor, y = its left, z up (`ground_frame`). A `GroundGrid` tiles that frame: row i
spans x in [x_min + i*cell_size, x_min + (i+1)*cell_size), column j spans y in [y_min + j*cell_size, ...).
In this frame "behind the chair" is the floor beyond the chair along the line of sight and "left of"
is +y beside it, wherever the chair stands: the same shape at every range and bearing.

`lift` carries an image-space heatmap onto the grid the way the costmap's affordance layer does:
floor cells look their centre up in the image (dense at every range; occluded cells are not observed)
and pixels on objects land on the cell of the surface point they show (per-cell max).
`rasterise` turns a world-frame shapely geometry (a goal region) into the grid's cells, and
`peak_in_region` scores a ground heatmap against such cells (the ground benchmark's and the relation
stream's validation score).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OBJECT_MIN_HEIGHT = 0.05  # m: a depth hit above this is an object surface, not floor


@dataclass(frozen=True)
class GroundGrid:
    cell_size: float = 0.2  # m
    x_min: float = 0.0  # m ahead of the camera
    y_min: float = -12.8  # m (left is +y)
    rows: int = 128  # along x
    cols: int = 128  # along y

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """(x float64 [rows, 1], y float64 [1, cols]): cell centres in the ground frame."""
        x = self.x_min + (np.arange(self.rows) + 0.5) * self.cell_size
        y = self.y_min + (np.arange(self.cols) + 0.5) * self.cell_size
        return x[:, None], y[None, :]

    def cell_of(self, xy_ground: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """xy_ground float [N, 2] -> (i int [N], j int [N], inside bool [N])."""
        xy = np.asarray(xy_ground, dtype=np.float64).reshape(-1, 2)
        i = np.floor((xy[:, 0] - self.x_min) / self.cell_size).astype(np.intp)
        j = np.floor((xy[:, 1] - self.y_min) / self.cell_size).astype(np.intp)
        inside = (i >= 0) & (i < self.rows) & (j >= 0) & (j < self.cols)
        return i, j, inside


GROUND_GRID = GroundGrid()  # the grid of training labels, the ground benchmark and the relation stream


def ground_frame(T_world_cam: np.ndarray) -> np.ndarray:
    """float64 [4, 4] T_world_ground: the camera centre on the floor, x along its heading, z up."""
    T = np.asarray(T_world_cam, dtype=np.float64)
    forward = T[:3, 2].copy()  # optical axis in the world
    forward[2] = 0.0
    n = float(np.linalg.norm(forward))
    if n < 1e-9:  # looking straight down: the camera's "up" in the image (-y) is the heading
        forward = -T[:3, 1].copy()
        forward[2] = 0.0
        n = float(np.linalg.norm(forward))
    forward /= n
    left = np.array([-forward[1], forward[0], 0.0])
    out = np.eye(4)
    out[:3, 0], out[:3, 1], out[:3, 2] = forward, left, (0.0, 0.0, 1.0)
    out[:2, 3] = T[:2, 3]
    return out


def world_to_ground(xy_world: np.ndarray, T_world_ground: np.ndarray) -> np.ndarray:
    """xy_world float [N, 2] -> xy_ground float64 [N, 2]."""
    R, t = T_world_ground[:2, :2], T_world_ground[:2, 3]
    return (np.asarray(xy_world, dtype=np.float64).reshape(-1, 2) - t) @ R


def ground_to_world(xy_ground: np.ndarray, T_world_ground: np.ndarray) -> np.ndarray:
    """xy_ground float [N, 2] -> xy_world float64 [N, 2]."""
    R, t = T_world_ground[:2, :2], T_world_ground[:2, 3]
    return np.asarray(xy_ground, dtype=np.float64).reshape(-1, 2) @ R.T + t


def rasterise(geometry_world, T_world_ground: np.ndarray, grid: GroundGrid = GROUND_GRID) -> np.ndarray:
    """bool [rows, cols]: cells whose centre lies in the world-frame shapely geometry."""
    import shapely

    if geometry_world is None or geometry_world.is_empty:
        return np.zeros(grid.shape, dtype=bool)
    x, y = grid.centres()
    gx, gy = np.broadcast_arrays(x, y)
    xy_w = ground_to_world(np.stack([gx.ravel(), gy.ravel()], axis=1), T_world_ground)
    shapely.prepare(geometry_world)
    return shapely.intersects_xy(geometry_world, xy_w[:, 0], xy_w[:, 1]).reshape(grid.shape)


@dataclass(frozen=True)
class ViewGeometry:
    """What a camera gives for lifting: metric depth, intrinsics and pose (a sim Frame has them)."""

    depth: np.ndarray  # float32 [H, W], metres along the optical axis; >= far: no hit
    K: np.ndarray  # float64 [3, 3]
    T_world_cam: np.ndarray  # float64 [4, 4], OpenCV camera -> world
    far: float = 40.0

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.depth.shape)


@dataclass(frozen=True)
class Lifted:
    """One view on the ground grid (all [rows, cols])."""

    floor_visible: np.ndarray  # bool: the cell centre on the floor is seen (not occluded, in the image)
    object_hits: np.ndarray  # float32: how many sampled object-surface pixels land in the cell
    T_world_ground: np.ndarray  # float64 [4, 4]


def _pixel_lookup(view: ViewGeometry, grid: GroundGrid, T_world_ground: np.ndarray):
    """(u int [M], v int [M], visible bool [M], in_image bool [M]) for the grid's floor-cell centres
    (M = rows * cols): in_image when the centre projects into the image, visible when also not occluded."""
    x, y = grid.centres()
    gx, gy = np.broadcast_arrays(x, y)
    xy_w = ground_to_world(np.stack([gx.ravel(), gy.ravel()], axis=1), T_world_ground)
    p_w = np.concatenate([xy_w, np.zeros((len(xy_w), 1))], axis=1)
    T = np.asarray(view.T_world_cam, dtype=np.float64)
    R_cw = T[:3, :3].T
    p_c = (p_w - T[:3, 3]) @ R_cw.T  # [M, 3]
    z = p_c[:, 2]
    zs = np.where(z > 1e-6, z, 1e-6)
    u = np.floor(view.K[0, 0] * p_c[:, 0] / zs + view.K[0, 2]).astype(np.intp)
    v = np.floor(view.K[1, 1] * p_c[:, 1] / zs + view.K[1, 2]).astype(np.intp)
    h, w = view.shape
    ok = (z > 1e-6) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    uc, vc = np.clip(u, 0, w - 1), np.clip(v, 0, h - 1)
    d = view.depth[vc, uc].astype(np.float64)
    visible = ok & (d >= z * 0.98 - grid.cell_size)  # the pixel sees this floor point or something beyond it
    return uc, vc, visible, ok


def _object_pixels(view: ViewGeometry, stride: int):
    """(v [N], u [N], xy_world [N, 2]) of sampled pixels whose depth hit is an object surface."""
    h, w = view.shape
    vv, uu = np.mgrid[stride // 2: h: stride, stride // 2: w: stride]
    vv, uu = vv.ravel(), uu.ravel()
    K, T = view.K, np.asarray(view.T_world_cam, dtype=np.float64)
    ray = np.stack([(uu + 0.5 - K[0, 2]) / K[0, 0], (vv + 0.5 - K[1, 2]) / K[1, 1], np.ones(uu.shape)], axis=1)
    d = view.depth[vv, uu].astype(np.float64)
    p = T[:3, 3] + (ray @ T[:3, :3].T) * d[:, None]
    keep = (d < view.far * 0.999) & (p[:, 2] >= OBJECT_MIN_HEIGHT)
    return vv[keep], uu[keep], p[keep, :2]


class Lifter:
    """Lifts image heatmaps of one view onto the grid; the per-view geometry is computed once."""

    def __init__(self, view: ViewGeometry, grid: GroundGrid = GROUND_GRID, stride: int = 2) -> None:
        self.view, self.grid = view, grid
        self.T_world_ground = ground_frame(view.T_world_cam)
        self._u, self._v, self._visible, self._in_image = _pixel_lookup(view, grid, self.T_world_ground)
        ov, ou, oxy = _object_pixels(view, stride)
        i, j, inside = grid.cell_of(world_to_ground(oxy, self.T_world_ground))
        self._ov, self._ou = ov[inside], ou[inside]
        self._flat = (i[inside] * grid.cols + j[inside]).astype(np.intp)

    def geometry(self) -> Lifted:
        hits = np.bincount(self._flat, minlength=self.grid.rows * self.grid.cols).astype(np.float32)
        return Lifted(self._visible.reshape(self.grid.shape), hits.reshape(self.grid.shape), self.T_world_ground)

    def in_view(self) -> np.ndarray:
        """bool [rows, cols]: the cells whose floor centre lies in the camera's view, seen or hidden
        behind something (what a grounder of this view can reason about)."""
        return self._in_image.reshape(self.grid.shape)

    def lift(self, values: np.ndarray) -> np.ndarray:
        """values float [H, W] (the view's resolution) -> float32 [rows, cols]: floor cells by lookup,
        object pixels onto their surface cell (per-cell max); 0 where unobserved."""
        vals = np.asarray(values, dtype=np.float32)
        if vals.shape != self.view.shape:
            import cv2

            vals = cv2.resize(vals, (self.view.shape[1], self.view.shape[0]), interpolation=cv2.INTER_LINEAR)
        out = np.where(self._visible, vals[self._v, self._u], 0.0).astype(np.float32)
        np.maximum.at(out, self._flat, vals[self._ov, self._ou])
        return out.reshape(self.grid.shape)



def peak_in_region(values: np.ndarray, region: np.ndarray) -> bool:
    """Whether the argmax of values [rows, cols] lies within one cell (3 x 3) of a True cell of region."""
    i, j = np.unravel_index(int(np.argmax(values)), values.shape)
    return bool(region[max(i - 1, 0): i + 2, max(j - 1, 0): j + 2].any())
