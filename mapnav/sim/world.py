"""World descriptions: a validated YAML format and their geometry (the named worlds: mapnav.sim.catalogue).

A world is data: bounds, floor, walls, paths (outdoor polylines with a width) and objects with a
category, a pose and a size. Everything else (PyBullet bodies, ground-truth regions, the true map for
SPL) is derived from it. Unknown keys are an error naming the file and line.
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.sim.categories import CATEGORIES, get_category

ROBOT_RADIUS = 0.2  # metres; the base's circumscribed radius (see mapnav.sim.robot)

RGB = tuple[float, float, float]
XY = tuple[float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _check_rgb(v: RGB | None) -> RGB | None:
    if v is not None and not all(0.0 <= c <= 1.0 for c in v):
        raise ValueError("colour components must be in [0, 1]")
    return v


class WorldObject(_Strict):
    """One object: a category at a planar pose with a size (defaults from its category)."""

    id: str = ""
    category: str
    pose: tuple[float, float, float]  # x, y, yaw (radians)
    size: tuple[float, float, float] | None = None  # length (local x), width (local y), height
    colour: RGB | None = None

    _v_colour = field_validator("colour")(_check_rgb)

    @field_validator("category")
    @classmethod
    def _known_category(cls, v: str) -> str:
        if v not in CATEGORIES:
            raise ValueError(f"unknown category {v!r}; valid: {', '.join(sorted(CATEGORIES))}")
        return v

    @field_validator("size")
    @classmethod
    def _positive_size(cls, v: tuple[float, float, float] | None):
        if v is not None and min(v) <= 0:
            raise ValueError("size components must be positive")
        return v

    @property
    def dims(self) -> tuple[float, float, float]:
        return self.size if self.size is not None else get_category(self.category).size

    @property
    def rgb(self) -> RGB:
        return self.colour if self.colour is not None else get_category(self.category).colour

    @property
    def flat(self) -> bool:
        return get_category(self.category).flat

    @property
    def xy(self) -> XY:
        return (self.pose[0], self.pose[1])

    def footprint(self):
        """The object's solid footprint on the ground (what the base can hit): a shapely Polygon in world
        metres. Its collision shape in PyBullet is this footprint extruded to the object's height."""
        from shapely import affinity
        from shapely.geometry import Point, box

        length, width, _ = self.dims
        x, y, yaw = self.pose
        category = get_category(self.category)
        if category.footprint == "circle":
            return Point(x, y).buffer(category.solid_scale * max(length, width) / 2.0, quad_segs=16)
        rect = box(-length / 2, -width / 2, length / 2, width / 2)
        rect = affinity.rotate(rect, yaw, origin=(0, 0), use_radians=True)
        return affinity.translate(rect, x, y)


class Wall(_Strict):
    start: XY
    end: XY
    thickness: float = Field(0.1, gt=0)
    height: float = Field(1.5, gt=0)
    colour: RGB = (0.82, 0.8, 0.76)

    _v_colour = field_validator("colour")(_check_rgb)

    def footprint(self):
        from shapely.geometry import LineString

        return LineString([self.start, self.end]).buffer(self.thickness / 2.0, cap_style="flat")


class PathSpec(_Strict):
    """A walkable path (outdoor): a polyline with a width, drawn on the ground."""

    id: str
    points: list[XY] = Field(min_length=2)
    width: float = Field(1.2, gt=0)
    colour: RGB = (0.6, 0.55, 0.45)

    _v_colour = field_validator("colour")(_check_rgb)

    def line(self):
        from shapely.geometry import LineString

        return LineString(self.points)


class Perimeter(_Strict):
    """Walls around the bounds (indoor worlds)."""

    height: float = Field(1.5, gt=0)
    thickness: float = Field(0.15, gt=0)
    colour: RGB = (0.82, 0.8, 0.76)


