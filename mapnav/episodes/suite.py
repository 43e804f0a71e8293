"""Episode files: a validated YAML list of scripted episodes (the format is below).

    episodes:
      - {id: sweepers-between, world: sweepers, seed: 0, start: [1.5, 4.0, 0.0],
         instruction: "the gap between the two sweepers",
         goal: {relation: between, objects: [sweeper, sweeper]}, expect: reach}
    max_time: 60   # optional, simulated seconds per episode (an episode may set its own)

Every mistake is one MapnavError line naming the file (with line), the episode id and the field:
unknown keys, unknown worlds, unknown relations or objects, duplicate ids, and starts that are not
finite, off the map or inside an obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.tasks.spec import GoalSpec

REACH, REFUSE = "reach", "refuse"
DEFAULT_MAX_TIME_S = 90.0
SUITE_SUFFIXES = (".yaml", ".yml")


class Episode(BaseModel):
    """One scripted episode; `goal` is the spec scored against, `instruction` what the robot hears."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(min_length=1, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$")
    world: str
    seed: int = Field(0, ge=0)
    start: tuple[float, float, float]  # x, y (metres), yaw (radians)
    instruction: str = Field(min_length=1, max_length=500)
    goal: dict[str, Any]  # validated into a GoalSpec by goal_spec_from_data (one-line errors)
    expect: Literal["reach", "refuse"]
    max_time: float | None = Field(None, gt=0)

    @field_validator("instruction")
    @classmethod
    def _speakable(cls, v: str) -> str:
        from mapnav.grounding import validate_instruction

        try:
            validate_instruction(v)  # blank or too long after whitespace folding: the navigator would refuse it
        except MapnavError as exc:
            raise ValueError(str(exc)) from None
        return v

    @field_validator("start")
    @classmethod
    def _finite(cls, v):
        if not all(math.isfinite(c) for c in v):
            raise ValueError(f"start {list(v)} has a NaN or infinite value")
        return v

    @property
    def start_pose(self) -> Pose2D:
        return Pose2D(*self.start)

    @property
    def spec(self) -> GoalSpec:
        return GoalSpec.model_validate(self.goal)


class _SuiteFile(BaseModel):
    model_config = ConfigDict(extra="forbid")

    episodes: list[Episode] = Field(min_length=1)
    max_time: float = Field(DEFAULT_MAX_TIME_S, gt=0)
    description: str = ""


@dataclass(frozen=True)
class Suite:
    name: str  # file stem
    path: Path
    episodes: tuple[Episode, ...]  # sorted by id
    max_time: float  # default per-episode limit, simulated seconds
    description: str = ""

    def time_limit(self, episode: Episode) -> float:
        return episode.max_time or self.max_time


def configs_dir() -> Path:
    """Where the shipped configs are: the installed package data, else the source tree."""
    from mapnav.fileio import shipped_dir

    return shipped_dir("configs")


def suite_names() -> list[str]:
    d = configs_dir() / "eval"
    return sorted(p.stem for p in d.glob("*.yaml")) if d.is_dir() else []


