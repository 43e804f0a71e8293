"""Fuzzing the world parser, the episode parser and the goal-spec evaluator (hypothesis, bounded).

Property: whatever the input, the only exception that escapes is MapnavError (the loaders wrap
pydantic's ValidationError and yaml's errors into it); what parses is usable (free space, regions).
Inputs are raw text and single-field mutations of valid files, so most examples reach deep checks.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mapnav.errors import MapnavError
from mapnav.episodes.suite import configs_dir, suite_from_yaml
from mapnav.sim.categories import CATEGORIES
from mapnav.sim.catalogue import load_world, world_files
from mapnav.sim.world import world_from_yaml

FUZZ = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
FIXTURES = Path(__file__).parent / "fixtures"

WORLD_TEXT = world_files()["sweepers"].read_text()
WORLD_DATA = yaml.safe_load(WORLD_TEXT)
SUITE_DATA = yaml.safe_load((configs_dir() / "eval" / "smoke.yaml").read_text())

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                    st.text(max_size=12), st.sampled_from(sorted(CATEGORIES)))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                        st.dictionaries(st.text(max_size=8), inner, max_size=3)),
                      max_leaves=8)


def _paths(node, prefix=()):
    """Every key path into nested dicts/lists: (), ("bounds",), ("objects", 0, "pose"), ..."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _mutate(data, path, value, delete: bool):
    data = copy.deepcopy(data)
    if not path:
        return value
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return data


def _mutations(base):
    paths = list(_paths(base))
    return st.tuples(st.sampled_from(paths), values, st.booleans()).map(
        lambda t: _mutate(base, t[0], t[1], t[2] and len(t[0]) > 0))


def _check_world(text: str):
    try:
        w = world_from_yaml(text, "fuzz.yaml")
    except MapnavError as exc:
        assert "\n" not in str(exc)
        return None
    x0, y0, x1, y1 = w.bounds
    w.is_free((x0 + x1) / 2, (y0 + y1) / 2)
    assert w.free_space.area >= 0.0
    return w


@FUZZ
@given(st.text(max_size=200))
def test_world_parser_on_arbitrary_text(text):
    _check_world(text)


@FUZZ
@given(_mutations(WORLD_DATA))
def test_world_parser_on_mutated_worlds(data):
    _check_world(yaml.safe_dump(data, allow_unicode=True))


@FUZZ
@given(st.one_of(_mutations(SUITE_DATA), st.text(max_size=120).map(lambda t: {"episodes": t})))
def test_episode_parser_on_mutated_suites(data):
    text = data["episodes"] if isinstance(data, dict) and isinstance(data.get("episodes"), str) else \
        yaml.safe_dump(data, allow_unicode=True)
    try:
        suite = suite_from_yaml(text, "fuzz.yaml")
    except MapnavError as exc:
        assert "\n" not in str(exc)
        return
    assert suite.episodes and all(math.isfinite(suite.time_limit(e)) for e in suite.episodes)


NAMES = st.one_of(st.sampled_from(sorted(CATEGORIES)), st.sampled_from(["sweeper_1", "chair_red", "rug_pen",
                  "rug_open", "grand_piano", "room", "path", "lawn", "x", ""]), st.text(max_size=10))
SPECS = st.fixed_dictionaries(
    {"relation": st.one_of(st.sampled_from(["at", "near", "between", "left_of", "right_of", "in_front_of",
                                            "behind", "nearest", "farthest", "along", "free_space_in"]),
                           st.text(max_size=8)),
     "objects": st.lists(NAMES, min_size=1, max_size=2)},
    optional={"distance": st.one_of(st.none(), st.floats(allow_nan=True)), "extra": st.integers()})
WORLDS = [load_world("sweepers"), load_world("random-indoor", 3), world_from_yaml((FIXTURES / "fenced_rugs.yaml")
                                                                                   .read_text())]


@FUZZ
@given(SPECS, st.sampled_from(range(len(WORLDS))))
def test_goal_spec_evaluation_never_crashes(data, wi):
    from mapnav.tasks.regions import evaluate
    from mapnav.tasks.spec import goal_spec_from_data

    world = WORLDS[wi]
    try:
        spec = goal_spec_from_data(data, source="fuzz goal")
        region = evaluate(spec, world, world.start_pose)
    except MapnavError as exc:
        assert "\n" not in str(exc)
        return
    x, y = world.start_pose.x, world.start_pose.y
    assert isinstance(region.contains(x, y), bool)
    d = region.distance_to(x, y)
    assert d >= 0.0 or math.isinf(d)
    assert region.present or not region.contains(x, y)
