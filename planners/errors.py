"""The exception that means "the caller gave the planner bad input" (planners knows nothing of mapnav)."""

from __future__ import annotations


class PlannerInputError(ValueError):
    """Bad planner input (unknown name, malformed costmap or pose), described in one line."""

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))  # always one line
