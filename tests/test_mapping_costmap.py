import math

import numpy as np
import pytest

from mapnav.errors import MapnavError
from mapnav.geometry import Pose2D
from mapnav.mapping import CostMap, CostmapConfig, inflation_cost
from mapnav.mapping.costmap import CELL_FREE, CELL_OCCUPIED, CELL_UNKNOWN, INSCRIBED, LETHAL, NO_INFORMATION
from test_mapping_frames import make_frame

BOX = (2.0, -0.5, 0.0, 2.5, 0.5, 0.6)


def _state(cm, x, y):
    i, j = cm.world_to_cell((x, y))
    return int(cm.occupancy[i, j])


def test_cell_layout_matches_the_planner_contract():
    cm = CostMap((-1.0, 2.0), (3.0, 2.0))
    cost, origin, res = cm.planner_grid()
    assert cost.dtype == np.uint8 and cost.shape == (40, 60) and origin == (-1.0, 2.0) and res == 0.05
    assert tuple(cm.world_to_cell((-1.0 + 0.07, 2.0 + 0.12))) == (2, 1)  # row from y, column from x
    assert np.allclose(cm.cell_to_world((2, 1)), (-1.0 + 0.075, 2.0 + 0.125))
    assert (cost == NO_INFORMATION).all()  # nothing observed yet


def test_box_is_marked_floor_cleared_and_unseen_stays_unknown():
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    cm.update(make_frame(Pose2D(0.0, 0.0, 0.0), boxes=[BOX]))
    assert _state(cm, 2.01, 0.0) == CELL_OCCUPIED  # the box face
    assert _state(cm, 2.01, 0.3) == CELL_OCCUPIED
    assert _state(cm, 1.0, 0.0) == CELL_FREE  # floor in front of it
    assert _state(cm, 1.5, 0.6) == CELL_FREE
    assert _state(cm, 0.0, 0.0) == CELL_FREE  # the robot's own footprint
    assert _state(cm, -1.5, 0.0) == CELL_UNKNOWN  # behind the camera
    assert _state(cm, 1.0, 3.5) == CELL_UNKNOWN  # outside the field of view
    assert _state(cm, 2.8, 0.0) == CELL_UNKNOWN  # shadow behind the 0.6 m box (rays above 0.5 m)
    assert _state(cm, 7.5, 0.0) == CELL_UNKNOWN  # beyond max_range (6 m)
    cost, _, _ = cm.planner_grid()
    i, j = cm.world_to_cell((2.01, 0.0))
    assert cost[i, j] == LETHAL
    i, j = cm.world_to_cell((1.0, 0.0))
    assert cost[i, j] == 0
    i, j = cm.world_to_cell((-1.5, 0.0))
    assert cost[i, j] == NO_INFORMATION
    assert cm.planner_grid(unknown_cost=0)[0][i, j] == 0


def test_a_moved_obstacle_is_cleared_when_the_floor_is_seen_again():
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    cm.update(make_frame(boxes=[BOX]))
    assert _state(cm, 2.01, 0.0) == CELL_OCCUPIED
    cm.update(make_frame())  # the box is gone
    assert _state(cm, 2.01, 0.0) == CELL_FREE
    assert _state(cm, 2.2, 0.0) == CELL_FREE
    assert cm.cost_at((2.01, 0.0)) == 0


def test_tall_things_out_of_band_are_not_obstacles():
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    # A slab hanging from 1.9 m to 2.5 m is above the base; a 3 cm mat is floor.
    cm.update(make_frame(boxes=[(2.0, -0.5, 1.9, 2.5, 0.5, 2.5), (1.0, -0.3, 0.0, 1.4, 0.3, 0.03)]))
    assert (cm.occupancy != CELL_OCCUPIED).all()
    assert _state(cm, 1.2, 0.0) == CELL_FREE


def test_inflation_follows_the_nav2_formula_exactly():
    cfg = CostmapConfig(inscribed_radius=0.2, footprint_padding=0.0, inflation_radius=0.6, cost_scaling_factor=4.0)
    cm = CostMap((0.0, 0.0), (4.0, 4.0), cfg)
    cm.set_occupancy(np.argwhere(np.ones(cm.shape, bool)), CELL_FREE)
    centre = np.array([40, 40])
    cm.set_occupancy(centre[None], CELL_OCCUPIED)
    cost = cm.planner_grid()[0]
    assert cost[40, 40] == LETHAL
    for di, dj in [(0, 1), (3, 0), (4, 0), (3, 3), (5, 0), (6, 2), (8, 0), (12, 0), (13, 0), (10, 7)]:
        d = math.hypot(di, dj) * 0.05
        if d <= 0.2 + 1e-9:
            expected = INSCRIBED
        elif d <= 0.6 + 1e-9:
            expected = math.floor(252 * math.exp(-4.0 * (d - 0.2)))
        else:
            expected = 0
        assert cost[40 + di, 40 + dj] == expected, (di, dj, d)
    assert cost[40 + 5, 40] == math.floor(252 * math.exp(-4.0 * 0.05))  # 206
    assert cost[40 + 13, 40] == 0
    assert inflation_cost(np.array([0.0, 0.2, 0.25, 0.61]), cfg).tolist() == [254, 253, 206, 0]
    assert cm.obstacle_distance(cm.cell_to_world(centre + (0, 8))) == pytest.approx(0.4, abs=1e-6)


