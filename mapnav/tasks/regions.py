"""Goal spec -> ground-truth region: where the robot's centre may stop for the goal to count as reached.

Every region is a shapely geometry in world metres, intersected with `world.free_space` (inside the
bounds, clear of obstacles inflated by ROBOT_RADIUS), so a region is the set of collision-free centre
positions that satisfy the spec. Semantics, per relation (distances from footprint boundaries):

- at X:          within AT_DISTANCE (0.6 m) of X's footprint (a flat X, e.g. a rug, includes itself).
- near X:        within NEAR_DISTANCE (1.5 m) of X's footprint.
- between A, B:  convex hull of both footprints minus both footprints, clipped to a band around the
                 centre segment (centroid to centroid) as wide as the narrower object measured across
                 that segment. [cat, cat] means two distinct instances; with several candidate pairs
                 the pair whose footprints are nearest each other (ties: midpoint nearest the start)
                 among those whose free strip holds the robot (>= MIN_BETWEEN_AREA), i.e. the tightest
                 usable gap, which is what "the gap between the sweepers" names.
- left_of / right_of / in_front_of / behind X (egocentric): a box beside X on that side, SIDE_NEAR to
                 SIDE_FAR (0.3-1.5 m) from its footprint, as long as X's extent on that side. Sides
                 come from the viewing direction d = start -> X's centre: in front = the face towards
                 the viewer (-d), behind = +d, left = d rotated +90 deg (the viewer's left), right = -left.
- nearest / farthest C: the `at` region of the instance of C whose centre is nearest / farthest from
                 the start position.
- along P:       a disc of ALONG_RADIUS (0.6 m) around the point `distance` m along P beyond the start's
                 projection onto P, clipped to P's corridor (width). "Ahead" is the path direction
                 closest to the start heading; the point is clamped to the path's ends; distance None
                 means the far end. "path" = the path nearest the start.
- free_space_in A: A's footprint (a flat category's instances, or "room" = the whole world) minus
                 inflated obstacles.

For a category with several instances, at/near/side relations take the union over instances (any
of them satisfies the words). `present=False` (empty geometry, a reason) when the spec names nothing
in this world: an absent noun, a category with no instance, a `between` with too few instances, a
world without paths. The geometry may be empty while `present` stays True (e.g. the gap is narrower
than the robot): the objects exist, the goal is just unreachable; the reason says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations
from typing import Any, Callable

import numpy as np

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.sim.categories import CATEGORIES
from mapnav.sim.world import World, WorldObject
from mapnav.tasks.spec import ABSENT_NAMES, ANY_PATH, RELATIONS, ROOM, GoalSpec

AT_DISTANCE = 0.6  # m from the footprint boundary
NEAR_DISTANCE = 1.5
SIDE_NEAR, SIDE_FAR = 0.3, 1.5  # m from the footprint, for left/right/front/behind
ALONG_RADIUS = 0.6
MIN_BETWEEN_AREA = 0.05  # m^2 of free strip for a pair of instances to count as a usable gap


@dataclass(frozen=True)
class Region:
    """A goal region in world metres (robot-centre positions), and whether its objects exist."""

    geometry: Any  # shapely geometry, world metres
    present: bool  # False: the spec names nothing present (a refusal is expected); geometry empty
    reason: str
    anchors: tuple[str, ...] = ()  # object ids whose pixels also count as on target (at/near/nearest/farthest)
    objects: tuple[str, ...] = ()  # object / path ids the region was built from (all relations)
    target_xy: tuple[float, float] | None = None  # representative point (world metres), for distances

    @property
    def empty(self) -> bool:
        return self.geometry.is_empty

    def contains(self, x: float, y: float) -> bool:
        from shapely.geometry import Point

        return bool(self.geometry.covers(Point(x, y)))

    def distance_to(self, x: float, y: float) -> float:
        """Metres from (x, y) to the region (0 inside); inf for an empty region."""
        from shapely.geometry import Point

        return math.inf if self.geometry.is_empty else float(self.geometry.distance(Point(x, y)))


def _empty():
    from shapely.geometry import Polygon

    return Polygon()


def _absent(reason: str) -> Region:
    return Region(_empty(), present=False, reason=reason)


def _readable(name: str) -> str:
    return name.replace("_", " ")


class _Missing(Exception):
    """A spec object is not in this world: evaluate() turns it into present=False."""


def _instances(world: World, name: str) -> list[WorldObject]:
    """The world objects a name refers to (category -> all instances, instance id -> itself)."""
    if name in ABSENT_NAMES:
        raise _Missing(f"no {_readable(name)} in this world")
    if name in CATEGORIES:
        found = world.objects_of(name)
        if not found:
            raise _Missing(f"no {CATEGORIES[name].noun} in world {world.name!r}")
        return found
    return [world.object(name)]  # an instance id that is not there is a bad episode: MapnavError


def _finish(world: World, geometry, start: Pose2D, *, objects: tuple[str, ...], anchors: tuple[str, ...] = (),
            what: str) -> Region:
    """Clip to free space, pick the representative point, word the reason."""
    from shapely.geometry import Point

    geometry = geometry.intersection(world.free_space)
    if geometry.is_empty:
        return Region(geometry, True, f"{what}: exists, but no collision-free position satisfies it",
                      anchors, objects, None)
    parts = list(getattr(geometry, "geoms", [geometry]))
    sp = Point(start.x, start.y)
    nearest = min((g for g in parts if g.area > 0 or g.length > 0), key=lambda g: g.distance(sp), default=geometry)
    p = nearest.representative_point() if not nearest.centroid.within(nearest) else nearest.centroid
    return Region(geometry, True, what, anchors, objects, (float(p.x), float(p.y)))


# ---- evaluators: (spec, world, start) -> Region -------------------------------------------------


def _ring(distance: float) -> Callable[[GoalSpec, World, Pose2D], Region]:
    def evaluate_ring(spec: GoalSpec, world: World, start: Pose2D) -> Region:
        from shapely.ops import unary_union

        objs = _instances(world, spec.objects[0])
        geom = unary_union([o.footprint().buffer(distance, quad_segs=16) for o in objs])
        ids = tuple(o.id for o in objs)
        return _finish(world, geom, start, objects=ids, anchors=ids,
                       what=f"{spec.relation} {_readable(spec.objects[0])} ({', '.join(ids)})")

    return evaluate_ring


def _candidate_pairs(world: World, a: str, b: str, start: Pose2D) -> list[tuple[WorldObject, WorldObject]]:
    """Distinct (A, B) instance pairs, tightest gap first (ties: midpoint nearest the start)."""
    from shapely.geometry import Point

    A, B = _instances(world, a), _instances(world, b)
    pairs = list(combinations(A, 2)) if a == b else [(p, q) for p in A for q in B if p.id != q.id]
    if not pairs:
        raise _Missing(f"'between' needs two distinct objects; world {world.name!r} has "
                       f"{len(A)} {_readable(a)}" + ("" if a == b else f" and {len(B)} {_readable(b)}"))
    sp = Point(start.x, start.y)

    def key(pq):
        p, q = pq
        mid = Point((p.xy[0] + q.xy[0]) / 2, (p.xy[1] + q.xy[1]) / 2)
        return (round(p.footprint().distance(q.footprint()), 6), round(mid.distance(sp), 6), p.id, q.id)

    return sorted(pairs, key=key)


def _extent_across(poly, origin: np.ndarray, axis: np.ndarray) -> float:
    """Width of `poly` measured along unit `axis` (world metres)."""
    s = (np.asarray(poly.exterior.coords) - origin) @ axis
    return float(s.max() - s.min())


def _strip_between(p: WorldObject, q: WorldObject):
    """Convex hull of both footprints minus both, clipped to a band as wide as the narrower object."""
    return strip_between(p.footprint(), q.footprint())


def strip_between(fa, fb):
    """The `between` rule on two footprint polygons (world metres): their convex hull minus both,
    clipped to a band around the centroid segment as wide as the narrower one across it. Shared by
    the goal specs and the navigator's perceived footprints, so both mean the same gap."""
    from shapely.geometry import LineString

    ca, cb = np.array(fa.centroid.coords[0]), np.array(fb.centroid.coords[0])
    seg = cb - ca
    if np.linalg.norm(seg) < 1e-9:
        return _empty()
    normal = np.array([-seg[1], seg[0]]) / np.linalg.norm(seg)
    half = min(_extent_across(fa, ca, normal), _extent_across(fb, ca, normal)) / 2.0
    band = LineString([ca, cb]).buffer(half, cap_style="flat")
    return fa.union(fb).convex_hull.intersection(band).difference(fa).difference(fb)


