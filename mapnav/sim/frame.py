"""What the camera gives every stage: one `Frame`.

Frames: the camera frame follows OpenCV (x right, y down, z forward along the optical axis);
`T_world_cam` maps camera-frame points to world-frame points. Pixel (u, v) is column u, row v.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from mapnav.geometry import Pose2D
from mapnav.grounding import View


@dataclass(frozen=True, kw_only=True)
class Frame(View):
    """A camera frame: a View with depth, segmentation and the pose it was taken from."""

    rgb: np.ndarray  # uint8 [H, W, 3]
    depth: np.ndarray  # float32 [H, W], metres along the optical axis (camera z); >= far means no hit
    seg: np.ndarray  # int32 [H, W], PyBullet body id per pixel, -1 where nothing was hit
    K: np.ndarray  # float64 [3, 3], pinhole intrinsics in pixels
    T_world_cam: np.ndarray  # float64 [4, 4], camera (OpenCV) -> world
    time: float  # simulation seconds
    robot_pose: Pose2D  # base pose when the frame was taken (from the simulator; no localisation)
    near: float
    far: float
    body_names: Mapping[int, str] = field(default_factory=dict)  # body id -> object id / "wall" / "floor" / "path_*"

    @property
    def shape(self) -> tuple[int, int]:
        return self.depth.shape  # (H, W)

    @property
    def hit(self) -> np.ndarray:
        """bool [H, W]: pixels where the ray hit geometry within the depth range."""
        return self.depth < self.far * 0.999

    def rays_cam(self) -> np.ndarray:
        """float64 [H, W, 3]: per-pixel ray directions in the camera frame, scaled so z = 1."""
        h, w = self.shape
        u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)  # pixel centres
        fx, fy, cx, cy = self.K[0, 0], self.K[1, 1], self.K[0, 2], self.K[1, 2]
        return np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)], axis=-1)

    def points_world(self) -> np.ndarray:
        """float64 [H, W, 3]: the world point each pixel sees (depth * ray, to world). Misses are at `far`."""
        p_cam = self.rays_cam() * self.depth[..., None].astype(np.float64)
        R, t = self.T_world_cam[:3, :3], self.T_world_cam[:3, 3]
        return p_cam @ R.T + t

    def ground_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Each pixel's ray intersected with the ground plane z = 0.

        Returns (xy_world float64 [H, W, 2], valid bool [H, W]); rays that point at or above the
        horizon never meet the ground and are invalid. Used for pixels that hit nothing (sky, beyond
        the depth range), so "in the distance" still lands somewhere.
        """
        d_world = self.rays_cam() @ self.T_world_cam[:3, :3].T  # [H, W, 3]
        origin = self.T_world_cam[:3, 3]
        dz = d_world[..., 2]
        valid = dz < -1e-6
        s = np.where(valid, -origin[2] / np.where(valid, dz, -1.0), 0.0)
        xy = origin[:2] + d_world[..., :2] * s[..., None]
        return xy, valid

    def project(self, xyz_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points [N, 3] -> (uv_pixel float [N, 2], z_cam [N]); z_cam <= 0 is behind the camera."""
        T_cam_world = np.linalg.inv(self.T_world_cam)
        p = np.asarray(xyz_world, dtype=np.float64) @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
        z = p[:, 2]
        zs = np.where(np.abs(z) < 1e-9, 1e-9, z)
        u = self.K[0, 0] * p[:, 0] / zs + self.K[0, 2]
        v = self.K[1, 1] * p[:, 1] / zs + self.K[1, 2]
        return np.stack([u, v], axis=1), z
