"""Episode files: the shipped suites load; every kind of mistake is one clear line and exit 2 (real CLI)."""

from __future__ import annotations

from pathlib import Path

import pytest

from mapnav.cli import main
from mapnav.episodes.suite import load_suite
from mapnav.tasks.spec import RELATIONS

GOOD = """\
episodes:
  - id: ep-a
    world: sweepers
    seed: 0
    start: [1.5, 4.0, 0.0]
    instruction: the gap between the two sweepers
    goal: {relation: between, objects: [sweeper, sweeper]}
    expect: reach
  - id: ep-b
    world: sweepers
    seed: 0
    start: [1.5, 4.0, 0.0]
    instruction: go to the grand piano
    goal: {relation: at, objects: [grand_piano]}
    expect: refuse
"""

MISTAKES = {
    "unknown key": (GOOD.replace("    expect: refuse", "    expect: refuse\n    colour: red"),
                    ["'ep-b'", "colour", "unknown key"]),
    "unknown world": (GOOD.replace("world: sweepers", "world: moonbase", 1), ["'ep-a'", "world", "moonbase"]),
    "unknown relation": (GOOD.replace("relation: between", "relation: beside"), ["'ep-a'", "goal", "beside"]),
    "unknown object": (GOOD.replace("[sweeper, sweeper]", "[sweeper, spaceship]"), ["'ep-a'", "goal", "spaceship"]),
    "duplicate id": (GOOD.replace("id: ep-b", "id: ep-a"), ["'ep-a'", "duplicate"]),
    "NaN start": (GOOD.replace("[1.5, 4.0, 0.0]", "[.nan, 4.0, 0.0]", 1), ["'ep-a'", "start", "NaN"]),
    "start off the map": (GOOD.replace("[1.5, 4.0, 0.0]", "[40.0, 4.0, 0.0]", 1), ["'ep-a'", "start", "off the map"]),
    "start in an obstacle": (GOOD.replace("[1.5, 4.0, 0.0]", "[4.5, 5.2, 0.0]", 1), ["'ep-a'", "start", "obstacle"]),
    "bad expect": (GOOD.replace("expect: reach", "expect: arrive"), ["'ep-a'", "expect"]),
    "absent target expected to reach": (GOOD.replace("expect: refuse", "expect: reach"), ["'ep-b'", "expect", "refuse"]),
    "missing field": (GOOD.replace("    seed: 0\n    start: [1.5, 4.0, 0.0]\n    instruction: go to", "    seed: 0\n    instruction: go to"),
                      ["'ep-b'", "start", "Field required"]),
    "top-level typo": ("episode:\n" + GOOD.split("\n", 1)[1], ["episodes"]),
}


