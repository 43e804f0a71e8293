"""The map of named objects and the between goal placed from it (synthetic frames: boxes on a floor)."""

import math

import numpy as np
from shapely.geometry import Point, box

from mapnav.geometry import Pose2D
from mapnav.goals import GoalSelectionConfig, between_goal, between_goals, instance_goal
from mapnav.mapping import CostMap
from mapnav.mapping.referents import ReferentLayer
from mapnav.tasks.regions import strip_between
from test_mapping_frames import FIRST_BOX_ID, make_frame

LEFT = (3.0, 0.6, 0.0, 3.4, 1.0, 0.6)  # two crates 1.2 m apart, across the camera's view
RIGHT = (3.0, -1.0, 0.0, 3.4, -0.6, 0.6)
WALL = (5.0, -3.0, 0.0, 5.2, 3.0, 1.5)  # behind them: an object of another kind


def _heats(frame, lit: dict[int, float]) -> dict[str, np.ndarray]:
    """A 'crate' heatmap that lights the boxes of `lit` (box index -> heat)."""
    heat = np.zeros(frame.shape, np.float32)
    for n, v in lit.items():
        heat[frame.seg == FIRST_BOX_ID + n] = v
    return {"box": heat}


def _layer(frames_and_heats):
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    layer = ReferentLayer(cm, ("box",))
    for frame, heats in frames_and_heats:
        cm.update(frame)
        layer.add(frame, heats)
    return cm, layer


def test_instances_are_the_lit_objects_where_they_stand():
    f = make_frame(boxes=[LEFT, RIGHT, WALL])
    cm, layer = _layer([(f, _heats(f, {0: 0.9, 1: 0.8, 2: 0.1}))])
    inst = layer.instances("box", min_evidence=0.45, min_cells=5)
    assert len(inst) == 2  # the wall's faint heat is not a crate
    centres = sorted((i.footprint.centroid.x, i.footprint.centroid.y) for i in inst)
    assert abs(centres[0][1] - (-0.8)) < 0.25 and abs(centres[1][1] - 0.8) < 0.25
    for i in inst:  # the seen face, on the near side of each crate
        assert 2.9 <= i.footprint.centroid.x <= 3.2
    assert {round(i.evidence, 1) for i in inst} == {0.9, 0.8}


def test_evidence_is_a_range_weighted_mean_over_the_views():
    near, far = make_frame(Pose2D(1.5, 0.0, 0.0), boxes=[LEFT]), make_frame(Pose2D(-1.5, 0.0, 0.0), boxes=[LEFT])
    cm, layer = _layer([(near, _heats(near, {0: 1.0})), (far, _heats(far, {0: 0.0}))])
    (inst,) = layer.instances("box", min_evidence=0.3, min_cells=5)
    assert 0.5 < inst.evidence < 0.9  # the nearer view (1.5 m against 4.5 m) weighs more
    f = make_frame(boxes=[LEFT])
    assert ReferentLayer(cm, ("box",)).instances("box", 0.3) == []  # nothing added: nothing perceived
    cm2, layer2 = _layer([(f, {})])  # a view with no heatmap of the category: evidence 0 where it saw objects
    assert layer2.instances("box", 0.3) == []


def test_between_goal_stands_in_the_strip_of_the_two_crates():
    f = make_frame(boxes=[LEFT, RIGHT, WALL])
    cm, layer = _layer([(f, _heats(f, {0: 0.9, 1: 0.9}))])
    goal = between_goal(cm, layer, ("box", "box"), Pose2D(0.0, 0.0, 0.0), GoalSelectionConfig())
    assert goal is not None and goal.source == "gap"
    true_strip = strip_between(box(3.0, 0.6, 3.4, 1.0), box(3.0, -1.0, 3.4, -0.6))
    assert true_strip.contains(Point(goal.x, goal.y))
    assert abs(goal.y) < 0.1  # the middle of the gap, not its rim
    assert cm.cost_at((goal.x, goal.y)) < GoalSelectionConfig().max_goal_cost


