"""The Grounder contract: an RGB image and an instruction in, a dense affordance `Heatmap` out.

Implementations are picked by name from `GROUNDERS`: `robomap` (the learned model, the default),
`point` (the same model collapsed to its argmax: the paper's points baseline) and `oracle` (ground
truth from the simulator, for measuring and tests only; never a default).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from mapnav.errors import MapnavError


@dataclass(frozen=True)
class Peak:
    u: int  # column, pixels
    v: int  # row, pixels
    value: float  # heatmap value in [0, 1]: the grounding's confidence at this peak


@dataclass(frozen=True)
class Heatmap:
    values: np.ndarray  # float32 [H, W] in [0, 1]

    @property
    def peak(self) -> Peak:
        v, u = np.unravel_index(int(np.argmax(self.values)), self.values.shape)
        return Peak(int(u), int(v), float(self.values[v, u]))

    @property
    def confidence(self) -> float:
        return float(self.values.max()) if self.values.size else 0.0

    def peaks(self, k: int = 5, min_distance: int = 12, threshold: float = 0.0) -> list[Peak]:
        """Up to k local maxima, best first, at least `min_distance` pixels apart (greedy NMS)."""
        import cv2

        vals = np.ascontiguousarray(self.values, dtype=np.float32)
        size = 2 * int(min_distance) + 1
        dil = cv2.dilate(vals, cv2.getStructuringElement(cv2.MORPH_RECT, (size, size)))
        vs, us = np.nonzero((vals >= dil) & (vals > threshold))
        order = np.argsort(-vals[vs, us], kind="stable")
        kept: list[Peak] = []
        for i in order:
            u, v = int(us[i]), int(vs[i])
            if all((p.u - u) ** 2 + (p.v - v) ** 2 >= min_distance**2 for p in kept):
                kept.append(Peak(u, v, float(vals[v, u])))
                if len(kept) == k:
                    break
        return kept


class Grounder(Protocol):
    name: str

    def predict(self, rgb: np.ndarray, instruction: str) -> Heatmap:
        """rgb: uint8 [H, W, 3]; returns a Heatmap of the same H, W."""
        ...


def validate_instruction(instruction: str) -> str:
    text = " ".join(str(instruction).split())
    if not text:
        raise MapnavError("the instruction is empty; say where to go, e.g. \"free space between the sweepers\"")
    if len(text) > 500:
        raise MapnavError(f"the instruction is {len(text)} characters long; at most 500 are accepted")
    return text


GROUNDERS: dict[str, Callable[..., Grounder]] = {}


def register_grounder(name: str):
    def deco(factory):
        GROUNDERS[name] = factory
        return factory

    return deco


def grounder_names() -> list[str]:
    _load_builtin()
    return sorted(GROUNDERS)


def make_grounder(name: str, **kwargs) -> Grounder:
    _load_builtin()
    if name not in GROUNDERS:
        raise MapnavError(f"unknown grounder {name!r}; valid grounders: {', '.join(sorted(GROUNDERS))}")
    return GROUNDERS[name](**kwargs)


def _load_builtin() -> None:
    # Importing the implementations registers them; kept lazy so `import mapnav` stays light.
    import importlib

    for mod in ("mapnav.robomap.grounder", "mapnav.tasks.oracle"):
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name != mod:
                raise
