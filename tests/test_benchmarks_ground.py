"""The ground benchmark and the composed grounder's region rules, on real rendered views."""

from __future__ import annotations

import numpy as np
import pytest

from mapnav.benchmarks.ground import evaluate_ground
from mapnav.mapping.ground import peak_in_region


def test_peak_in_region_allows_one_cell_and_no_more():
    region = np.zeros((8, 8), bool)
    region[4, 4] = True
    for ij, expect in (((4, 4), True), ((5, 5), True), ((3, 4), True), ((6, 4), False), ((2, 2), False)):
        v = np.zeros((8, 8), np.float32)
        v[ij] = 1.0
        assert peak_in_region(v, region) is expect, ij


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    """Two generated held-out-range worlds, written as a val shard with view geometry."""
    from mapnav.robomap.datagen import DatagenConfig, world_views
    from mapnav.robomap.dataset import write_shard
    from mapnav.tasks.seeds import seed_range

    out = tmp_path_factory.mktemp("ground")
    views, samples = world_views("random-indoor", seed_range("regression").start + 500, DatagenConfig(views_per_world=5))
    rgb = views.pop("rgb")
    write_shard(out, 0, rgb, samples, split="val", views=views)
    return out


def test_the_oracle_row_finds_the_visible_region_and_a_blind_row_does_not(shards):
    def nowhere(sample, text):  # a grounder that always points at the grid's far corner
        v = np.zeros((128, 128), np.float32)
        v[-1, -1] = 1.0
        return v

    r = evaluate_ground({"corner": (nowhere, 0.5)}, shards)
    oracle, corner = r["grounders"]["oracle (projected)"], r["grounders"]["corner"]
    assert r["samples"] >= 10 and oracle["overall"]["n"] >= 8
    assert oracle["overall"]["peak_in_region"] >= 0.9
    assert corner["overall"]["peak_in_region"] == 0.0 and corner["absent"]["refusal_acc"] == 0.0


def test_composed_rules_on_true_object_masks_land_in_the_true_region():
    """With perfect object heatmaps (the segmentation), perception is out of the way: what remains is the
    composition (footprints from the seen faces, the spec's region rules, rasterising)."""
    from mapnav.mapping.ground import GROUND_GRID, Lifter, ViewGeometry, rasterise
    from mapnav.robomap.composed import compose_ground
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world
    from mapnav.tasks.masks import object_pixels
    from mapnav.tasks.phrasings import parse
    from mapnav.tasks.regions import evaluate

    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset(world.start_pose)
        frame = env.observe()
    lifter = Lifter(ViewGeometry(frame.depth, frame.K, frame.T_world_cam, frame.far))

    def object_heat(category):
        return object_pixels(frame, [o.id for o in world.objects_of(category)]).astype(np.float32)

    for text in ("free space between the sweepers", "go near the sweeper"):
        spec = parse(text)
        truth = rasterise(evaluate(spec, world, world.start_pose).geometry, lifter.T_world_ground, GROUND_GRID)
        values = compose_ground(lifter, np.full(frame.shape, 0.8, np.float32), spec, object_heat)
        assert values.max() == pytest.approx(0.8)
        assert peak_in_region(values, truth), text
