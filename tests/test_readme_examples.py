"""The README's "How to extend" examples, run as written: a world from a file, a grounder, a planner and a
metric registered, and goto driving with the toy grounder and the toy planner."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_example(name: str, lang: str = "python") -> str:
    """The README code block whose first line is `# example: NAME`."""
    blocks = re.findall(rf"```{lang}\n(# example: ([a-z]+)\n.*?)```", README.read_text(encoding="utf-8"), re.S)
    found = [code for code, label in blocks if label == name]
    assert len(found) == 1, f"README has {len(found)} '{name}' examples"
    return found[0]


def run_example(name: str, namespace: dict | None = None) -> dict:
    ns = {} if namespace is None else namespace
    exec(compile(readme_example(name), f"README.md:{name}", "exec"), ns)  # noqa: S102 - the README's own code
    return ns


@pytest.fixture(scope="module")
def registered():
    """The README's grounder and planner, registered for this module's tests, then removed."""
    from planners import PLANNERS

    from mapnav.grounding import GROUNDERS

    ns = run_example("grounder")
    run_example("planner", ns)
    yield ns
    GROUNDERS.pop("ahead", None)
    PLANNERS.pop("kpiece", None)


def test_a_world_from_a_file_loads_and_goto_reaches_between_its_cones(tmp_path):
    from mapnav.commands.goto import GotoRequest, run_goto
    from mapnav.nav.config import NavConfig
    from mapnav.sim.catalogue import load_world

    text = readme_example("world", "yaml")
    path = tmp_path / "two-cones.yaml"
    path.write_text(text)
    world = load_world(str(path))
    assert world.name == yaml.safe_load(text)["name"] and len(world.objects) == 2
    out = run_goto(GotoRequest("free space between the cones", world=str(path), grounder="oracle",
                               nav=NavConfig(max_time_s=40.0)), log=lambda msg: None)
    assert out["outcome"] == "reached" and out["distance_to_region"] == 0.0, out["reason"]


def test_the_toy_grounder_and_planner_are_registered_and_used_by_goto(registered):
    from planners import PLANNERS

    from mapnav.grounding import grounder_names, make_grounder

    assert "ahead" in grounder_names() and make_grounder("ahead").name == "ahead"
    assert "kpiece" in PLANNERS
    ns = run_example("goto", {})
    out = ns["out"]
    assert out["grounder"] == "ahead" and out["planner"] == "kpiece" and out["collisions"] == 0
    assert out["path_length"] > 0.5  # it drove to the floor ahead


def test_the_metric_example_joins_every_episode_score():
    from mapnav.episodes.metrics import MEASURES, EpisodeMeasurements, measure_all

    run_example("metric")
    try:
        m = EpisodeMeasurements(expect="reach", outcome="reached", final_xy=(1.0, 1.0), inside_region=True,
                                euclidean_to_region=0.0, shortest_path_length=4.0, geodesic_to_region=0.0,
                                path_length=5.0, collisions=0, fallbacks=0, sim_time_s=10.0, time_limit_s=60.0,
                                grounding_hit=True, decision_ms=50.0)
        assert measure_all(m)["detour_ratio"] == pytest.approx(1.25)
    finally:
        MEASURES.pop("detour_ratio", None)