def test_whole_instances_join_the_lit_ends_of_one_bench_and_never_two_crates():
    bench = (3.0, -0.8, 0.0, 3.4, 0.8, 0.5)  # 1.6 m across the view, seen face-on
    f = make_frame(boxes=[bench])
    on = f.seg == FIRST_BOX_ID
    cols = np.nonzero(on.any(axis=0))[0]
    third = (cols.max() - cols.min()) // 3
    heat = np.zeros(f.shape, np.float32)
    heat[:, : cols.min() + third] = 0.9  # its two ends lit, its middle not (seen, evidence 0)
    heat[:, cols.max() - third + 1:] = 0.9
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    layer = ReferentLayer(cm, ("bench",))
    cm.update(f)
    layer.add(f, {"bench": np.where(on, heat, 0.0).astype(np.float32)})
    assert len(layer.instances("bench", 0.45, 5)) == 2  # the lit faces
    (whole,) = layer.instances("bench", 0.45, 5, whole=True)
    assert whole.footprint.bounds[3] - whole.footprint.bounds[1] > 1.2
    f = make_frame(boxes=[LEFT, RIGHT])  # two crates 1.2 m apart: free floor between them
    cm, layer = _layer([(f, _heats(f, {0: 0.9, 1: 0.9}))])
    assert len(layer.instances("box", 0.45, 5, whole=True)) == 2


def test_between_goals_offer_every_usable_gap_tightest_first():
    beyond = (4.8, 1.4, 0.0, 5.2, 1.8, 0.6)  # a third crate beyond the left one: two wider gaps
    f = make_frame(boxes=[LEFT, RIGHT, beyond])
    cm, layer = _layer([(f, _heats(f, {0: 0.9, 1: 0.9, 2: 0.9}))])
    start = Pose2D(0.0, 0.0, 0.0)
    gaps = list(between_goals(cm, layer, ("box", "box"), start, GoalSelectionConfig()))
    assert len(gaps) == 3 and all(g.source == "gap" for g in gaps)
    assert abs(gaps[0].y) < 0.1  # left-right, 1.2 m apart: the tightest first
    left_beyond = strip_between(box(3.0, 0.6, 3.4, 1.0), box(4.8, 1.4, 5.2, 1.8))  # 1.46 m apart
    assert left_beyond.buffer(0.1).contains(Point(gaps[1].x, gaps[1].y))
    first = between_goal(cm, layer, ("box", "box"), start)
    assert (first.x, first.y) == (gaps[0].x, gaps[0].y)


def test_between_goal_needs_two_instances_and_a_gap_the_robot_fits():
    f = make_frame(boxes=[LEFT, RIGHT])
    cm, layer = _layer([(f, _heats(f, {0: 0.9}))])  # only one crate lit
    assert between_goal(cm, layer, ("box", "box"), Pose2D(0.0, 0.0, 0.0)) is None
    tight = [(3.0, 0.25, 0.0, 3.4, 0.65, 0.6), (3.0, -0.65, 0.0, 3.4, -0.25, 0.6)]  # a 0.5 m gap: the 0.5 m robot
    f = make_frame(boxes=tight)
    cm, layer = _layer([(f, _heats(f, {0: 0.9, 1: 0.9}))])
    assert between_goal(cm, layer, ("box", "box"), Pose2D(0.0, 0.0, 0.0)) is None


def test_instance_goal_stands_beside_the_instance_on_the_robots_side():
    f = make_frame(boxes=[LEFT, RIGHT])
    cm, layer = _layer([(f, _heats(f, {0: 0.9, 1: 0.9}))])
    (inst, _) = sorted(layer.instances("box", 0.45, 5), key=lambda i: -i.footprint.centroid.y)  # the left crate
    goal = instance_goal(cm, inst, Pose2D(0.0, 0.0, 0.0), GoalSelectionConfig())
    assert goal is not None and goal.source == "instance"
    crate = box(3.0, 0.6, 3.4, 1.0)
    assert crate.distance(Point(goal.x, goal.y)) <= 0.6  # inside the 0.6 m an `at` goal allows
    assert goal.x < 3.0  # on the near side, not round the back
    assert cm.cost_at((goal.x, goal.y)) < GoalSelectionConfig().max_goal_cost


