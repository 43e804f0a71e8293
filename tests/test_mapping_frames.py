"""Hand-built camera frames with analytic depth (ground plane z = 0 plus axis-aligned boxes).

Other mapping/goals tests import `make_frame` from here; the tests below check the builder itself.
"""

from __future__ import annotations

import math

import numpy as np

from mapnav.geometry import Pose2D
from mapnav.sim.frame import Frame

FLOOR_ID, FIRST_BOX_ID = 0, 1


def camera_pose(x: float, y: float, yaw: float, height: float = 0.9, pitch_down_deg: float = 20.0) -> np.ndarray:
    """T_world_cam float [4, 4] (OpenCV: x right, y down, z forward) for a camera at (x, y, height)."""
    p = math.radians(pitch_down_deg)
    fwd = np.array([math.cos(yaw) * math.cos(p), math.sin(yaw) * math.cos(p), -math.sin(p)])
    right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    down = np.cross(fwd, right)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = right, down, fwd, (x, y, height)
    return T


def intrinsics(w: int = 224, h: int = 224, hfov_deg: float = 70.0) -> np.ndarray:
    f = (w / 2) / math.tan(math.radians(hfov_deg) / 2)
    return np.array([[f, 0, w / 2], [0, f, h / 2], [0, 0, 1.0]])


def make_frame(pose: Pose2D = Pose2D(0.0, 0.0, 0.0), boxes: list[tuple] = (), w: int = 224, h: int = 224,
               height: float = 0.9, pitch_down_deg: float = 20.0, far: float = 40.0,
               ground: bool = True) -> Frame:
    """A frame of a flat floor (if `ground`) and boxes ((xmin, ymin, zmin, xmax, ymax, zmax), ...)."""
    K = intrinsics(w, h)
    T = camera_pose(pose.x, pose.y, pose.yaw, height, pitch_down_deg)
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    ray_cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    d = ray_cam @ T[:3, :3].T  # [h, w, 3], world ray per unit camera depth
    o = T[:3, 3]
    depth = np.full((h, w), np.inf)
    seg = np.full((h, w), -1, dtype=np.int32)
    if ground:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d[..., 2] < -1e-9, -o[2] / d[..., 2], np.inf)
        depth, seg = np.where(t < depth, t, depth), np.where(t < depth, FLOOR_ID, seg)
    for n, box in enumerate(boxes):
        lo, hi = np.array(box[:3]), np.array(box[3:])
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - o) / d, (hi - o) / d
        tmin = np.nanmax(np.minimum(t1, t2), axis=-1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=-1)
        t = np.where((tmax >= tmin) & (tmin > 0), tmin, np.inf)
        seg = np.where(t < depth, FIRST_BOX_ID + n, seg)
        depth = np.minimum(depth, t)
    depth = np.where(depth < far, depth, far).astype(np.float32)
    seg[depth >= far] = -1
    return Frame(rgb=np.zeros((h, w, 3), np.uint8), depth=depth, seg=seg, K=K, T_world_cam=T, time=0.0,
                 robot_pose=pose, near=0.05, far=far)


def test_floor_points_lie_on_the_ground():
    f = make_frame(Pose2D(1.0, 2.0, 0.7))
    pts = f.points_world()[f.hit]
    assert len(pts) > 1000
    assert np.abs(pts[:, 2]).max() < 1e-6


def test_box_points_lie_on_the_box_face():
    f = make_frame(boxes=[(2.0, -0.5, 0.0, 2.5, 0.5, 0.8)])
    pts = f.points_world()[f.seg == FIRST_BOX_ID]
    assert len(pts) > 100
    on_face = np.abs(pts[:, 0] - 2.0) < 1e-4  # the camera sees the face at x = 2 ...
    on_top = np.abs(pts[:, 2] - 0.8) < 1e-4  # ... and, from 0.9 m up, the top at z = 0.8
    assert (on_face | on_top).all() and on_face.sum() > 100 and on_top.sum() > 10
    assert pts[:, 2].min() >= -1e-4 and pts[:, 2].max() <= 0.8 + 1e-4
