"""Ground-truth regions on hand-built worlds, checked against geometry worked out by hand."""

import math

import pytest
from shapely.geometry import Point, box

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.sim.world import ROBOT_RADIUS, PathSpec, World, WorldObject
from mapnav.tasks.regions import AT_DISTANCE, NEAR_DISTANCE, SIDE_FAR, SIDE_NEAR, evaluate
from mapnav.tasks.spec import GoalSpec

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def world(*objects, paths=(), bounds=(-2.0, -5.0, 12.0, 5.0)) -> World:
    return World(name="hand", kind="indoor", bounds=bounds, objects=list(objects), paths=list(paths))


def sweeper(x, y, yaw=0.0):
    return WorldObject(category="sweeper", pose=(x, y, yaw))  # 1.0 x 0.7 m box


def spec(relation, *objects, distance=None):
    return GoalSpec(relation=relation, objects=list(objects), distance=distance)


def test_between_two_boxes_is_the_gap_minus_inflation():
    # Footprints x in [2.5, 3.5], y in [-1.35, -0.65] and [0.65, 1.35]; the gap is y in [-0.65, 0.65],
    # clipped to the 1.0 m band across, minus 0.2 m inflation: exactly [2.5, 3.5] x [-0.45, 0.45].
    w = world(sweeper(3.0, -1.0), sweeper(3.0, 1.0))
    r = evaluate(spec("between", "sweeper", "sweeper"), w, ORIGIN)
    assert r.present and r.objects == ("sweeper_1", "sweeper_2") and r.anchors == ()
    expected = box(2.5, -0.45, 3.5, 0.45)
    assert r.geometry.symmetric_difference(expected).area < 1e-6
    assert r.contains(3.0, 0.0) and not r.contains(3.0, 0.5) and not r.contains(2.4, 0.0)
    for o in w.objects:
        assert r.geometry.intersection(o.footprint().buffer(ROBOT_RADIUS - 1e-6)).area < 1e-9
    assert r.target_xy == pytest.approx((3.0, 0.0), abs=1e-6)


def test_between_with_three_instances_takes_the_tightest_gap():
    w = world(sweeper(3.0, -1.0), sweeper(3.0, 1.0), sweeper(3.0, 4.0))  # gaps 1.3 m and 2.3 m
    r = evaluate(spec("between", "sweeper", "sweeper"), w, ORIGIN)
    assert r.objects == ("sweeper_1", "sweeper_2")
    r2 = evaluate(spec("between", "sweeper_2", "sweeper_3"), w, ORIGIN)
    assert r2.contains(3.0, 2.5) and not r2.contains(3.0, 0.0)


def test_between_needs_two_instances_and_reports_blocked_gaps():
    r = evaluate(spec("between", "sweeper", "sweeper"), world(sweeper(3.0, 0.0)), ORIGIN)
    assert not r.present and r.geometry.is_empty and "two distinct" in r.reason
    blocked = evaluate(spec("between", "sweeper", "sweeper"), world(sweeper(3.0, -0.5), sweeper(3.0, 0.5)), ORIGIN)
    assert blocked.present and blocked.geometry.is_empty and "no collision-free" in blocked.reason  # 0.3 m gap
    # A blocked tightest gap gives way to the next usable one.
    w = world(sweeper(3.0, -0.5), sweeper(3.0, 0.5), sweeper(3.0, 2.5))
    r = evaluate(spec("between", "sweeper", "sweeper"), w, ORIGIN)
    assert r.objects == ("sweeper_2", "sweeper_3") and r.geometry.symmetric_difference(box(2.5, 1.05, 3.5, 1.95)).area < 1e-6


def test_egocentric_sides_from_a_start_looking_along_x():
    # Chair 0.5 x 0.5 at (3, 0), viewer at the origin: view direction +x, viewer's left = +y.
    w = world(WorldObject(category="chair", pose=(3.0, 0.0, 0.0)))
    h = 0.25
    expect = {
        "in_front_of": box(3 - h - SIDE_FAR, -h, 3 - h - SIDE_NEAR, h),
        "behind": box(3 + h + SIDE_NEAR, -h, 3 + h + SIDE_FAR, h),
        "left_of": box(3 - h, h + SIDE_NEAR, 3 + h, h + SIDE_FAR),
        "right_of": box(3 - h, -h - SIDE_FAR, 3 + h, -h - SIDE_NEAR),
    }
    for relation, geom in expect.items():
        r = evaluate(spec(relation, "chair"), w, ORIGIN)
        assert r.present and r.anchors == ()
        assert r.geometry.symmetric_difference(geom).area < 1e-6, relation
        assert r.target_xy == pytest.approx(tuple(geom.centroid.coords[0]), abs=1e-6)


def test_egocentric_sides_turn_with_the_viewer():
    # Viewer north of the chair looking south (-y): its left is east (+x), the near side is north.
    w = world(WorldObject(category="chair", pose=(3.0, 0.0, 0.0)))
    north = Pose2D(3.0, 4.0, -math.pi / 2)
    left = evaluate(spec("left_of", "chair"), w, north)
    front = evaluate(spec("in_front_of", "chair"), w, north)
    assert left.target_xy[0] == pytest.approx(3.25 + (SIDE_NEAR + SIDE_FAR) / 2) and abs(left.target_xy[1]) < 1e-6
    assert front.target_xy[1] == pytest.approx(0.25 + (SIDE_NEAR + SIDE_FAR) / 2) and front.contains(3.0, 1.0)
    assert not front.contains(3.0, -1.0)


