"""A 2-D Nav2-style costmap on a regular grid, and the exact cell traversal of a segment over it.

Grid convention: `cost[i, j]` with row index i along world y and column index j along world x. Cell
(i, j) covers x in [x0 + j*res, x0 + (j+1)*res) and y in [y0 + i*res, y0 + (i+1)*res), where
(x0, y0) = `origin_xy` is the world position (metres) of cell (0, 0)'s lower-left corner.

Cost values follow Nav2: 0 free, 1..252 inflated (graded), 253 inscribed (the robot's disc would touch
an obstacle), 254 lethal, 255 unknown. The robot is treated as a point on this already-inflated map:
a position is traversable when its cell cost is < 253, or == 255 with `allow_unknown`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from planners.errors import PlannerInputError

FREE = 0
MAX_INFLATED = 252
INSCRIBED = 253
LETHAL = 254
UNKNOWN = 255

# cost value -> normalised cost in [0, 1] (the objective's c): 1..252 graded, 253/254 and unknown 1.0
COST_NORM_LUT: tuple[float, ...] = tuple(1.0 if v == UNKNOWN else min(v / MAX_INFLATED, 1.0) for v in range(256))


def traversable_lut(allow_unknown: bool) -> bytes:
    """256 bytes, 1 where a cell of that cost value is traversable (cost < 253; 255 when allowed)."""
    return bytes(1 if v < INSCRIBED or (allow_unknown and v == UNKNOWN) else 0 for v in range(256))


@dataclass(frozen=True)
class GridCostmap:
    """An immutable costmap: one copy of the caller's cost array, nothing else derived on construction.

    allow_unknown defaults to True (Nav2's planner default, needed for exploration: the camera has
    not seen everything yet). Unknown cells, when allowed, are charged the highest non-lethal cost
    (normalised 1.0) so a path prefers known free space; with allow_unknown=False they are walls.

    Why lookup tables and no per-cell derived arrays: the planners' Python hot loops read a cell's cost
    byte from `cost_bytes` and map it through a 256-entry table (`traversable_lut`, `cost_norm_lut`), so
    building the grid from a 1280 x 1280 costmap is one 1.6 MB copy (float64 per-cell arrays took ~8 ms).
    """

    cost: np.ndarray  # uint8 [H, W], row = y, column = x (read-only, backed by cost_bytes)
    origin_xy: tuple[float, float]  # world metres of cell (0, 0)'s lower-left corner
    resolution: float  # metres per cell
    allow_unknown: bool = True
    cost_bytes: bytes = field(init=False, repr=False)  # H*W bytes, row-major: the cost of cell k = i*W + j
    traversable_lut: bytes = field(init=False, repr=False)  # 256 bytes: 1 where a cost value is traversable
    cost_norm_lut: tuple[float, ...] = field(init=False, repr=False)  # 256 floats: cost value -> 0..1

    def __post_init__(self) -> None:
        cost = np.asarray(self.cost)
        if cost.ndim != 2 or cost.shape[0] < 1 or cost.shape[1] < 1:
            raise PlannerInputError(f"costmap must be a 2-D [H, W] array, got shape {cost.shape}")
        if cost.dtype != np.uint8:
            if not np.issubdtype(cost.dtype, np.integer) or cost.min() < 0 or cost.max() > 255:
                raise PlannerInputError(f"costmap must hold uint8 values 0..255, got dtype {cost.dtype}")
            cost = cost.astype(np.uint8)
        if not (np.isfinite(self.resolution) and self.resolution > 0):
            raise PlannerInputError(f"resolution must be a positive number of metres, got {self.resolution}")
        if len(self.origin_xy) != 2 or not np.all(np.isfinite(self.origin_xy)):
            raise PlannerInputError(f"origin_xy must be two finite numbers, got {self.origin_xy}")
        cost_bytes = np.ascontiguousarray(cost).tobytes()  # own it: the caller's array stays writable
        owned = np.frombuffer(cost_bytes, dtype=np.uint8).reshape(cost.shape)  # read-only view of the bytes
        object.__setattr__(self, "cost", owned)
        object.__setattr__(self, "cost_bytes", cost_bytes)
        object.__setattr__(self, "origin_xy", (float(self.origin_xy[0]), float(self.origin_xy[1])))
        object.__setattr__(self, "resolution", float(self.resolution))
        object.__setattr__(self, "traversable_lut", traversable_lut(self.allow_unknown))
        object.__setattr__(self, "cost_norm_lut", COST_NORM_LUT)

    @cached_property
    def traversable(self) -> np.ndarray:
        """bool [H, W]: cost < 253, or unknown when allowed (built on first use)."""
        out = np.frombuffer(self.traversable_lut, dtype=np.uint8)[self.cost].astype(bool)
        out.setflags(write=False)
        return out

    @cached_property
    def cost_norm(self) -> np.ndarray:
        """float64 [H, W], 0..1 (1 also for unknown), built on first use."""
        out = np.asarray(self.cost_norm_lut, dtype=np.float64)[self.cost]
        out.setflags(write=False)
        return out

    @property
    def shape(self) -> tuple[int, int]:
        return self.cost.shape  # (H, W)

    @property
    def extent_xy(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the grid in world metres."""
        x0, y0 = self.origin_xy
        h, w = self.shape
        return x0, x0 + w * self.resolution, y0, y0 + h * self.resolution

    def world_to_cell(self, xy_world: np.ndarray) -> np.ndarray:
        """xy_world [..., 2] metres -> ij_grid int64 [..., 2] (row i, column j); may lie outside."""
        xy = np.asarray(xy_world, dtype=np.float64)
        x0, y0 = self.origin_xy
        j = np.floor((xy[..., 0] - x0) / self.resolution)
        i = np.floor((xy[..., 1] - y0) / self.resolution)
        return np.stack([i, j], axis=-1).astype(np.int64)

    def cell_to_world(self, ij_grid: np.ndarray) -> np.ndarray:
        """ij_grid [..., 2] (row, column) -> xy_world [..., 2] of the cell centres."""
        ij = np.asarray(ij_grid, dtype=np.float64)
        x0, y0 = self.origin_xy
        return np.stack([x0 + (ij[..., 1] + 0.5) * self.resolution, y0 + (ij[..., 0] + 0.5) * self.resolution], axis=-1)

    def in_bounds(self, ij_grid: np.ndarray) -> np.ndarray:
        ij = np.asarray(ij_grid)
        h, w = self.shape
        return (ij[..., 0] >= 0) & (ij[..., 0] < h) & (ij[..., 1] >= 0) & (ij[..., 1] < w)

    def cost_at(self, x: float, y: float) -> int:
        """The Nav2 cost of the cell holding (x, y); outside the grid counts as LETHAL."""
        i, j = self.world_to_cell(np.array([x, y]))
        if not self.in_bounds(np.array([i, j])):
            return LETHAL
        return int(self.cost[i, j])

    def is_free(self, x: float, y: float) -> bool:
        """True where the robot (a point on this inflated map) may be: cost < 253, unknown if allowed."""
        i, j = self.world_to_cell(np.array([x, y]))
        return bool(self.in_bounds(np.array([i, j])) and self.traversable_lut[self.cost[i, j]])

    def describe_cell(self, x: float, y: float) -> str:
        """A short phrase naming why a position is not free ('a lethal cell', 'outside the map')."""
        i, j = self.world_to_cell(np.array([x, y]))
        if not self.in_bounds(np.array([i, j])):
            return "outside the map"
        c = int(self.cost[i, j])
        names = {INSCRIBED: "an inscribed cell (cost 253)", LETHAL: "a lethal cell (cost 254)",
                 UNKNOWN: "an unknown cell (cost 255, allow_unknown=False)"}
        return names.get(c, f"a cell of cost {c}")