@pytest.mark.parametrize("kind", sorted(MISTAKES))
def test_each_mistake_is_one_line_and_exit_2(kind, tmp_path: Path, capsys):
    text, needles = MISTAKES[kind]
    f = tmp_path / "suite.yaml"
    f.write_text(text)
    with pytest.raises(SystemExit) as exc:
        main(["eval", str(f), "--grounder", "oracle", "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert str(f) in err, err
    for n in needles:
        assert n in err, (n, err)
    assert not (tmp_path / "out").exists()  # nothing half-written on bad input


def test_good_file_loads_sorted_by_id(tmp_path: Path):
    f = tmp_path / "s.yaml"
    f.write_text(GOOD.replace("id: ep-a", "id: z-last"))
    s = load_suite(f)
    assert [e.id for e in s.episodes] == ["ep-b", "z-last"]
    assert s.episodes[1].spec.relation == "between"


def test_unknown_suite_name_and_bad_grounder(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["eval", "no-such-suite", "--grounder", "oracle"])
    assert exc.value.code == 2 and "smoke" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["eval", "smoke", "--grounder", "oracle,telepathy"])
    assert exc.value.code == 2 and "telepathy" in capsys.readouterr().err


def test_shipped_suites_meet_their_contracts():
    from mapnav.tasks.phrasings import split_of

    std = load_suite("standard")
    assert len(std.episodes) >= 60
    rel = {r: sum(e.spec.relation == r for e in std.episodes) for r in RELATIONS}
    assert min(rel.values()) >= 4, rel
    assert sum(e.expect == "refuse" for e in std.episodes) >= 8
    kinds = {"indoor", "outdoor"}
    from mapnav.sim.catalogue import load_world

    assert {load_world(e.world, e.seed).kind for e in std.episodes} == kinds
    generated = [e for e in std.episodes if e.world.startswith("random-")]
    assert generated and all(e.seed >= 2_000_000 for e in generated)
    splits = [split_of(e.instruction) for e in std.episodes]
    assert splits.count("test") > len(splits) / 2 and "train" in splits
    fb = load_suite("fallback")
    assert len(fb.episodes) >= 12 and all(e.expect == "reach" for e in fb.episodes)
    for e in fb.episodes:
        _assert_the_fenced_instance_is_the_prominent_one(e)
    smoke = load_suite("smoke")
    assert len(smoke.episodes) == 3 and sum(e.expect == "refuse" for e in smoke.episodes) == 1


def _assert_the_fenced_instance_is_the_prominent_one(episode) -> None:
    """The fallback contract, in geometry any grounder sees: of the two instances of the goal's object,
    the one enclosed by the world's walls is at most 0.6 x as far from the start as the open one,
    and both lie inside the camera's field of view, so the highest-scoring region is the fenced one."""
    import math

    from shapely.geometry import LineString, Point
    from shapely.ops import polygonize, unary_union

    from mapnav.geometry import wrap_angle
    from mapnav.sim.camera import CameraConfig
    from mapnav.sim.catalogue import load_world

    world = load_world(episode.world, episode.seed)
    pens = list(polygonize(unary_union([LineString([w.start, w.end]) for w in world.walls])))
    instances = world.objects_of(episode.spec.objects[0])
    fenced = [o for o in instances if any(p.contains(Point(o.xy)) for p in pens)]
    free = [o for o in instances if o not in fenced]
    assert len(fenced) == 1 and len(free) == 1, (episode.id, [o.id for o in instances])
    x, y, yaw = episode.start

    def dist(o) -> float:
        return math.hypot(o.xy[0] - x, o.xy[1] - y)

    assert dist(fenced[0]) <= 0.6 * dist(free[0]), episode.id
    half_fov = math.radians(CameraConfig().hfov_deg) / 2
    for o in (fenced[0], free[0]):
        bearing = wrap_angle(math.atan2(o.xy[1] - y, o.xy[0] - x) - yaw)
        assert abs(bearing) < half_fov, (episode.id, o.id, math.degrees(bearing))



def test_dev_suite_has_standards_relation_mix_on_worlds_of_its_own(tmp_path: Path):
    """dev is for tuning, standard for reporting: no world (generator, seed) in common, the same
    (relation, expect) mix, val phrasings; and the file is what its generating command writes."""
    from collections import Counter

    from mapnav.episodes.suitegen import main as suitegen
    from mapnav.tasks.phrasings import split_of

    std, dev = load_suite("standard"), load_suite("dev")
    assert not {(e.world, e.seed) for e in std.episodes} & {(e.world, e.seed) for e in dev.episodes}
    assert all(e.world.startswith("random-") and e.seed >= 3_000_000 for e in dev.episodes)

    def mix(s):
        return Counter((e.spec.relation, e.expect) for e in s.episodes)

    assert mix(dev) == mix(std)
    assert all(split_of(e.instruction) == "val" for e in dev.episodes)
    out = tmp_path / "dev.yaml"
    assert suitegen(["standard", "--first-seed", "3000001", "--split", "val", "--out", str(out)]) == 0
    assert out.read_text() == dev.path.read_text()
