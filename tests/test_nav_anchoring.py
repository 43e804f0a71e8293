"""View-relative goals stay anchored to the view they were grounded in (one closed-loop test per family).

The grounder here is the oracle re-evaluated from the robot's *current* pose at every view: exactly
what re-grounding "left of the chair" or "4 m along the path" in each new view does. Without
anchoring, "4 m down the walkway" runs ahead of the robot (it stopped 7.9 m off the region seen from
the start); anchored, the robot ends in the region as seen from the start. (In these scenes the other
families' regions move little as the robot drives; their tests hold the behaviour, the along test is
the one that fails without anchoring.)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mapnav.geometry import Pose2D
from mapnav.grounding import Grounder
from mapnav.nav.decision import view_relative_relation
from mapnav.navigator import REACHED, NavConfig, Navigator
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world
from mapnav.tasks.oracle import OracleGrounder
from mapnav.tasks.phrasings import parse
from mapnav.tasks.regions import evaluate


class CurrentViewOracle(OracleGrounder):
    """The oracle's region for the spec as seen from wherever the robot is now (no anchoring of its own)."""

    name = "current-view-oracle"

    def __init__(self, world, env, spec, frame_source) -> None:
        super().__init__(world, env.pose, frame_source, spec=spec)
        self.env = env

    def region_for(self, instruction: str):
        return evaluate(self.spec, self.world, self.env.pose)


def _run(world_name: str, start: tuple[float, float, float], instruction: str, max_time: float = 60.0,
         config: NavConfig | None = None, observers=()):
    spec = parse(instruction)
    assert spec is not None, instruction
    world = load_world(world_name, 0)
    with SimEnv(world) as env:
        env.reset(Pose2D(*start))
        frames = {}

        def latest():
            return frames["f"]

        grounder = CurrentViewOracle(world, env, spec, latest)
        observe = env.observe

        def observe_and_keep():
            frames["f"] = observe()
            return frames["f"]

        env.observe = observe_and_keep
        region = evaluate(spec, world, env.pose)  # as seen from the start: what the instruction meant
        config = config or NavConfig()
        result = Navigator(env, grounder, replace(config, max_time_s=max_time, seed=0), observers=observers).run(instruction)
    _, x, y, _ = result.trajectory[-1]
    return result, region, (x, y)


CASES = {  # family: (world, start, instruction)
    "along": ("park", (0.0, 0.0, 0.0), "drive 4 metres down the walkway"),
    "in_front_of/behind": ("sweepers", (1.5, 4.0, 0.0), "stop in front of the sweeper"),
    "left_of/right_of": ("sweepers", (1.5, 4.0, 0.0), "the spot left of the chair"),
    "nearest/farthest": ("sweepers", (1.5, 4.0, 0.0), "the closest sweeper to you"),
}


@pytest.mark.parametrize("family", list(CASES))
def test_a_view_relative_goal_ends_in_the_region_seen_from_the_start(family: str) -> None:
    world, start, instruction = CASES[family]
    assert view_relative_relation(Grounder(), instruction) == parse(instruction).relation  # the parser's
    result, region, (x, y) = _run(world, start, instruction)
    assert result.outcome == REACHED, result.reason
    assert any("is view-relative: the goal is anchored" in e for e in result.events)
    assert region.distance_to(x, y) <= 0.1, (family, region.distance_to(x, y))


def test_a_frozen_anchored_goal_takes_no_later_view_into_its_layer() -> None:
    """anchor_frozen: once "4 m down the walkway" is anchored, the views re-grounded on the way (each
    measuring 4 m from where the robot is then) leave the goal layer as the anchor view made it; the
    obstacle layer still takes them, and the robot ends in the region seen from the start."""
    from mapnav.observers import NavObserver

    class Layers(NavObserver):
        def __init__(self) -> None:
            self.anchored: list[tuple[int, float, int]] = []  # (frames, affordance sum, obstacle cells known)

        def on_costmap(self, cm) -> None:
            if cm.anchored is not None:
                self.anchored.append((cm.frames, float(cm.affordance.sum()), int((cm.occupancy >= 0).sum())))

    layers = Layers()
    world, start, instruction = CASES["along"]
    result, region, (x, y) = _run(world, start, instruction, config=NavConfig(anchor_frozen=("along",)),
                                  observers=[layers])
    assert result.outcome == REACHED, result.reason
    assert any("later views only reveal obstacles" in e for e in result.events)
    assert region.distance_to(x, y) <= 0.1, region.distance_to(x, y)
    assert len(layers.anchored) >= 3  # views were taken on the way
    sums = np.array([s for _, s, _ in layers.anchored])
    assert sums.min() > 0 and np.allclose(sums, sums[0])  # the goal layer never changed
    known = [k for _, _, k in layers.anchored]
    assert known[-1] > known[0]  # while the map kept growing


