import math

import numpy as np

from mapnav.geometry import Pose2D
from mapnav.mapping import project_heatmap
from test_mapping_frames import make_frame

BOX = (2.0, -0.5, 0.0, 2.5, 0.5, 0.8)


def _one_hot(frame, u, v, shape=None):
    hm = np.zeros(shape or frame.shape, np.float32)
    hm[v, u] = 1.0
    return hm


def test_ground_pixel_projects_to_its_world_point():
    f = make_frame(Pose2D(1.0, -2.0, 0.5))
    u, v = 150, 180
    expected = f.points_world()[v, u]
    xy, w = project_heatmap(_one_hot(f, u, v), f)
    assert xy.shape == (1, 2) and w[0] == 1.0
    assert np.linalg.norm(xy[0] - expected[:2]) < 0.03
    assert abs(expected[2]) < 1e-6


def test_object_pixel_maps_to_its_footprint_boundary():
    f = make_frame(boxes=[BOX])
    vs, us = np.nonzero(f.seg == 1)
    u, v = int(us[len(us) // 2]), int(vs[len(vs) // 2])
    xy, _ = project_heatmap(_one_hot(f, u, v), f)
    assert abs(xy[0, 0] - 2.0) < 0.03 and -0.5 <= xy[0, 1] <= 0.5  # on the box face, x = 2


def test_sky_pixel_lands_on_ray_ground_intersection():
    # Camera looking down 20 deg with a far plane of 5 m: a pixel just below the horizon misses the
    # depth range; it must land where its ray meets z = 0.
    f = make_frame(far=5.0)
    gxy, gvalid = f.ground_points()
    misses = ~f.hit & gvalid
    vs, us = np.nonzero(misses)
    v, u = int(vs.max()), int(us[np.argmax(vs)])
    xy, _ = project_heatmap(_one_hot(f, u, v), f)
    assert xy.shape == (1, 2)
    # Independent check: the ray from the camera through the pixel, scaled to reach z = 0.
    K, T = f.K, f.T_world_cam
    d = T[:3, :3] @ np.array([(u + 0.5 - K[0, 2]) / K[0, 0], (v + 0.5 - K[1, 2]) / K[1, 1], 1.0])
    s = -T[2, 3] / d[2]
    expected = T[:2, 3] + s * d[:2]
    assert np.hypot(*expected) > 5.0
    assert np.linalg.norm(xy[0] - expected) < 0.03


def test_pixels_above_the_horizon_are_dropped():
    f = make_frame(far=5.0)
    xy, _ = project_heatmap(_one_hot(f, 112, 0), f)  # top row: 15 deg above the horizon
    assert len(xy) == 0


def test_heatmap_of_another_resolution_is_resized():
    f = make_frame()
    hm = np.zeros((56, 56), np.float32)
    hm[40:48, 24:32] = 1.0  # a block in the lower middle
    xy, w = project_heatmap(hm, f, min_value=0.5)
    assert len(xy) > 100 and (w >= 0.5).all()
    full = np.zeros(f.shape, np.float32)
    full[160:192, 96:128] = 1.0
    xy_full, _ = project_heatmap(full, f, min_value=0.5)
    assert np.linalg.norm(xy.mean(0) - xy_full.mean(0)) < 0.1


def test_threshold_and_stride_reduce_points():
    f = make_frame()
    hm = np.linspace(0, 1, f.shape[0] * f.shape[1], dtype=np.float32).reshape(f.shape)
    xy_all, _ = project_heatmap(hm, f, min_value=0.0)
    xy_thr, w_thr = project_heatmap(hm, f, min_value=0.5)
    xy_str, _ = project_heatmap(hm, f, min_value=0.0, stride=2)
    assert len(xy_thr) < len(xy_all) and w_thr.min() >= 0.5
    assert abs(len(xy_str) - len(xy_all) / 4) < len(xy_all) * 0.02
    xy_near, _ = project_heatmap(hm, f, min_value=0.0, max_range=3.0)
    assert np.hypot(*xy_near.T).max() <= 3.0 + 1e-9
    assert math.isfinite(float(np.abs(xy_all).max()))