def test_the_robots_own_disc_clears_only_its_footprint():
    """A trunk 5 cm beside the body, out of view, stays on the map: a 0.3 m clearing disc erased it and
    the oracle drove into a tree."""
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    cm.set_occupancy(np.array([cm.world_to_cell((0.0, 0.26))]), CELL_OCCUPIED)
    cm.update(make_frame(Pose2D(0.0, 0.0, 0.0), boxes=[]))
    assert _state(cm, 0.0, 0.26) == CELL_OCCUPIED and _state(cm, 0.0, 0.1) == CELL_FREE
    assert CostmapConfig().footprint_clear_radius == CostmapConfig().inscribed_radius


def test_footprint_padding_widens_the_inscribed_disc_and_shifts_the_decay():
    cfg = CostmapConfig(inscribed_radius=0.2, footprint_padding=0.05, inflation_radius=0.6, cost_scaling_factor=4.0)
    # r = 0.25: 0.22 m is now inscribed (a lethal cell's surface may be up to half a cell nearer)
    assert inflation_cost(np.array([0.0, 0.22, 0.25, 0.30, 0.61]), cfg).tolist() == [
        254, 253, 253, math.floor(252 * math.exp(-4.0 * 0.05)), 0]
    assert CostmapConfig().footprint_padding == 0.05
    with pytest.raises(MapnavError, match="footprint_padding"):
        CostmapConfig(footprint_padding=-0.01)
    with pytest.raises(MapnavError, match="inscribed_radius \\+ footprint_padding"):
        CostmapConfig(inscribed_radius=0.3, footprint_padding=0.1, inflation_radius=0.35)


def test_unknown_cells_keep_255_unless_inflated_to_inscribed():
    cm = CostMap((0.0, 0.0), (2.0, 2.0))
    cm.set_occupancy(np.array([[20, 20]]), CELL_OCCUPIED)  # everything else unknown
    cost = cm.planner_grid()[0]
    assert cost[20, 20] == LETHAL
    assert cost[20, 23] == INSCRIBED  # 0.15 m: inside the inscribed radius
    assert cost[20, 26] == NO_INFORMATION  # 0.30 m: inflated below 253 -> stays unknown


def test_affordance_accumulates_and_a_cold_reobservation_lowers_it():
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    f_left, f_right = make_frame(Pose2D(0, 0, 0.5)), make_frame(Pose2D(0, 0, -0.5))
    hot = np.full(f_left.shape, 0.8, np.float32)
    cold = np.zeros(f_left.shape, np.float32)
    left_cell, right_cell = (2.0, 1.1), (2.0, -1.1)
    cm.update(f_left, hot)
    a1 = cm.affordance
    assert a1[tuple(cm.world_to_cell(left_cell))] == pytest.approx(0.8, abs=1e-5)
    assert a1[tuple(cm.world_to_cell(right_cell))] == 0.0  # not seen yet
    cm.update(f_right, hot)  # a look-around step: the second view adds its own cells
    a2 = cm.affordance
    assert a2[tuple(cm.world_to_cell(left_cell))] == pytest.approx(0.8, abs=1e-5)
    assert a2[tuple(cm.world_to_cell(right_cell))] == pytest.approx(0.8, abs=1e-5)
    assert (a2 > 0.5).sum() > (a1 > 0.5).sum() * 1.5
    cm.update(f_right, cold)  # seen again, and it is not there
    a3 = cm.affordance
    assert a3[tuple(cm.world_to_cell(right_cell))] == pytest.approx(0.4, abs=1e-5)
    assert a3[tuple(cm.world_to_cell(left_cell))] == pytest.approx(0.8, abs=1e-5)  # untouched
    i, j = cm.world_to_cell(right_cell)
    win = (slice(i - 3, i + 4), slice(j - 5, j + 2))
    np.testing.assert_array_equal(cm.affordance_in(win), a3[win])  # the local query is the same layer


