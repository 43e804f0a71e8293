"""The `oracle` grounder: ground truth from the simulator, shaped like a learned grounder's output.

PRIVILEGED: it reads simulator truth (the world's object poses, the frame's depth and segmentation)
that a real robot never has. It exists to measure (an upper bound for the navigation stack, with
grounding taken out of the error budget) and for tests; it is never a default and never stands in
for the learned model.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.grounding import (
    Grounder, GroundHeatmap, Heatmap, Understanding, View, as_view, register_grounder, validate_instruction,
)
from mapnav.tasks.synthesis import mask_heatmap
from mapnav.sim.frame import Frame
from mapnav.sim.world import World
from mapnav.tasks.masks import region_mask
from mapnav.tasks.phrasings import parse
from mapnav.tasks.regions import Region, evaluate
from mapnav.tasks.spec import GoalSpec, understanding_of


ORACLE_SIGMA = 1.5  # pixels of fall-off outside the region mask


@register_grounder("oracle")
class OracleGrounder(Grounder):
    """Heatmap = mask_heatmap(region_mask(region of the spec, latest frame), ORACLE_SIGMA); ground heatmap =
    the region's cells in the camera's view; nothing in view = refusal.

    The fall-off is 1.5 px, not the training targets' 6: a wider tail leaks across depth edges (a shelf
    top seen over a partition paints the floor in front of the partition at 0.5), and the oracle is
    there to take grounding error out of the measurement.

    `spec` fixes the goal (episodes know it); without it the instruction is parsed with the task
    templates (`mapnav.tasks.phrasings.parse`). `frame_source()` returns the Frame the rgb came from.
    """

    name = "oracle"

    def __init__(self, world: World, start: Pose2D, frame_source: Callable[[], Frame],
                 spec: GoalSpec | None = None) -> None:
        self.world = world
        self.start = start
        self.frame_source = frame_source
        self.spec = spec
        self._regions: dict[str, Region] = {}  # spec JSON -> region
        self._last_ground: tuple | None = None  # (depth array, region, (cells, lifter)) of the latest view

    def spec_for(self, instruction: str) -> GoalSpec:
        if self.spec is not None:
            return self.spec
        spec = parse(validate_instruction(instruction))
        if spec is None:
            raise MapnavError(
                f"the oracle grounder only understands the task phrasings (e.g. \"free space between the "
                f"sweepers\", \"go to the chair\", \"follow the path\"), not {instruction!r}")
        return spec

    def understand(self, instruction: str) -> Understanding:
        """The goal spec itself (confidence 1): ground truth, like its heatmap."""
        return understanding_of(self.spec_for(instruction))

    def region_for(self, instruction: str) -> Region:
        spec = self.spec_for(instruction)
        key = spec.model_dump_json()
        if key not in self._regions:
            self._regions[key] = evaluate(spec, self.world, self.start)
        return self._regions[key]

    def predict(self, view: View, instruction: str) -> Heatmap:
        """view.rgb: uint8 [H, W, 3] (only its size is used); returns float32 [H, W] in [0, 1]. Its
        confidence is 1 when the region's floor lies in the camera's view, seen or hidden (else the
        image mask's peak), as its ground heatmap says."""
        region = self.region_for(instruction)
        frame = self.frame_source()
        mask = region_mask(region, frame)  # bool [Hf, Wf] in the frame's pixels
        h, w = np.asarray(as_view(view).rgb).shape[:2]
        if mask.shape != (h, w):
            import cv2

            mask = cv2.resize(mask.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST).astype(bool)
        in_view = bool(self._ground(frame, region)[0].any())
        return Heatmap(mask_heatmap(mask, ORACLE_SIGMA), calibrated_confidence=1.0 if in_view else None)

    def predict_ground(self, view: View, instruction: str) -> GroundHeatmap | None:
        """The spec's region on the view's ground grid where the camera's view covers the floor, seen or
        hidden behind something (the ceiling of a ground-plane grounder); None without depth."""
        view = as_view(view)
        if view.depth is None:
            return None
        cells, lifter = self._ground(view, self.region_for(instruction))
        g = lifter.grid
        return GroundHeatmap(values=cells.astype(np.float32), cell_size=g.cell_size, x_min=g.x_min, y_min=g.y_min,
                             T_world_ground=lifter.T_world_ground, support=lifter.in_view())

    def _ground(self, view: View, region: Region):
        """(bool [rows, cols] region cells in the camera's view, the view's Lifter); the navigator's
        predict and predict_ground of one frame share one computation."""
        from mapnav.mapping.ground import Lifter, ViewGeometry, rasterise

        last = self._last_ground
        if last is not None and last[0] is view.depth and last[1] is region:
            return last[2]
        lifter = Lifter(ViewGeometry(np.asarray(view.depth, np.float32), np.asarray(view.K, np.float64),
                                     np.asarray(view.T_world_cam, np.float64)))
        result = rasterise(region.geometry, lifter.T_world_ground) & lifter.in_view(), lifter
        self._last_ground = (view.depth, region, result)
        return result