class World(_Strict):
    name: str
    kind: Literal["indoor", "outdoor"]
    description: str = ""
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax (metres)
    floor_colour: RGB = (0.62, 0.62, 0.6)
    perimeter: Perimeter | None = None
    walls: list[Wall] = Field(default_factory=list)
    paths: list[PathSpec] = Field(default_factory=list)
    objects: list[WorldObject] = Field(default_factory=list)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)

    _v_colour = field_validator("floor_colour")(_check_rgb)

    @field_validator("bounds")
    @classmethod
    def _ordered_bounds(cls, v):
        if not (v[0] < v[2] and v[1] < v[3]):
            raise ValueError("bounds must be [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax")
        return v

    @model_validator(mode="after")
    def _ids(self) -> "World":
        # Give unnamed objects ids `category_N` (1-based, in file order) and reject duplicates.
        counts: dict[str, int] = {}
        objs = []
        seen: set[str] = set()
        for o in self.objects:
            counts[o.category] = counts.get(o.category, 0) + 1
            oid = o.id or f"{o.category}_{counts[o.category]}"
            if oid in seen:
                raise ValueError(f"duplicate object id {oid!r}")
            seen.add(oid)
            objs.append(o if o.id else o.model_copy(update={"id": oid}))
        object.__setattr__(self, "objects", objs)
        path_ids = [p.id for p in self.paths]
        if len(set(path_ids)) != len(path_ids):
            raise ValueError("duplicate path id")
        return self

    # ---- derived geometry -------------------------------------------------------------------

    @property
    def start_pose(self) -> Pose2D:
        return Pose2D(*self.start)

    def all_walls(self) -> list[Wall]:
        """Explicit walls plus the perimeter, if any."""
        walls = list(self.walls)
        if self.perimeter is not None:
            p = self.perimeter
            x0, y0, x1, y1 = self.bounds
            h = p.thickness / 2
            corners = [(x0 - h, y0 - h), (x1 + h, y0 - h), (x1 + h, y1 + h), (x0 - h, y1 + h)]
            for a, b in zip(corners, corners[1:] + corners[:1]):
                walls.append(Wall(start=a, end=b, thickness=p.thickness, height=p.height, colour=p.colour))
        return walls

    def object(self, object_id: str) -> WorldObject:
        for o in self.objects:
            if o.id == object_id:
                return o
        raise MapnavError(f"world {self.name!r} has no object {object_id!r}")

    def objects_of(self, category: str) -> list[WorldObject]:
        return [o for o in self.objects if o.category == category]

    @cached_property
    def obstacles(self):
        """Union of everything the robot cannot drive through (walls, non-flat objects), shapely."""
        from shapely.ops import unary_union

        parts = [w.footprint() for w in self.all_walls()]
        parts += [o.footprint() for o in self.objects if not o.flat]
        return unary_union(parts)

    @cached_property
    def free_space(self):
        """Where the robot's centre may be: inside the bounds, clear of inflated obstacles."""
        from shapely.geometry import box

        inner = box(*self.bounds).buffer(-ROBOT_RADIUS, join_style="mitre")
        return inner.difference(self.obstacles.buffer(ROBOT_RADIUS, quad_segs=8))

    def is_free(self, x: float, y: float) -> bool:
        from shapely.geometry import Point

        return bool(self.free_space.contains(Point(x, y)))


# ---- loading --------------------------------------------------------------------------------


def world_from_yaml(text: str, source: str = "<world>") -> World:
    from mapnav.yamlfile import format_validation_error, parse_yaml

    data, root = parse_yaml(text, source)
    if not isinstance(data, dict):
        raise MapnavError(f"{source}: a world file must be a YAML mapping")
    try:
        return World.model_validate(data)
    except ValidationError as err:
        raise MapnavError(format_validation_error(err, source, root)) from None


def load_world_file(path: str | Path) -> World:
    from mapnav.fileio import read_text_file

    path = Path(path)
    return world_from_yaml(read_text_file(path, "world file"), str(path))
