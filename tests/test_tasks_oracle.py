"""The oracle grounder on the ground plane: the spec's region where the camera's view covers the floor,
seen or hidden behind something (the ceiling a ground-plane grounder is measured against)."""

from __future__ import annotations

import numpy as np

from mapnav.grounding import make_grounder
from mapnav.sim.catalogue import load_world
from mapnav.sim.env import SimEnv


def test_the_oracle_knows_the_hidden_floor_of_its_region_and_refuses_what_is_not_there():
    from mapnav.mapping.ground import Lifter, ViewGeometry

    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset()
        frame = env.observe()
        g = make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe)
        text = "go behind the sweeper"
        ground = g.predict_ground(frame, text)
        lifter = Lifter(ViewGeometry(frame.depth, frame.K, frame.T_world_cam))
        seen = lifter.geometry().floor_visible
        region = ground.values > 0
        assert region.any() and not (region & ~ground.support).any()  # only the floor in the camera's view
        assert (region & ~seen).sum() > 0  # the floor behind the sweeper counts, though the camera cannot see it
        assert g.predict(frame, text).confidence == 1.0
        absent = g.predict_ground(frame, "go to the grand piano")
        assert not absent.values.any() and g.predict(frame, "go to the grand piano").confidence == 0.0
