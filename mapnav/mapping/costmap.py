"""A world-frame grid costmap: obstacles from depth, Nav2 inflation, and the fused affordance layer.

Grid layout (the one `planners.GridCostmap` takes): `cost uint8 [H, W]`, row i is y, column j is x;
cell (i, j) covers x in [x0 + j*res, x0 + (j+1)*res), y in [y0 + i*res, y0 + (i+1)*res).
Cost values are Nav2's: 0 free .. 252 inflated, 253 inscribed, 254 lethal, 255 unknown.

Obstacle layer (per cell: unknown / free / lethal), Nav2's obstacle-layer rules on a depth image:
- mark: depth points whose height is within [obstacle_min_height, obstacle_max_height] and whose
  xy range from the camera is within `max_range` make their cell lethal;
- clear: every ray going down clears the cells its ground track passes over while the ray is below
  `clearing_max_height`, up to its hit (one cell short of an obstacle hit), or up to `max_range` when
  it hit nothing or hit beyond it; floor hits mark their own cell free. Clearing comes first, then
  marking, so one frame never erases what it sees. Why the height limit: Nav2's 2-D layer clears the
  whole track, so a ray passing high over a low box that has left the view erases it, and the shadow
  behind an object becomes "free"; here those stay as they were (unknown or lethal).
  Rays are binned by azimuth (all rays of a bin share one ground track from the camera), their
  intervals merged per bin and each merged interval traced once: a 224x224 frame in a few ms.
  The robot's own disc (`footprint_clear_radius`, its footprint only: a real obstacle can stand just beside
  it, out of view) is free; the blind ring under the camera stays as it was.

Inflation, exactly Nav2's: lethal 254 at obstacle cells, 253 within r = `inscribed_radius` +
`footprint_padding`, beyond it `floor(252 * exp(-cost_scaling_factor * (d - r)))` up to `inflation_radius`, 0 beyond;
d is the Euclidean distance between cell centres (OpenCV's exact distance transform). Unknown cells stay
255 unless inflated to >= 253 (Nav2's rule). Only the box of the cells whose state an update changed is
re-inflated (grown by the inflation radius), as Nav2's layers report bounds.

Affordance fusion: an observation-weighted average per cell,
    affordance = sum_k w_k * h_k / (prior_weight + sum_k w_k),
where frame k splats its heatmap into the grid over every cell it observed, hot or cold (h_k: floor
cells look their centre up in the image, and a cell counts as observed when that pixel sees the floor
or something beyond the cell, so far cells are covered densely and occluded ones are not observed;
pixels on objects land on the footprint boundary they show, per-cell max), and w_k = 1 / (1 + (r / affordance_range_scale)^2)
weighs the observation by its range r from the camera (far pixels are smeared over many cells and
less trustworthy). Why this and not a running max: a max lets one noisy frame put a permanent hot
spot on the map; the average gives a frame 1/n of a cell seen n times, so "seen again and it's not
there" lowers the cell, and a close look outweighs a distant one. Why not log-odds: the value stays
on the heatmap's own [0, 1] scale (a region seen consistently at 0.7 stays 0.7), so the refusal
threshold means the same thing for one view and for a look-around. A look-around accumulates evidence
by coverage: each view adds the cells it saw, overlapping views average.

Anchoring (`anchor`): a goal whose meaning depends on the viewpoint ("left of the chair", "the
nearest cone", "4 m along the path") is defined by the view in which it was grounded; a view from
elsewhere calls another place "left of". `view_support` gives the cells that view found hot, and
`anchor(support, margin)` confines the fused layer to them (grown by a margin): later views still
fuse there (unless the navigator freezes the anchored layer: `NavConfig.anchor_frozen`), confirming the
goal or moving its peak within the region, and the obstacle layer takes them all, but nothing outside
the anchored region can become a goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from planners.costmap import FREE as FREE_SPACE  # Nav2's cost values: the planners own them
from planners.costmap import INSCRIBED, LETHAL, MAX_INFLATED
from planners.costmap import UNKNOWN as NO_INFORMATION

from mapnav.errors import MapnavError
from mapnav.mapping.projection import pixel_rays, resize_to_frame
from mapnav.sim.frame import Frame
from mapnav.sim.world import ROBOT_RADIUS

CELL_UNKNOWN = -1  # occupancy states of the obstacle layer (int8)
CELL_FREE = 0
CELL_OCCUPIED = 1


@dataclass(frozen=True)
class CostmapConfig:
    resolution: float = 0.05  # m per cell
    inscribed_radius: float = ROBOT_RADIUS  # m
    footprint_padding: float = 0.05  # m added to the inscribed radius (Nav2's footprint_padding): a lethal
    # cell stands for a surface anywhere in its 5 cm, and edges seen edge-on (table corners, door jambs) were
    # mapped up to 7 cm short; without it the oracle's runs touched them in 3 of 78 standard episodes
    inflation_radius: float = 0.55  # m
    cost_scaling_factor: float = 3.0  # 1/m
    obstacle_min_height: float = 0.05  # m above the ground; lower hits are floor
    obstacle_max_height: float = 1.8  # m; higher hits cannot touch the base
    max_range: float = 6.0  # m in xy from the camera, for marking and clearing
    clearing_max_height: float = 0.5  # m; a ray clears only where it passes below this height
    footprint_clear_radius: float = ROBOT_RADIUS  # m; the robot's own disc is free (wider erased a trunk beside it)
    ray_stride: int = 2  # obstacle layer uses every ray_stride-th pixel row and column
    affordance_stride: int = 2  # affordance layer likewise
    affordance_max_range: float = 30.0  # m; farther heatmap pixels are not splatted
    affordance_range_scale: float = 4.0  # m; observation weight halves at this range
    affordance_prior_weight: float = 0.0  # pseudo-weight of a cold prior observation per cell

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name not in ("affordance_prior_weight", "footprint_padding") and not getattr(self, f.name) > 0:
                raise MapnavError(f"costmap {f.name} must be > 0, got {getattr(self, f.name)}")
        if self.footprint_padding < 0:
            raise MapnavError(f"costmap footprint_padding must be >= 0, got {self.footprint_padding}")
        if self.affordance_prior_weight < 0:
            raise MapnavError(f"costmap affordance_prior_weight must be >= 0, got {self.affordance_prior_weight}")
        if self.inflation_radius < self.inscribed_radius + self.footprint_padding:
            raise MapnavError(
                f"costmap inflation_radius ({self.inflation_radius}) must be >= inscribed_radius + "
                f"footprint_padding ({self.inscribed_radius + self.footprint_padding:g})"
            )
        if self.obstacle_max_height <= self.obstacle_min_height:
            raise MapnavError("costmap obstacle_max_height must be above obstacle_min_height")


def inflation_cost(distance_m: np.ndarray, config: CostmapConfig) -> np.ndarray:
    """uint8 Nav2 cost of cells at `distance_m` (float [...]) from the nearest lethal cell centre."""
    d = np.asarray(distance_m, dtype=np.float64)
    inscribed = config.inscribed_radius + config.footprint_padding
    decay = MAX_INFLATED * np.exp(-config.cost_scaling_factor * (d - inscribed))
    cost = np.where(d <= config.inflation_radius + 1e-6, np.floor(decay), FREE_SPACE)
    cost = np.where(d <= inscribed + 1e-6, INSCRIBED, cost)
    cost = np.where(d <= 1e-6, LETHAL, cost)
    return cost.astype(np.uint8)


def _floor_pixels(frame: Frame, tolerance_m: float) -> np.ndarray:
    """bool [H, W]: pixels that see the floor: their depth reaches (within 2 % and `tolerance_m`) the depth at
    which their own centre ray meets z = 0, or they hit nothing (the ground-plane rule)."""
    h, w = frame.shape
    K, r = frame.K, frame.T_world_cam[2, :3]  # r: the world-z row of the camera rotation
    dz = ((r[0] * (np.arange(w) + 0.5 - K[0, 2]) / K[0, 0])[None, :]
          + (r[1] * (np.arange(h) + 0.5 - K[1, 2]) / K[1, 1] + r[2])[:, None])  # [H, W], world z of z = 1 rays
    down = dz < -1e-6
    z_floor = np.where(down, -frame.T_world_cam[2, 3] / np.where(down, dz, -1.0), np.inf)  # [H, W] camera z
    return ~frame.hit | (frame.depth >= z_floor * 0.98 - tolerance_m)


class CostMap:
    """A fixed-extent world grid; `update(frame, heatmap)` folds one camera frame in."""

    def __init__(self, origin_xy: tuple[float, float], size_xy_m: tuple[float, float],
                 config: CostmapConfig | None = None) -> None:
        self.config = config or CostmapConfig()
        res = self.config.resolution
        if not (size_xy_m[0] > 0 and size_xy_m[1] > 0):
            raise MapnavError(f"costmap size must be positive, got {size_xy_m}")
        self.origin_xy = (float(origin_xy[0]), float(origin_xy[1]))
        self.resolution = res
        self.width = int(math.ceil(size_xy_m[0] / res - 1e-9))  # columns (x)
        self.height = int(math.ceil(size_xy_m[1] / res - 1e-9))  # rows (y)
        shape = (self.height, self.width)
        self.occupancy = np.full(shape, CELL_UNKNOWN, dtype=np.int8)  # obstacle layer
        self.obstacle_distance_m = np.full(shape, np.inf, dtype=np.float32)  # exact up to inflation_radius
        self._cost = np.full(shape, NO_INFORMATION, dtype=np.uint8)
        self._heat_sum = np.zeros(shape, dtype=np.float32)  # sum_k w_k h_k
        self.affordance_weight = np.zeros(shape, dtype=np.float32)  # sum_k w_k
        self._observed: tuple[int, int, int, int] | None = None  # (i0, i1, j0, j1) bounding every fused window
        self._written: tuple[int, int, int, int] | None = None  # (i0, i1, j0, j1) bounding every cost write
        self._cost_version = 0  # bumped by every cost write
        self._labels: tuple[int, tuple[int, int], np.ndarray] | None = None  # (version, crop origin, labels)
        self._last_view: tuple[tuple[slice, slice], np.ndarray] | None = None  # (window, h_k where observed)
        self.anchored: np.ndarray | None = None  # bool [H, W]: where the affordance may be non-zero (None: anywhere)
        self.frames = 0

    @classmethod
    def from_bounds(cls, bounds: tuple[float, float, float, float], margin: float = 1.0,
                    config: CostmapConfig | None = None) -> "CostMap":
        """A map covering world bounds (xmin, ymin, xmax, ymax) plus `margin` metres on every side."""
        xmin, ymin, xmax, ymax = bounds
        return cls((xmin - margin, ymin - margin), (xmax - xmin + 2 * margin, ymax - ymin + 2 * margin), config)

    # ---- coordinates ---------------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        return (self.height, self.width)

    def world_to_cell(self, xy_world: np.ndarray) -> np.ndarray:
        """xy_world float [N, 2] (or [2]) -> ij_grid int [N, 2] (row i from y, column j from x)."""
        xy = np.asarray(xy_world, dtype=np.float64)
        j = np.floor((xy[..., 0] - self.origin_xy[0]) / self.resolution).astype(np.intp)
        i = np.floor((xy[..., 1] - self.origin_xy[1]) / self.resolution).astype(np.intp)
        return np.stack([i, j], axis=-1)

    def cell_to_world(self, ij_grid: np.ndarray) -> np.ndarray:
        """ij_grid int [N, 2] (or [2]) -> xy_world float [N, 2] of the cell centres."""
        ij = np.asarray(ij_grid, dtype=np.float64)
        x = self.origin_xy[0] + (ij[..., 1] + 0.5) * self.resolution
        y = self.origin_xy[1] + (ij[..., 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def in_bounds(self, ij_grid: np.ndarray) -> np.ndarray:
        ij = np.asarray(ij_grid)
        return (ij[..., 0] >= 0) & (ij[..., 0] < self.height) & (ij[..., 1] >= 0) & (ij[..., 1] < self.width)

    def _on_map(self, ij: np.ndarray) -> np.ndarray:
        """The rows of ij int [N, 2] that lie on the map, in order: `ij` itself when all its values lie in
        [0, min(H, W)) (a view away from the map's edge: two reductions instead of a mask and a copy)."""
        if len(ij) == 0 or (int(ij.min()) >= 0 and int(ij.max()) < min(self.shape)):
            return ij
        return ij[self.in_bounds(ij)]

    # ---- layers --------------------------------------------------------------------------------

    @property
    def cost(self) -> np.ndarray:
        """uint8 [H, W] Nav2 costs (read-only view; use planner_grid() for a copy)."""
        view = self._cost.view()
        view.flags.writeable = False
        return view

    @property
    def observed_window(self) -> tuple[slice, slice] | None:
        """(rows, cols) bounding every cell the affordance layer has fused (None: nothing yet).
        Outside it the affordance is 0, so whole-grid work on the layer can be limited to it."""
        if self._observed is None:
            return None
        i0, i1, j0, j1 = self._observed
        return (slice(i0, i1), slice(j0, j1))

    @property
    def affordance(self) -> np.ndarray:
        """float32 [H, W] in [0, 1]: the fused affordance (0 where never observed)."""
        out = np.zeros(self.shape, dtype=np.float32)
        win = self.observed_window
        if win is not None:
            out[win] = self.affordance_in(win)
        return out

    def affordance_in(self, window: tuple[slice, slice]) -> np.ndarray:
        """The fused affordance over `window` of the grid only (no whole-grid array: for local queries)."""
        heat = self._heat_sum[window]
        denom = self.affordance_weight[window] + np.float32(self.config.affordance_prior_weight)
        out = np.zeros(heat.shape, dtype=np.float32)
        np.divide(heat, denom, out=out, where=denom > 0)
        if self.anchored is not None:
            out *= self.anchored[window]
        return out

    def affordance_near(self, xy_world, radius_m: float) -> float:
        """The fused affordance's best within `radius_m` (a square of at least one cell each way) of the
        cell of `xy_world`: what a goal's peak scores now."""
        i, j = self.world_to_cell(xy_world)
        r = max(1, int(round(radius_m / self.resolution)))
        near = self.affordance_in((slice(max(i - r, 0), i + r + 1), slice(max(j - r, 0), j + r + 1)))
        return float(near.max()) if near.size else 0.0

    def view_support(self, fraction: float) -> np.ndarray | None:
        """bool [H, W]: cells where the last fused view's heat is >= fraction x that view's hottest
        cell (None before any view, or when the view saw nothing hot)."""
        if self._last_view is None:
            return None
        win, heat = self._last_view
        peak = float(heat.max()) if heat.size else 0.0
        if peak <= 0.0:
            return None
        out = np.zeros(self.shape, dtype=bool)
        out[win] = heat >= fraction * peak
        return out

    def anchor(self, support: np.ndarray | None, margin_m: float, within: np.ndarray | None = None) -> None:
        """Confine the affordance layer to `support` (bool [H, W]) grown by margin_m, and to `within`
        (bool [H, W], not grown) when given; both None lift it."""
        if support is None and within is None:
            self.anchored = None
            return
        import cv2

        if support is None:
            self.anchored = within.astype(bool)
            return
        r = max(0, int(round(margin_m / self.resolution)))
        grown = support.astype(np.uint8)
        if r:
            kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
            grown = cv2.dilate(grown, kernel)
        self.anchored = grown.astype(bool) if within is None else grown.astype(bool) & within

    def ring(self, centre_xy, r_min: float, r_max: float) -> np.ndarray:
        """bool [H, W]: cells whose centres lie r_min..r_max metres from centre_xy."""
        y = self.origin_xy[1] + (np.arange(self.height) + 0.5) * self.resolution  # rows
        x = self.origin_xy[0] + (np.arange(self.width) + 0.5) * self.resolution  # columns
        d = np.hypot(x[None, :] - centre_xy[0], y[:, None] - centre_xy[1])
        return (d >= r_min) & (d <= r_max)

    def planner_grid(self, unknown_cost: int | None = None) -> tuple[np.ndarray, tuple[float, float], float]:
        """(cost uint8 [H, W], origin_xy, resolution) for `planners.GridCostmap`.

        unknown_cost: None keeps unknown cells at 255; a value (e.g. 0 for an optimistic planner)
        replaces them.
        """
        cost = self._cost.copy()
        if unknown_cost is not None:
            cost[cost == NO_INFORMATION] = np.uint8(unknown_cost)
        return cost, self.origin_xy, self.resolution

    def component(self, xy_world) -> int:
        """Connected-component label (8-connected) of xy's cell among traversable cells (cost < 253 or
        unknown): 0 when the cell itself is not traversable, -1 off the map. Equal labels = connected.

        Why on a crop: outside the box of every cost write all cells are unknown, i.e. traversable, so
        the labels are computed on that box grown by one cell; the grown ring stands for the whole
        outside (a cell outside the box takes the label of the nearest ring cell), which connects
        exactly as the outside does. Cached until the next cost write.
        """
        import cv2

        ij = self.world_to_cell(xy_world)
        if not self.in_bounds(ij):
            return -1
        if self._written is None:
            return 1  # all unknown: one component
        if self._labels is None or self._labels[0] != self._cost_version:
            i0, i1, j0, j1 = self._written
            i0, j0 = max(i0 - 1, 0), max(j0 - 1, 0)
            i1, j1 = min(i1 + 1, self.height), min(j1 + 1, self.width)
            crop = self._cost[i0:i1, j0:j1]
            traversable = ((crop < INSCRIBED) | (crop == NO_INFORMATION)).astype(np.uint8)
            self._labels = (self._cost_version, (i0, j0), cv2.connectedComponents(traversable, connectivity=8)[1])
        _, (i0, j0), labels = self._labels
        i = min(max(int(ij[0]) - i0, 0), labels.shape[0] - 1)
        j = min(max(int(ij[1]) - j0, 0), labels.shape[1] - 1)
        return int(labels[i, j])

    def cost_at(self, xy_world) -> int:
        ij = self.world_to_cell(xy_world)
        return int(self._cost[ij[0], ij[1]]) if self.in_bounds(ij) else NO_INFORMATION

    def obstacle_distance(self, xy_world) -> float:
        """Metres from xy to the nearest lethal cell, capped at inflation_radius (inf if off the map)."""
        ij = self.world_to_cell(xy_world)
        if not self.in_bounds(ij):
            return math.inf
        return float(min(self.obstacle_distance_m[ij[0], ij[1]], self.config.inflation_radius))

    def fuse_affordance(self, heat: np.ndarray, weight: np.ndarray,
                        window: tuple[slice, slice] | None = None) -> None:
        """Fold one world-frame observation in: heat float [h, w] in [0, 1] with observation weight
        float [h, w] (0 = not observed), over `window` of the grid (None: the whole grid)."""
        win = window or (slice(0, self.height), slice(0, self.width))
        heat = np.clip(np.asarray(heat, dtype=np.float32), 0.0, 1.0)
        weight = np.maximum(np.asarray(weight, dtype=np.float32), 0.0)
        self._heat_sum[win] += weight * heat
        self.affordance_weight[win] += weight
        self._last_view = (win, np.where(weight > 0, heat, np.float32(0.0)))
        rows, cols = (range(self.height)[win[0]], range(self.width)[win[1]])
        if len(rows) and len(cols):
            box = (rows.start, rows.stop, cols.start, cols.stop) if rows.step == 1 == cols.step else \
                (0, self.height, 0, self.width)
            old = self._observed or box
            self._observed = (min(old[0], box[0]), max(old[1], box[1]), min(old[2], box[2]), max(old[3], box[3]))

    def fuse_ground(self, ground) -> None:
        """Fold a grounder's own ground heatmap (a `GroundHeatmap`: a grid in the view's ground frame) into
        the affordance layer: every map cell whose centre falls in the grid takes that grid cell's value,
        weighted by its range from the camera as a frame's splat is (cells the camera cannot see count too:
        the grounder has reasoned about them), except the cells outside the heatmap's `support`."""
        vals = np.asarray(ground.values, dtype=np.float32)
        rows, cols = vals.shape
        cs = float(ground.cell_size)
        T = np.asarray(ground.T_world_ground, dtype=np.float64)
        corners_g = np.array([[ground.x_min, ground.y_min], [ground.x_min + rows * cs, ground.y_min],
                              [ground.x_min, ground.y_min + cols * cs],
                              [ground.x_min + rows * cs, ground.y_min + cols * cs]])
        corners_w = corners_g @ T[:2, :2].T + T[:2, 3]
        lo = np.maximum(self.world_to_cell(corners_w.min(axis=0)), 0)
        hi = np.minimum(self.world_to_cell(corners_w.max(axis=0)) + 1, self.shape)
        if (hi <= lo).any():
            return
        win = (slice(int(lo[0]), int(hi[0])), slice(int(lo[1]), int(hi[1])))
        # Map cell centres in the ground frame, (xy_world - t) @ R, from one row and one column of
        # offsets: dx [1, w] along the map's x (columns), dy [h, 1] along its y (rows).
        dx = (self.origin_xy[0] + (np.arange(win[1].start, win[1].stop) + 0.5) * self.resolution - T[0, 3])[None, :]
        dy = (self.origin_xy[1] + (np.arange(win[0].start, win[0].stop) + 0.5) * self.resolution - T[1, 3])[:, None]
        g0 = dx * T[0, 0] + dy * T[1, 0]  # [h, w] forward
        g1 = dx * T[0, 1] + dy * T[1, 1]  # [h, w] left
        gi = np.floor((g0 - ground.x_min) / cs).astype(np.intp)
        gj = np.floor((g1 - ground.y_min) / cs).astype(np.intp)
        inside = (gi >= 0) & (gi < rows) & (gj >= 0) & (gj < cols)
        flat = gi[inside] * cols + gj[inside]  # grid cell of each inside map cell
        if ground.support is not None:  # cells outside the grounder's support keep what the map knew
            keep = np.asarray(ground.support, dtype=bool).ravel()[flat]
            inside[inside] = keep
            flat = flat[keep]
        heat = np.zeros(g0.shape, dtype=np.float32)
        heat[inside] = vals.ravel()[flat]
        weight = np.zeros(g0.shape, dtype=np.float32)
        r = np.hypot(g0[inside], g1[inside])
        weight[inside] = 1.0 / (1.0 + (r / self.config.affordance_range_scale) ** 2)
        self.fuse_affordance(heat, weight, win)

    def reset_affordance(self) -> None:
        """Forget the affordance layer (a new instruction); the obstacle layer stays."""
        self._heat_sum[:] = 0
        self.affordance_weight[:] = 0
        self._observed = None
        self._last_view = None
        self.anchored = None

    # ---- updates -------------------------------------------------------------------------------

    def update(self, frame: Frame, heatmap: np.ndarray | None = None, ground=None) -> tuple[slice, slice]:
        """Fold one frame in: obstacle marking/clearing, re-inflation, and (if given) its heatmap.

        heatmap: float [h, w] in [0, 1] (or a `Heatmap`), any resolution (resized to the frame).
        ground: the grounder's own `GroundHeatmap` of the frame; when given it is fused (`fuse_ground`)
        instead of projecting `heatmap`.
        Returns the touched window (rows, cols) of the obstacle layer.
        """
        window, changed = self._update_obstacles(frame)
        self._reinflate(changed)
        if ground is not None:
            self.fuse_ground(ground)
        elif heatmap is not None:
            self._update_affordance(frame, heatmap)
        self.frames += 1
        return window

    def set_occupancy(self, ij_grid: np.ndarray, state: int) -> None:
        """Set cells (int [N, 2]) to CELL_FREE / CELL_OCCUPIED / CELL_UNKNOWN and re-inflate around them."""
        ij = np.asarray(ij_grid, dtype=np.intp).reshape(-1, 2)
        ij = ij[self.in_bounds(ij)]
        if len(ij) == 0:
            return
        self.occupancy[ij[:, 0], ij[:, 1]] = state
        self._reinflate((slice(ij[:, 0].min(), ij[:, 0].max() + 1), slice(ij[:, 1].min(), ij[:, 1].max() + 1)))

    def _disc_cells(self, xy: np.ndarray, radius: float) -> np.ndarray:
        r = int(math.ceil(radius / self.resolution))
        c = self.world_to_cell(xy)
        di, dj = np.mgrid[-r : r + 1, -r : r + 1]
        ij = np.stack([di.ravel() + c[0], dj.ravel() + c[1]], axis=1)
        near = np.hypot(*(self.cell_to_world(ij) - xy).T) <= radius
        ij = ij[near]
        return ij[self.in_bounds(ij)]

    def _update_obstacles(self, frame: Frame) -> tuple[tuple[slice, slice], tuple[slice, slice]]:
        """Mark and clear one frame's rays; returns (the touched window, the box of the cells it changed)."""
        cfg, res = self.config, self.resolution
        h, w = frame.shape
        s = cfg.ray_stride
        vv, uu = np.mgrid[s // 2 : h : s, s // 2 : w : s]
        rays = pixel_rays(frame, vv.ravel(), uu.ravel())
        cam_xy = rays.origin_world[:2]
        rng = np.hypot(*(rays.xy_ground - cam_xy).T)  # [N], xy range of where each ray lands
        z = rays.xyz_hit[:, 2]
        with np.errstate(invalid="ignore"):
            in_band = rays.hit & (z >= cfg.obstacle_min_height) & (z <= cfg.obstacle_max_height)
        robot_xy = frame.robot_pose.xy
        not_self = np.hypot(*(rays.xy_ground - robot_xy).T) > cfg.inscribed_radius + res
        obstacle = in_band & (rng <= cfg.max_range) & not_self
        with np.errstate(invalid="ignore"):
            floor_hit = rays.hit & (z < cfg.obstacle_min_height) & (rng <= cfg.max_range)
            z_end = np.where(rays.hit, z, 0.0)  # misses: where the ray meets the floor
        cam_z = float(rays.origin_world[2])
        # Only rays going down see the low space under them; rising rays clear nothing.
        descending = rays.valid & (z_end < cam_z)
        # Clearing interval per ray along its ground track, [start, end] metres from the camera:
        # only where the ray is below clearing_max_height (above it, a low obstacle hides under the
        # ray), up to the hit (one cell short of an obstacle) or max_range.
        end = np.where(rays.hit & in_band, rng - res, rng)
        end = np.where(rays.hit, end, np.maximum(rng, cfg.max_range))
        frac = np.clip((cam_z - cfg.clearing_max_height) / np.maximum(cam_z - z_end, 1e-9), 0.0, 1.0)
        start = rng * frac
        end = np.minimum(end, cfg.max_range)
        use = descending & (end > start)
        start, end = start[use], end[use]

        # Bin rays by azimuth (all rays of a bin share one ground track from the camera), merge the
        # intervals of each bin, and trace each merged interval once.
        d_theta = res / cfg.max_range  # one cell of arc at max_range
        az = np.arctan2(rays.xy_ground[use, 1] - cam_xy[1], rays.xy_ground[use, 0] - cam_xy[0])
        b = np.clip(((az + math.pi) / d_theta).astype(np.intp), 0, int(2 * math.pi / d_theta))
        order = np.lexsort((start, b))
        b, start, end = b[order], start[order], end[order]
        big = 4.0 * cfg.max_range + 1.0
        run_end = np.maximum.accumulate(end + b * big) - b * big  # running max end within a bin
        step = 0.5 * res
        new_iv = np.ones(len(b), dtype=bool)
        new_iv[1:] = (b[1:] != b[:-1]) | (start[1:] > run_end[:-1] + step)
        first = np.flatnonzero(new_iv)
        last = np.r_[first[1:] - 1, len(b) - 1].astype(np.intp)
        iv_bin, iv_start, iv_end = b[first], start[first], run_end[last]  # [B] merged intervals
        n = np.ceil((iv_end - iv_start) / step).astype(np.intp) + 1  # samples per interval, incl. ends
        ray_id = np.repeat(np.arange(len(n)), n)
        k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        t = np.minimum(iv_start[ray_id] + k * step, iv_end[ray_id])  # [S] metres along the track
        theta = (iv_bin + 0.5) * d_theta - math.pi  # [B], bin centre azimuths
        x0, y0 = self.origin_xy
        tj = ((cam_xy[0] - x0) + np.cos(theta)[ray_id] * t) / res  # [S], fractional column
        ti = ((cam_xy[1] - y0) + np.sin(theta)[ray_id] * t) / res  # [S], fractional row
        free_ij = np.concatenate([
            np.stack([np.floor(ti), np.floor(tj)], axis=1).astype(np.intp),
            self.world_to_cell(rays.xy_ground[floor_hit]),
            self._disc_cells(robot_xy, cfg.footprint_clear_radius),
        ])
        free_ij = self._on_map(free_ij)
        occ_ij = self._on_map(self.world_to_cell(rays.xyz_hit[obstacle, :2]))
        occupancy = self.occupancy.reshape(-1)  # a view: cells by flat index i * W + j
        free_k, occ_k = free_ij[:, 0] * self.width + free_ij[:, 1], occ_ij[:, 0] * self.width + occ_ij[:, 1]
        was_free, was_occ = occupancy[free_k], occupancy[occ_k]  # the states before this frame's writes
        occupancy[free_k] = CELL_FREE
        occupancy[occ_k] = CELL_OCCUPIED
        # The cells whose state this frame changed (most of a view repeats the last one): only around them
        # can a cost change (Nav2's bounded update), so only their box is re-inflated.
        changed = np.concatenate([free_ij[was_free != occupancy[free_k]], occ_ij[was_occ != occupancy[occ_k]]])
        changed_window = (slice(0, 0), slice(0, 0)) if len(changed) == 0 else (
            slice(int(changed[:, 0].min()), int(changed[:, 0].max()) + 1),
            slice(int(changed[:, 1].min()), int(changed[:, 1].max()) + 1))
        # Touched window: everything lies within the longest trace or max_range of the camera, or
        # in the robot's footprint.
        reach = max(float(iv_end.max()) if len(iv_end) else 0.0, cfg.max_range if obstacle.any() else 0.0)
        lo_xy = np.minimum(cam_xy - reach, robot_xy - cfg.footprint_clear_radius) - res
        hi_xy = np.maximum(cam_xy + reach, robot_xy + cfg.footprint_clear_radius) + res
        lo = np.maximum(self.world_to_cell(lo_xy), 0)
        hi = np.minimum(self.world_to_cell(hi_xy) + 1, self.shape)
        if (hi <= lo).any():
            return (slice(0, 0), slice(0, 0)), changed_window
        return (slice(int(lo[0]), int(hi[0])), slice(int(lo[1]), int(hi[1]))), changed_window

    def _reinflate(self, window: tuple[slice, slice]) -> None:
        """Recompute distances and costs for cells within inflation_radius of `window`."""
        import cv2

        rows, cols = window
        if rows.stop <= rows.start or cols.stop <= cols.start:
            return
        m = int(math.ceil(self.config.inflation_radius / self.resolution)) + 1
        H, W = self.shape
        # Cells whose cost may change: the window grown by m; their distances depend on obstacles
        # within m of them: compute on the window grown by 2m.
        r0, r1 = max(rows.start - m, 0), min(rows.stop + m, H)
        c0, c1 = max(cols.start - m, 0), min(cols.stop + m, W)
        R0, R1 = max(rows.start - 2 * m, 0), min(rows.stop + 2 * m, H)
        C0, C1 = max(cols.start - 2 * m, 0), min(cols.stop + 2 * m, W)
        occ = self.occupancy[R0:R1, C0:C1]
        src = np.where(occ == CELL_OCCUPIED, 0, 255).astype(np.uint8)
        if (src == 0).any():
            dist = cv2.distanceTransform(src, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)  # cells, float32
            dist = dist[r0 - R0 : r1 - R0, c0 - C0 : c1 - C0]
            # The distance between cell centres is sqrt of a whole number of cells squared: take float32's
            # sqrt of it. OpenCV's precise transform gives exactly that on large images (the windows of a
            # whole view) but is up to 1 ulp off on small ones (a box around a few changed cells), and the
            # result must not depend on the window it was computed in.
            dist = np.sqrt(np.rint(np.square(dist, dtype=np.float64)).astype(np.float32))
            dist = dist.astype(np.float64) * self.resolution
        else:
            dist = np.full((r1 - r0, c1 - c0), np.inf)
        self.obstacle_distance_m[r0:r1, c0:c1] = dist
        cost = inflation_cost(dist, self.config)
        unknown = (self.occupancy[r0:r1, c0:c1] == CELL_UNKNOWN) & (cost < INSCRIBED)
        cost[unknown] = NO_INFORMATION
        self._cost[r0:r1, c0:c1] = cost
        self._cost_version += 1
        old = self._written or (r0, r1, c0, c1)
        self._written = (min(old[0], r0), max(old[1], r1), min(old[2], c0), max(old[3], c1))

    def _update_affordance(self, frame: Frame, heatmap: np.ndarray) -> None:
        """Splat one frame's heatmap: floor cells by looking each cell up in the image (dense even far
        away, where a pixel row spans many cells), object pixels forward onto their footprint."""
        cfg, res = self.config, self.resolution
        vals = resize_to_frame(heatmap, frame)
        h, w = frame.shape
        s = cfg.affordance_stride
        vv, uu = np.mgrid[s // 2 : h : s, s // 2 : w : s]
        vv, uu = vv.ravel(), uu.ravel()
        rays = pixel_rays(frame, vv, uu)
        cam_xy = rays.origin_world[:2]
        rng = np.hypot(*(rays.xy_ground - cam_xy).T)
        seen = rays.valid & (rng <= cfg.affordance_max_range)
        beyond = rays.valid & ~seen
        if not (seen.any() or beyond.any()):
            return
        # Window: the ground footprint of the view out to affordance_max_range (clipped to the map): the
        # sampled rays' ground points, and where farther rays cross that range (near the horizon one pixel
        # row spans metres of floor, so the sampled points alone would end the footprint short of it).
        cross = cam_xy + (rays.xy_ground[beyond] - cam_xy) * (cfg.affordance_max_range / rng[beyond])[:, None]
        xy_seen = np.concatenate([rays.xy_ground[seen], cross])
        lo = np.maximum(self.world_to_cell(xy_seen.min(axis=0)) - 1, 0)
        hi = np.minimum(self.world_to_cell(xy_seen.max(axis=0)) + 2, self.shape)
        if (hi <= lo).any():
            return
        win = (slice(int(lo[0]), int(hi[0])), slice(int(lo[1]), int(hi[1])))
        shape = (int(hi[0] - lo[0]), int(hi[1] - lo[1]))

        # Floor cells: project each cell centre (z = 0) into the image. The floor-to-image map is a
        # homography whose numerators and denominator are each a column term plus a row term, so every
        # per-cell quantity is one broadcast sum of two 1-D arrays (cells [h, w] of the window).
        x0, y0 = self.origin_xy
        x_col = x0 + (np.arange(lo[1], hi[1]) + 0.5) * res  # [w] cell centre x
        y_row = y0 + (np.arange(lo[0], hi[0]) + 0.5) * res  # [h] cell centre y
        R_cw = frame.T_world_cam[:3, :3].T  # world -> camera rotation
        c = -R_cw @ frame.T_world_cam[:3, 3]
        H = frame.K @ np.column_stack([R_cw[:, 0], R_cw[:, 1], c])  # [3, 3]: (x, y, 1) -> (u z, v z, z)
        z_cam = (H[2, 0] * x_col)[None, :] + (H[2, 1] * y_row + H[2, 2])[:, None]  # [h, w] depth along the axis
        zs = np.maximum(z_cam, 1e-6)
        u = np.floor(((H[0, 0] * x_col)[None, :] + (H[0, 1] * y_row + H[0, 2])[:, None]) / zs).astype(np.intp)
        v = np.floor(((H[1, 0] * x_col)[None, :] + (H[1, 1] * y_row + H[1, 2])[:, None]) / zs).astype(np.intp)
        r2_cell = ((x_col - cam_xy[0]) ** 2)[None, :] + ((y_row - cam_xy[1]) ** 2)[:, None]  # [h, w]
        ok = ((z_cam > 1e-6) & (u.view(np.uintp) < w) & (v.view(np.uintp) < h)  # uintp: negatives are huge
              & (r2_cell <= cfg.affordance_max_range ** 2)).ravel()
        uo, vo, z_ok = u.ravel()[ok], v.ravel()[ok], z_cam.ravel()[ok]
        # Occlusion: a cell is observed when its pixel sees the floor (every cell whose centre falls in
        # such a pixel, so far cells stay dense where one pixel row spans many of them), or when the
        # pixel sees something farther than the cell (the cell stands in front of it).
        visible = _floor_pixels(frame, res)[vo, uo] | (frame.depth[vo, uo] >= z_ok * 0.98 - res)
        idx = np.flatnonzero(ok)[visible]
        frame_heat = np.zeros(shape[0] * shape[1], dtype=np.float32)  # per-cell max heat h_k
        frame_w = np.zeros_like(frame_heat)  # per-cell observation weight w_k
        frame_heat[idx] = vals[vo[visible], uo[visible]]
        frame_w[idx] = 1.0 / (1.0 + r2_cell.ravel()[idx] / cfg.affordance_range_scale ** 2)

        # Object pixels: forward onto the footprint boundary they show (per-cell max).
        z = rays.xyz_hit[:, 2]
        with np.errstate(invalid="ignore"):
            obj = seen & rays.hit & (z >= cfg.obstacle_min_height)
        ij = self.world_to_cell(rays.xy_ground[obj])
        inside = self.in_bounds(ij)
        flat = (ij[inside, 0] - lo[0]) * shape[1] + (ij[inside, 1] - lo[1])
        np.maximum.at(frame_heat, flat, vals[vv[obj][inside], uu[obj][inside]].astype(np.float32))
        w_obj = 1.0 / (1.0 + (rng[obj][inside] / cfg.affordance_range_scale) ** 2)
        np.maximum.at(frame_w, flat, w_obj.astype(np.float32))

        self.fuse_affordance(frame_heat.reshape(shape), frame_w.reshape(shape), win)