def test_one_noisy_frame_does_not_dominate():
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    f = make_frame()
    cold = np.zeros(f.shape, np.float32)
    noisy = cold.copy()
    noisy[150:170, 100:120] = 1.0
    for hm in (cold, cold, noisy, cold):
        cm.update(f, hm)
    assert 0.2 < cm.affordance.max() <= 0.25 + 1e-6  # 1 of 4 equal-weight views


def test_a_close_look_outweighs_a_distant_one():
    cm = CostMap((-2.0, -4.0), (12.0, 8.0))
    far, near = make_frame(Pose2D(0, 0, 0)), make_frame(Pose2D(3.0, 0, 0))
    cell = (5.0, 0.0)  # 5 m from the first camera, 2 m from the second
    cm.update(far, np.ones(far.shape, np.float32))
    cm.update(near, np.zeros(near.shape, np.float32))
    w_far, w_near = 1 / (1 + (5 / 4) ** 2), 1 / (1 + (2 / 4) ** 2)
    assert cm.affordance[tuple(cm.world_to_cell(cell))] == pytest.approx(w_far / (w_far + w_near), abs=0.03)


def test_bad_config_is_a_clear_error():
    with pytest.raises(MapnavError, match="inflation_radius"):
        CostmapConfig(inscribed_radius=0.3, inflation_radius=0.2)
    with pytest.raises(MapnavError, match="resolution"):
        CostmapConfig(resolution=0.0)


def _full_grid_connected(cm, a, b) -> bool:
    import cv2

    cost = cm.cost
    labels = cv2.connectedComponents(((cost < INSCRIBED) | (cost == NO_INFORMATION)).astype(np.uint8), connectivity=8)[1]
    la, lb = labels[tuple(cm.world_to_cell(a))], labels[tuple(cm.world_to_cell(b))]
    return la != 0 and la == lb


@pytest.mark.parametrize("layout", ["enclosure", "wall_across", "random"])
def test_components_on_the_written_crop_connect_exactly_as_on_the_whole_grid(layout):
    cm = CostMap((0.0, 0.0), (6.0, 4.0))  # 80 x 120 cells
    assert cm.component((1.0, 1.0)) == cm.component((5.0, 3.0)) == 1  # nothing written: all unknown
    if layout == "enclosure":  # a closed ring of walls in the middle: its inside is cut off
        ii, jj = np.mgrid[30:50, 50:70]
        ring = (ii == 30) | (ii == 49) | (jj == 50) | (jj == 69)
        cm.set_occupancy(np.stack([ii[ring], jj[ring]], 1), CELL_OCCUPIED)
    elif layout == "wall_across":  # a wall from the bottom edge to the top edge: two halves
        cm.set_occupancy(np.stack([np.arange(80), np.full(80, 60)], 1), CELL_OCCUPIED)
    else:
        rng = np.random.default_rng(0)
        cm.set_occupancy(np.argwhere(np.ones((40, 40), bool)) + (20, 40), CELL_FREE)
        cm.set_occupancy(np.argwhere(rng.random((40, 40)) < 0.08) + (20, 40), CELL_OCCUPIED)
    rng = np.random.default_rng(1)
    pts = rng.uniform((0.0, 0.0), (6.0, 4.0), (300, 2))
    connected = same = 0
    for a, b in zip(pts[:-1], pts[1:]):
        ca, cb = cm.component(a), cm.component(b)
        mine = ca != 0 and ca == cb
        same += mine == _full_grid_connected(cm, a, b)
        connected += mine
    assert same == len(pts) - 1
    assert 0 < connected < len(pts) - 1  # both kinds of pair occur
    assert cm.component((-1.0, 1.0)) == -1


def test_an_anchored_layer_keeps_the_goal_in_the_anchor_views_region():
    """A later view that calls another place hot (a view-relative goal seen from elsewhere) cannot move
    the fused peak out of the region the anchor view found; it can still move it within the region."""
    from mapnav.mapping.costmap import CostMap

    cm = CostMap((0.0, 0.0), (10.0, 10.0))
    n = cm.width
    first = np.zeros((n, n), np.float32)
    first[40:60, 20:40] = 0.8  # the anchor view: hot at x 1-2 m, y 2-3 m
    cm.fuse_affordance(first, np.full((n, n), 0.2, np.float32))
    support = cm.view_support(0.5)
    assert support.sum() == 400
    cm.anchor(support, margin_m=0.5)
    later = np.zeros((n, n), np.float32)
    later[40:60, 140:160] = 1.0  # a closer view calls x 7-8 m hot (weight 5x the first's)
    later[50:60, 20:30] = 1.0  # and agrees on part of the anchored region
    cm.fuse_affordance(later, np.full((n, n), 1.0, np.float32))
    aff = cm.affordance
    assert aff[40:60, 140:160].max() == 0.0  # outside the anchor: nothing can become a goal
    i, j = np.unravel_index(np.argmax(aff), aff.shape)
    assert 50 <= i < 60 and 20 <= j < 30  # the peak moved within the region, to where both agree
    assert np.allclose(cm.affordance_in((slice(40, 60), slice(140, 160))), 0.0)
    cm.anchor(None, 0.5)
    assert cm.affordance[50, 150] > 0.8  # lifted: the layer itself was kept whole
    cm.anchor(support, 0.5)
    cm.reset_affordance()
    assert cm.anchored is None and cm.view_support(0.5) is None


