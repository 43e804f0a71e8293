"""The view's ground frame and grid: frame axes, rasterised regions, and lifting image heatmaps onto it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mapnav.geometry import Pose2D
from mapnav.mapping.ground import GROUND_GRID, GroundGrid, Lifter, ViewGeometry, ground_frame, ground_to_world, \
    rasterise, world_to_ground


def test_ground_frame_is_the_camera_dropped_to_the_floor_along_its_heading():
    from mapnav.sim.camera import CameraConfig

    T = CameraConfig().T_world_cam(Pose2D(2.0, -1.0, math.radians(30)))
    G = ground_frame(T)
    assert G[:3, 3] == pytest.approx([2.0, -1.0, 0.0])
    assert G[:3, 0] == pytest.approx([math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0])
    assert G[:3, 1] == pytest.approx([-math.sin(math.radians(30)), math.cos(math.radians(30)), 0.0])
    xy = np.array([[3.0, 4.0], [-1.0, 0.5]])
    assert world_to_ground(ground_to_world(xy, G), G) == pytest.approx(xy)
    assert world_to_ground(np.array([[2.0, -1.0]]) + G[:2, 0] * 5, G) == pytest.approx(np.array([[5.0, 0.0]]))


def test_rasterise_marks_the_cells_whose_centre_is_inside():
    from shapely.geometry import box

    grid = GroundGrid(cell_size=0.5, x_min=0.0, y_min=-2.0, rows=8, cols=8)
    G = np.eye(4)  # ground frame = world frame
    cells = rasterise(box(1.0, 0.0, 2.0, 1.0), G, grid)  # x in [1, 2], y in [0, 1]
    ii, jj = np.nonzero(cells)
    assert sorted(set(ii)) == [2, 3] and sorted(set(jj)) == [4, 5]
    assert not rasterise(box(0, 0, 1, 1).buffer(-1), G, grid).any()


def test_lift_puts_a_floor_pixel_on_its_cell_and_object_pixels_on_their_surface():
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset(world.start_pose)
        frame = env.observe()
    lifter = Lifter(ViewGeometry(frame.depth, frame.K, frame.T_world_cam, frame.far))
    geo = lifter.geometry()
    assert geo.floor_visible.sum() > 500 and geo.object_hits.sum() > 50
    # a floor cell takes the value of the pixel its centre projects to
    ii, jj = np.nonzero(geo.floor_visible)
    k = len(ii) // 2
    x, y = GROUND_GRID.centres()
    xy_w = ground_to_world(np.array([[x[ii[k], 0], y[0, jj[k]]]]), geo.T_world_ground)
    uv, z = frame.project(np.array([[xy_w[0, 0], xy_w[0, 1], 0.0]]))
    heat = np.zeros(frame.shape, np.float32)
    heat[int(uv[0, 1]), int(uv[0, 0])] = 1.0
    lifted = lifter.lift(heat)
    assert z[0] > 0 and lifted[ii[k], jj[k]] == 1.0
    assert lifted.sum() <= 3.0  # a pixel far from the camera is the lookup of at most a few cells
    # the whole-image heatmap: observed floor cells and object cells are 1, the rest 0
    full = lifter.lift(np.ones(frame.shape, np.float32))
    assert ((full > 0) == (geo.floor_visible | (geo.object_hits > 0))).all()
    # the view: every seen floor cell, and floor hidden behind the sweepers too, but nothing behind the camera
    view = lifter.in_view()
    assert (view >= geo.floor_visible).all() and (view & ~geo.floor_visible).sum() > 20
    bearing = np.arctan2(*np.broadcast_arrays(y, x))
    hfov = np.arctan2(frame.shape[1] / 2, frame.K[0, 0])
    assert not view[np.abs(bearing) > hfov + 0.1].any()  # 0.1 rad: cells straddle the edge; the camera pitches


def test_costmap_fuses_a_ground_heatmap_where_its_cells_lie_in_the_world():
    from mapnav.grounding import GroundHeatmap
    from mapnav.mapping.costmap import CostMap

    G = ground_frame(np.array([[0.0, 0.0, 1.0, 1.0], [-1.0, 0.0, 0.0, 2.0], [0.0, -1.0, 0.0, 0.9],
                               [0.0, 0.0, 0.0, 1.0]]))  # camera at (1, 2) looking along +x
    values = np.zeros((20, 20), np.float32)
    values[10, 5] = 0.9  # x in [2.0, 2.2), y in [-1.0, -0.8) of the ground frame
    cm = CostMap((-5.0, -5.0), (15.0, 15.0))
    cm.fuse_ground(GroundHeatmap(values=values, cell_size=0.2, x_min=0.0, y_min=-2.0, T_world_ground=G))
    i, j = np.unravel_index(int(np.argmax(cm.affordance)), cm.shape)
    x, y = cm.cell_to_world(np.array([i, j]))
    assert cm.affordance.max() == pytest.approx(0.9)
    assert 3.0 <= x <= 3.2 and 1.0 <= y <= 1.2  # world = (1, 2) + ground (x, y)


def test_a_ground_heatmap_leaves_the_cells_outside_its_support_as_the_map_knew_them():
    from mapnav.grounding import GroundHeatmap
    from mapnav.mapping.costmap import CostMap

    G = ground_frame(np.array([[0.0, 0.0, 1.0, 1.0], [-1.0, 0.0, 0.0, 2.0], [0.0, -1.0, 0.0, 0.9],
                               [0.0, 0.0, 0.0, 1.0]]))  # camera at (1, 2) looking along +x
    cm = CostMap((-5.0, -5.0), (15.0, 15.0))
    before = np.full((20, 20), 0.8, np.float32)
    cm.fuse_ground(GroundHeatmap(values=before, cell_size=0.2, x_min=0.0, y_min=-2.0, T_world_ground=G))
    support = np.zeros((20, 20), bool)
    support[:, 10:] = True  # an opinion on the left half only (y >= 0)
    cm.fuse_ground(GroundHeatmap(values=np.zeros((20, 20), np.float32), cell_size=0.2, x_min=0.0, y_min=-2.0,
                                 T_world_ground=G, support=support))
    left = cm.affordance[cm.world_to_cell(np.array([2.0, 3.0]))[0], cm.world_to_cell(np.array([2.0, 3.0]))[1]]
    right = cm.affordance[cm.world_to_cell(np.array([2.0, 1.0]))[0], cm.world_to_cell(np.array([2.0, 1.0]))[1]]
    assert right == pytest.approx(float(cm.affordance.max())) and right > 0.6  # untouched by the second view
    assert left == pytest.approx(0.5 * right, rel=0.05)  # averaged with the second view's 0 at the same weight
