"""Recovery behaviours tried before giving up (Nav2's spin / back up / wait), as finite command lists.

Each is a name and a tuple of (v m/s, omega rad/s, duration s) segments the navigator plays open-loop
through the simulator's `step(v, omega, duration)`, then re-observes and replans.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mapnav.errors import MapnavError

Command = tuple[float, float, float]  # (v m/s, omega rad/s, duration s)


@dataclass(frozen=True)
class Recovery:
    name: str
    commands: tuple[Command, ...]

    @property
    def duration(self) -> float:
        return sum(c[2] for c in self.commands)


def _positive(name: str, **values: float) -> None:
    for key, value in values.items():
        if not value > 0:
            raise MapnavError(f"recovery {name}: {key} must be > 0, got {value}")


def back_up(distance: float = 0.3, speed: float = 0.15, max_v: float = 0.6) -> Recovery:
    """Drive straight backwards `distance` metres."""
    _positive("back_up", distance=distance, speed=speed)
    v = min(speed, max_v)
    return Recovery("back_up", ((-v, 0.0, distance / v),))


def spin(angle: float = math.pi / 2, omega: float = 1.0, max_omega: float = 1.5) -> Recovery:
    """Turn in place by `angle` radians (sign gives the direction), to look at more of the scene."""
    _positive("spin", angle=abs(angle), omega=omega)
    w = min(omega, max_omega)
    return Recovery("spin", ((0.0, math.copysign(w, angle), abs(angle) / w),))


def wait(duration: float = 1.0) -> Recovery:
    """Stand still (a moving obstacle may pass; the map is re-observed after)."""
    _positive("wait", duration=duration)
    return Recovery("wait", ((0.0, 0.0, duration),))


def default_recoveries(max_v: float, max_omega: float) -> list[Recovery]:
    """Nav2's default order: spin, back up, wait."""
    return [spin(math.pi / 2, 1.0, max_omega), back_up(0.3, 0.15, max_v), wait(1.0)]
