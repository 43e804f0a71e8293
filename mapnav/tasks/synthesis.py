"""Ground-truth heatmaps from sparse labels, as the RoboMAP paper synthesises them (Sec. III-C).

- points:  M*(u) = max_i exp(-||u - p_i||^2 / (2 sigma^2))           (max, not sum: close peaks stay apart)
- box:     M*(u) = exp(-((u_x - c_x)^2 / (2 sigma_x^2) + (u_y - c_y)^2 / (2 sigma_y^2))),
           sigma_x = box_sigma_scale * width, sigma_y = box_sigma_scale * height
- mask:    M*(u) = exp(-d(u, mask)^2 / (2 sigma^2)), d from OpenCV's distance transform (1 inside)

All return float32 [H, W] in [0, 1]; pixel u = (column + 0.5, row + 0.5) is a pixel centre, and
label coordinates are in the same continuous pixel frame (u right, v down).
"""

from __future__ import annotations

import numpy as np

POINT_SIGMA = 4.0  # pixels, at 224 x 224: a sharp single-point peak
BOX_SIGMA_SCALE = 0.25  # sigma_x = 0.25 * box width: the box edge sits at 2 sigma (value 0.135)
MASK_SIGMA = 6.0  # pixels of fall-off outside a goal mask


def _grid(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    h, w = shape
    return np.arange(w, dtype=np.float32) + 0.5, np.arange(h, dtype=np.float32) + 0.5


def point_heatmap(points_uv: np.ndarray, shape: tuple[int, int], sigma: float = POINT_SIGMA) -> np.ndarray:
    """points_uv: [N, 2] (u, v) pixels. Empty N gives an all-zero heatmap."""
    xs, ys = _grid(shape)
    out = np.zeros(shape, dtype=np.float32)
    for u, v in np.asarray(points_uv, dtype=np.float32).reshape(-1, 2):
        gx = np.exp(-((xs - u) ** 2) / (2 * sigma**2))
        gy = np.exp(-((ys - v) ** 2) / (2 * sigma**2))
        np.maximum(out, gy[:, None] * gx[None, :], out=out)
    return out


def box_heatmap(box_uv: tuple[float, float, float, float], shape: tuple[int, int],
                sigma_scale: float = BOX_SIGMA_SCALE) -> np.ndarray:
    """box_uv: (u0, v0, u1, v1) pixel extents of an axis-aligned box."""
    u0, v0, u1, v1 = (float(x) for x in box_uv)
    cx, cy = (u0 + u1) / 2, (v0 + v1) / 2
    sx = max(sigma_scale * (u1 - u0), 1.0)
    sy = max(sigma_scale * (v1 - v0), 1.0)
    xs, ys = _grid(shape)
    gx = np.exp(-((xs - cx) ** 2) / (2 * sx**2))
    gy = np.exp(-((ys - cy) ** 2) / (2 * sy**2))
    return (gy[:, None] * gx[None, :]).astype(np.float32)


def mask_heatmap(mask: np.ndarray, sigma: float = MASK_SIGMA) -> np.ndarray:
    """mask: bool [H, W] goal region. 1 inside, Gaussian of the distance to the mask outside."""
    import cv2

    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        return np.zeros(mask.shape, dtype=np.float32)
    # distanceTransform measures distance to the nearest zero pixel: zeros = the mask.
    outside = (~mask).astype(np.uint8)
    d = cv2.distanceTransform(outside, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return np.exp(-(d.astype(np.float32) ** 2) / (2 * sigma**2)).astype(np.float32)