def resolve_suite(name_or_path: str | Path) -> Path:
    """A suite by name in configs/eval (e.g. "smoke") or by path to a YAML file."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    shipped = configs_dir() / "eval" / f"{name_or_path}.yaml"
    if p.suffix not in SUITE_SUFFIXES and "/" not in str(name_or_path) and shipped.is_file():
        return shipped
    if p.suffix in SUITE_SUFFIXES or "/" in str(name_or_path):
        raise MapnavError(f"suite file {p} does not exist")
    raise MapnavError(f"unknown suite {str(name_or_path)!r}; shipped suites: {', '.join(suite_names()) or 'none'}"
                      " (or give a path to an episode YAML file)")


def _episode_where(source: str, root, index: int, field: str | None = None) -> str:
    from mapnav.yamlfile import line_of

    loc: tuple[Any, ...] = ("episodes", index) + ((field,) if field else ())
    line = line_of(root, loc)
    return f"{source}:{line}" if line else source


def check_episode_in_world(ep: Episode, where: str, worlds: dict) -> None:
    """MapnavError (one line, prefixed by `where`) unless the episode's world loads, its start is free and
    its goal suits its expect there; `worlds` caches loaded worlds by (name, seed)."""
    from mapnav.sim.catalogue import load_world
    from mapnav.sim.world import ROBOT_RADIUS

    key = (ep.world, ep.seed)
    if key not in worlds:
        try:
            worlds[key] = load_world(ep.world, ep.seed)
        except MapnavError as exc:
            raise MapnavError(f"{where}: episode {ep.id!r}: world: {exc}") from None
    w = worlds[key]
    x, y, _ = ep.start
    x0, y0, x1, y1 = w.bounds
    if not (x0 <= x <= x1 and y0 <= y <= y1):
        raise MapnavError(f"{where}: episode {ep.id!r}: start: ({x:.2f}, {y:.2f}) is off the map of world "
                          f"{w.name!r} (bounds [{x0}, {y0}, {x1}, {y1}])")
    if not w.is_free(x, y):
        raise MapnavError(f"{where}: episode {ep.id!r}: start: ({x:.2f}, {y:.2f}) is inside or within "
                          f"{ROBOT_RADIUS:.1f} m of an obstacle in world {w.name!r}")
    from mapnav.tasks.regions import evaluate

    try:
        region = evaluate(ep.spec, w, ep.start_pose)
    except MapnavError as exc:
        raise MapnavError(f"{where}: episode {ep.id!r}: goal: {exc}") from None
    if ep.expect == REACH and (not region.present or region.empty):
        raise MapnavError(f"{where}: episode {ep.id!r}: expect: 'reach' but the goal has no reachable region in "
                          f"world {w.name!r} ({region.reason})")
    if ep.expect == REFUSE and region.present:
        raise MapnavError(f"{where}: episode {ep.id!r}: expect: 'refuse' but the goal is present in world "
                          f"{w.name!r} ({region.reason})")


def suite_from_yaml(text: str, source: str = "<suite>", path: Path | None = None) -> Suite:
    """Validate an episode file's text into a Suite; every mistake is one MapnavError line."""
    from mapnav.yamlfile import format_validation_error, parse_yaml
    from mapnav.tasks.spec import goal_spec_from_data

    data, root = parse_yaml(text, source)
    if not isinstance(data, dict) or "episodes" not in data:
        raise MapnavError(f"{source}: an episode file must be a YAML mapping with an 'episodes:' list")
    raw = data.get("episodes")
    try:
        parsed = _SuiteFile.model_validate(data)
    except ValidationError as err:
        e = err.errors()[0]
        loc = e["loc"]
        msg = format_validation_error(err, source, root)
        if len(loc) >= 2 and loc[0] == "episodes" and isinstance(loc[1], int) and isinstance(raw, list):
            item = raw[loc[1]] if loc[1] < len(raw) else None
            eid = item.get("id") if isinstance(item, dict) else None
            where, _, rest = msg.partition(": ")
            field = ".".join(str(x) for x in loc[2:]) or "(episode)"
            detail = rest.partition(": ")[2] or rest
            label = f"episode {eid!r}" if eid is not None else f"episode #{loc[1] + 1}"
            msg = f"{where}: {label}: {field}: {detail}"
        raise MapnavError(msg) from None
    seen: dict[str, int] = {}
    worlds: dict = {}
    for i, ep in enumerate(parsed.episodes):
        if ep.id in seen:
            raise MapnavError(f"{_episode_where(source, root, i, 'id')}: episode {ep.id!r}: id: duplicate id "
                              f"(also episode #{seen[ep.id] + 1})")
        seen[ep.id] = i
        spec = goal_spec_from_data(ep.goal, source=f"{_episode_where(source, root, i, 'goal')}: episode {ep.id!r}: goal")
        if spec.names_absent() and ep.expect != REFUSE:
            raise MapnavError(f"{_episode_where(source, root, i, 'expect')}: episode {ep.id!r}: expect: the goal "
                              f"names something absent from every world; it must expect 'refuse'")
        check_episode_in_world(ep, _episode_where(source, root, i, "start"), worlds)
    episodes = tuple(sorted(parsed.episodes, key=lambda e: e.id))
    stem = path.stem if path is not None else Path(source).stem
    return Suite(stem, path or Path(source), episodes, parsed.max_time, parsed.description)


def load_suite(name_or_path: str | Path) -> Suite:
    from mapnav.fileio import read_text_file

    path = resolve_suite(name_or_path)
    return suite_from_yaml(read_text_file(path, "suite file"), str(path), path)
