"""Writing files so that nothing half-written is ever left under the name a user asked for, and
finding the data files mapnav ships.

Every output (PNGs, reports, summaries, shards) is written to a temporary name beside its target and
renamed into place; a failure or an interrupt removes the temporary file. OS errors become one-line
`MapnavError`s.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable

from mapnav.errors import MapnavError


def atomic_write(path: str | Path, write: Callable[[BinaryIO], None]) -> Path:
    """Call `write(f)` on a binary temporary file beside `path`, then rename it to `path`."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(dir=parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise MapnavError(f"cannot write {path}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise MapnavError(f"cannot write {path}: {exc.strerror or exc}") from None
        raise
    return path


def read_text_file(path: str | Path, what: str) -> str:
    """A UTF-8 text file's contents; unreadable or not text -> one MapnavError line naming `what`."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise MapnavError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise MapnavError(f"{path}: not a UTF-8 text file") from None


def read_json_config(path: str | Path, format: str | None, what: str) -> dict:
    """A JSON object file mapnav wrote (a checkpoint's config, a manifest): unreadable, not JSON, not an
    object, or with another "format" (when `format` is given) -> one MapnavError line naming `what`."""
    path = Path(path)
    try:
        doc = json.loads(read_text_file(path, what))
    except json.JSONDecodeError as exc:
        raise MapnavError(f"{path} is not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or (format is not None and doc.get("format") != format):
        raise MapnavError(f"{path} is not a {what}")
    return doc


def check_writable_file(path: str | Path, what: str = "") -> Path:
    """Fail early (before any work) when `path` cannot be written: a directory, or a missing or
    read-only parent."""
    path = Path(path)
    label = f"{what} {path}".strip()
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise MapnavError(f"cannot write {label}: it is a directory; give a file name")
    if not parent.is_dir():
        raise MapnavError(f"cannot write {label}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise MapnavError(f"cannot write {label}: directory {parent} is not writable")
    return path


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    return atomic_write(path, lambda f: f.write(data))


def write_text_atomic(path: str | Path, text: str) -> Path:
    return write_bytes_atomic(path, text.encode("utf-8"))


def ensure_dir(path: str | Path, what: str = "output directory") -> Path:
    """mkdir -p; a directory that cannot be created or written is one MapnavError line."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MapnavError(f"cannot create {what} {path}: {exc.strerror or exc}") from None
    if not os.access(path, os.W_OK):
        raise MapnavError(f"cannot write to {what} {path}: permission denied")
    return path


def shipped_dir(name: str) -> Path:
    """A top-level data folder of the project (`worlds`, `configs`): the installed package data
    (`mapnav.data.<name>`), else the source tree's. In a checkout `mapnav/data/<name>` is a link to the
    top-level folder, resolved so that paths in messages name the file people edit."""
    from importlib import resources

    try:
        p = Path(str(resources.files(f"mapnav.data.{name}"))).resolve()
        if p.is_dir():
            return p
    except ModuleNotFoundError:
        pass
    return Path(__file__).resolve().parents[1] / name
