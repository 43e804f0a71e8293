"""The robot's camera: RGB, metric depth and segmentation from PyBullet's TinyRenderer.

The camera rides on the mast at `mount_height` above the base centre, looking along the robot's
heading, pitched down by `pitch_down_deg`. Its pose comes from the robot's planar pose (the base stays
level on flat ground), so the frame's extrinsics are exact.

Frames: `T_world_cam` maps OpenCV camera coordinates (x right, y down, z forward along the optical
axis) to world coordinates (x/y ground plane, z up). Pixel (u, v) = (column, row), row 0 at the top.
PyBullet's projection takes a *vertical* field of view; we derive it from the horizontal one so that
fx = fy (square pixels).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.sim.frame import Frame


# Where TinyRenderer samples pixel (u, v), in the ideal camera's pixel coordinates: (u + 0, v + 1).
_RASTER_OFFSET_U = 0.0
_RASTER_OFFSET_V = 1.0


@dataclass(frozen=True)
class CameraConfig:
    width: int = 224
    height: int = 224
    hfov_deg: float = 70.0
    mount_height: float = 0.9  # m, optical centre above the ground
    pitch_down_deg: float = 20.0
    near: float = 0.05  # m
    far: float = 40.0  # m

    def __post_init__(self) -> None:
        if self.width < 8 or self.height < 8:
            raise MapnavError(f"camera image must be at least 8x8 pixels, got {self.width}x{self.height}")
        if not 1.0 < self.hfov_deg < 170.0:
            raise MapnavError(f"camera hfov_deg must be in (1, 170), got {self.hfov_deg}")
        if not 0.0 < self.near < self.far:
            raise MapnavError(f"camera needs 0 < near < far, got near={self.near} far={self.far}")

    @property
    def fx(self) -> float:
        """Focal length in pixels (fx = fy)."""
        return (self.width / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan((self.height / 2.0) / self.fx))

    def intrinsics(self) -> np.ndarray:
        """K float64 [3, 3] describing the image TinyRenderer actually produces.

        `Frame` puts pixel centres at (u + 0.5, v + 0.5). TinyRenderer samples each pixel at its
        corner and PyBullet flips rows, so pixel (u, v) sees the ray through (u, v + 1) of the ideal
        centred camera (measured: 4e-6 relative depth error on a floor and an oblique wall, vs up to
        10 % at grazing angles with the naive centre). The principal point absorbs that offset.
        """
        f = self.fx
        cx = self.width / 2.0 + 0.5 - _RASTER_OFFSET_U
        cy = self.height / 2.0 + 0.5 - _RASTER_OFFSET_V
        return np.array([[f, 0.0, cx], [0.0, f, cy], [0.0, 0.0, 1.0]])

    def T_world_cam(self, robot_pose: Pose2D) -> np.ndarray:
        """float64 [4, 4]: OpenCV camera frame -> world, for the robot at `robot_pose`."""
        yaw, pitch = robot_pose.yaw, math.radians(self.pitch_down_deg)
        z_axis = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), -math.sin(pitch)])
        x_axis = np.array([math.sin(yaw), -math.cos(yaw), 0.0])  # right of the heading
        y_axis = np.cross(z_axis, x_axis)  # down-ish, so x, y, z is right-handed
        T = np.eye(4)
        T[:3, 0], T[:3, 1], T[:3, 2] = x_axis, y_axis, z_axis
        T[:3, 3] = (robot_pose.x, robot_pose.y, self.mount_height)
        return T


class Camera:
    """Renders `Frame`s in one PyBullet client with TinyRenderer (CPU; the EGL plugin is no faster here)."""

    def __init__(self, client_id: int, config: CameraConfig = CameraConfig()) -> None:
        from mapnav.sim.bullet import pybullet
        p = pybullet()

        self._p = p
        self._cid = client_id
        self.config = config
        c = config
        self._projection = p.computeProjectionMatrixFOV(
            fov=c.vfov_deg, aspect=c.width / c.height, nearVal=c.near, farVal=c.far, physicsClientId=client_id
        )

    def intrinsics(self) -> np.ndarray:
        return self.config.intrinsics()

    def capture(self, robot_pose: Pose2D, time: float, body_names: Mapping[int, str] | None = None) -> Frame:
        p, c = self._p, self.config
        T = c.T_world_cam(robot_pose)
        eye = T[:3, 3]
        view = p.computeViewMatrix(
            cameraEyePosition=eye.tolist(), cameraTargetPosition=(eye + T[:3, 2]).tolist(),
            cameraUpVector=(-T[:3, 1]).tolist(), physicsClientId=self._cid,
        )
        _, _, rgba, depth_buffer, seg = p.getCameraImage(
            c.width, c.height, viewMatrix=view, projectionMatrix=self._projection,
            renderer=p.ER_TINY_RENDERER, shadow=0, physicsClientId=self._cid,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(c.height, c.width, 4)[..., :3].copy()  # [H, W, 3]
        d = np.asarray(depth_buffer, dtype=np.float64).reshape(c.height, c.width)  # OpenGL depth in [0, 1]
        depth = (c.far * c.near / (c.far - (c.far - c.near) * d)).astype(np.float32)  # metres along z_cam
        seg_ids = np.asarray(seg, dtype=np.int32).reshape(c.height, c.width)
        return Frame(
            rgb=rgb, depth=depth, seg=seg_ids, K=c.intrinsics(), T_world_cam=T, time=float(time),
            robot_pose=robot_pose, near=c.near, far=c.far, body_names=dict(body_names or {}),
        )
