"""Every shipped world builds in PyBullet with a free start and objects in view; generators give valid layouts."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from shapely.geometry import Point, box

from mapnav.sim.env import SimEnv
from mapnav.sim.generators import GAP, GENERATORS, START_CLEARANCE
from mapnav.sim.catalogue import DEFAULT_WORLD, load_world, world_files
from mapnav.sim.world import ROBOT_RADIUS

SEEDS = range(50)


def test_shipped_worlds_cover_indoor_and_outdoor():
    worlds = {name: load_world(name) for name in world_files()}
    kinds = [w.kind for w in worlds.values()]
    assert kinds.count("indoor") >= 4 and kinds.count("outdoor") >= 3
    assert {"sweepers", "office", "living_room", "warehouse", "park", "plaza"} <= set(worlds)
    assert DEFAULT_WORLD == "sweepers"
    assert all(w.description for w in worlds.values())


@pytest.mark.parametrize("name", sorted(world_files()))
def test_world_builds_with_free_start_and_objects_in_view(name):
    world = load_world(name)
    assert world.is_free(*world.start[:2])
    with SimEnv(world) as env:
        scene = env.scene
        assert set(scene.object_bodies) == {o.id for o in world.objects}
        flat = {scene.object_bodies[o.id] for o in world.objects if o.flat}
        assert not (flat & scene.obstacle_ids) and scene.floor_id not in scene.obstacle_ids
        frame = env.observe()
        seen = {frame.body_names[i] for i in np.unique(frame.seg) if i >= 0 and (frame.seg == i).sum() >= 10}
        in_view = seen & {o.id for o in world.objects}
        assert len(in_view) >= 3, f"{name}: only {sorted(in_view)} visible from the start"
        assert env.collisions == 0 and not env.tipped


def test_sweepers_world_has_two_sweepers_ahead_with_a_gap():
    world = load_world("sweepers")
    a, b = world.objects_of("sweeper")
    assert abs(Point(a.xy).distance(Point(b.xy)) - 2.4) < 0.3
    mid = (np.array(a.xy) + np.array(b.xy)) / 2
    assert abs(np.linalg.norm(mid - world.start_pose.xy) - 3.0) < 0.5
    assert world.is_free(*mid)


def _check_layout(world) -> None:
    inner = box(*world.bounds)
    fps = [o.footprint() for o in world.objects]
    assert all(inner.contains(fp) for fp in fps), world.name
    for (oa, fa), (ob, fb) in itertools.combinations(zip(world.objects, fps), 2):
        assert fa.distance(fb) >= GAP - 1e-9, f"{world.name}: {oa.id} and {ob.id} closer than {GAP} m"
    x, y, _ = world.start
    assert world.is_free(x, y)
    assert Point(x, y).distance(world.obstacles) >= ROBOT_RADIUS + START_CLEARANCE - 1e-9


@pytest.mark.parametrize("gen", sorted(GENERATORS))
def test_generators_valid_and_deterministic(gen):
    worlds = [GENERATORS[gen](s) for s in SEEDS]
    kind = "indoor" if "indoor" in gen else "outdoor"
    for s, w in zip(SEEDS, worlds):
        assert w.name == f"{gen}-{s}" and w.kind == kind
        _check_layout(w)
        assert len(w.objects) >= 5
    assert GENERATORS[gen](7).model_dump() == worlds[7].model_dump()
    assert len({str(w.model_dump()["objects"]) for w in worlds}) == len(worlds)  # seeds differ
    # Often several instances of one category (for "between the two ...", "nearest ...").
    repeated = sum(any(len(w.objects_of(c)) >= 2 for c in {o.category for o in w.objects if not o.flat})
                   for w in worlds)
    assert repeated >= 25


def test_outdoor_generator_paths_and_far_objects():
    worlds = [GENERATORS["random-outdoor"](s) for s in SEEDS]
    assert sum(bool(w.paths) for w in worlds) >= 30
    for w in worlds:
        start = w.start_pose
        far = [o for o in w.objects if 10.0 <= start.distance_to(type(start)(*o.pose)) <= 25.0]
        assert far, f"{w.name} has no object 10-25 m away"
        for path in w.paths:  # obstacles stay off the path
            area = path.line().buffer(path.width / 2)
            assert all(o.footprint().distance(area) >= GAP - 1e-9 for o in w.objects if not o.flat)


def test_generated_worlds_build_and_show_objects():
    for gen in sorted(GENERATORS):
        for seed in (0, 1, 2):
            with SimEnv(GENERATORS[gen](seed)) as env:
                frame = env.observe()
                ids = {frame.body_names[i] for i in np.unique(frame.seg) if i >= 0}
                assert len(ids & {o.id for o in env.world.objects}) >= 2, f"{gen} seed {seed}: {ids}"