def test_a_closer_look_does_not_move_a_frozen_goal_to_where_it_was_looked_from() -> None:
    """A weak "4 m down the walkway" (half confidence until the robot has driven 1.5 m; nothing in the
    look-around's other directions) gets a closer look; the views on the way, re-grounded from where the
    robot is then, are sure (1.0) but measure 4 m from there. The goal keeps the start views' meaning: the
    robot ends in the region seen from the start."""
    import dataclasses
    import math

    from mapnav.geometry import wrap_angle
    from mapnav.goals import RefusalPolicy
    from mapnav.grounding import Heatmap

    class SureOnceMoved(CurrentViewOracle):
        def _sureness(self) -> float:
            pose = self.env.pose
            if abs(wrap_angle(pose.yaw - self.start.yaw)) > 0.5:
                return 0.0
            return 1.0 if math.hypot(pose.x - self.start.x, pose.y - self.start.y) >= 1.5 else 0.5

        def predict(self, view, instruction):
            heat = super().predict(view, instruction)
            return Heatmap(heat.values * self._sureness(), calibrated_confidence=heat.confidence * self._sureness())

        def predict_ground(self, view, instruction):
            ground = super().predict_ground(view, instruction)
            return None if ground is None else dataclasses.replace(ground, values=ground.values * self._sureness())

    world_name, start, instruction = CASES["along"]
    spec = parse(instruction)
    world = load_world(world_name, 0)
    with SimEnv(world) as env:
        env.reset(Pose2D(*start))
        frames = {}
        grounder = SureOnceMoved(world, env, spec, lambda: frames["f"])
        observe = env.observe

        def observe_and_keep():
            frames["f"] = observe()
            return frames["f"]

        env.observe = observe_and_keep
        region = evaluate(spec, world, env.pose)
        config = NavConfig(max_time_s=60.0, seed=0, refusal=RefusalPolicy(threshold=0.8), anchor_frozen=("along",))
        result = Navigator(env, grounder, config).run(instruction)
    _, x, y, _ = result.trajectory[-1]
    assert result.looked_closer and result.outcome == REACHED, result.events
    assert region.distance_to(x, y) <= 0.1, region.distance_to(x, y)


def test_anchor_frozen_names_view_relative_relations_only() -> None:
    from mapnav.errors import MapnavError

    assert NavConfig().anchor_frozen == ()
    assert NavConfig(anchor_frozen=["along", "nearest"]).anchor_frozen == ("along", "nearest")
    with pytest.raises(MapnavError, match="'between' is not a view-relative relation"):
        NavConfig(anchor_frozen=("between",))


def test_relations_that_do_not_depend_on_the_viewpoint_are_not_anchored() -> None:
    for text in ("go to the chair", "hang around the shelving unit", "the space between both sweepers"):
        assert parse(text) is not None and view_relative_relation(Grounder(), text) is None, text


def test_what_the_grounder_understood_decides_before_the_parser() -> None:
    from mapnav.grounding import Understanding

    class Says(Grounder):
        def __init__(self, relation):
            self.relation = relation

        def understand(self, instruction):
            return Understanding(self.relation, ("chair",), 0.9)

    assert view_relative_relation(Says("left_of"), "go to the chair") == "left_of"
    assert view_relative_relation(Says("at"), "the spot left of the chair") is None


def test_a_goal_d_metres_along_the_path_stands_about_d_metres_from_where_it_was_told() -> None:
    """A grounder that lights the whole walkway for "drive 4 metres down the walkway": the anchored goal
    stands in the along band, 0.7-1.08 x 4 m from the start in a straight line; with the band opened wide
    it stands wherever the lit walkway gives the best goal."""
    from mapnav.tasks.regions import Region

    class WholeWalkway(OracleGrounder):
        name = "whole-walkway"

        def region_for(self, instruction: str) -> Region:
            (path,) = self.world.paths
            strip = path.line().buffer(path.width / 2.0).intersection(self.world.free_space)
            return Region(strip, True, "the whole walkway", objects=(path.id,), target_xy=(0.0, 0.0))

    instruction = "drive 4 metres down the walkway"
    reached = {}
    for name, cfg in {"band": NavConfig(), "wide": NavConfig(along_band_min=0.0, along_band_max=100.0)}.items():
        world = load_world("park", 0)
        with SimEnv(world) as env:
            env.reset(Pose2D(0.0, 0.0, 0.0))
            grounder = WholeWalkway(world, env.pose, env.observe)
            result = Navigator(env, grounder, replace(cfg, max_time_s=60.0, seed=0)).run(instruction)
        assert result.outcome == REACHED, (name, result.reason)
        _, x, y, _ = result.trajectory[-1]
        reached[name] = (float(np.hypot(x, y)), result.events)
    d, events = reached["band"]
    assert 0.7 * 4 - 0.1 <= d <= 1.08 * 4 + 0.1, d
    assert any("2.8-4.3 m from where it was told (4 m along)" in e for e in events)
    assert not 0.7 * 4 - 0.1 <= reached["wide"][0] <= 1.08 * 4 + 0.1, reached["wide"][0]  # the band made the difference