def test_referent_relation_reads_between_nearest_and_farthest_only():
    from mapnav.grounding import Grounder
    from mapnav.nav.decision import referent_relation

    words = Grounder()  # understands nothing: the task parser reads the words
    assert referent_relation(words, "free space between the sweepers") == ("between", ("sweeper", "sweeper"))
    assert referent_relation(words, "go to the closest traffic cone") == ("nearest", ("cone",))
    assert referent_relation(words, "the farthest box") == ("farthest", ("box",))
    assert referent_relation(words, "stop in front of the sweeper") is None
    assert referent_relation(words, "go to the grand piano") is None  # nothing in the catalogue


def test_side_goal_stands_in_the_specs_side_box_of_the_completed_footprint():
    from mapnav.goals import side_goal
    from mapnav.mapping.referents import completed_footprint
    from mapnav.tasks.regions import side_box

    crate = (3.0, -0.25, 0.0, 3.5, 0.25, 0.5)  # the catalogue's 0.5 m box, its near face seen at x = 3
    f = make_frame(boxes=[crate])
    cm, layer = _layer([(f, _heats(f, {0: 0.9}))])
    (inst,) = layer.instances("box", 0.45, 5)
    start = Pose2D(0.0, 0.0, 0.0)
    done = completed_footprint(inst, start.xy)
    assert done.bounds[2] > 3.4 and abs(done.centroid.x - 3.25) < 0.1  # the hidden depth filled in
    true = box(3.0, -0.25, 3.5, 0.25)
    for side in ("behind", "left_of"):
        goal = side_goal(cm, layer, side, "box", start, start, GoalSelectionConfig())
        assert goal is not None and goal.source == "side"
        assert side_box(true, start, side).contains(Point(goal.x, goal.y)), (side, goal)
    assert side_goal(cm, ReferentLayer(cm, ("box",)), "behind", "box", start, start) is None  # nothing perceived


def test_side_snap_moves_a_goal_near_a_side_box_into_it_and_leaves_others():
    from dataclasses import replace

    from mapnav.goals import GoalCandidate, side_boxes, side_snap
    from mapnav.tasks.regions import side_box

    crate = (3.0, -0.25, 0.0, 3.5, 0.25, 0.5)
    f = make_frame(boxes=[crate])
    cm, layer = _layer([(f, _heats(f, {0: 0.9}))])
    start = Pose2D(0.0, 0.0, 0.0)
    cfg = GoalSelectionConfig()
    boxes = side_boxes(layer, "behind", "box", start, cfg)
    assert len(boxes) == 1
    true = side_box(box(3.0, -0.25, 3.5, 0.25), start, "behind")
    near = GoalCandidate(x=4.0, y=0.35, yaw=0.0, score=0.7, peak_xy=(4.0, 0.3), rank=2)  # 0.1 m beside the box
    assert not true.contains(Point(near.x, near.y))
    snapped = side_snap(cm, boxes, near, cfg)
    assert true.contains(Point(snapped.x, snapped.y)) and snapped.source == "side"
    assert (snapped.rank, snapped.score, snapped.peak_xy) == (2, 0.7, (4.0, 0.3))  # still that peak's candidate
    assert math.hypot(snapped.x - near.x, snapped.y - near.y) < 0.6  # the deep cell nearest the goal
    far = replace(near, x=4.0, y=1.5)  # 1.25 m off: another place, not a near miss
    assert side_snap(cm, boxes, far, cfg) == far
    assert side_snap(cm, boxes, near, replace(cfg, side_snap_m=0.0)) == near  # 0: off
    assert side_snap(cm, [], near, cfg) == near
