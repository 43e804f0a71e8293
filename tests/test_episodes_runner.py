"""The evaluation's grounder wrapper must not change how the navigator decides."""

from __future__ import annotations

import numpy as np

from mapnav.episodes.runner import _FirstHeatmap
from mapnav.grounding import Heatmap


class _CalibratedGrounder:
    name = "calibrated"
    refuse_threshold = 0.392

    def __init__(self) -> None:
        self.prepared: list[str] = []

    def prepare(self, instruction: str) -> None:
        self.prepared.append(instruction)

    def predict(self, rgb, instruction):
        values = np.zeros(rgb.shape[:2], dtype=np.float32)
        values[3, 5] = 0.7
        return Heatmap(values)


def test_wrapper_keeps_the_calibrated_threshold_and_prepare():
    inner = _CalibratedGrounder()
    g = _FirstHeatmap(inner)
    assert g.refuse_threshold == 0.392  # was silently replaced by the navigator's 0.35 default
    g.prepare("go to the chair")
    assert inner.prepared == ["go to the chair"]
    heat = g.predict(np.zeros((8, 10, 3), np.uint8), "go to the chair")
    assert heat.confidence == np.float32(0.7) and g.first[3, 5] == np.float32(0.7)
    assert not hasattr(_FirstHeatmap(object()), "refuse_threshold")  # absent stays absent: the default applies
