"""One contract every grounder passes: robomap, robomap-image, point, composed, oracle, and the README's toy grounder."""

from __future__ import annotations

import numpy as np
import pytest

from mapnav.errors import MapnavError
from mapnav.grounding import (GROUNDERS, Grounder, GroundHeatmap, Heatmap, Understanding, View, grounder_names,
                              make_grounder)
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world

INSTRUCTION = "free space between the sweepers"


def _readme_grounder() -> type:
    """The README's toy grounder class, as the README writes it (its registration undone here)."""
    from test_readme_examples import run_example

    cls = run_example("grounder")["AheadGrounder"]
    GROUNDERS.pop("ahead", None)
    return cls


AheadGrounder = _readme_grounder()


@pytest.fixture(scope="module")
def scene():
    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset()
        yield world, env, env.observe()


def _make(name: str, world, env) -> Grounder:
    if name == "oracle":
        return make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe)
    if name == "ahead":
        return AheadGrounder()
    return make_grounder(name)


@pytest.mark.parametrize("name", ["robomap", "robomap-image", "point", "composed", "oracle", "ahead"])
def test_every_grounder_keeps_the_contract(name, scene):
    world, env, frame = scene
    g = _make(name, world, env)
    assert isinstance(g, Grounder) and isinstance(g.name, str) and g.name == name
    assert 0.0 <= g.refuse_threshold <= 1.0
    assert g.prepare([INSTRUCTION]) is None
    h, w = frame.rgb.shape[:2]
    for view in (frame, View(rgb=frame.rgb)):  # the simulator's frame, and a plain image of it
        heat = g.predict(view, INSTRUCTION)
        assert isinstance(heat, Heatmap)
        assert heat.values.dtype == np.float32 and heat.values.shape == (h, w)
        assert float(heat.values.min()) >= 0.0 and float(heat.values.max()) <= 1.0
        assert heat.confidence > 0.3  # every grounder finds the gap between the sweepers in view
    small = g.predict(View(rgb=np.ascontiguousarray(frame.rgb[::2, ::2])), INSTRUCTION)
    assert small.values.shape == (h // 2, w // 2)
    u = g.understand(INSTRUCTION)
    assert isinstance(u, Understanding) and 0.0 <= u.confidence <= 1.0 and isinstance(u.describe(), str)
    ground = g.predict_ground(frame, INSTRUCTION)
    assert ground is None or (isinstance(ground, GroundHeatmap) and ground.values.ndim == 2)
    assert g.predict_ground(View(rgb=frame.rgb), INSTRUCTION) is None  # no depth: the image heatmap is projected
    with pytest.raises(MapnavError, match="empty"):
        g.predict(frame, "   ")


def test_the_base_defaults_say_nothing_is_known():
    from mapnav.grounding import DEFAULT_REFUSE_THRESHOLD, UNKNOWN

    g = AheadGrounder()
    assert g.understand("anything") is UNKNOWN and UNKNOWN.describe() == "unknown"
    assert Grounder.refuse_threshold == DEFAULT_REFUSE_THRESHOLD
    assert Understanding("in_front_of", ("chair",), 0.93).describe() == "in_front_of(chair) 0.93"
    with pytest.raises(NotImplementedError):
        Grounder().predict(View(rgb=np.zeros((4, 4, 3), np.uint8)), "go")


def test_registered_grounders_are_grounders():
    assert {"robomap", "point", "oracle"} <= set(grounder_names())
    assert all(isinstance(f, type) and issubclass(f, Grounder) for f in GROUNDERS.values())


def test_ground_heatmap_cells_land_in_the_world():
    T = np.eye(4)
    T[:2, :2] = [[0.0, -1.0], [1.0, 0.0]]  # ground frame yawed +90 deg in the world
    T[:2, 3] = [2.0, 3.0]
    g = GroundHeatmap(np.array([[0.0, 1.0]], np.float32), cell_size=0.5, x_min=1.0, y_min=-0.5, T_world_ground=T)
    xy, vals = g.to_world_points()
    # cells centred at ground (1.25, -0.25) and (1.25, 0.25) -> world (2 + 0.25, 3 + 1.25) and (2 - 0.25, 4.25)
    assert np.allclose(xy, [[2.25, 4.25], [1.75, 4.25]]) and vals.tolist() == [0.0, 1.0]
