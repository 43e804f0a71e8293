"""The evaluation decides exactly as `mapnav goto` does: its capture is an observer, not a grounder wrapper."""

from __future__ import annotations

import numpy as np

from mapnav.episodes.runner import EvalCapture
from mapnav.grounding import Grounder, Heatmap, make_grounder
from mapnav.navigator import REACHED, NavConfig, Navigator
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world


class _CalibratedOracle(Grounder):
    """The oracle's heatmaps with a calibrated threshold of its own, counting prepare()."""

    name = "calibrated"
    refuse_threshold = 0.392

    def __init__(self, oracle) -> None:
        self.oracle = oracle
        self.prepared: list[str] = []

    def prepare(self, instructions) -> None:
        self.prepared.extend(instructions)

    def predict(self, view, instruction) -> Heatmap:
        return self.oracle.predict(view, instruction)


def test_capture_keeps_the_first_heatmap_and_every_plan_without_changing_the_decision():
    world = load_world("sweepers")
    instruction = "free space between the sweepers"
    with SimEnv(world) as env:
        env.reset()
        g = _CalibratedOracle(make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe))
        first = g.predict(env.observe(), instruction).values.copy()
        capture = EvalCapture()
        nav = Navigator(env, g, NavConfig(max_time_s=60.0), observers=[capture])
        assert nav.refusal_threshold == 0.392  # the grounder's own, not the default
        result = nav.run(instruction)
    assert g.prepared == [instruction]
    assert result.outcome == REACHED, result.reason
    assert capture.first_heatmap is not None and np.array_equal(capture.first_heatmap, first)
    assert len(capture.planned_paths) >= 1 and capture.planned_paths[0].shape[1] == 2
    assert np.hypot(*(capture.planned_paths[-1][-1] - np.asarray(result.goal_xy))) < 0.05