def evaluate_between(spec: GoalSpec, world: World, start: Pose2D) -> Region:
    """The tightest gap that still holds the robot (free area >= MIN_BETWEEN_AREA); if none does,
    the tightest gap (empty geometry, present=True: the objects exist but the gap is blocked)."""
    pairs = _candidate_pairs(world, spec.objects[0], spec.objects[1], start)
    chosen = pairs[0]
    for p, q in pairs:
        if _strip_between(p, q).intersection(world.free_space).area >= MIN_BETWEEN_AREA:
            chosen = (p, q)
            break
    p, q = chosen
    return _finish(world, _strip_between(p, q), start, objects=(p.id, q.id), what=f"between {p.id} and {q.id}")


def side_box(fp, start: Pose2D, side: str):
    """The side rule on one footprint polygon (world metres), seen from `start`: the box beside it on
    that side, SIDE_NEAR to SIDE_FAR from it, as long as its extent on that side. Shared by the goal
    specs and the navigator's perceived footprints."""
    from shapely.geometry import Polygon

    c = np.array(fp.centroid.coords[0])
    d = c - start.xy  # viewing direction; the start heading if the start is at the centre
    n = float(np.linalg.norm(d))
    d = d / n if n > 1e-9 else np.array([math.cos(start.yaw), math.sin(start.yaw)])
    left = np.array([-d[1], d[0]])  # viewer's left
    xy = np.asarray(fp.exterior.coords) - c
    s, t = xy @ d, xy @ left  # footprint extent along the view and across it
    s0, s1, t0, t1 = s.min(), s.max(), t.min(), t.max()
    box_st = {  # (along-view range, across range) of the side box, relative to the centre
        "in_front_of": ((s0 - SIDE_FAR, s0), (t0, t1)),
        "behind": ((s1, s1 + SIDE_FAR), (t0, t1)),
        "left_of": ((s0, s1), (t1, t1 + SIDE_FAR)),
        "right_of": ((s0, s1), (t0 - SIDE_FAR, t0)),
    }[side]
    (a0, a1), (b0, b1) = box_st
    corners = [c + a * d + b * left for a, b in [(a0, b0), (a1, b0), (a1, b1), (a0, b1)]]
    shell = fp.buffer(SIDE_FAR, quad_segs=16).difference(fp.buffer(SIDE_NEAR, quad_segs=16))
    return Polygon(corners).intersection(shell)