def test_at_and_near_rings():
    w = world(WorldObject(category="cone", pose=(4.0, 0.0, 0.0)))  # circle, radius 0.2
    at = evaluate(spec("at", "cone"), w, ORIGIN)
    near = evaluate(spec("near", "cone"), w, ORIGIN)
    assert at.anchors == ("cone_1",)
    # ring: from the inflated cone (0.2 + 0.2) out to 0.2 + 0.6
    ring = math.pi * ((0.2 + AT_DISTANCE) ** 2 - (0.2 + ROBOT_RADIUS) ** 2)
    assert at.geometry.area == pytest.approx(ring, rel=0.01)
    assert at.contains(4.0 + 0.7, 0.0) and not at.contains(4.0 + 0.9, 0.0) and not at.contains(4.0 + 0.3, 0.0)
    assert near.contains(4.0 + 1.6, 0.0) and not near.contains(4.0 + 1.8, 0.0)
    assert near.geometry.area == pytest.approx(math.pi * ((0.2 + NEAR_DISTANCE) ** 2 - 0.4**2), rel=0.01)


def test_nearest_and_farthest_pick_the_right_instance():
    w = world(*[WorldObject(category="cone", pose=(x, y, 0.0)) for x, y in [(5.0, 1.0), (2.0, -1.0), (9.0, 2.0)]])
    near = evaluate(spec("nearest", "cone"), w, ORIGIN)
    far = evaluate(spec("farthest", "cone"), w, ORIGIN)
    assert near.anchors == ("cone_2",) and far.anchors == ("cone_3",)
    assert Point(near.target_xy).distance(Point(2.0, -1.0)) < 0.8
    assert Point(far.target_xy).distance(Point(9.0, 2.0)) < 0.8
    # From the far end, the roles swap.
    back = Pose2D(11.0, 2.0, math.pi)
    assert evaluate(spec("nearest", "cone"), w, back).anchors == ("cone_3",)
    assert evaluate(spec("farthest", "cone"), w, back).anchors == ("cone_2",)


def test_along_lands_d_metres_along_the_path():
    path = PathSpec(id="walk", points=[(0.0, 0.0), (5.0, 0.0), (5.0, 4.0)], width=1.2)
    w = world(paths=[path])
    start = Pose2D(1.0, 0.3, 0.0)  # projects to s = 1, heading along the path
    r = evaluate(spec("along", "path", distance=6.0), w, start)  # s = 7: (5, 2) on the second leg
    assert r.objects == ("walk",) and r.target_xy == pytest.approx((5.0, 2.0), abs=1e-3)
    assert r.geometry.area == pytest.approx(math.pi * 0.6**2, rel=0.01)  # the disc fits the corridor
    end = evaluate(spec("along", "walk"), w, start)  # no distance: the far end, clipped to the corridor
    assert end.contains(5.0, 3.7) and not end.contains(5.0, 3.0)
    clamped = evaluate(spec("along", "path", distance=50.0), w, start)
    assert clamped.geometry.equals(end.geometry)
    backwards = evaluate(spec("along", "path", distance=0.5), w, Pose2D(1.0, 0.3, math.pi))
    assert backwards.contains(0.5, 0.0) and not backwards.contains(1.5, 0.0)


def test_along_picks_the_nearest_path_and_reports_missing_ones():
    a = PathSpec(id="a", points=[(0.0, 3.0), (8.0, 3.0)])
    b = PathSpec(id="b", points=[(0.0, -1.0), (8.0, -1.0)])
    w = world(paths=[a, b])
    assert evaluate(spec("along", "path", distance=2.0), w, ORIGIN).objects == ("b",)
    assert evaluate(spec("along", "a", distance=2.0), w, ORIGIN).target_xy == pytest.approx((2.0, 3.0), abs=1e-3)
    assert not evaluate(spec("along", "path", distance=2.0), world(), ORIGIN).present
    with pytest.raises(MapnavError, match="no path 'c'"):
        evaluate(spec("along", "c"), w, ORIGIN)


def test_free_space_in_excludes_obstacles():
    rug = WorldObject(category="rug", pose=(4.0, 0.0, 0.0))  # 2.0 x 1.4 m, flat
    chair = WorldObject(category="chair", pose=(4.0, 0.0, 0.0))  # 0.5 x 0.5 m on the rug
    w = world(rug, chair)
    r = evaluate(spec("free_space_in", "rug"), w, ORIGIN)
    inflated_chair = chair.footprint().buffer(ROBOT_RADIUS, quad_segs=8)
    assert r.geometry.area == pytest.approx(2.0 * 1.4 - inflated_chair.area, rel=1e-6)
    assert not r.contains(4.0, 0.0) and not r.contains(4.0, 0.4) and r.contains(4.0, 0.6) and r.contains(3.1, 0.0)
    room = evaluate(spec("free_space_in", "room"), w, ORIGIN)
    assert room.geometry.equals(w.free_space) and not room.contains(4.0, 0.0)


def test_absent_things_expect_a_refusal():
    w = world(sweeper(3.0, 0.0))
    for s in [spec("at", "grand_piano"), spec("near", "chair"), spec("nearest", "cone"),
              spec("between", "sweeper", "bicycle"), spec("free_space_in", "rug"), spec("left_of", "sofa")]:
        r = evaluate(s, w, ORIGIN)
        assert not r.present and r.geometry.is_empty and r.reason.startswith("no "), (s, r.reason)
    assert "grand piano" in evaluate(spec("at", "grand_piano"), w, ORIGIN).reason
    with pytest.raises(MapnavError, match="no object 'sweeper_7'"):
        evaluate(spec("at", "sweeper_7"), w, ORIGIN)
