"""Seeded random worlds: `random-indoor` rooms and `random-outdoor` areas, for data and evaluation.

Every layout is valid by construction (rejection sampling with shapely): footprints inside the bounds,
no two footprints closer than `GAP` (so the robot fits between any two objects), the start pose free
with `START_CLEARANCE` to the nearest obstacle, and several objects placed in the start view's wedge.
The same seed always gives the same world (one `random.Random(seed)` drives every choice).
"""

from __future__ import annotations

import math
import random
from typing import Callable

from mapnav.sim.categories import categories_for, get_category
from mapnav.sim.world import ROBOT_RADIUS, PathSpec, Perimeter, Wall, World, WorldObject

GAP = 0.6  # m, minimum clearance between any two footprints (and to walls)
START_CLEARANCE = 0.5  # m between the robot's edge and the nearest obstacle at the start
VIEW_HALF_ANGLE = 0.45  # rad; "in view" placements stay inside the camera's +-35 deg
MIN_OBJECTS = 5
_TRIES = 300

_MUTED_FLOORS = [(0.62, 0.62, 0.6), (0.55, 0.5, 0.45), (0.5, 0.55, 0.58), (0.66, 0.6, 0.52), (0.48, 0.48, 0.5)]
_GRASS = (0.33, 0.5, 0.24)
_ASPHALT = (0.36, 0.36, 0.38)


def _jitter_colour(rng: random.Random, rgb, amount: float = 0.05):
    return tuple(round(min(1.0, max(0.0, c + rng.uniform(-amount, amount))), 3) for c in rgb)


def _jitter_size(rng: random.Random, category: str):
    return tuple(round(d * rng.uniform(0.85, 1.15), 3) for d in get_category(category).size)


class _Layout:
    """Accumulates objects, accepting a candidate only if it keeps the layout valid."""

    def __init__(self, world_box, blocked, start_xy: tuple[float, float]) -> None:
        from shapely.geometry import Point

        self.inner = world_box.buffer(-GAP, join_style="mitre")  # footprints must lie inside
        self.blocked = blocked  # shapely geometry objects keep GAP from (walls; paths for obstacles)
        self.start = Point(*start_xy)
        self.objects: list[WorldObject] = []
        self._footprints = []

    def try_add(self, obj: WorldObject) -> bool:
        fp = obj.footprint()
        if not self.inner.contains(fp):
            return False
        if self.blocked is not None and not self.blocked.is_empty and fp.distance(self.blocked) < GAP:
            return False
        if fp.distance(self.start) < ROBOT_RADIUS + START_CLEARANCE:
            return False
        if any(fp.distance(other) < GAP for other in self._footprints):
            return False
        self.objects.append(obj)
        self._footprints.append(fp)
        return True


def _place(rng, layout: _Layout, category: str, sampler: Callable[[], tuple[float, float]],
           yaw: Callable[[], float] | None = None, colour_amount: float = 0.05) -> bool:
    """Sample positions for one object of `category` until one fits (or give up after _TRIES)."""
    size = _jitter_size(rng, category)
    colour = _jitter_colour(rng, get_category(category).colour, colour_amount)
    for _ in range(_TRIES):
        x, y = sampler()
        th = yaw() if yaw is not None else rng.uniform(-math.pi, math.pi)
        obj = WorldObject(category=category, pose=(round(x, 3), round(y, 3), round(th, 3)), size=size,
                          colour=colour)
        if layout.try_add(obj):
            return True
    return False


def _top_up(rng, layout: _Layout, pool: list[str], sampler, minimum: int) -> None:
    """Add random objects from `pool` until the layout has `minimum` (a few bounded attempts)."""
    for _ in range(4 * minimum):
        if len(layout.objects) >= minimum:
            return
        _place(rng, layout, rng.choice(pool), sampler)


def _in_view(rng, sx, sy, syaw, dmin, dmax):
    def sample() -> tuple[float, float]:
        b = syaw + rng.uniform(-VIEW_HALF_ANGLE, VIEW_HALF_ANGLE)
        d = rng.uniform(dmin, dmax)
        return sx + d * math.cos(b), sy + d * math.sin(b)

    return sample


def _anywhere(rng, bounds):
    x0, y0, x1, y1 = bounds
    return lambda: (rng.uniform(x0, x1), rng.uniform(y0, y1))


def _category_list(rng, pool: list[str], n: int, repeatable: list[str]) -> list[str]:
    """n category names; often (70 %) 2-3 instances of one repeatable category come first."""
    names: list[str] = []
    if rng.random() < 0.7:
        names += [rng.choice(repeatable)] * rng.randint(2, 3)
    while len(names) < n:
        names.append(rng.choice(pool))
    return names


