"""The object categories a world may contain, with the facts every stage needs about them.

A category is data: its default size, footprint shape, main colour, whether the robot can drive over
it (`flat`: rugs, lawns), where it appears (indoor/outdoor), and the words people use for it. The
visual build of each category (its primitive parts) lives in `mapnav.sim.builder`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from mapnav.errors import MapnavError

Footprint = Literal["box", "circle"]
Setting = Literal["indoor", "outdoor"]


@dataclass(frozen=True)
class Category:
    name: str
    size: tuple[float, float, float]  # default (length along x, width along y, height), metres
    footprint: Footprint
    colour: tuple[float, float, float]  # main RGB in [0, 1]
    settings: tuple[Setting, ...]
    words: tuple[str, ...]  # what people call it; words[0] is the canonical phrase
    flat: bool = False  # drivable over (rug, lawn patch): not an obstacle
    solid_scale: float = 1.0  # share of the footprint that is solid at the base's height (a tree: its trunk)
    plural: tuple[str, ...] = field(default=())

    @property
    def noun(self) -> str:
        return self.words[0]

CATEGORIES: dict[str, Category] = {
    c.name: c
    for c in [
        Category("sweeper", (1.0, 0.7, 0.75), "box", (0.95, 0.75, 0.05), ("indoor", "outdoor"),
                 ("sweeper", "floor sweeper", "sweeping machine", "cleaning machine")),
        Category("chair", (0.5, 0.5, 0.9), "box", (0.75, 0.12, 0.12), ("indoor",), ("chair", "seat")),
        Category("table", (1.2, 0.8, 0.75), "box", (0.55, 0.35, 0.18), ("indoor", "outdoor"),
                 ("table", "desk")),
        Category("sofa", (1.8, 0.8, 0.8), "box", (0.2, 0.3, 0.7), ("indoor",), ("sofa", "couch")),
        Category("plant", (0.45, 0.45, 1.0), "circle", (0.15, 0.6, 0.15), ("indoor",),
                 ("plant", "potted plant", "houseplant")),
        Category("shelf", (1.0, 0.4, 1.6), "box", (0.3, 0.62, 0.62), ("indoor",),
                 ("shelf", "bookshelf", "shelving unit"), plural=("shelves", "bookshelves")),
        Category("box", (0.5, 0.5, 0.5), "box", (0.7, 0.5, 0.3), ("indoor", "outdoor"),
                 ("box", "cardboard box", "crate"), plural=("boxes", "cardboard boxes", "crates")),
        Category("trash_can", (0.45, 0.45, 0.8), "circle", (0.45, 0.47, 0.5), ("indoor", "outdoor"),
                 ("trash can", "bin", "garbage can", "waste bin")),
        Category("door", (0.15, 1.0, 2.0), "box", (0.45, 0.25, 0.1), ("indoor",), ("door", "doorway")),
        Category("bench", (1.6, 0.5, 0.5), "box", (0.2, 0.45, 0.25), ("outdoor", "indoor"),
                 ("bench", "park bench"), plural=("benches", "park benches")),
        Category("tree", (1.2, 1.2, 3.5), "circle", (0.1, 0.45, 0.1), ("outdoor",), ("tree",),
                 solid_scale=0.2),
        Category("cone", (0.4, 0.4, 0.7), "circle", (1.0, 0.45, 0.0), ("outdoor", "indoor"),
                 ("cone", "traffic cone", "orange cone")),
        Category("lamp_post", (0.3, 0.3, 3.0), "circle", (0.15, 0.15, 0.18), ("outdoor",),
                 ("lamp post", "street lamp", "light pole")),
        Category("hydrant", (0.35, 0.35, 0.7), "circle", (0.85, 0.05, 0.05), ("outdoor",),
                 ("fire hydrant", "hydrant")),
        Category("rug", (2.0, 1.4, 0.01), "box", (0.55, 0.1, 0.45), ("indoor",), ("rug", "carpet"),
                 flat=True),
        Category("lawn", (3.0, 3.0, 0.01), "box", (0.35, 0.75, 0.25), ("outdoor",),
                 ("lawn", "grass patch", "patch of grass"), flat=True),
    ]
}

# Things people may ask for that no world contains: the robot must refuse them.
ABSENT_NOUNS: tuple[str, ...] = (
    "grand piano", "refrigerator", "bicycle", "car", "dog", "television", "bathtub", "guitar",
    "washing machine", "fountain", "statue", "motorcycle", "umbrella", "ladder", "aquarium",
    "telephone booth", "piano", "horse", "bookcase ladder", "vending machine",
)


def get_category(name: str) -> Category:
    try:
        return CATEGORIES[name]
    except KeyError:
        raise MapnavError(
            f"unknown object category {name!r}; valid categories: {', '.join(sorted(CATEGORIES))}"
        ) from None


def categories_for(setting: Setting) -> list[Category]:
    return [c for c in CATEGORIES.values() if setting in c.settings]
