"""The Grounder contract: a view (an RGB image, with depth and camera geometry when the robot has them)
and an instruction in, a dense affordance `Heatmap` out.

Implementations subclass `Grounder` and are picked by name from `GROUNDERS`: `robomap` (the learned
model with its ground-plane relation stream, the default), `robomap-image` (its image heatmap alone),
`point` (the image heatmap collapsed to its argmax: the paper's points baseline), `composed` (its object
heatmaps and the goal specs' region rules: a measuring stick) and `oracle` (ground truth from the
simulator, for measuring and tests only; never a default). The base
class declares everything a caller may use, with defaults, so no caller probes for attributes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from mapnav.errors import MapnavError

DEFAULT_REFUSE_THRESHOLD = 0.35  # refusal threshold on the peak confidence of a grounder with no calibrated one


@dataclass(frozen=True)
class Understanding:
    """What a grounder understood an instruction to ask for (the relation and the objects filling it)."""

    relation: str | None  # a tasks.spec relation name, "absent", or None: unknown
    objects: tuple[str, ...]  # category names filling the relation's slots
    confidence: float  # 0..1

    def describe(self) -> str:
        """e.g. "in_front_of(chair) 0.93", "absent 0.97" (nothing in its slots), or "unknown"."""
        if self.relation is None:
            return "unknown"
        args = f"({', '.join(self.objects)})" if self.objects else ""
        return f"{self.relation}{args} {self.confidence:.2f}"

    def to_dict(self) -> dict:
        """JSON-ready: {"relation", "objects", "confidence"} (goto --json, eval rows)."""
        return {"relation": self.relation, "objects": list(self.objects), "confidence": self.confidence}


UNKNOWN = Understanding(None, (), 0.0)


@dataclass(frozen=True)
class View:
    """What a grounder looks at. The simulator's `Frame` is a View; `View(rgb=img)` is a plain image.

    Frames: the camera follows OpenCV (x right, y down, z forward); `T_world_cam` maps camera-frame
    points to world-frame points.
    """

    rgb: np.ndarray  # uint8 [H, W, 3]
    depth: np.ndarray | None = None  # float32 [H, W], metres along the optical axis
    K: np.ndarray | None = None  # float64 [3, 3], pinhole intrinsics in pixels
    T_world_cam: np.ndarray | None = None  # float64 [4, 4], camera (OpenCV) -> world


@dataclass(frozen=True)
class GroundHeatmap:
    """An affordance heatmap on a ground grid in the view's ground frame.

    The ground frame: origin = the camera position dropped to the floor, x = the camera heading
    projected on the floor, y = left, z up; `T_world_ground` [4, 4] is its pose in the world. Row i
    spans x in [x_min + i * cell_size, x_min + (i + 1) * cell_size), column j spans y likewise from y_min.
    """

    values: np.ndarray  # float32 [H, W] in [0, 1]
    cell_size: float  # metres
    x_min: float  # metres, ground frame
    y_min: float  # metres, ground frame
    T_world_ground: np.ndarray  # float64 [4, 4], ground frame -> world
    support: np.ndarray | None = None  # bool [H, W]: the cells the grounder has an opinion on (None: all)

    def to_world_points(self) -> tuple[np.ndarray, np.ndarray]:
        """(xy_world float64 [H * W, 2] of the cell centres, values float32 [H * W])."""
        h, w = self.values.shape
        x = self.x_min + (np.arange(h) + 0.5) * self.cell_size  # [H]
        y = self.y_min + (np.arange(w) + 0.5) * self.cell_size  # [W]
        xx, yy = np.meshgrid(x, y, indexing="ij")  # [H, W]
        xy_ground = np.stack([xx.ravel(), yy.ravel()], axis=1)  # [H * W, 2]
        T = np.asarray(self.T_world_ground, dtype=np.float64)
        xy_world = xy_ground @ T[:2, :2].T + T[:2, 3]
        return xy_world, np.asarray(self.values, dtype=np.float32).ravel()


@dataclass(frozen=True)
class Peak:
    u: int  # column, pixels
    v: int  # row, pixels
    value: float  # heatmap value in [0, 1]: the grounding's confidence at this peak


@dataclass(frozen=True)
class Heatmap:
    values: np.ndarray  # float32 [H, W] in [0, 1]
    calibrated_confidence: float | None = None  # the grounder's confidence that the goal is in view (None: the peak)

    @property
    def peak(self) -> Peak:
        v, u = np.unravel_index(int(np.argmax(self.values)), self.values.shape)
        return Peak(int(u), int(v), float(self.values[v, u]))

    @property
    def confidence(self) -> float:
        """What refusal compares with the grounder's `refuse_threshold`."""
        if self.calibrated_confidence is not None:
            return float(self.calibrated_confidence)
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


class Grounder:
    """The base of every grounder: subclasses set `name` and implement `predict`; the rest has defaults.

    - `refuse_threshold`: the peak confidence below which the robot refuses (a learned grounder
      returns the one calibrated with its weights).
    - `prepare(instructions)`: load lazily-loaded parts and cache what the instructions need, so the
      first `predict` is only inference (the navigator calls it before its clock starts).
    - `predict(view, instruction)`: a Heatmap of the view's H x W.
    - `understand(instruction)`: the relation and objects the grounder reads in the words.
    - `predict_ground(view, instruction)`: a heatmap on the ground, or None: the navigator then
      projects the image heatmap with the view's depth and camera pose.
    - `referent_heatmaps(view, instruction)`: where the view shows each object the words name, for the
      navigator's map of them ({}: the grounder does not see objects apart from the goal).
    - `sees_objects`: whether `referent_heatmaps` does (the navigator then waits for the map to hold a
      named object before placing a goal by it).
    """

    name: str = "grounder"
    refuse_threshold: float = DEFAULT_REFUSE_THRESHOLD
    sees_objects: bool = False

    def prepare(self, instructions: Sequence[str]) -> None:
        """Default: nothing to prepare."""

    def predict(self, view: View, instruction: str) -> Heatmap:
        """view.rgb: uint8 [H, W, 3]; returns a Heatmap of the same H, W."""
        raise NotImplementedError(f"{type(self).__name__} does not implement predict(view, instruction)")

    def understand(self, instruction: str) -> Understanding:
        """Default: nothing is known about what the words ask for."""
        return UNKNOWN

    def predict_ground(self, view: View, instruction: str) -> GroundHeatmap | None:
        """Default: no ground heatmap (the navigator projects `predict`'s image heatmap)."""
        return None

    def referent_heatmaps(self, view: View, instruction: str) -> dict[str, np.ndarray]:
        """category -> float [H, W] in [0, 1] of the view. Default: none."""
        return {}


def as_view(view: View | np.ndarray) -> View:
    """A View; a bare uint8 [H, W, 3] array is taken as a plain image without depth."""
    return View(rgb=view) if isinstance(view, np.ndarray) else view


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


# Modules whose import registers grounders (a new grounder's module goes here for the CLI to know it).
BUILTIN_GROUNDER_MODULES = ("mapnav.robomap.grounder", "mapnav.robomap.composed", "mapnav.tasks.oracle")


def _load_builtin() -> None:
    # Importing the implementations registers them; kept lazy so `import mapnav` stays light.
    import importlib

    for mod in BUILTIN_GROUNDER_MODULES:
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name != mod:
                raise
