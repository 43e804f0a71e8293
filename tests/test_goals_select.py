import math

import numpy as np
import pytest

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.goals import ACCEPT, LOOK_AROUND, LOOK_CLOSER, REFUSE, GoalSelectionConfig, RefusalPolicy, select_goals
from mapnav.mapping import CostMap
from mapnav.mapping.costmap import CELL_FREE, CELL_OCCUPIED, INSCRIBED
from test_mapping_frames import make_frame


def _free_map(size=8.0):
    cm = CostMap((0.0, 0.0), (size, size))
    cm.set_occupancy(np.argwhere(np.ones(cm.shape, bool)), CELL_FREE)
    return cm


def _blob(cm, xy, value, sigma=0.15):
    g = cm.cell_to_world(np.argwhere(np.ones(cm.shape, bool))).reshape(cm.height, cm.width, 2)
    return value * np.exp(-((g - np.asarray(xy)) ** 2).sum(-1) / (2 * sigma**2))


def _with_heat(cm, *blobs):
    heat = np.maximum.reduce([_blob(cm, xy, v) for xy, v in blobs])
    cm.fuse_affordance(heat, np.ones(cm.shape, np.float32))
    return cm


def test_separated_peaks_are_kept_close_ones_suppressed_best_first():
    cm = _with_heat(_free_map(), ((2.0, 2.0), 0.9), ((6.0, 2.0), 0.7), ((2.4, 2.3), 0.8), ((4.0, 6.0), 0.5))
    goals = select_goals(cm, Pose2D(4.0, 4.0, 0.0), GoalSelectionConfig(k=5, min_separation_m=1.0))
    peaks = [g.peak_xy for g in goals]
    assert [g.rank for g in goals] == list(range(len(goals)))
    assert len(goals) == 3  # (2.4, 2.3) is 0.5 m from the best peak: suppressed
    assert [round(g.score, 1) for g in goals] == [0.9, 0.7, 0.5]
    for (px, py), (ex, ey) in zip(peaks, [(2.0, 2.0), (6.0, 2.0), (4.0, 6.0)]):
        assert math.hypot(px - ex, py - ey) < 0.15
    for g in goals:  # free peak: the goal sits on its mass, facing along the approach
        assert math.hypot(g.x - g.mass_xy[0], g.y - g.mass_xy[1]) < 0.05 and g.goal_cost == 0
    assert len(select_goals(cm, Pose2D(4.0, 4.0, 0.0), GoalSelectionConfig(k=2))) == 2
    assert len(select_goals(cm, Pose2D(4.0, 4.0, 0.0), GoalSelectionConfig(k=5, min_separation_m=0.3))) == 4


def test_peak_on_an_obstacle_gets_a_free_goal_on_the_robot_side():
    cm = _free_map()
    ii, jj = np.nonzero(np.ones(cm.shape, bool))
    xy = cm.cell_to_world(np.stack([ii, jj], 1))
    chair = (np.abs(xy[:, 0] - 5.0) <= 0.25) & (np.abs(xy[:, 1] - 4.0) <= 0.25)
    cm.set_occupancy(np.stack([ii, jj], 1)[chair], CELL_OCCUPIED)
    _with_heat(cm, ((5.0, 4.0), 0.8))
    robot = Pose2D(2.0, 4.0, 0.0)
    [g] = select_goals(cm, robot, GoalSelectionConfig(k=1))
    assert math.hypot(g.peak_xy[0] - 5.0, g.peak_xy[1] - 4.0) < 0.1
    assert cm.cost_at((g.x, g.y)) < 200  # free enough to stand on (max_goal_cost)
    assert g.x < 5.0 - 0.25 and abs(g.y - 4.0) < 0.3  # in front of the chair, facing the robot's side
    assert g.offset_m < 1.0
    assert abs(g.yaw) < 0.3  # facing the peak (+x)


def test_unknown_cells_can_be_goals_unless_forbidden():
    cm = CostMap((0.0, 0.0), (6.0, 6.0))  # never observed: all unknown
    _with_heat(cm, ((4.0, 3.0), 0.6))
    [g] = select_goals(cm, Pose2D(1.0, 3.0, 0.0))
    assert g.goal_cost == 255
    assert select_goals(cm, Pose2D(1.0, 3.0, 0.0), GoalSelectionConfig(allow_unknown=False)) == []


def test_goals_from_a_real_projected_heatmap():
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    f = make_frame(boxes=[(3.0, -0.4, 0.0, 3.4, 0.4, 0.8)])
    hm = (f.seg == 1).astype(np.float32) * 0.9  # "the box": heat on the box's pixels
    cm.update(f, hm)
    goals = select_goals(cm, f.robot_pose, GoalSelectionConfig(k=3))
    assert goals and goals[0].score > 0.5
    g = goals[0]
    assert abs(g.peak_xy[0] - 3.0) < 0.2  # heat lands on the box face (its footprint boundary)
    assert cm.cost_at((g.x, g.y)) < INSCRIBED
    assert g.x < 3.0 - 0.2  # stands in front of the box


