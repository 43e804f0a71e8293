"""Ground-truth regions seen through a camera: which pixels of a Frame are "on target".

`region_mask` is the label the RoboMAP training set and the grounding metrics are built on: a pixel
is on target when the world point it sees lies on the ground (|z| < GROUND_TOLERANCE, so rugs, lawns
and paths count) inside the region, or, for object-anchored relations (at/near/nearest/farthest),
when it sees one of the anchor objects. Occlusion comes for free: each pixel's depth is its first hit.
"""

from __future__ import annotations

import numpy as np

from mapnav.sim.frame import Frame
from mapnav.tasks.regions import Region

GROUND_TOLERANCE = 0.03  # m: |z| below this counts as ground (flat objects are ~1 cm tall)


def ground_mask(frame: Frame) -> tuple[np.ndarray, np.ndarray]:
    """(on_ground bool [H, W], xy_world float64 [H, W, 2]): pixels that see the ground, and where."""
    p = frame.points_world()  # [H, W, 3] world metres
    return frame.hit & (np.abs(p[..., 2]) < GROUND_TOLERANCE), p[..., :2]


def object_pixels(frame: Frame, object_ids: tuple[str, ...] | list[str]) -> np.ndarray:
    """bool [H, W]: pixels whose segmentation body maps to one of `object_ids`."""
    wanted = set(object_ids)
    bodies = [bid for bid, name in frame.body_names.items() if name in wanted]
    if not bodies:
        return np.zeros(frame.shape, dtype=bool)
    return np.isin(frame.seg, np.asarray(bodies, dtype=frame.seg.dtype))


def region_mask(region: Region, frame: Frame) -> np.ndarray:
    """bool [H, W]: where `region` is visible in `frame` (ground inside it, plus anchor-object pixels)."""
    import shapely

    out = np.zeros(frame.shape, dtype=bool)
    if not region.present:
        return out
    if not region.geometry.is_empty:
        on_ground, xy = ground_mask(frame)
        vs, us = np.nonzero(on_ground)
        geom = region.geometry
        shapely.prepare(geom)
        inside = shapely.contains_xy(geom, xy[vs, us, 0], xy[vs, us, 1])
        out[vs[inside], us[inside]] = True
    if region.anchors:
        out |= object_pixels(frame, region.anchors)
    return out


def object_box(frame: Frame, object_id: str) -> tuple[float, float, float, float] | None:
    """(u0, v0, u1, v1) pixel extents of an object in the segmentation (continuous pixel frame:
    u0 = first column, u1 = last column + 1); None when it is not visible."""
    vs, us = np.nonzero(object_pixels(frame, (object_id,)))
    if us.size == 0:
        return None
    return (float(us.min()), float(vs.min()), float(us.max() + 1), float(vs.max() + 1))