def _observed_fraction(cm, frame, r_lo, r_hi, half_angle):
    ij = np.argwhere(np.ones(cm.shape, bool))
    d = cm.cell_to_world(ij) - frame.T_world_cam[:2, 3]
    r, az = np.hypot(*d.T), np.abs(np.arctan2(d[:, 1], d[:, 0]))  # the camera looks along +x
    ring = (r >= r_lo) & (r < r_hi) & (az < half_angle)
    return float((cm.affordance_weight.reshape(-1)[ring] > 0).mean())


def test_dense_projection_covers_far_floor_cells_and_not_the_shadow_behind_a_box():
    """Cells look themselves up in the image: every cell of a floor pixel is observed, so coverage does not
    thin with range where one pixel row spans many cells; a box's shadow stays unobserved."""
    frame = make_frame(pitch_down_deg=10.0, boxes=[(3.0, 1.5, 0.0, 3.4, 2.0, 1.0)])  # off to the left
    cm = CostMap((-1.0, -16.0), (32.0, 32.0))
    cm.update(frame, np.full(frame.shape, 0.5, np.float32))
    half = 0.4 * math.atan(frame.shape[1] / 2 / frame.K[0, 0])  # a wedge the box does not shadow
    for r_lo, r_hi in ((1.0, 3.0), (6.0, 10.0), (10.0, 20.0), (20.0, 28.0)):
        assert _observed_fraction(cm, frame, r_lo, r_hi, half) > 0.97, (r_lo, r_hi)
    i, j = cm.world_to_cell((6.4, 3.5))  # behind the box as seen from the camera
    assert cm.affordance_weight[i, j] == 0
    assert np.isclose(cm.affordance[cm.affordance_weight > 0], 0.5).all()


def test_bounded_updates_give_the_costs_of_a_whole_grid_reinflation():
    """An update re-inflates only around the cells it changed: after frames that add, move and remove
    boxes, the costs (and the distances the follower reads, capped at the inflation radius) are those
    of re-inflating the whole grid."""
    cm = CostMap((-2.0, -4.0), (10.0, 8.0))
    for pose, boxes in ((Pose2D(0.0, 0.0, 0.0), [BOX]), (Pose2D(0.3, 0.1, 0.2), [BOX, (3.0, -1.5, 0.0, 3.4, -1.1, 0.8)]),
                        (Pose2D(0.3, 0.1, 0.2), [(3.0, -1.5, 0.0, 3.4, -1.1, 0.8)]), (Pose2D(0.5, 0.0, -0.3), [])):
        cm.update(make_frame(pose, boxes=boxes))
    cost, dist = cm.cost.copy(), np.minimum(cm.obstacle_distance_m, cm.config.inflation_radius)
    cm._reinflate((slice(0, cm.height), slice(0, cm.width)))
    assert np.array_equal(cost, cm.cost)
    assert np.array_equal(dist, np.minimum(cm.obstacle_distance_m, cm.config.inflation_radius))


def test_anchor_within_confines_without_growing_and_ring_measures_from_a_point():
    cm = CostMap((0.0, 0.0), (4.0, 4.0))
    ring = cm.ring((1.0, 1.0), 0.5, 1.0)
    for xy, inside in (((1.75, 1.0), True), ((1.0, 1.2), False), ((2.2, 1.0), False), ((1.0, 1.55), True)):
        i, j = cm.world_to_cell(np.array(xy))
        assert ring[i, j] == inside, xy
    support = np.zeros(cm.shape, bool)
    support[:, :20] = True  # x < 1 m
    cm.anchor(support, margin_m=0.5, within=ring)
    grown = np.zeros(cm.shape, bool)
    grown[:, :30] = True  # support grown by 0.5 m; the ring is not grown
    assert np.array_equal(cm.anchored, ring & grown)
    cm.anchor(None, 0.0, within=ring)
    assert np.array_equal(cm.anchored, ring)
    cm.anchor(None, 0.0)
    assert cm.anchored is None
