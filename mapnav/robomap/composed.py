"""The `composed` grounder: RoboMAP's perception, the goal specs' own region rules (VLMaps' approach).

It measures how much of the grounding gap is perception and how much relational reasoning; it is not
the default. For a view with depth and pose:
1. what the words ask for: the grounder's `understand` when it names a relation, else the task
   templates' parser (`mapnav.tasks.phrasings.parse`: a text parser, no simulator state);
2. for every named category, the learned model's heatmap of "go to the <noun>", lifted onto the view's
   ground grid; the object-surface cells above half its peak (and above OBJECT_MIN_HEAT), grouped
   into connected blobs, are the perceived instances: each gets its category's default footprint,
   set back from the seen face along the line of sight (a flat category, a rug, is its seen cells);
3. the region of the spec in that perceived world, from the start pose = the camera on the floor,
   with `mapnav.tasks.regions.evaluate` (the rules every goal spec is scored with), rasterised on
   the ground grid and scaled by the model's confidence (its instruction heatmap's peak), so refusal
   works as robomap's does; inside the region the lifted instruction heatmap breaks ties.
Where a step cannot be done (no depth, words no parser reads, an along goal: paths are not perceived,
fewer instances than the relation needs) it returns the instruction heatmap lifted, i.e. robomap.
"""

from __future__ import annotations

import math

import numpy as np

from mapnav.grounding import register_grounder
from mapnav.robomap.grounder import RobomapGrounder

OBJECT_MIN_HEAT = 0.2  # an object blob's cells are >= max(this, half the heatmap's peak)


def _perceived_objects(category: str, lifter, heat_ground: np.ndarray) -> list:
    """WorldObjects of `category` perceived in one view (world frame), from its lifted heatmap [rows, cols]."""
    import cv2

    from mapnav.mapping.ground import ground_to_world
    from mapnav.sim.categories import CATEGORIES
    from mapnav.sim.world import WorldObject

    cat = CATEGORIES[category]
    grid = lifter.grid
    geo = lifter.geometry()
    src = np.where(geo.floor_visible if cat.flat else geo.object_hits > 0, heat_ground, 0.0)
    peak = float(src.max())
    if peak < OBJECT_MIN_HEAT:
        return []
    mask = (src >= max(OBJECT_MIN_HEAT, 0.5 * peak)).astype(np.uint8)
    n, labels = cv2.connectedComponents(mask, connectivity=8)
    x, y = np.broadcast_arrays(*grid.centres())
    L, W, H = cat.size
    out = []
    for k in range(1, n):
        ii, jj = np.nonzero(labels == k)
        xy_g = np.stack([x[ii, jj], y[ii, jj]], axis=1)  # [M, 2] ground frame
        c = xy_g.mean(axis=0)
        bearing = math.atan2(c[1], c[0])
        ray = np.array([math.cos(bearing), math.sin(bearing)])
        if cat.flat:  # a rug or lawn: its seen extent
            across = np.array([-ray[1], ray[0]])
            length = float(np.ptp(xy_g @ ray)) + grid.cell_size
            width = float(np.ptp(xy_g @ across)) + grid.cell_size
            centre_g = c
        else:  # the seen face is the near side: the footprint lies behind it along the ray
            length, width = (min(L, W), max(L, W)) if cat.footprint == "box" else (L, W)
            depth = length if cat.footprint == "box" else max(L, W) * cat.solid_scale
            near = float((xy_g @ ray).min())
            centre_g = ray * (near + depth / 2.0) + (c - ray * float(c @ ray))
        centre_w = ground_to_world(centre_g[None], lifter.T_world_ground)[0]
        yaw = bearing + math.atan2(lifter.T_world_ground[1, 0], lifter.T_world_ground[0, 0])
        out.append(WorldObject(id=f"{category}_{k}", category=category,
                               pose=(float(centre_w[0]), float(centre_w[1]), float(yaw)), size=(length, width, H)))
    return out


def compose_ground(lifter, instruction_heat: np.ndarray, spec, object_heat) -> np.ndarray:
    """float32 [rows, cols] on the lifter's grid: the spec's region in the perceived world, or the
    lifted instruction heatmap when it cannot be composed. object_heat(category) -> image heatmap."""
    from mapnav.errors import MapnavError
    from mapnav.geometry import Pose2D
    from mapnav.mapping.ground import rasterise
    from mapnav.sim.world import World
    from mapnav.tasks.spec import ROOM, category_of

    lifted = lifter.lift(instruction_heat)
    conf = float(instruction_heat.max())
    if spec is None or spec.relation == "along" or spec.names_absent():
        return lifted
    objects = []
    for cat in sorted({category_of(n) for n in spec.objects if n != ROOM}):
        if cat is None:
            return lifted
        heat = object_heat(cat)
        objects += _perceived_objects(cat, lifter, lifter.lift(heat))
    grid = lifter.grid
    corners = np.array([[grid.x_min, grid.y_min], [grid.x_min + grid.rows * grid.cell_size, grid.y_min],
                        [grid.x_min, grid.y_min + grid.cols * grid.cell_size],
                        [grid.x_min + grid.rows * grid.cell_size, grid.y_min + grid.cols * grid.cell_size]])
    from mapnav.mapping.ground import ground_to_world
    from mapnav.tasks.regions import evaluate

    cw = ground_to_world(corners, lifter.T_world_ground)
    T = lifter.T_world_ground
    start = Pose2D(float(T[0, 3]), float(T[1, 3]), math.atan2(T[1, 0], T[0, 0]))
    x0, y0 = cw.min(axis=0) - 1.0
    x1, y1 = cw.max(axis=0) + 1.0
    x0, y0, x1, y1 = min(x0, start.x - 1), min(y0, start.y - 1), max(x1, start.x + 1), max(y1, start.y + 1)
    try:
        world = World(name="perceived", kind="indoor", bounds=(x0, y0, x1, y1), objects=objects)
        region = evaluate(spec, world, start)
    except (ValueError, MapnavError):  # a perceived world the rules cannot use: fall back
        return lifted
    if not region.present or region.geometry.is_empty:
        return lifted
    cells = rasterise(region.geometry, T, grid)
    if not cells.any():
        return lifted
    # Inside the region, prefer where the model's own heatmap of the words is high (half the height
    # is the region alone, so an unseen part of it still beats everything outside).
    lift_max = float(lifted.max())
    inside = cells * (0.5 + 0.5 * (lifted / lift_max if lift_max > 0 else 0.0))
    return (inside * (conf / float(inside.max()))).astype(np.float32)  # peak = the model's confidence


@register_grounder("composed")
class ComposedGrounder(RobomapGrounder):
    """RoboMAP's object heatmaps lifted to perceived footprints + the spec's region rules (see module doc)."""

    name = "composed"

    def __init__(self, weights=None, threads: int = 2, text_encoder=None, text_side=None,
                 conditioning: bool = True) -> None:
        super().__init__(weights=weights, threads=threads, text_encoder=text_encoder, text_side=text_side,
                         conditioning=conditioning, ground_stream=False, calibrated=False)

    @property
    def offers_ground(self) -> bool:
        return True

    def ground_from_heatmaps(self, lifter, instruction_heat: np.ndarray, spec, object_heat,
                             confidence: float | None = None, rgb: np.ndarray | None = None) -> np.ndarray:
        """The composed ground heatmap; its height is always the instruction heatmap's peak."""
        return compose_ground(lifter, instruction_heat, spec, object_heat)