def test_refusal_policy_sequence():
    p = RefusalPolicy(threshold=0.4, look_around_views=6, closer_look_ratio=0.0, look_around_first=False,
                      explorations=0)
    assert p.decide(0.7, looked_around=False).action == ACCEPT
    d = p.decide(0.2, looked_around=False)
    assert d.action == LOOK_AROUND and d.refusal is None
    d = p.decide(0.2, looked_around=True)
    assert d.action == REFUSE and d.refusal.confidence == pytest.approx(0.2)
    assert "0.20" in d.refusal.reason and "0.40" in d.refusal.reason and "\n" not in d.refusal.reason
    assert p.decide(0.45, looked_around=True).action == ACCEPT
    d = p.decide(None, looked_around=True)
    assert d.action == REFUSE and "nothing" in d.refusal.reason
    assert RefusalPolicy(0.4, look_around_views=0).decide(0.1, looked_around=False).action == REFUSE


def test_refusal_policy_closer_look_comes_after_looking_around():
    p = RefusalPolicy(threshold=0.4, look_around_views=6, closer_look_ratio=0.5, explorations=0)
    assert p.decide(0.25, looked_around=False).action == LOOK_AROUND
    assert p.decide(0.25, looked_around=True).action == LOOK_CLOSER  # 0.25 >= 0.5 * 0.4
    assert p.decide(0.15, looked_around=True).action == REFUSE  # too weak to be worth the drive
    assert p.decide(None, looked_around=True).action == REFUSE
    d = p.decide(0.25, looked_around=True, looked_closer=True)
    assert d.action == REFUSE and "closer look" in d.refusal.reason
    assert p.decide(0.45, looked_around=True, looked_closer=True).action == ACCEPT
    assert RefusalPolicy(0.4, 6, closer_look_ratio=0.0, explorations=0).decide(0.25, looked_around=True).action == REFUSE  # 0: off
    with pytest.raises(MapnavError):
        RefusalPolicy(0.4, 6, closer_look_ratio=1.5)


def test_refusal_policy_look_around_first():
    p = RefusalPolicy(threshold=0.4, look_around_views=6, explorations=0)  # the default: look around first
    assert p.decide(0.9, looked_around=False).action == LOOK_AROUND  # confident, but the map sees one way
    assert p.decide(0.9, looked_around=True).action == ACCEPT
    assert p.decide(0.1, looked_around=True).action == REFUSE
    assert RefusalPolicy(0.4, look_around_views=0, look_around_first=True).decide(
        0.9, looked_around=False).action == ACCEPT  # no views to turn through


def test_look_around_yaws_cover_the_circle():
    yaws = RefusalPolicy(look_around_views=6).look_around_yaws(0.5)
    assert len(yaws) == 5
    steps = np.diff(np.unwrap([0.5, *yaws]))
    assert np.allclose(steps, math.pi / 3)
    with pytest.raises(MapnavError):
        RefusalPolicy(threshold=1.5)


def test_goal_sits_inside_the_region_core_not_in_the_heatmap_tail():
    # A region x in [4, 6], y in [3, 5], hottest at its near edge (seen closest, densest), with a 0.3 m
    # Gaussian tail outside it, as a mask target's fall-off gives once projected onto the ground.
    cm = _free_map()
    g = cm.cell_to_world(np.argwhere(np.ones(cm.shape, bool))).reshape(cm.height, cm.width, 2)
    x, y = g[..., 0], g[..., 1]
    d = np.hypot(np.maximum(np.maximum(4.0 - x, x - 6.0), 0.0), np.maximum(np.maximum(3.0 - y, y - 5.0), 0.0))
    inside = 1.0 - 0.2 * np.clip(x - 4.0, 0.0, 2.0) - 0.02 * np.abs(y - 4.0)
    heat = np.where(d > 0, np.exp(-d**2 / (2 * 0.3**2)), inside).astype(np.float32)
    cm.fuse_affordance(heat, np.ones(cm.shape, np.float32))
    robot = Pose2D(1.0, 4.0, 0.0)
    [core] = select_goals(cm, robot, GoalSelectionConfig(k=1))
    [half] = select_goals(cm, robot, GoalSelectionConfig(k=1, core_fraction=0.5))
    assert abs(core.peak_xy[0] - 4.0) < 0.15  # the peak is on the near rim
    tolerance = 0.15  # the navigator's goal tolerance: the robot may stop anywhere this close to the goal
    assert core.x - tolerance > 4.0  # anywhere it stops is inside the region
    assert half.x - tolerance < 4.0 < core.x  # the half-peak "interior" reaches into the tail: it may not be


