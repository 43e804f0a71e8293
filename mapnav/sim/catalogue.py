"""The world catalogue: the shipped world files and the seeded generators, by name.

`load_world(name, seed)` takes a registry name (a file stem under worlds/, or a generator such as
`random-indoor`) or a path to a world YAML file.
"""

from __future__ import annotations

from pathlib import Path

from mapnav.errors import MapnavError
from mapnav.sim.generators import GENERATORS
from mapnav.sim.world import World, load_world_file


def worlds_dir() -> Path:
    """Where the shipped world files are: the installed package data, else the source tree."""
    from mapnav.fileio import shipped_dir

    return shipped_dir("worlds")


def world_files() -> dict[str, Path]:
    """Name -> YAML file for every hand-made world (name = file stem)."""
    return {p.stem: p for p in sorted(worlds_dir().rglob("*.yaml"))}


DEFAULT_WORLD = "sweepers"


def world_names() -> list[str]:
    return sorted(world_files()) + sorted(GENERATORS)


def load_world(name: str, seed: int = 0) -> World:
    """A world by registry name (a shipped file or a seeded generator) or by path to a YAML file."""
    if name in GENERATORS:
        return GENERATORS[name](seed)
    files = world_files()
    if name in files:
        return load_world_file(files[name])
    if name.endswith((".yaml", ".yml")) or "/" in name:
        return load_world_file(name)
    raise MapnavError(f"unknown world {name!r}; valid worlds: {', '.join(world_names())}")
