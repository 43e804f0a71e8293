"""region_mask / object_box on an analytic frame (ground plane + boxes ray-cast by hand), the oracle
grounder on the same frame, and one real PyBullet frame."""

import math

import numpy as np
import pytest

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.grounding import make_grounder
from mapnav.sim.frame import Frame
from mapnav.sim.world import World, WorldObject
from mapnav.tasks.masks import object_box, region_mask
from mapnav.tasks.oracle import OracleGrounder
from mapnav.tasks.regions import evaluate
from mapnav.tasks.spec import GoalSpec

W, H, F = 160, 120, 100.0
CAM_XYZ = np.array([0.0, 0.0, 1.2])
PITCH = math.radians(25.0)  # down from horizontal, looking along +x
FAR = 20.0
ORIGIN = Pose2D(0.0, 0.0, 0.0)

WORLD = World(name="analytic", kind="indoor", bounds=(-1.0, -4.0, 10.0, 4.0), objects=[
    WorldObject(category="sweeper", pose=(3.0, -1.0, 0.0)),  # x [2.5, 3.5], y [-1.35, -0.65], h 0.75
    WorldObject(category="sweeper", pose=(3.0, 1.0, 0.0)),   # x [2.5, 3.5], y [0.65, 1.35]
    WorldObject(category="box", pose=(1.8, 0.25, 0.0)),      # x [1.55, 2.05], y [0, 0.5], h 0.5: hides part of the gap
])
BODY_NAMES = {0: "floor", 1: "sweeper_1", 2: "sweeper_2", 3: "box_1"}


def _camera() -> tuple[np.ndarray, np.ndarray]:
    """K [3,3] and T_world_cam [4,4] (OpenCV axes: x right, y down, z forward)."""
    K = np.array([[F, 0.0, W / 2], [0.0, F, H / 2], [0.0, 0.0, 1.0]])
    z = np.array([math.cos(PITCH), 0.0, -math.sin(PITCH)])
    x = np.array([0.0, -1.0, 0.0])
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], axis=1)
    T[:3, 3] = CAM_XYZ
    return K, T


