"""Build a `World` into a PyBullet client: ground, walls, paths and one body per object.

Each object is ONE multi-body (a static base plus fixed visual-only links), so a segmentation pixel's
body id names the object. Its collision shape is its footprint extruded to its height (a box or a
cylinder); flat categories (rug, lawn) have none, so the robot drives over them. Its visual is a few
primitives per category (`PARTS`), chosen so categories look distinct from the robot's camera; the
object's colour paints its main part.

Paths are flat ribbons (one non-colliding triangle-strip mesh per path) just above the ground.

Object-local frame: origin on the ground at the object's centre, x along its length, y along its width.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Literal

import numpy as np

from mapnav.sim.world import World, WorldObject

RGB = tuple[float, float, float]
FLOOR = "floor"
WALL = "wall"
PATH_PREFIX = "path_"
_PATH_Z = 0.003  # height of the flat path ribbon above the ground (under any rug or lawn top)


@dataclass(frozen=True)
class Part:
    """One visual primitive: `dims` = half extents (box), (radius, length) (cyl, along z), (radius,) (sphere)."""

    shape: Literal["box", "cyl", "sphere"]
    dims: tuple[float, ...]
    xyz: tuple[float, float, float]  # centre in the object-local frame
    rgb: RGB
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass
class Scene:
    """What was built: body ids by object id, names by body id, and which bodies are obstacles."""

    object_bodies: dict[str, int]
    body_names: dict[int, str]  # body id -> object id / "wall" / "floor" / "path_<id>"
    obstacle_ids: frozenset[int]  # walls and non-flat objects (not floor, paths, rugs, lawns)
    floor_id: int
    wall_ids: list[int] = field(default_factory=list)
    path_ids: dict[str, int] = field(default_factory=dict)
    build_ms: float = 0.0


def _shade(rgb: RGB, k: float) -> RGB:
    """Darker (k < 1) or lighter (k > 1) version of a colour."""
    if k <= 1.0:
        return tuple(c * k for c in rgb)  # type: ignore[return-value]
    return tuple(c + (1.0 - c) * (k - 1.0) for c in rgb)  # type: ignore[return-value]


def _box(l: float, w: float, h: float, x: float, y: float, z: float, rgb: RGB) -> Part:
    """A box of full size (l, w, h) centred at (x, y, z)."""
    return Part("box", (l / 2, w / 2, h / 2), (x, y, z), rgb)


def _cyl(r: float, h: float, x: float, y: float, z: float, rgb: RGB,
         rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Part:
    return Part("cyl", (r, h), (x, y, z), rgb, rpy)


def _legs(l: float, w: float, top: float, t: float, rgb: RGB) -> list[Part]:
    """Four square legs of thickness t from the ground to `top`, inset at the corners."""
    dx, dy = l / 2 - t, w / 2 - t
    return [_box(t, t, top, sx * dx, sy * dy, top / 2, rgb) for sx in (-1, 1) for sy in (-1, 1)]


DARK: RGB = (0.12, 0.12, 0.13)
WOOD: RGB = (0.45, 0.3, 0.16)
_AXIS_Y = (math.pi / 2, 0.0, 0.0)  # rotates a z-axis cylinder onto the y axis


def _sweeper(l, w, h, c):
    body_h = 0.72 * h
    return [
        _box(l, w, body_h, 0, 0, body_h / 2, c),
        _box(0.55 * l, 0.85 * w, h - body_h, -0.12 * l, 0, body_h + (h - body_h) / 2, DARK),  # seat/top
        _cyl(0.1 * h, 0.95 * w, 0.42 * l, 0, 0.1 * h, (0.2, 0.2, 0.22), _AXIS_Y),  # brush roller
        _box(0.06, 0.5 * w, 0.35 * h, 0.3 * l, 0, body_h + 0.1 * h, DARK),  # steering column
    ]


def _chair(l, w, h, c):
    seat = 0.5 * h
    return [
        _box(l, w, 0.07, 0, 0, seat, c),
        _box(0.07, w, h - seat, -l / 2 + 0.035, 0, seat + (h - seat) / 2, c),  # back at -x
        *_legs(l, w, seat - 0.035, 0.05, _shade(c, 0.45)),
    ]


def _table(l, w, h, c):
    return [_box(l, w, 0.06, 0, 0, h - 0.03, c), *_legs(l, w, h - 0.06, 0.07, _shade(c, 0.6))]


def _sofa(l, w, h, c):
    base_h = 0.5 * h
    arm = 0.15 * l
    return [
        _box(l, w, base_h, 0, 0, base_h / 2, c),
        _box(l, 0.25 * w, h, 0, -w / 2 + 0.125 * w, h / 2, _shade(c, 0.8)),  # back at -y
        _box(arm, w, 0.75 * h, -l / 2 + arm / 2, 0, 0.375 * h, _shade(c, 0.7)),
        _box(arm, w, 0.75 * h, l / 2 - arm / 2, 0, 0.375 * h, _shade(c, 0.7)),
        _box(l - 2 * arm, 0.7 * w, 0.08, 0, 0.1 * w, base_h + 0.04, _shade(c, 1.25)),  # cushion
    ]


def _plant(l, w, h, c):
    r = max(l, w) / 2
    pot_h = 0.35 * h
    return [
        Part("sphere", (r,), (0, 0, max(pot_h + 0.6 * r, h - r)), c),
        _cyl(0.6 * r, pot_h, 0, 0, pot_h / 2, (0.7, 0.35, 0.2)),  # terracotta pot
    ]


def _shelf(l, w, h, c):
    t = 0.04
    board = _shade(c, 0.7)
    parts = [
        _box(t, w, h, -l / 2 + t / 2, 0, h / 2, c),
        _box(t, w, h, l / 2 - t / 2, 0, h / 2, c),
        _box(l, 0.02, h, 0, -w / 2 + 0.01, h / 2, _shade(c, 0.85)),  # back panel
    ]
    for k in range(5):
        z = 0.03 + k * (h - 0.06) / 4
        parts.append(_box(l - 2 * t, w, 0.03, 0, 0, z, board))
    # a few "books" so it reads as a bookshelf
    for k, col in enumerate([(0.6, 0.15, 0.15), (0.15, 0.3, 0.6), (0.2, 0.5, 0.2)]):
        z = 0.045 + (k + 1) * (h - 0.06) / 4
        parts.append(_box(0.25 * l, 0.7 * w, 0.18 * h / 1.6, (k - 1) * 0.28 * l, 0, z + 0.09 * h / 1.6, col))
    return parts


def _box_obj(l, w, h, c):
    return [_box(l, w, h, 0, 0, h / 2, c), _box(l * 1.002, 0.12 * w, h * 1.004, 0, 0, h / 2, _shade(c, 1.35))]


def _trash_can(l, w, h, c):
    r = max(l, w) / 2
    return [
        _cyl(0.92 * r, 0.9 * h, 0, 0, 0.45 * h, c),
        _cyl(r, 0.1 * h, 0, 0, 0.95 * h, _shade(c, 0.55)),  # lid
        _box(0.5 * r, 0.08, 0.05, 0, 0, h + 0.025, DARK),  # handle
    ]


def _door(l, w, h, c):
    knob = (0.85, 0.7, 0.2)
    return [
        _box(l, w, h, 0, 0, h / 2, c),
        _box(l * 1.05, 0.06, h, 0, -w / 2 - 0.03, h / 2, (0.9, 0.9, 0.88)),  # frame sides
        _box(l * 1.05, 0.06, h, 0, w / 2 + 0.03, h / 2, (0.9, 0.9, 0.88)),
        Part("sphere", (0.045,), (l / 2 + 0.04, 0.35 * w, 0.48 * h), knob),
        Part("sphere", (0.045,), (-l / 2 - 0.04, 0.35 * w, 0.48 * h), knob),
    ]


def _bench(l, w, h, c):
    seat = 0.8 * h
    slat_w = 0.26 * w
    parts = [_box(l, slat_w, 0.04, 0, (k - 1) * 0.34 * w, seat, c) for k in range(3)]
    parts.append(_box(l, slat_w, 0.12, 0, -w / 2 + slat_w / 2, h + 0.1, c))  # backrest slat
    for sx in (-1, 1):
        parts.append(_box(0.06, 0.9 * w, seat - 0.02, sx * (l / 2 - 0.12), 0, (seat - 0.02) / 2, DARK))
        parts.append(_box(0.05, 0.05, 0.3, sx * (l / 2 - 0.12), -w / 2 + slat_w / 2, seat + 0.15, DARK))
    return parts


def _tree(l, w, h, c):
    r = max(l, w) / 2
    trunk_h = 0.55 * h
    return [
        Part("sphere", (r,), (0, 0, h - r), c),
        _cyl(0.12 * r + 0.05, trunk_h, 0, 0, trunk_h / 2, (0.4, 0.26, 0.13)),
        Part("sphere", (0.7 * r,), (0.3 * r, 0.2 * r, h - 1.5 * r), _shade(c, 0.8)),
    ]


def _cone(l, w, h, c):
    r = max(l, w) / 2
    seg = (h - 0.03) / 5
    parts = [_cyl(r * (0.8 - 0.13 * k), seg, 0, 0, 0.03 + seg * (k + 0.5), (0.97, 0.97, 0.95) if k == 2 else c)
             for k in range(5)]
    parts.insert(1, _box(2 * r, 2 * r, 0.03, 0, 0, 0.015, _shade(c, 0.5)))  # square base
    return parts


def _lamp_post(l, w, h, c):
    return [
        _cyl(0.06, 0.92 * h, 0, 0, 0.46 * h, c),
        _cyl(max(l, w) / 2, 0.25, 0, 0, 0.125, _shade(c, 1.4)),  # footing
        _box(0.5, 0.08, 0.06, 0.2, 0, 0.92 * h, c),  # arm
        Part("sphere", (0.16,), (0.42, 0, 0.9 * h), (1.0, 0.95, 0.7)),  # lamp
    ]


def _hydrant(l, w, h, c):
    r = max(l, w) / 2
    body_h = 0.7 * h
    return [
        _cyl(0.6 * r, body_h, 0, 0, body_h / 2, c),
        Part("sphere", (0.62 * r,), (0, 0, body_h), _shade(c, 0.8)),  # cap dome
        _cyl(0.2 * r, 2 * r, 0, 0, 0.55 * h, _shade(c, 0.7), _AXIS_Y),  # side nozzles
        _cyl(0.25 * r, 0.1 * h, 0, 0, body_h + 0.62 * r, (0.8, 0.75, 0.2)),  # top nut
        _cyl(r, 0.06, 0, 0, 0.03, (0.55, 0.55, 0.55)),  # base plate
    ]


def _rug(l, w, h, c):
    return [_box(l, w, h, 0, 0, h / 2, c), _box(0.75 * l, 0.65 * w, h, 0, 0, h / 2 + 0.001, _shade(c, 1.35))]


def _lawn(l, w, h, c):
    return [_box(l, w, h, 0, 0, h / 2, c)]


PARTS: dict[str, Callable[[float, float, float, RGB], list[Part]]] = {
    "sweeper": _sweeper, "chair": _chair, "table": _table, "sofa": _sofa, "plant": _plant,
    "shelf": _shelf, "box": _box_obj, "trash_can": _trash_can, "door": _door, "bench": _bench,
    "tree": _tree, "cone": _cone, "lamp_post": _lamp_post, "hydrant": _hydrant, "rug": _rug,
    "lawn": _lawn,
}


def object_parts(obj: WorldObject) -> list[Part]:
    """The visual primitives of one object, first part painted with its main colour."""
    l, w, h = obj.dims
    return PARTS[obj.category](l, w, h, obj.rgb)


# ---- PyBullet bodies ---------------------------------------------------------------------------


def _visual(p, part: Part, cid: int, frame_xyz=(0.0, 0.0, 0.0), frame_quat=(0, 0, 0, 1)) -> int:
    rgba = [*part.rgb, 1.0]
    kw = dict(rgbaColor=rgba, visualFramePosition=frame_xyz, visualFrameOrientation=frame_quat,
              physicsClientId=cid)
    if part.shape == "box":
        return p.createVisualShape(p.GEOM_BOX, halfExtents=part.dims, **kw)
    if part.shape == "cyl":
        return p.createVisualShape(p.GEOM_CYLINDER, radius=part.dims[0], length=part.dims[1], **kw)
    return p.createVisualShape(p.GEOM_SPHERE, radius=part.dims[0], **kw)


def _multibody(p, cid: int, parts: list[Part], xyz, yaw: float, collision: int = -1) -> int:
    """One static body: parts[0] on the base (with `collision`), the rest as fixed visual-only links."""
    base = parts[0]
    base_vis = _visual(p, base, cid, base.xyz, p.getQuaternionFromEuler(base.rpy))
    rest = parts[1:]
    n = len(rest)
    return p.createMultiBody(
        baseMass=0.0, baseCollisionShapeIndex=collision, baseVisualShapeIndex=base_vis,
        basePosition=xyz, baseOrientation=p.getQuaternionFromEuler((0, 0, yaw)),
        linkMasses=[0.0] * n, linkCollisionShapeIndices=[-1] * n,
        linkVisualShapeIndices=[_visual(p, q, cid) for q in rest],
        linkPositions=[q.xyz for q in rest],
        linkOrientations=[p.getQuaternionFromEuler(q.rpy) for q in rest],
        linkInertialFramePositions=[(0, 0, 0)] * n, linkInertialFrameOrientations=[(0, 0, 0, 1)] * n,
        linkParentIndices=[0] * n, linkJointTypes=[p.JOINT_FIXED] * n, linkJointAxis=[(0, 0, 1)] * n,
        physicsClientId=cid,
    )


def _object_collision(p, cid: int, obj: WorldObject) -> int:
    from mapnav.sim.categories import get_category

    if obj.flat:
        return -1
    l, w, h = obj.dims
    frame = (0.0, 0.0, h / 2)
    category = get_category(obj.category)
    if category.footprint == "circle":
        return p.createCollisionShape(p.GEOM_CYLINDER, radius=category.solid_scale * max(l, w) / 2, height=h,
                                      collisionFramePosition=frame, physicsClientId=cid)
    return p.createCollisionShape(p.GEOM_BOX, halfExtents=(l / 2, w / 2, h / 2),
                                  collisionFramePosition=frame, physicsClientId=cid)


def _ground(p, cid: int, world: World) -> int:
    """An infinite collision plane with a coloured slab as its visual (larger outdoors, to the horizon)."""
    x0, y0, x1, y1 = world.bounds
    margin = 1.0 if world.kind == "indoor" else 45.0
    half = ((x1 - x0) / 2 + margin, (y1 - y0) / 2 + margin, 0.01)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[*world.floor_colour, 1.0],
                              visualFramePosition=((x0 + x1) / 2, (y0 + y1) / 2, -0.01), physicsClientId=cid)
    col = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
    return p.createMultiBody(0.0, col, vis, physicsClientId=cid)


def path_strip(points: list[tuple[float, float]], width: float) -> tuple[np.ndarray, np.ndarray]:
    """A path's ground ribbon: (left_xy [N, 2], right_xy [N, 2]) with mitred joints so bends stay full width.

    Why a mesh: boxes per segment leave wedges at bends, and TinyRenderer shades cylinder "discs"
    darker than boxes, so the joints showed as dark blobs. One triangle strip is continuous and flat.
    """
    pts = np.asarray(points, dtype=np.float64)  # [N, 2]
    seg = np.diff(pts, axis=0)
    seg /= np.maximum(np.linalg.norm(seg, axis=1, keepdims=True), 1e-9)  # [N-1, 2] unit directions
    tangent = np.vstack([seg[:1], seg[:-1] + seg[1:], seg[-1:]])  # bisectors at the joints
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-9)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)  # [N, 2], to the left
    dirs = np.vstack([seg[:1], seg])  # the incoming segment at each point
    scale = 1.0 / np.clip(np.abs(np.sum(normal * np.stack([-dirs[:, 1], dirs[:, 0]], 1), axis=1)), 0.5, 1.0)
    offset = normal * (width / 2) * scale[:, None]
    return pts + offset, pts - offset


def _path_body(p, cid: int, path) -> int:
    left, right = path_strip(path.points, path.width)
    vertices = [[float(x), float(y), _PATH_Z] for lr in zip(left, right) for x, y in lr]  # 2N
    indices = []
    for k in range(len(left) - 1):
        a, b, c, d = 2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3
        indices += [a, b, c, b, d, c]
    vis = p.createVisualShape(p.GEOM_MESH, vertices=vertices, indices=indices, normals=[[0, 0, 1]] * len(vertices),
                              rgbaColor=[*path.colour, 1.0], physicsClientId=cid)
    return p.createMultiBody(0.0, -1, vis, physicsClientId=cid)


def build_world(world: World, client_id: int) -> Scene:
    """Create every body of `world` in the client; returns the `Scene` index of what was built."""
    from mapnav.sim.bullet import pybullet
    p = pybullet()

    t0 = time.perf_counter()
    cid = client_id
    floor = _ground(p, cid, world)
    names: dict[int, str] = {floor: FLOOR}
    obstacles: set[int] = set()
    walls: list[int] = []
    for wall in world.all_walls():
        (ax, ay), (bx, by) = wall.start, wall.end
        length = math.hypot(bx - ax, by - ay)
        half = (length / 2, wall.thickness / 2, wall.height / 2)
        quat = p.getQuaternionFromEuler((0, 0, math.atan2(by - ay, bx - ax)))
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[*wall.colour, 1.0], physicsClientId=cid)
        bid = p.createMultiBody(0.0, col, vis, ((ax + bx) / 2, (ay + by) / 2, wall.height / 2), quat,
                                physicsClientId=cid)
        names[bid] = WALL
        obstacles.add(bid)
        walls.append(bid)
    path_ids: dict[str, int] = {}
    for path in world.paths:
        bid = _path_body(p, cid, path)
        names[bid] = PATH_PREFIX + path.id
        path_ids[path.id] = bid
    bodies: dict[str, int] = {}
    for obj in world.objects:
        x, y, yaw = obj.pose
        bid = _multibody(p, cid, object_parts(obj), (x, y, 0.0), yaw, _object_collision(p, cid, obj))
        bodies[obj.id] = bid
        names[bid] = obj.id
        if not obj.flat:
            obstacles.add(bid)
    return Scene(object_bodies=bodies, body_names=names, obstacle_ids=frozenset(obstacles), floor_id=floor,
                 wall_ids=walls, path_ids=path_ids, build_ms=(time.perf_counter() - t0) * 1e3)
