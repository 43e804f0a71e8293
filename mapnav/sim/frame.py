"""What the camera gives every stage: one `Frame`.

Frames: the camera frame follows OpenCV (x right, y down, z forward along the optical axis);
`T_world_cam` maps camera-frame points to world-frame points. Pixel (u, v) is column u, row v.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from mapnav.geometry import Pose2D


@dataclass(frozen=True)
class Frame:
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
