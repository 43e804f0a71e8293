"""Metrics on hand-computed cases, and the true-map geodesic on small grids."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mapnav.episodes.metrics import SPL, EpisodeMeasurements, RefusalStats, SoftSPL, Success, measure_all
from mapnav.episodes.truemap import geodesic_field, region_field


def _m(**kw) -> EpisodeMeasurements:
    base = dict(expect="reach", outcome="reached", final_xy=(0.0, 0.0), inside_region=True, euclidean_to_region=0.0,
                shortest_path_length=4.0, geodesic_to_region=0.0, path_length=5.0, collisions=0, fallbacks=0,
                sim_time_s=10.0, time_limit_s=60.0, grounding_hit=True, decision_ms=12.0)
    base.update(kw)
    return EpisodeMeasurements(**base)


def test_success_needs_stop_inside_no_collision_within_time():
    assert Success().measure(_m()) is True
    assert Success().measure(_m(inside_region=False, euclidean_to_region=0.3)) is False
    assert Success().measure(_m(collisions=1)) is False
    assert Success().measure(_m(outcome="failed")) is False  # e.g. timed out standing in the region
    assert Success().measure(_m(sim_time_s=61.0)) is False
    assert Success().measure(_m(expect="refuse", outcome="refused")) is True
    assert Success().measure(_m(expect="refuse", outcome="reached")) is False


def test_spl_hand_computed():
    # l = 4, p = 5: SPL = 4 / 5.
    assert SPL().measure(_m()) == pytest.approx(0.8)
    # Shorter than the shortest path (grid over-estimate, or start near the edge): capped at 1.
    assert SPL().measure(_m(path_length=3.0)) == pytest.approx(1.0)
    # Failure scores 0 whatever the path.
    assert SPL().measure(_m(collisions=2)) == 0.0
    assert SPL().measure(_m(expect="refuse", outcome="refused")) is None


def test_soft_spl_hand_computed():
    # Stopped 1 m (geodesic) short of a region 4 m away after driving 6 m: (1 - 1/4) * 4/6 = 0.5.
    m = _m(outcome="failed", inside_region=False, geodesic_to_region=1.0, path_length=6.0)
    assert SoftSPL().measure(m) == pytest.approx(0.5)
    assert SPL().measure(m) == 0.0
    # Ended farther than it started: clipped at 0.
    assert SoftSPL().measure(_m(geodesic_to_region=5.0, inside_region=False)) == 0.0
    assert SoftSPL().measure(_m()) == pytest.approx(0.8)  # success: equals SPL


def test_measure_all_names():
    out = measure_all(_m(fallbacks=2, grounding_hit=False))
    assert out["fallbacks"] == 2 and out["grounding_hit"] is False and out["decision_ms"] == 12.0
    assert set(out) >= {"success", "spl", "soft_spl", "distance_to_region", "collisions"}


def test_refusal_precision_recall():
    rows = ([{"expect": "refuse", "outcome": "refused"}] * 3 + [{"expect": "refuse", "outcome": "failed"}]
            + [{"expect": "reach", "outcome": "refused"}] + [{"expect": "reach", "outcome": "reached"}] * 5)
    s = RefusalStats.of(rows)
    assert (s.tp, s.fp, s.fn) == (3, 1, 1)
    assert s.precision == pytest.approx(0.75) and s.recall == pytest.approx(0.75)
    assert s.false_refusal_rate == pytest.approx(1 / 6)
    assert RefusalStats.of([{"expect": "reach", "outcome": "reached"}]).recall is None


def test_geodesic_goes_around_a_wall():
    # 1 m cells; a wall in column 2 except the top row: from (0, 0) to (0, 4) the path bends over it.
    free = np.ones((5, 5), dtype=bool)
    free[0:4, 2] = False
    src = np.zeros_like(free)
    src[0, 4] = True
    d = geodesic_field(free, src, 1.0)
    assert d[0, 4] == 0.0
    assert d[0, 3] == pytest.approx(1.0)
    assert math.isinf(d[0, 2])
    # No corner cutting past the wall's end cell (3, 2): (0,0)-(3,0) 3 m, diagonal to (4,1), (4,1)-(4,3) 2 m,
    # diagonal to (3,4), (3,4)-(0,4) 3 m: 8 + 2 sqrt(2).
    route = [(0, 0), (3, 0), (4, 1), (4, 3), (3, 4), (0, 4)]
    length = sum(math.hypot(a[0] - b[0], a[1] - b[1]) for a, b in zip(route, route[1:]))
    assert length == pytest.approx(8 + 2 * math.sqrt(2))
    assert d[0, 0] == pytest.approx(length)


def test_region_field_on_the_sweepers_world():
    from mapnav.sim.catalogue import load_world
    from mapnav.tasks.regions import evaluate
    from mapnav.tasks.spec import GoalSpec

    w = load_world("sweepers")
    region = evaluate(GoalSpec(relation="between", objects=["sweeper", "sweeper"]), w, w.start_pose)
    f = region_field(w, region)
    straight = region.distance_to(*w.start[:2])
    l = f.distance_from(*w.start[:2])
    # Open floor between start and gap: the geodesic is the straight line up to the grid's octile bias.
    assert straight <= l <= 1.09 * straight + 0.1
    cx, cy = region.target_xy
    assert f.distance_from(cx, cy) < 0.15
