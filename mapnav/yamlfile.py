"""YAML files with line numbers: every mistake in a world, suite, training or navigation config is one
line naming the file and the line (`file:line: field.path: message`).

`parse_yaml` keeps the node tree beside the data; `line_of` finds the line of a field path in it;
`format_validation_error` turns a pydantic error into that line; `dataclass_from_data` builds a
(nested, frozen) dataclass config from a mapping with the same kind of line, for configs that are
plain dataclasses rather than pydantic models.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from mapnav.errors import MapnavError


def parse_yaml(text: str, source: str) -> tuple[Any, yaml.Node | None]:
    """Parse YAML text into (data, node tree); malformed YAML is a MapnavError with the line."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{source}:{mark.line + 1}" if mark is not None else source
        problem = getattr(exc, "problem", None) or str(exc)
        raise MapnavError(f"{where}: malformed YAML: {problem}") from None
    return data, root


def line_of(node: yaml.Node | None, loc: tuple[Any, ...]) -> int | None:
    """1-based line of the YAML node at a field path (the deepest one that exists)."""
    line = node.start_mark.line + 1 if node is not None else None
    for key in loc:
        if isinstance(node, yaml.MappingNode):
            nxt = next(((k, v) for k, v in node.value if k.value == key), None)
            if nxt is None:
                break
            line, node = nxt[0].start_mark.line + 1, nxt[1]
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
            node = node.value[key]
            line = node.start_mark.line + 1
        else:
            break
    return line


def where(source: str, root: yaml.Node | None, loc: tuple[Any, ...]) -> str:
    """`file:line` of a field path, or just `file` when the line is unknown."""
    line = line_of(root, loc)
    return f"{source}:{line}" if line else source


def format_validation_error(err: ValidationError, source: str, root: yaml.Node | None) -> str:
    """One line: `file:line: field.path: message` for the first error."""
    e = err.errors()[0]
    loc = tuple(x for x in e["loc"] if not (isinstance(x, str) and x.startswith("function-")))
    field = ".".join(str(x) for x in loc) or "(top level)"
    msg = e["msg"]
    if e["type"] == "extra_forbidden":
        msg = "unknown key"
    return f"{where(source, root, loc)}: {field}: {msg}"


def read_yaml_file(path: str | Path, what: str) -> tuple[Any, yaml.Node | None, str]:
    """(data, node tree, source name) of a YAML file; a missing or unreadable file is one MapnavError line."""
    from mapnav.fileio import read_text_file

    path = Path(path)
    if not path.is_file():
        raise MapnavError(f"{what} {path} does not exist")
    data, root = parse_yaml(read_text_file(path, what), str(path))
    return data, root, str(path)


# ---- plain dataclass configs ---------------------------------------------------------------------

def _type_name(tp: Any) -> str:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return " or ".join("null" if a is type(None) else _type_name(a) for a in typing.get_args(tp))
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}.get(tp, getattr(tp, "__name__", str(tp)))


def _accepts(tp: Any, value: Any) -> bool:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return any(_accepts(a, value) for a in typing.get_args(tp))
    if tp is type(None):
        return value is None
    if tp is bool:
        return isinstance(value, bool)
    if tp is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if tp is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if tp is str:
        return isinstance(value, str)
    return isinstance(value, tp) if isinstance(tp, type) else True


def dataclass_from_data(cls: type, data: Any, source: str, root: yaml.Node | None, loc: tuple[str, ...] = (),
                        base: Any = None) -> Any:
    """`cls` (a dataclass, possibly nesting others) from a YAML mapping; fields not given keep `base`'s
    values (default: the class defaults). Unknown keys, wrong types and values the dataclass rejects in
    its `__post_init__` (a MapnavError) are one MapnavError line `file:line: field.path: message`."""
    base = cls() if base is None else base
    label = ".".join(loc) or "(top level)"
    if data is None:
        return base
    if not isinstance(data, dict):
        raise MapnavError(f"{where(source, root, loc)}: {label}: must be a mapping of settings")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    changes: dict[str, Any] = {}
    for key, value in data.items():
        at = (*loc, str(key))
        if key not in names:
            valid = ", ".join(sorted(names))
            raise MapnavError(f"{where(source, root, at)}: {'.'.join(at)}: unknown key (valid: {valid})")
        tp = hints[key]
        if dataclasses.is_dataclass(tp):
            changes[key] = dataclass_from_data(tp, value, source, root, at, getattr(base, key))
        elif not _accepts(tp, value):
            raise MapnavError(f"{where(source, root, at)}: {'.'.join(at)}: must be {_type_name(tp)}, got {value!r}")
        else:
            changes[key] = float(value) if tp is float else value
    try:
        return dataclasses.replace(base, **changes)
    except MapnavError as exc:
        named = [k for k in changes if k in str(exc).replace(",", " ").replace("(", " ").split()]
        at = (*loc, named[0]) if named else loc
        raise MapnavError(f"{where(source, root, at)}: {'.'.join(at) or label}: {exc}") from None