def random_indoor(seed: int) -> World:
    """Random room 6-12 m with perimeter walls, 5-10 indoor objects, sometimes a rug and an interior wall."""
    from shapely.geometry import box
    from shapely.ops import unary_union

    rng = random.Random(f"indoor-{seed}")
    length, width = round(rng.uniform(6, 12), 1), round(rng.uniform(6, 12), 1)
    bounds = (0.0, 0.0, length, width)
    sx, sy, syaw = round(rng.uniform(0.8, 1.4), 2), round(rng.uniform(0.35, 0.65) * width, 2), round(
        rng.uniform(-0.25, 0.25), 3)
    walls: list[Wall] = []
    wall_x = None
    if length >= 8 and rng.random() < 0.35:
        wall_x = round(rng.uniform(0.62, 0.75) * length, 2)
        gap = rng.uniform(1.2, 1.8)
        gy = rng.uniform(1.0 + gap / 2, width - 1.0 - gap / 2)
        walls = [Wall(start=(wall_x, 0.0), end=(wall_x, round(gy - gap / 2, 2))),
                 Wall(start=(wall_x, round(gy + gap / 2, 2)), end=(wall_x, width))]
    blocked = unary_union([w.footprint() for w in walls]) if walls else None
    layout = _Layout(box(*bounds), blocked, (sx, sy))
    reach = (wall_x - 1.0 - sx) if wall_x is not None else length - 1.0 - sx
    view = _in_view(rng, sx, sy, syaw, 1.8, max(2.5, min(7.5, reach)))
    pool = [c.name for c in categories_for("indoor") if not c.flat and c.name != "door"]
    repeatable = ["sweeper", "chair", "box", "plant", "trash_can", "table"]
    n = rng.randint(5, 10)
    anywhere = _anywhere(rng, bounds)
    for i, cat in enumerate(_category_list(rng, pool, n, repeatable)):
        in_view = i < 4 or rng.random() < 0.5
        if not (in_view and _place(rng, layout, cat, view)):
            _place(rng, layout, cat, anywhere)
    _top_up(rng, layout, pool, anywhere, MIN_OBJECTS)
    if rng.random() < 0.4:
        _place(rng, layout, "rug", _anywhere(rng, bounds), colour_amount=0.1)
    if rng.random() < 0.25:  # a door set against the far wall, facing the robot
        _place(rng, layout, "door", lambda: (length - GAP - 0.1, rng.uniform(1.5, width - 1.5)),
               yaw=lambda: 0.0)
    floor = _jitter_colour(rng, rng.choice(_MUTED_FLOORS), 0.03)
    return World(
        name=f"random-indoor-{seed}", kind="indoor",
        description=f"random room {length} x {width} m, {len(layout.objects)} objects (seed {seed})",
        bounds=bounds, floor_colour=floor, perimeter=Perimeter(), walls=walls,
        objects=layout.objects, start=(sx, sy, syaw),
    )


def _curved_path(rng, sx, sy, bounds) -> PathSpec:
    """A smooth sine-like polyline starting just behind the start and running ahead, inside the bounds."""
    x0, y0, x1, y1 = bounds
    width = round(rng.uniform(1.0, 2.0), 2)
    amp, period, phase = rng.uniform(2.0, 5.0), rng.uniform(14.0, 28.0), rng.uniform(0, 2 * math.pi)
    end = x1 - 3.0
    pts = []
    n = 14
    for k in range(n + 1):
        x = sx - 1.0 + (end - sx + 1.0) * k / n
        y = sy + amp * (math.sin(2 * math.pi * (x - sx) / period + phase) - math.sin(phase))
        y = min(y1 - 2.0, max(y0 + 2.0, y))
        pts.append((round(x, 3), round(y, 3)))
    return PathSpec(id="main", points=pts, width=width, colour=(0.62, 0.56, 0.44))


def random_outdoor(seed: int) -> World:
    """Random outdoor area 20-40 m: grass or asphalt, usually a curved path, lawns, trees, benches, cones, far objects."""
    from shapely.geometry import box

    rng = random.Random(f"outdoor-{seed}")
    length, width = round(rng.uniform(20, 40), 1), round(rng.uniform(20, 40), 1)
    bounds = (-3.0, round(-width / 2, 2), round(length - 3.0, 2), round(width / 2, 2))
    sx, sy, syaw = 0.0, round(rng.uniform(-2, 2), 2), round(rng.uniform(-0.2, 0.2), 3)
    grass = rng.random() < 0.6
    ground = _jitter_colour(rng, _GRASS if grass else _ASPHALT, 0.03)
    paths = [_curved_path(rng, sx, sy, bounds)] if rng.random() < 0.8 else []
    path_area = paths[0].line().buffer(paths[0].width / 2) if paths else None
    layout = _Layout(box(*bounds), path_area, (sx, sy))
    pool = ["tree", "bench", "cone", "lamp_post", "hydrant", "trash_can", "tree", "bench", "cone", "box", "table"]
    repeatable = ["cone", "bench", "tree", "lamp_post", "trash_can"]
    near = _in_view(rng, sx, sy, syaw, 3.0, 9.0)
    far = _in_view(rng, sx, sy, syaw, 10.0, 25.0)
    n = rng.randint(6, 12)
    anywhere = _anywhere(rng, bounds)
    for i, cat in enumerate(_category_list(rng, pool, n, repeatable)):
        if i < 3:
            sampler = near
        elif i < 5:
            sampler = far  # "the cone in the distance": a couple of objects 10-25 m out
        else:
            sampler = rng.choice([near, far, anywhere])
        if not _place(rng, layout, cat, sampler):
            _place(rng, layout, cat, anywhere)
    _top_up(rng, layout, pool, anywhere, MIN_OBJECTS)
    for _ in range(rng.randint(0, 2) if grass else rng.randint(0, 1)):
        _place(rng, layout, "lawn", rng.choice([near, _anywhere(rng, bounds)]), colour_amount=0.06)
    return World(
        name=f"random-outdoor-{seed}", kind="outdoor",
        description=f"random {'park' if grass else 'lot'} {length} x {width} m, {len(layout.objects)} objects"
                    f"{', curved path' if paths else ''} (seed {seed})",
        bounds=bounds, floor_colour=ground, paths=paths, objects=layout.objects, start=(sx, sy, syaw),
    )


GENERATORS: dict[str, Callable[[int], World]] = {
    "random-indoor": random_indoor,
    "random-outdoor": random_outdoor,
}
