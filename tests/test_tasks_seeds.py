"""World-seed ranges per use are disjoint, and a data set reaching into another use's worlds is an error."""

from __future__ import annotations

import pytest

from mapnav.errors import MapnavError
from mapnav.tasks.seeds import SEED_RANGES, check_seed_range, use_of_seed


def test_ranges_are_disjoint_and_cover_the_known_uses():
    assert set(SEED_RANGES) == {"train", "val", "benchmark", "regression", "eval", "dev"}
    spans = sorted((r.start, r.stop) for r in SEED_RANGES.values())
    assert all(a_stop <= b_start for (_, a_stop), (b_start, _) in zip(spans, spans[1:]))


def test_the_existing_data_sets_sit_in_their_ranges():
    from mapnav.robomap.benchmark import heldout_config

    cfg = heldout_config()
    assert check_seed_range("benchmark", cfg.seed_base, cfg.worlds) == range(1_001_000, 1_001_040)
    assert use_of_seed(0) == "train" and use_of_seed(1_000_019) == "val" and use_of_seed(2_000_016) == "eval"


def test_the_eval_suites_use_their_own_seeds_for_generated_worlds():
    from mapnav.episodes.suite import load_suite

    for name, use in (("standard", "eval"), ("fallback", "eval"), ("smoke", "eval"), ("dev", "dev"),
                      ("dev-b", "dev"), ("dev-c", "dev")):
        for ep in load_suite(name).episodes:
            if ep.world.startswith("random-"):
                assert use_of_seed(ep.seed) == use, (name, ep.id, ep.seed)


@pytest.mark.parametrize("use, first, count, needle", [
    ("train", 999_990, 20, "reach into the val worlds"),
    ("val", 1_000_000, 1_500, "reach into the benchmark worlds"),
    ("benchmark", 1_000_999, 2, "reach into the val worlds"),
    ("regression", 1_002_000, 0, "at least one world"),
    ("nope", 0, 1, "unknown seed use"),
])
def test_overlapping_ranges_are_refused(use, first, count, needle):
    with pytest.raises(MapnavError, match=needle):
        check_seed_range(use, first, count)


def test_datagen_cli_refuses_an_overlapping_seed_base(tmp_path):
    from tests.test_reliability_support import run_cli

    p = run_cli(["datagen", tmp_path / "d", "--use", "val", "--seed-base", "990", "--worlds", "20"], cwd=tmp_path)
    assert p.returncode == 2 and "reach into the benchmark worlds" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (tmp_path / "d").exists()
