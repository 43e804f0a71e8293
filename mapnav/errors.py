"""The one exception type that means "the user gave us bad input".

The CLI turns a `MapnavError` into one line on stderr and exit code 2; anything else is a bug and
keeps its traceback.
"""

from __future__ import annotations


class MapnavError(Exception):
    """Bad input or an unusable resource, described in one line a user can act on."""

    exit_code = 2

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))  # always one line