def _side(side: str) -> Callable[[GoalSpec, World, Pose2D], Region]:
    """left_of / right_of / in_front_of / behind, egocentric from the start position."""

    def evaluate_side(spec: GoalSpec, world: World, start: Pose2D) -> Region:
        from shapely.ops import unary_union

        objs = _instances(world, spec.objects[0])
        pieces = [side_box(o.footprint(), start, side) for o in objs]
        ids = tuple(o.id for o in objs)
        seen = f"seen from ({start.x:.2f}, {start.y:.2f})"
        return _finish(world, unary_union(pieces), start, objects=ids,
                       what=f"{side} {_readable(spec.objects[0])} ({', '.join(ids)}) {seen}")

    return evaluate_side


def _extreme(pick: Callable) -> Callable[[GoalSpec, World, Pose2D], Region]:
    def evaluate_extreme(spec: GoalSpec, world: World, start: Pose2D) -> Region:
        objs = _instances(world, spec.objects[0])
        o = pick(objs, key=lambda o: (math.hypot(o.xy[0] - start.x, o.xy[1] - start.y), o.id))
        geom = o.footprint().buffer(AT_DISTANCE, quad_segs=16)
        return _finish(world, geom, start, objects=(o.id,), anchors=(o.id,),
                       what=f"{spec.relation} {_readable(spec.objects[0])}: {o.id}")

    return evaluate_extreme


