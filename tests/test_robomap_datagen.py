"""Relation-balanced generation: shares capped per world, absent near 15 %, specs and ground labels stored."""

from __future__ import annotations

from collections import Counter

import numpy as np

from mapnav.robomap.datagen import ABSENT_RELATION, DatagenConfig, _share, world_views


def test_a_world_draws_relations_within_their_shares_and_absent_near_its_fraction():
    cfg = DatagenConfig(views_per_world=16)
    for generator in ("random-indoor", "random-outdoor"):
        views, samples = world_views(generator, 3, cfg)
        counts = Counter(s.relation for s in samples)
        total = len(samples)
        assert total >= 30 and len(views["rgb"]) == len(views["depth"]) == len(views["K"]) <= 16
        assert abs(counts[ABSENT_RELATION] / total - cfg.absent_fraction) <= 0.04, counts
        for rel, n in counts.items():
            if rel != ABSENT_RELATION:
                assert n <= max(2, _share(cfg, rel) * total) + 1, (generator, rel, n, total)
        assert len([r for r in counts if r != ABSENT_RELATION]) >= 7, counts


def test_samples_carry_their_spec_and_whole_region_on_the_ground_grid():
    from mapnav.mapping.ground import GROUND_GRID, ground_frame, world_to_ground
    from mapnav.sim.frame import Frame
    from mapnav.tasks.spec import GoalSpec

    views, samples = world_views("random-indoor", 5, DatagenConfig(views_per_world=6))
    checked = 0
    for s in samples:
        if s.relation == ABSENT_RELATION:
            assert s.spec == "" and s.ground is None
            continue
        assert GoalSpec.model_validate_json(s.spec).relation == s.relation
        assert s.ground.shape == GROUND_GRID.shape and s.ground.any()
        if s.relation in ("near", "left_of", "right_of", "in_front_of", "behind", "between"):
            # the visible floor of the label lies in the ground label's cells
            f = s.frame_index
            frame = Frame(rgb=views["rgb"][f], depth=views["depth"][f], seg=np.zeros((224, 224), np.int32),
                          K=views["K"][f], T_world_cam=views["T_world_cam"][f], time=0.0, robot_pose=None,
                          near=0.05, far=40.0)
            from mapnav.tasks.masks import ground_mask

            on_ground, xy = ground_mask(frame)
            vs, us = np.nonzero(s.eval_mask & on_ground)
            i, j, inside = GROUND_GRID.cell_of(world_to_ground(xy[vs, us], ground_frame(views["T_world_cam"][f])))
            assert inside.mean() > 0.95 and s.ground[i[inside], j[inside]].mean() > 0.8, s.relation
            checked += 1
    assert checked >= 3


def test_generation_is_deterministic_per_seed():
    a = world_views("random-outdoor", 11, DatagenConfig(views_per_world=4))
    b = world_views("random-outdoor", 11, DatagenConfig(views_per_world=4))
    assert [s.text for s in a[1]] == [s.text for s in b[1]]
    assert all(np.array_equal(a[0][k], b[0][k]) for k in a[0])


def test_flat_at_adds_at_goals_for_the_flat_areas_in_view():
    """Without `flat_at`, "at" names solid objects only (what the shipped models were trained on)."""
    import json

    from mapnav.sim.categories import CATEGORIES

    def at_flat(cfg):
        _, samples = world_views("random-outdoor", 0, cfg)
        return [s for s in samples if s.relation == "at"
                and CATEGORIES[json.loads(s.spec)["objects"][0]].flat]

    assert not at_flat(DatagenConfig(views_per_world=16))
    found = at_flat(DatagenConfig(views_per_world=16, flat_at=True))
    assert found and all(s.ground.any() for s in found)


def test_far_views_face_objects_from_farther_and_name_smaller_ones():
    """`far_views` poses half the views facing an object from 8 m or more outdoors, and a lower
    `min_object_pixels` lets the small instances those views show be named."""
    from mapnav.robomap.datagen import FACED_MAX_M, FAR_M, _free_pose
    from mapnav.sim.generators import GENERATORS

    world = GENERATORS["random-outdoor"](0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        pose = _free_pose(rng, world, far=True)
        assert pose is not None
        faced = [np.hypot(o.xy[0] - pose.x, o.xy[1] - pose.y) for o in world.objects
                 if abs(np.angle(np.exp(1j * (np.arctan2(o.xy[1] - pose.y, o.xy[0] - pose.x) - pose.yaw)))) < 1.25]
        assert any(FAR_M["outdoor"] <= d <= FACED_MAX_M["outdoor"] for d in faced)

    def box_areas(cfg):
        _, samples = world_views("random-outdoor", 0, cfg)
        return [(s.box[2] - s.box[0]) * (s.box[3] - s.box[1]) if s.box is not None else int(s.mask.sum()) for s in samples
                if s.relation in ("at", "nearest", "farthest")]

    plain = box_areas(DatagenConfig(views_per_world=12))
    far = box_areas(DatagenConfig(views_per_world=12, far_views=0.5, min_object_pixels=40))
    assert far and plain and np.median(far) < 0.7 * np.median(plain)
