"""Goal specs: what an instruction asks for, independent of its wording.

`GoalSpec(relation="between", objects=["sweeper", "sweeper"])` is the meaning of "free space between
the sweepers", "the gap between the two sweepers" and "go between the sweepers" alike; evaluation
scores against the region it denotes (`mapnav.tasks.regions.evaluate`), never against the text.

Object names (`objects`) are one of:
- a category name ("sweeper", "trash_can"): any instance of it;
- an instance id `<category>_<suffix>` ("sweeper_2", "chair_red"): exactly that object;
- an absent noun from `ABSENT_NOUNS` with spaces as underscores ("grand_piano"): nothing in any
  world, so the episode expects a refusal;
- for `along`: "path" (the path nearest the start) or a path id (any lowercase identifier);
- for `free_space_in`: "room" (the whole world) or a flat category / instance (rug, lawn).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError, field_validator, model_validator

from mapnav.errors import MapnavError
from mapnav.grounding import Understanding
from mapnav.sim.categories import ABSENT_NOUNS, CATEGORIES

ANY_PATH = "path"  # `along` object meaning "the path nearest the start"
ROOM = "room"  # `free_space_in` object meaning "the whole world"

ABSENT_NAMES: frozenset[str] = frozenset(n.replace(" ", "_") for n in ABSENT_NOUNS)
_IDENTIFIER = re.compile(r"[a-z][a-z0-9_]*")
_SUFFIX = re.compile(r"[a-z0-9][a-z0-9_]*")


@dataclass(frozen=True)
class RelationInfo:
    """What a relation needs: how many objects, whether `distance` applies, what each object may be."""

    arity: int
    takes_distance: bool = False
    category_only: bool = False  # nearest/farthest: "the nearest cone" chooses among a category
    kind: str = "object"  # "object" | "path" | "area": which names `objects` accepts
    summary: str = ""
    view_relative: bool = False  # the region depends on where it is seen from (the start view)
    heading_relative: bool = False  # ... and on which way the robot faces there (along: "ahead")


RELATIONS: dict[str, RelationInfo] = {
    "at": RelationInfo(1, summary="within 0.6 m of the object"),
    "near": RelationInfo(1, summary="within 1.5 m of the object"),
    "between": RelationInfo(2, summary="the strip between two objects (two instances for [cat, cat])"),
    "left_of": RelationInfo(1, summary="beside the object on the viewer's left, seen from the start",
                            view_relative=True),
    "right_of": RelationInfo(1, summary="beside the object on the viewer's right, seen from the start",
                             view_relative=True),
    "in_front_of": RelationInfo(1, summary="on the object's side facing the start", view_relative=True),
    "behind": RelationInfo(1, summary="on the object's side away from the start", view_relative=True),
    "nearest": RelationInfo(1, category_only=True, summary="at the instance nearest the start", view_relative=True),
    "farthest": RelationInfo(1, category_only=True, summary="at the instance farthest from the start",
                             view_relative=True),
    "along": RelationInfo(1, takes_distance=True, kind="path", view_relative=True, heading_relative=True,
                          summary="on a path, `distance` m ahead of the start (None: the path's end)"),
    "free_space_in": RelationInfo(1, kind="area", summary="open floor in a flat area (rug, lawn) or the room"),
}


def category_of(name: str) -> str | None:
    """The category a name refers to: itself if a category, the prefix of an instance id, else None."""
    if name in CATEGORIES:
        return name
    # Longest prefix first: "trash_can_1" is a trash_can, not a "trash" anything.
    for cat in sorted(CATEGORIES, key=len, reverse=True):
        if name.startswith(cat + "_") and _SUFFIX.fullmatch(name[len(cat) + 1:]):
            return cat
    return None


def _object_error(relation: str, info: RelationInfo, name: str) -> str | None:
    """Why `name` is not a valid object for `relation` (None when it is)."""
    if name in ABSENT_NAMES:
        return None
    if info.kind == "path":
        if _IDENTIFIER.fullmatch(name):
            return None
        return f"{name!r} is not a path id; use {ANY_PATH!r} for the path nearest the start"
    if info.kind == "area" and name == ROOM:
        return None
    cat = category_of(name)
    if cat is None:
        return (f"unknown object {name!r}: expected a category ({', '.join(sorted(CATEGORIES))}), "
                f"an instance id like 'sweeper_2', or an absent noun like 'grand_piano'")
    if info.category_only and name != cat:
        return f"{relation} chooses among a category: use {cat!r}, not the instance {name!r}"
    if info.kind == "area" and not CATEGORIES[cat].flat:
        flats = sorted(c for c, v in CATEGORIES.items() if v.flat)
        return f"free_space_in needs a flat area ({', '.join(flats)}) or {ROOM!r}, not {name!r}"
    return None


class GoalSpec(BaseModel):
    """A structured goal: a relation over named objects (and a distance for `along`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    relation: str
    objects: list[str]
    distance: float | None = None  # metres ahead along the path; `along` only

    @field_validator("relation")
    @classmethod
    def _known_relation(cls, v: str) -> str:
        if v not in RELATIONS:
            raise ValueError(f"unknown relation {v!r}; valid relations: {', '.join(RELATIONS)}")
        return v

    @model_validator(mode="after")
    def _arity_and_names(self) -> "GoalSpec":
        info = RELATIONS[self.relation]
        if len(self.objects) != info.arity:
            raise ValueError(f"objects: {self.relation} takes {info.arity} object(s), got {len(self.objects)}")
        for name in self.objects:
            why = _object_error(self.relation, info, name)
            if why is not None:
                raise ValueError(f"objects: {why}")
        if self.distance is not None:
            if not info.takes_distance:
                raise ValueError(f"distance: only 'along' takes a distance, not {self.relation!r}")
            if not (self.distance >= 0.0):
                raise ValueError(f"distance: must be >= 0 metres, got {self.distance}")
        return self

    @property
    def info(self) -> RelationInfo:
        return RELATIONS[self.relation]

    def names_absent(self) -> bool:
        """True when an object is an absent noun (nothing in any world matches)."""
        return any(n in ABSENT_NAMES for n in self.objects)


def goal_spec_from_data(data: Any, source: str = "goal") -> GoalSpec:
    """Validate plain data (from YAML/JSON) into a GoalSpec; errors are one MapnavError line."""
    try:
        return GoalSpec.model_validate(data)
    except ValidationError as err:
        e = err.errors()[0]
        msg = "unknown key" if e["type"] == "extra_forbidden" else e["msg"].removeprefix("Value error, ")
        field = ".".join(str(x) for x in e["loc"])  # empty for whole-spec checks: their message names it
        raise MapnavError(f"{source}: {field}: {msg}" if field else f"{source}: {msg}") from None


def understanding_of(spec: GoalSpec, confidence: float = 1.0) -> Understanding:
    """The understanding a goal spec stands for: its relation (or "absent" when it names something no
    world has) and the category of each slot ("path" for along, "room" for the whole room)."""
    if spec.names_absent():
        return Understanding("absent", (), confidence)
    if spec.relation == "along":
        return Understanding("along", (ANY_PATH,), confidence)
    objects = tuple(ROOM if n == ROOM else (category_of(n) or n) for n in spec.objects)
    return Understanding(spec.relation, objects, confidence)