def _path(world: World, name: str, start: Pose2D):
    from shapely.geometry import Point

    if name in ABSENT_NAMES:
        raise _Missing(f"no {_readable(name)} in this world")
    if not world.paths:
        raise _Missing(f"world {world.name!r} has no path")
    if name == ANY_PATH:
        sp = Point(start.x, start.y)
        return min(world.paths, key=lambda p: (p.line().distance(sp), p.id))
    for p in world.paths:
        if p.id == name:
            return p
    raise MapnavError(f"world {world.name!r} has no path {name!r}; its paths: {', '.join(p.id for p in world.paths)}")


def evaluate_along(spec: GoalSpec, world: World, start: Pose2D) -> Region:
    from shapely.geometry import Point

    path = _path(world, spec.objects[0], start)
    line = path.line()
    s0 = float(line.project(Point(start.x, start.y)))
    eps = min(0.05, line.length / 2)
    a = line.interpolate(max(s0 - eps, 0.0))
    b = line.interpolate(min(s0 + eps, line.length))
    tangent = np.array([b.x - a.x, b.y - a.y])
    forward = float(tangent @ np.array([math.cos(start.yaw), math.sin(start.yaw)])) >= 0.0
    if spec.distance is None:
        s = line.length if forward else 0.0
    else:
        s = min(max(s0 + (spec.distance if forward else -spec.distance), 0.0), line.length)
    p = line.interpolate(s)
    geom = p.buffer(ALONG_RADIUS, quad_segs=16).intersection(line.buffer(path.width / 2.0, quad_segs=16))
    how = "to its end" if spec.distance is None else f"{spec.distance:g} m"
    return _finish(world, geom, start, objects=(path.id,),
                   what=f"along {path.id} {how} ({'forward' if forward else 'backward'}) from s={s0:.2f} to s={s:.2f}")


def evaluate_free_space_in(spec: GoalSpec, world: World, start: Pose2D) -> Region:
    from shapely.geometry import box
    from shapely.ops import unary_union

    name = spec.objects[0]
    if name == ROOM:
        return _finish(world, box(*world.bounds), start, objects=(), what="free space in the room")
    objs = _instances(world, name)
    ids = tuple(o.id for o in objs)
    return _finish(world, unary_union([o.footprint() for o in objs]), start, objects=ids,
                   what=f"free space in {_readable(name)} ({', '.join(ids)})")


EVALUATORS: dict[str, Callable[[GoalSpec, World, Pose2D], Region]] = {
    "at": _ring(AT_DISTANCE),
    "near": _ring(NEAR_DISTANCE),
    "between": evaluate_between,
    "left_of": _side("left_of"),
    "right_of": _side("right_of"),
    "in_front_of": _side("in_front_of"),
    "behind": _side("behind"),
    "nearest": _extreme(min),
    "farthest": _extreme(max),
    "along": evaluate_along,
    "free_space_in": evaluate_free_space_in,
}
assert set(EVALUATORS) == set(RELATIONS), "every relation needs an evaluator"


def evaluate(spec: GoalSpec, world: World, start: Pose2D) -> Region:
    """The ground-truth region of `spec` in `world`, seen from the start pose (egocentric relations)."""
    try:
        fn = EVALUATORS[spec.relation]
    except KeyError:
        raise MapnavError(f"unknown relation {spec.relation!r}; valid relations: {', '.join(EVALUATORS)}") from None
    try:
        return fn(spec, world, start)
    except _Missing as missing:
        return _absent(str(missing))
