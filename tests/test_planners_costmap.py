"""GridCostmap conversions and exact segment traversal (thin walls are never stepped over)."""

from __future__ import annotations

import numpy as np
import pytest

from planners import FREE, INSCRIBED, LETHAL, UNKNOWN, GridCostmap, PlannerInputError
from planners.traversal import polyline_cost, segment_cost, segment_is_free


def test_world_cell_round_trip_and_cell_extent() -> None:
    cm = GridCostmap(np.zeros((30, 50), np.uint8), origin_xy=(-1.0, 2.0), resolution=0.1)
    ij = np.stack(np.meshgrid(np.arange(30), np.arange(50), indexing="ij"), -1).reshape(-1, 2)
    assert np.array_equal(cm.world_to_cell(cm.cell_to_world(ij)), ij)
    # cell (i=3, j=7) covers x in [-1 + 0.7, -1 + 0.8), y in [2 + 0.3, 2 + 0.4)
    assert cm.world_to_cell(np.array([-0.2999, 2.3001])).tolist() == [3, 7]
    assert cm.world_to_cell(np.array([-0.2001, 2.3999])).tolist() == [3, 7]
    assert cm.world_to_cell(np.array([-0.1999, 2.4001])).tolist() == [4, 8]
    assert cm.extent_xy == pytest.approx((-1.0, 4.0, 2.0, 5.0))


def test_cost_lookup_outside_is_lethal_and_unknown_policy() -> None:
    cost = np.zeros((10, 10), np.uint8)
    cost[2, 3] = LETHAL
    cost[4, 4] = INSCRIBED
    cost[6, 6] = UNKNOWN
    cost[8, 8] = 200
    cm = GridCostmap(cost, (0.0, 0.0), 1.0)
    assert cm.cost_at(3.5, 2.5) == LETHAL and not cm.is_free(3.5, 2.5)
    assert cm.cost_at(-0.1, 5.0) == LETHAL and cm.cost_at(10.0, 5.0) == LETHAL and not cm.is_free(5.0, 10.0)
    assert not cm.is_free(4.5, 4.5)
    assert cm.is_free(8.5, 8.5) and cm.cost_at(8.5, 8.5) == 200
    assert cm.is_free(6.5, 6.5)  # allow_unknown defaults to True
    assert not GridCostmap(cost, (0.0, 0.0), 1.0, allow_unknown=False).is_free(6.5, 6.5)
    assert "lethal" in cm.describe_cell(3.5, 2.5) and "outside" in cm.describe_cell(-1, 0)


def test_bad_costmaps_are_rejected() -> None:
    with pytest.raises(PlannerInputError, match="2-D"):
        GridCostmap(np.zeros((3, 3, 3), np.uint8), (0, 0), 0.05)
    with pytest.raises(PlannerInputError, match="resolution"):
        GridCostmap(np.zeros((3, 3), np.uint8), (0, 0), 0.0)
    with pytest.raises(PlannerInputError, match="uint8"):
        GridCostmap(np.full((3, 3), 300), (0, 0), 0.05)


def test_segment_never_crosses_a_one_cell_wall() -> None:
    cost = np.zeros((100, 100), np.uint8)
    cost[:, 50] = LETHAL  # x in [2.5, 2.55) at 0.05 m cells
    cm = GridCostmap(cost, (0.0, 0.0), 0.05)
    rng = np.random.default_rng(0)
    for _ in range(500):  # random segments from the left half to the right half all cross it
        a = (rng.uniform(0.0, 2.49), rng.uniform(0.0, 4.99))
        b = (rng.uniform(2.56, 4.99), rng.uniform(0.0, 4.99))
        assert not segment_is_free(cm, a, b)
        assert segment_cost(cm, a, b, 1.0) == float("inf")
    assert segment_is_free(cm, (0.1, 0.1), (2.49, 4.9))
    assert segment_is_free(cm, (2.56, 0.1), (4.9, 4.9))


def test_cost_integral_is_exact_per_cell() -> None:
    cost = np.zeros((10, 10), np.uint8)
    cost[:, 4:6] = 126  # a 2 m band of half cost (126/252) across x in [4, 6)
    cm = GridCostmap(cost, (0.0, 0.0), 1.0)
    # 8 m straight line: 2 m of it in the band -> 8 + w * 2 * 0.5
    assert segment_cost(cm, (1.0, 5.5), (9.0, 5.5), 3.0) == pytest.approx(8.0 + 3.0)
    assert polyline_cost(cm, np.array([[1.0, 5.5], [5.0, 5.5], [9.0, 5.5]]), 3.0) == pytest.approx(11.0)
    assert segment_cost(cm, (1.0, 5.5), (9.0, 5.5), 0.0) == pytest.approx(8.0)


def test_lookup_tables_give_the_normalised_cost_and_traversability_of_every_value() -> None:
    cost = np.arange(256, dtype=np.uint8).reshape(16, 16)
    for allow in (True, False):
        cm = GridCostmap(cost, (0.0, 0.0), 1.0, allow_unknown=allow)
        expected_norm = np.minimum(cost.astype(np.float64) / 252.0, 1.0)
        expected_norm[cost == UNKNOWN] = 1.0
        assert np.array_equal(cm.cost_norm, expected_norm)
        expected_trav = (cost < INSCRIBED) | ((cost == UNKNOWN) if allow else False)
        assert np.array_equal(cm.traversable, expected_trav)
        assert all(cm.is_free(j + 0.5, i + 0.5) == bool(expected_trav[i, j]) for i in range(16) for j in range(16))


def test_the_grid_owns_one_copy_and_planning_builds_no_per_cell_arrays() -> None:
    from planners import plan

    cost = np.zeros((400, 400), np.uint8)
    cost[100:300, 200] = LETHAL
    cm = GridCostmap(cost, (0.0, 0.0), 0.05)
    cost[:] = FREE  # the caller's array stays writable and the grid keeps its own copy
    assert not cm.cost.flags.writeable and int(cm.cost.max()) == LETHAL and cm.cost[0, 0] == 0
    res = plan(cm, (5.0, 10.0, 0.0), (15.0, 10.0, None), seed=0)
    assert res.success and res.length_m > 10.0  # round the wall
    assert "cost_norm" not in cm.__dict__ and "traversable" not in cm.__dict__  # lazy numpy views never built
