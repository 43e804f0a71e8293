"""The camera's frames are geometrically right: world points land on the pixels that see them, depth is metric."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from mapnav.geometry import Pose2D
from mapnav.sim.camera import CameraConfig
from mapnav.sim.env import SimEnv
from mapnav.sim.world import world_from_yaml

WORLD = world_from_yaml(
    """
name: markers
kind: indoor
bounds: [-2, -5, 12, 5]
perimeter: {}
start: [0.0, 0.0, 0.0]
objects:
  - {id: marker, category: box, pose: [3.0, 0.8, 0.0], size: [0.5, 0.6, 0.5]}
  - {id: tall, category: shelf, pose: [5.0, -1.5, 0.0]}
""",
    "markers.yaml",
)


def _pixel(uv: np.ndarray) -> tuple[int, int]:
    return int(math.floor(uv[0])), int(math.floor(uv[1]))


def test_intrinsics_follow_the_horizontal_fov():
    cfg = CameraConfig()
    K = cfg.intrinsics()
    assert K[0, 0] == pytest.approx(112 / math.tan(math.radians(35)))
    assert K[0, 0] == K[1, 1] and abs(K[0, 2] - 112.0) <= 1.0 and abs(K[1, 2] - 112.0) <= 1.0
    wide = CameraConfig(width=320, height=240)
    assert wide.vfov_deg < wide.hfov_deg  # PyBullet's fov is vertical: derived, not copied


@pytest.mark.parametrize("robot", [Pose2D(0.0, 0.0, 0.0), Pose2D(0.5, 0.3, -0.25)])
def test_object_face_projects_to_its_pixel_and_back_through_depth(robot):
    with SimEnv(WORLD) as env:
        env.reset(robot)
        frame = env.observe()
        assert frame.rgb.shape == (224, 224, 3) and frame.depth.dtype == np.float32
        # The centre of the marker box's face towards the robot (-x face), and a point on the floor.
        for xyz, expect in ([(2.75, 0.8, 0.25), "marker"], [(2.0, -0.4, 0.0), "floor"], [(4.5, -1.55, 1.0), "tall"]):
            uv, z = frame.project(np.array([xyz]))
            assert z[0] > 0
            u, v = _pixel(uv[0])
            assert 0 <= u < 224 and 0 <= v < 224
            assert frame.body_names[int(frame.seg[v, u])] == expect
            back = frame.points_world()[v, u]
            # The pixel's ray passes within half a pixel of the point; both lie on the same surface.
            assert np.linalg.norm(back - np.array(xyz)) < 0.02, (expect, back, xyz)


def test_depth_matches_ray_casts():
    with SimEnv(WORLD) as env:
        env.reset(Pose2D(0.2, -0.1, 0.2))
        frame = env.observe()
        origin = frame.T_world_cam[:3, 3]
        rays = frame.rays_cam()
        pts = frame.points_world()
        solid = {"floor", "wall", "marker"}
        checked = 0
        for v in range(8, 224, 24):
            for u in range(8, 224, 24):
                # Only where the visual is the collision shape (the shelf's visual is an open frame).
                if not frame.hit[v, u] or frame.body_names.get(int(frame.seg[v, u])) not in solid:
                    continue
                d_world = frame.T_world_cam[:3, :3] @ rays[v, u]
                to = origin + d_world / np.linalg.norm(d_world) * 60.0
                hit = p.rayTest(origin.tolist(), to.tolist(), physicsClientId=env.client_id)[0]
                if hit[0] < 0:
                    continue
                dist_ray = np.linalg.norm(np.array(hit[3]) - origin)
                dist_depth = np.linalg.norm(pts[v, u] - origin)
                assert abs(dist_depth - dist_ray) <= 0.003 * dist_ray + 0.005
                checked += 1
        assert checked > 40


def test_camera_pose_is_opencv_convention():
    with SimEnv(WORLD) as env:
        env.reset(Pose2D(0.0, 0.0, math.pi / 2))
        T = env.observe().T_world_cam
        R = T[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert T[2, 3] == pytest.approx(0.9)
        np.testing.assert_allclose(R[:, 0], [1, 0, 0], atol=1e-12)  # x right of a robot facing +y is +x
        assert R[2, 1] < 0  # y points down-ish
        pitch = math.degrees(math.asin(-R[2, 2]))
        assert pitch == pytest.approx(20.0)


def test_robot_does_not_see_itself():
    with SimEnv(WORLD) as env:
        frame = env.observe()
        assert env.robot.body_id not in set(np.unique(frame.seg).tolist())


def test_floor_depth_agrees_with_ground_plane_everywhere():
    """Catches half-pixel offsets between K and the rasteriser: grazing floor pixels amplify them ~40x."""
    with SimEnv(WORLD) as env:
        env.reset(Pose2D(0.0, 0.0, 0.3))
        frame = env.observe()
        floor = frame.seg == env.scene.floor_id
        xy_ground, valid = frame.ground_points()
        m = floor & valid
        assert m.sum() > 5000
        err = np.linalg.norm(frame.points_world()[..., :2][m] - xy_ground[m], axis=1)
        dist = np.linalg.norm(xy_ground[m] - frame.T_world_cam[:2, 3], axis=1)
        assert np.all(err <= 0.002 * dist + 0.005), float(err.max())