def test_refusal_policy_explores_before_refusing():
    from mapnav.goals import EXPLORE

    p = RefusalPolicy(threshold=0.4, look_around_views=6, closer_look_ratio=0.5, explorations=2)
    assert p.decide(0.1, looked_around=False).action == LOOK_AROUND  # first look around where it stands
    assert p.decide(0.1, looked_around=True).action == EXPLORE  # too faint for a closer look: explore
    assert p.decide(0.25, looked_around=True).action == LOOK_CLOSER  # a closer look comes first
    assert p.decide(0.25, looked_around=True, looked_closer=True).action == EXPLORE
    assert "closer look, exploring once" in p.decide(0.25, True, looked_closer=True, explored=1, may_explore=False).refusal.reason
    assert p.decide(0.1, looked_around=True, explored=1).action == EXPLORE
    d = p.decide(0.1, looked_around=True, explored=2)
    assert d.action == REFUSE and "and exploring twice" in d.refusal.reason
    assert p.decide(0.1, looked_around=True, may_explore=False).action == REFUSE  # no time left for it
    assert p.decide(0.5, looked_around=True, explored=1).action == ACCEPT
    assert RefusalPolicy(0.4, 6, explorations=0).decide(0.1, looked_around=True).action == REFUSE  # off
    assert RefusalPolicy(0.4, 6).decide(0.1, looked_around=True).action == EXPLORE  # the default: twice
    # no view matched at all (the grounder left no evidence, as for words naming nothing a world has):
    # there is no best view to drive towards, so it refuses after looking around
    d = p.decide(None, looked_around=True)
    assert d.action == REFUSE and d.refusal.reason == "nothing matches the instruction after looking around (6 views)"
    for bad in ({"explorations": -1}, {"explore_m": 0.0}):
        with pytest.raises(MapnavError):
            RefusalPolicy(0.4, 6, **bad)


def test_refusal_policy_explores_for_a_named_object_the_map_does_not_hold():
    """A confident match whose named object is not on the map: explore for it (within the explorations),
    then accept; never before the look around, never without time, and never when the map holds it."""
    from mapnav.goals import FIND

    p = RefusalPolicy(threshold=0.4, look_around_views=6, explorations=2)
    assert p.find_named  # the default
    assert p.decide(0.6, looked_around=False, named_mapped=False).action == LOOK_AROUND
    assert p.decide(0.6, looked_around=True, named_mapped=False).action == FIND
    assert p.decide(0.6, looked_around=True, explored=1, named_mapped=False).action == FIND
    assert p.decide(0.6, looked_around=True, explored=2, named_mapped=False).action == ACCEPT  # spent
    assert p.decide(0.6, looked_around=True, named_mapped=False, may_explore=False).action == ACCEPT
    assert p.decide(0.6, looked_around=True, named_mapped=True).action == ACCEPT
    assert RefusalPolicy(0.4, 6, find_named=False).decide(0.6, True, named_mapped=False).action == ACCEPT
    assert p.decide(0.1, looked_around=True, named_mapped=False).action != FIND  # a faint match explores as before


def test_exploration_goals_go_as_far_as_the_map_lets_towards_the_heading():
    from mapnav.goals import exploration_goals

    cm = _free_map(12.0)
    robot = Pose2D(2.0, 6.0, 0.0)
    goals = exploration_goals(cm, robot, 0.0, 6.0, max_goal_cost=200)
    assert goals and goals[0].source == "explore" and goals[0].score == 0.0
    assert goals[0].x == pytest.approx(8.0, abs=0.06) and goals[0].y == pytest.approx(6.0, abs=0.06)  # straight on
    ii, jj = np.nonzero(np.ones(cm.shape, bool))
    xy = cm.cell_to_world(np.stack([ii, jj], 1))
    wall = (np.abs(xy[:, 0] - 5.0) <= 0.1) & (np.abs(xy[:, 1] - 6.0) <= 1.0)  # a wall 3 m ahead, 2 m wide
    cm.set_occupancy(np.stack([ii, jj], 1)[wall], CELL_OCCUPIED)
    goals = exploration_goals(cm, robot, 0.0, 6.0, max_goal_cost=200)
    best = goals[0]
    assert math.hypot(best.x - robot.x, best.y - robot.y) > 4.0  # round the wall's end, not into it
    assert abs(best.yaw) in (pytest.approx(0.3), pytest.approx(0.6))
    ahead = [g for g in goals if g.yaw == 0.0]
    assert ahead and ahead[0].x < 5.0 - 0.1 - 0.2 - 0.4  # straight on stops half a metre short of the wall's inflation
    assert [g.rank for g in goals] == list(range(len(goals)))
    boxed = _free_map(12.0)
    ring = np.hypot(xy[:, 0] - 2.0, xy[:, 1] - 6.0) <= 1.2
    boxed.set_occupancy(np.stack([ii, jj], 1)[~ring], CELL_OCCUPIED)
    assert exploration_goals(boxed, robot, 0.0, 6.0, max_goal_cost=200) == []  # nowhere 1.5 m away