def _ray_box(o, d, lo, hi):
    """Slab test: entry distance t [H, W] of rays o + t d into the box [lo, hi], inf on a miss."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    tmin = np.nanmax(np.minimum(t1, t2), axis=-1)
    tmax = np.nanmin(np.maximum(t1, t2), axis=-1)
    return np.where((tmax >= tmin) & (tmin > 0), tmin, np.inf)


def analytic_frame(floating=()) -> tuple[Frame, np.ndarray, np.ndarray]:
    """The frame, the analytic ground hit xy [H, W, 2] and whether the ground is the first hit [H, W].

    `floating`: extra (lo_xyz, hi_xyz) boxes in the scene but not in WORLD (body ids 4, 5, ...)."""
    K, T = _camera()
    u, v = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    rays = np.stack([(u - W / 2) / F, (v - H / 2) / F, np.ones_like(u)], -1) @ T[:3, :3].T  # z_cam = 1
    t_ground = np.where(rays[..., 2] < 0, -CAM_XYZ[2] / np.where(rays[..., 2] < 0, rays[..., 2], -1), np.inf)
    ts = [t_ground]
    for o in WORLD.objects:
        (x, y), (l, w_, h) = o.xy, o.dims
        ts.append(_ray_box(CAM_XYZ, rays, np.array([x - l / 2, y - w_ / 2, 0.0]), np.array([x + l / 2, y + w_ / 2, h])))
    for lo, hi in floating:
        ts.append(_ray_box(CAM_XYZ, rays, np.array(lo), np.array(hi)))
    t = np.stack(ts)  # [4, H, W]; depth along the optical axis = t (rays have z_cam = 1)
    first = np.argmin(t, axis=0)
    depth = np.min(t, axis=0)
    hit = depth < FAR
    seg = np.where(hit, first, -1).astype(np.int32)  # 0 floor, 1.. objects in order = BODY_NAMES
    frame = Frame(rgb=np.zeros((H, W, 3), np.uint8), depth=np.where(hit, depth, FAR).astype(np.float32), seg=seg,
                  K=K, T_world_cam=T, time=0.0, robot_pose=ORIGIN, near=0.05, far=FAR, body_names=BODY_NAMES)
    ground_xy = CAM_XYZ[:2] + rays[..., :2] * np.where(np.isfinite(t_ground), t_ground, 0.0)[..., None]
    return frame, ground_xy, hit & (first == 0)


def _in_rect(xy, x0, y0, x1, y1, margin=0.0):
    x, y = xy[..., 0], xy[..., 1]
    return (x > x0 + margin) & (x < x1 - margin) & (y > y0 + margin) & (y < y1 - margin)


def test_between_mask_marks_exactly_the_visible_gap():
    frame, gxy, ground_first = analytic_frame()
    region = evaluate(GoalSpec(relation="between", objects=["sweeper", "sweeper"]), WORLD, ORIGIN)
    mask = region_mask(region, frame)
    assert mask.shape == (H, W) and mask.dtype == bool
    # The region is exactly [2.5, 3.5] x [-0.45, 0.45] (see test_tasks_regions); compare away from its edges.
    expected = ground_first & _in_rect(gxy, 2.5, -0.45, 3.5, 0.45)
    edge = _in_rect(gxy, 2.5, -0.45, 3.5, 0.45, margin=-1e-3) & ~_in_rect(gxy, 2.5, -0.45, 3.5, 0.45, margin=1e-3)
    assert np.array_equal(mask & ~edge, expected & ~edge)
    hidden = _in_rect(gxy, 2.5, -0.45, 3.5, 0.45) & np.isfinite(gxy[..., 0]) & (frame.seg == 3)
    assert expected.sum() > 150 and hidden.sum() > 10  # part of the gap is behind the box: not marked
    assert not (mask & (frame.seg == 3)).any()


def test_points_above_the_ground_are_not_marked():
    # A box hovering 0.3-0.5 m over the gap (in the scene, not in WORLD): its xy lies inside the region,
    # but its pixels see it, not the floor.
    frame, gxy, ground_first = analytic_frame(floating=[((2.8, -0.3, 0.3), (3.2, 0.3, 0.5))])
    region = evaluate(GoalSpec(relation="between", objects=["sweeper", "sweeper"]), WORLD, ORIGIN)
    mask = region_mask(region, frame)
    hover = frame.seg == 4
    assert hover.sum() > 30 and not (mask & hover).any()
    expected = ground_first & _in_rect(gxy, 2.5, -0.45, 3.5, 0.45)
    edge = _in_rect(gxy, 2.5, -0.45, 3.5, 0.45, margin=-1e-3) & ~_in_rect(gxy, 2.5, -0.45, 3.5, 0.45, margin=1e-3)
    assert np.array_equal(mask & ~edge, expected & ~edge)


def test_at_mask_adds_the_anchor_object_pixels():
    frame, gxy, ground_first = analytic_frame()
    region = evaluate(GoalSpec(relation="at", objects=["sweeper_1"]), WORLD, ORIGIN)
    mask = region_mask(region, frame)
    assert (frame.seg == 1).sum() > 100 and mask[frame.seg == 1].all()
    assert not mask[frame.seg == 2].any() and not mask[frame.seg == 3].any()
    on_ground = mask & (frame.seg == 0)
    fp = WORLD.objects[0].footprint()
    from shapely import distance, points

    d = distance(fp, points(gxy[on_ground]))  # marked ground lies 0.2..0.6 m from the footprint
    assert on_ground.sum() > 50 and d.min() >= 0.2 - 1e-3 and d.max() <= 0.6 + 1e-3


def test_object_box_matches_the_projected_box():
    frame, _, _ = analytic_frame()
    o = WORLD.objects[0]
    (x, y), (l, w_, h) = o.xy, o.dims
    corners = np.array([[x + sx * l / 2, y + sy * w_ / 2, z] for sx in (-1, 1) for sy in (-1, 1) for z in (0, h)])
    uv, _ = frame.project(corners)
    u0, v0, u1, v1 = object_box(frame, "sweeper_1")
    assert u0 == pytest.approx(uv[:, 0].min(), abs=1.0) and u1 == pytest.approx(uv[:, 0].max(), abs=1.0)
    assert v0 == pytest.approx(uv[:, 1].min(), abs=1.0) and v1 == pytest.approx(min(uv[:, 1].max(), H), abs=1.0)
    assert object_box(frame, "sofa_1") is None


def test_absent_region_masks_nothing():
    frame, _, _ = analytic_frame()
    region = evaluate(GoalSpec(relation="at", objects=["grand_piano"]), WORLD, ORIGIN)
    assert not region_mask(region, frame).any()


def test_oracle_grounder_heatmap_is_the_mask():
    frame, _, _ = analytic_frame()
    oracle = make_grounder("oracle", world=WORLD, start=ORIGIN, frame_source=lambda: frame)
    assert isinstance(oracle, OracleGrounder) and oracle.name == "oracle"
    hm = oracle.predict(frame.rgb, "Free space between the sweepers.")
    mask = region_mask(evaluate(GoalSpec(relation="between", objects=["sweeper", "sweeper"]), WORLD, ORIGIN), frame)
    assert hm.values.shape == (H, W) and hm.values.dtype == np.float32
    assert np.array_equal(hm.values == 1.0, mask) and hm.confidence == 1.0
    assert mask[hm.peak.v, hm.peak.u]
    refuse = oracle.predict(frame.rgb, "go to the grand piano")
    assert refuse.confidence == 0.0 and not refuse.values.any()
    with pytest.raises(MapnavError, match="only understands"):
        oracle.predict(frame.rgb, "do a little dance")
    small = oracle.predict(np.zeros((60, 80, 3), np.uint8), "go between the sweepers")  # a smaller model input
    assert small.values.shape == (60, 80) and small.values.max() == 1.0
    fixed = OracleGrounder(WORLD, ORIGIN, lambda: frame, spec=GoalSpec(relation="at", objects=["sweeper_2"]))
    assert fixed.predict(frame.rgb, "whatever the words").values[frame.seg == 2].min() == 1.0
    # A short fall-off: heat 4 px outside the mask is below 0.1 (a 6 px tail leaked 0.8 across depth edges).
    import cv2

    d = cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    ring = (d >= 4) & (d < 5)
    assert ring.any() and hm.values[ring].max() < 0.1


def test_real_pybullet_frame():
    pytest.importorskip("pybullet")
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    world = load_world("sweepers")
    start = world.start_pose
    with SimEnv(world) as env:
        frame = env.observe()
    region = evaluate(GoalSpec(relation="between", objects=["sweeper", "sweeper"]), world, start)
    mask = region_mask(region, frame)
    assert mask.sum() > 100
    p = frame.points_world()[mask]  # every marked pixel sees floor inside the region
    assert np.abs(p[:, 2]).max() < 0.03
    import shapely

    assert shapely.contains_xy(region.geometry.buffer(1e-6), p[:, 0], p[:, 1]).all()
    uv, z = frame.project(np.array([[*region.target_xy, 0.0]]))
    assert z[0] > 0 and mask[int(uv[0, 1]), int(uv[0, 0])]  # the gap's centre is seen and marked
    at = region_mask(evaluate(GoalSpec(relation="at", objects=["sweeper_left"]), world, start), frame)
    ids = [b for b, n in frame.body_names.items() if n == "sweeper_left"]
    assert np.isin(frame.seg, ids).sum() > 50 and at[np.isin(frame.seg, ids)].all()
    box = object_box(frame, "sweeper_left")
    assert box is not None and box[0] < box[2] and box[1] < box[3]
