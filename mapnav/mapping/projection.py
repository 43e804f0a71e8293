"""Camera pixels -> the world ground plane: where on the floor a heatmap pixel points.

Rule per pixel (vectorised, no per-pixel Python):
- the ray hit geometry within the depth range: take the xy of the 3-D hit point. For a floor pixel that
  is the floor point; for a pixel on an object it is the object's surface as seen, i.e. the boundary of
  its footprint facing the camera ("pixels on objects map to the object's footprint");
- the ray hit nothing (sky, or beyond `far`): intersect the ray with the ground plane z = 0
  (`Frame.ground_points`), so "in the distance" still lands somewhere; rays at or above the horizon
  never meet the ground and are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mapnav.grounding import Heatmap
from mapnav.sim.frame import Frame


@dataclass(frozen=True)
class PixelRays:
    """The world geometry of a set of pixels of one frame (all arrays have N rows)."""

    uv_pixel: np.ndarray  # int [N, 2], (column u, row v) in the frame's resolution
    xyz_hit: np.ndarray  # float64 [N, 3], world hit point; NaN where the ray hit nothing
    xy_ground: np.ndarray  # float64 [N, 2], where the pixel lands on the ground (rule above)
    hit: np.ndarray  # bool [N], the ray hit geometry within the depth range
    valid: np.ndarray  # bool [N], xy_ground is defined (hit, or the ray goes below the horizon)
    origin_world: np.ndarray  # float64 [3], camera centre


def pixel_rays(frame: Frame, v: np.ndarray, u: np.ndarray) -> PixelRays:
    """World geometry for pixels (row v [N], column u [N]) of `frame`."""
    v = np.asarray(v, dtype=np.intp).ravel()
    u = np.asarray(u, dtype=np.intp).ravel()
    K = frame.K
    ray_cam = np.stack(
        [(u + 0.5 - K[0, 2]) / K[0, 0], (v + 0.5 - K[1, 2]) / K[1, 1], np.ones(u.shape)], axis=1
    )  # [N, 3], z = 1 (same convention as Frame.rays_cam)
    R, t = frame.T_world_cam[:3, :3], frame.T_world_cam[:3, 3]
    ray_world = ray_cam @ R.T  # [N, 3]
    depth = frame.depth[v, u].astype(np.float64)  # [N], metres along camera z
    hit = depth < frame.far * 0.999
    xyz_hit = t + ray_world * depth[:, None]  # [N, 3]
    xyz_hit[~hit] = np.nan
    dz = ray_world[:, 2]
    below = dz < -1e-6
    s = np.where(below, -t[2] / np.where(below, dz, -1.0), 0.0)
    xy_plane = t[:2] + ray_world[:, :2] * s[:, None]  # [N, 2], ray meets z = 0
    xy_ground = np.where(hit[:, None], xyz_hit[:, :2], xy_plane)
    valid = hit | below
    return PixelRays(np.stack([u, v], axis=1), xyz_hit, xy_ground, hit, valid, t.copy())


def resize_to_frame(values: np.ndarray | Heatmap, frame: Frame) -> np.ndarray:
    """float32 [H, W] heatmap in the frame's resolution (bilinear resize when the model's differs)."""
    vals = np.asarray(values.values if isinstance(values, Heatmap) else values, dtype=np.float32)
    if vals.ndim != 2:
        raise ValueError(f"heatmap must be 2-D [H, W], got shape {vals.shape}")
    h, w = frame.shape
    if vals.shape != (h, w):
        import cv2

        vals = cv2.resize(vals, (w, h), interpolation=cv2.INTER_LINEAR)
    return vals


def project_heatmap(
    heatmap: np.ndarray,
    frame: Frame,
    min_value: float = 0.05,
    stride: int = 1,
    max_range: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Heatmap pixels -> ground-plane points.

    heatmap: float [h, w] in [0, 1] (or a `Heatmap`); resized to the frame when h, w differ.
    min_value: pixels below it are skipped (most of a heatmap is ~0; this keeps it fast).
    stride: keep every stride-th row and column (2 on a 224x224 frame: 4x fewer points).
    max_range: drop points farther than this from the camera in xy (None: keep all).
    Returns (xy_world float64 [N, 2], weight float32 [N]) with weight the heatmap value.
    """
    vals = resize_to_frame(heatmap, frame)
    s = max(1, int(stride))
    sub = vals[::s, ::s]
    vs, us = np.nonzero(sub >= min_value)
    vs, us = vs * s, us * s
    rays = pixel_rays(frame, vs, us)
    keep = rays.valid
    if max_range is not None:
        keep &= np.hypot(*(rays.xy_ground - rays.origin_world[:2]).T) <= max_range
    return rays.xy_ground[keep], vals[vs[keep], us[keep]]
