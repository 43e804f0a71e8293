"""The default grounder in the closed loop: the shipped robomap model drives fixed episodes end to end
(real simulator, costmap, planner, follower) and the outcomes hold with margin: a reach, a refusal,
a fallback from a fenced-in target to the reachable one, a between goal placed from the map and kept
while the map shows its pair, a side goal snapped into the map's side box, and a goal d metres along a path."""

from __future__ import annotations

from functools import lru_cache

from mapnav.episodes.runner import run_episode
from mapnav.episodes.suite import load_suite
from mapnav.robomap.grounder import SHIPPED_WEIGHTS


@lru_cache(maxsize=None)
def _episode(suite: str, episode_id: str):
    s = load_suite(suite)
    (ep,) = [e for e in s.episodes if e.id == episode_id]
    return ep, s.time_limit(ep)


_CACHE: dict = {}  # one loaded model for the module's episodes


def _row(suite: str, episode_id: str, nav=None) -> dict:
    assert SHIPPED_WEIGHTS.is_file(), f"the shipped model is missing: {SHIPPED_WEIGHTS}"
    ep, limit = _episode(suite, episode_id)
    return run_episode(ep, "robomap", limit, cache=_CACHE, threads=2, nav=nav)


def _threshold() -> float:
    from mapnav.grounding import make_grounder

    return _CACHE.setdefault("robomap", make_grounder("robomap", threads=2)).refuse_threshold


def test_robomap_reaches_the_front_of_the_sweeper() -> None:
    # measured: reached inside the region, confidence 0.88 against the calibrated threshold 0.62
    row = _row("smoke", "smoke-front")
    assert row["outcome"] == "reached" and row["success"], row["reason"]
    assert row["distance_to_region"] == 0.0 and row["collisions"] == 0
    assert row["confidence"] >= _threshold() + 0.15
    assert row["sim_time_s"] <= 20.0  # 5.2 s measured


def test_robomap_refuses_an_absent_target_after_looking_around() -> None:
    # measured: no candidate after six views, against the threshold 0.62
    row = _row("smoke", "smoke-refuse")
    assert row["outcome"] == "refused" and row["success"], row["reason"]
    assert row["looked_around"] and row["explored"] == 0 and row["path_length"] < 0.5
    assert row["confidence"] <= _threshold() - 0.3


def test_robomap_falls_back_from_the_fenced_cone_to_the_reachable_one() -> None:
    # measured: two candidates given up (the fenced-in cone and its surroundings), then the open cone
    # reached inside its region after 36.4 s simulated
    row = _row("fallback", "fenced_cones-at-cone-7p3-m5p95")
    assert row["outcome"] == "reached" and row["success"], row["reason"]
    assert row["fallbacks"] >= 1 and row["distance_to_region"] == 0.0
    assert row["confidence"] >= _threshold() + 0.1  # 0.80 measured


def test_robomap_stops_in_the_gap_between_two_trees() -> None:
    # measured: the goal moved to the gap of the two trunks the map perceived and the robot stopped inside
    # the strip (0.2 m deep along its approach); the relation stream's own goal lay 0.10 m outside it
    row = _row("dev", "random-outdoor-3000005-between-tree-tree")
    assert row["outcome"] == "reached" and row["success"], row["reason"]
    assert row["distance_to_region"] == 0.0 and row["collisions"] == 0
    assert row["looked_around"]  # a confident first view, and still one turn before choosing


def test_robomap_keeps_the_gap_of_its_pair_while_the_map_shows_it() -> None:
    # measured: the gap of the two trees is the first goal (the stream scores it 0.00); without keep_gap it
    # was left as faded for a peak at 0.78 and then for the gap beside a lit fragment 2.2 m from a tree, and
    # the robot stopped 2.75 m from the region; with it, inside the strip (27.0 s simulated)
    from dataclasses import replace

    from mapnav.nav.config import NavConfig

    row = _row("dev", "random-outdoor-3000008-between-tree-tree")
    assert row["outcome"] == "reached" and row["success"], row["reason"]
    assert row["distance_to_region"] == 0.0 and row["collisions"] == 0 and row["fallbacks"] == 0
    left = _row("dev", "random-outdoor-3000008-between-tree-tree", nav=replace(NavConfig(), keep_gap=False))
    assert not left["success"] and left["fallbacks"] >= 1 and left["distance_to_region"] > 1.0


def test_robomap_stops_inside_the_side_box_behind_the_chair() -> None:
    # measured: the stream's goal lay beside the chair's behind box and the robot stopped 0.06 m outside
    # the region; snapped into the box of the chair on the map, it stops inside (26.6 s simulated)
    from dataclasses import replace

    from mapnav.nav.config import NavConfig

    row = _row("dev", "random-indoor-3000005-behind-chair")
    assert row["outcome"] == "reached" and row["success"], row["reason"]
    assert row["distance_to_region"] == 0.0 and row["collisions"] == 0
    nav = NavConfig()
    unsnapped = _row("dev", "random-indoor-3000005-behind-chair", nav=replace(nav, goals=replace(nav.goals, side_snap_m=0.0)))
    assert not unsnapped["success"] and 0.0 < unsnapped["distance_to_region"] < 0.2


def test_robomap_ends_four_metres_along_the_path() -> None:
    # measured: without the along band the goal was refined 0.45 m further on and the robot stopped 4.57 m
    # from the start, 0.50 m past the region; with it, 3.93 m away, inside (10.1 s simulated)
    row = _row("dev", "random-outdoor-3000006-along-path")
    assert row["outcome"] == "reached" and row["success"], row["reason"]
    assert row["distance_to_region"] == 0.0 and row["collisions"] == 0
    x, y = row["final_xy"]
    assert 2.8 <= ((x - 0.0) ** 2 + (y + 0.58) ** 2) ** 0.5 <= 4.35  # the episode starts at (0, -0.58)
    from dataclasses import replace

    from mapnav.nav.config import NavConfig

    wide = _row("dev", "random-outdoor-3000006-along-path", nav=replace(NavConfig(), along_band_min=0.0, along_band_max=100.0))
    assert not wide["success"] and wide["distance_to_region"] > 0.3
