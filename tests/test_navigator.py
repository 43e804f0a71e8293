"""The closed loop with the real simulator, real costmap and real OMPL planner (oracle grounder)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mapnav.grounding import DEFAULT_REFUSE_THRESHOLD, Grounder, Heatmap, make_grounder
from mapnav.goals import RefusalPolicy
from mapnav.navigator import REACHED, REFUSED, NavConfig, Navigator
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world
from mapnav.sim.world import load_world_file
from mapnav.tasks.phrasings import parse
from mapnav.tasks.regions import evaluate

FIXTURES = Path(__file__).parent / "fixtures"


def _run(world, instruction, grounder_factory=None, config=None, observers=()):
    with SimEnv(world) as env:
        env.reset()
        start = env.pose
        oracle = make_grounder("oracle", world=world, start=start, frame_source=env.observe)
        grounder = grounder_factory(oracle) if grounder_factory else oracle
        result = Navigator(env, grounder, config or NavConfig(max_time_s=60.0), observers=observers).run(instruction)
        return result, start


def test_goto_between_the_sweepers_reaches_the_region():
    world = load_world("sweepers")
    result, start = _run(world, "free space between the sweepers")
    assert result.outcome == REACHED, result.reason
    region = evaluate(parse("free space between the sweepers"), world, start)
    _, x, y, _ = result.trajectory[-1]
    assert region.contains(x, y), (x, y, region.distance_to(x, y))
    assert result.collisions == 0
    assert result.fallbacks == []
    # Driven about as far as the straight line to the goal: no wandering.
    assert result.path_length < 1.5 * np.hypot(result.goal_xy[0] - start.x, result.goal_xy[1] - start.y) + 0.5


def test_absent_target_looks_around_then_refuses():
    """Nothing matches in any view: there is no best view to explore towards, so it refuses after the
    look around (the default explores only towards a match)."""
    world = load_world("sweepers")
    assert NavConfig().refusal.explorations > 0
    result, _ = _run(world, "go to the grand piano")
    assert result.outcome == REFUSED
    assert result.looked_around and result.explored == 0
    assert result.confidence < DEFAULT_REFUSE_THRESHOLD
    assert result.reason == "nothing matches the instruction after looking around (6 views)"
    # It turned in place only: rotation, no travel.
    assert result.path_length < 0.1


class _Faint(Grounder):
    """Test grounder: the oracle's heatmap at 0.15 of its height, a match too faint to accept or to take
    a closer look at (as a far object seen by a few pixels)."""

    name = "oracle-faint"

    def __init__(self, oracle) -> None:
        self.oracle = oracle

    def predict(self, view, instruction):
        return Heatmap(self.oracle.predict(view, instruction).values * 0.15)


def test_a_faint_match_is_explored_for_before_refusing():
    world = load_world("sweepers")
    config = NavConfig(max_time_s=60.0, refusal=RefusalPolicy(explorations=2))
    result, _ = _run(world, "go to the sweeper", grounder_factory=_Faint, config=config)
    assert result.outcome == REFUSED and result.collisions == 0
    # two allowed; the second would start with under half the 60 s left
    assert result.looked_around and result.explored == 1
    assert "and exploring once" in result.reason
    assert result.path_length > 2.0  # it drove off to look
    assert sum("towards the view that matched best" in e for e in result.events) == 1


class _SeesObjectsNear(Grounder):
    """Test grounder: the oracle's heatmap, and a heatmap of each named object that lights its pixels only
    within `range_m` (as the image model names a far object by a dozen pixels, or not at all)."""

    name = "oracle-sees-objects-near"
    sees_objects = True

    def __init__(self, oracle, world, range_m: float) -> None:
        self.oracle, self.range_m = oracle, range_m
        self.category_of = {o.id: o.category for o in world.objects}

    def predict(self, view, instruction):
        return self.oracle.predict(view, instruction)

    def understand(self, instruction):
        return self.oracle.understand(instruction)

    def referent_heatmaps(self, view, instruction):
        out = {}
        for cat in self.understand(instruction).objects:
            ids = [b for b, name in view.body_names.items() if self.category_of.get(name) == cat]
            out[cat] = (np.isin(view.seg, ids) & (view.depth < self.range_m)).astype(np.float32)
        return out


@pytest.mark.parametrize("range_m, explored", [(4.0, 1), (50.0, 0)])
def test_a_confident_goal_waits_for_the_named_object_to_be_on_the_map(range_m, explored):
    """"Near the box" with the box 6.8 m off: a grounder that names the box only within 4 m explores
    towards the view that matched best until the map holds it, then reaches the goal; one that names it
    from the start goes at once."""
    world = load_world("sweepers")
    result, start = _run(world, "go near the box", lambda oracle: _SeesObjectsNear(oracle, world, range_m))
    assert result.outcome == REACHED, result.reason
    region = evaluate(parse("go near the box"), world, start)
    _, x, y, _ = result.trajectory[-1]
    assert region.contains(x, y), (x, y, region.distance_to(x, y))
    assert result.looked_around and result.explored == explored
    finds = [e for e in result.events if "but no box is on the map: exploring" in e]
    assert len(finds) == explored
    assert sum("explored: the map holds box" in e for e in result.events) == explored


class _PreferRight(Grounder):
    """Test grounder: the oracle's heatmap, with the right half of the image scored 1.0 and the left
    0.8, so the fenced rug (on the right) is the best candidate and the open one the second."""

    name = "oracle-prefer-right"

    def __init__(self, oracle) -> None:
        self.oracle = oracle

    def predict(self, view, instruction):
        values = self.oracle.predict(view, instruction).values.copy()
        values[:, : values.shape[1] // 2] *= 0.8
        return Heatmap(values)


def test_fallback_when_the_best_region_is_fenced_off():
    world = load_world_file(FIXTURES / "fenced_rugs.yaml")
    result, start = _run(world, "free space on the rug", grounder_factory=_PreferRight)
    assert result.outcome == REACHED, result.reason
    assert len(result.fallbacks) >= 1
    first = result.fallbacks[0]
    pen = world.object("rug_pen").footprint()
    from shapely.geometry import Point

    assert pen.buffer(0.3).contains(Point(*first["goal_xy"])), first
    _, x, y, _ = result.trajectory[-1]
    assert world.object("rug_open").footprint().buffer(0.25).contains(Point(x, y)), (x, y)


class _FalsePeakFromAfar(Grounder):
    """Test grounder: the oracle's heatmap at 0.8, plus a hot (1.0) patch of floor to the front left in
    the first view only, the way a learned model's false peak is hot from afar and cold up close."""

    name = "oracle-false-peak"

    def __init__(self, oracle) -> None:
        self.oracle = oracle
        self.calls = 0

    def predict(self, view, instruction):
        values = self.oracle.predict(view, instruction).values * 0.8
        if self.calls == 0:
            values[125:140, 5:50] = 1.0
        self.calls += 1
        return Heatmap(values)


def test_a_goal_whose_peak_fades_on_closer_views_is_left_for_the_next():
    world = load_world("sweepers")
    instruction = "free space between the sweepers"
    # choosing from the first view alone (a turn first would fuse five views without the false patch)
    first_view = RefusalPolicy(look_around_first=False)
    result, start = _run(world, instruction, grounder_factory=_FalsePeakFromAfar,
                         config=NavConfig(max_time_s=60.0, refusal=first_view))
    region = evaluate(parse(instruction), world, start)
    assert result.outcome == REACHED and result.collisions == 0, result.reason
    _, x, y, _ = result.trajectory[-1]
    assert region.contains(x, y), (x, y, result.events)
    assert len(result.fallbacks) == 1 and "faded" in result.fallbacks[0]["reason"], result.fallbacks
    assert not region.contains(*result.fallbacks[0]["goal_xy"])
    # Without the check the robot commits to the false peak and stops outside the region.
    stuck, _ = _run(world, instruction, grounder_factory=_FalsePeakFromAfar,
                    config=NavConfig(max_time_s=60.0, fade_ratio=0.0, refusal=first_view))
    assert stuck.outcome == REACHED and stuck.fallbacks == []
    assert not region.contains(*stuck.trajectory[-1][1:3])


class _UnsureFromAfar(Grounder):
    """Test grounder: the oracle's heatmap scaled to `far` for the first `views` calls (the start view
    and the look-around) and to `near` after, the way a learned model is surer up close."""

    name = "oracle-unsure-from-afar"

    def __init__(self, oracle, far: float = 0.25, near: float = 1.0, views: int = 6) -> None:
        self.oracle, self.far, self.near, self.views = oracle, far, near, views
        self.calls = 0

    def predict(self, view, instruction):
        scale = self.far if self.calls < self.views else self.near
        self.calls += 1
        return Heatmap(self.oracle.predict(view, instruction).values * scale)


def test_a_far_unsure_match_is_looked_at_closer_before_refusing():
    world = load_world("sweepers")
    instruction = "free space between the sweepers"
    result, start = _run(world, instruction, grounder_factory=_UnsureFromAfar)
    assert result.looked_around and result.looked_closer
    assert result.outcome == REACHED and result.collisions == 0, (result.reason, result.events)
    region = evaluate(parse(instruction), world, start)
    assert region.contains(*result.trajectory[-1][1:3])
    assert any("closer look" in e for e in result.events)
    # Off (and exploring off), the same grounder is refused where it stands.
    refused, _ = _run(world, instruction, grounder_factory=_UnsureFromAfar,
                      config=NavConfig(max_time_s=60.0, refusal=RefusalPolicy(closer_look_ratio=0.0, explorations=0)))
    assert refused.outcome == REFUSED and not refused.looked_closer and refused.path_length < 0.1


def test_a_match_that_stays_unsure_up_close_is_refused_after_the_closer_look():
    world = load_world("sweepers")
    result, _ = _run(world, "free space between the sweepers",
                     grounder_factory=lambda o: _UnsureFromAfar(o, far=0.25, near=0.25))
    assert result.outcome == REFUSED and result.looked_closer
    assert "closer look" in result.reason and result.confidence < 0.35
    assert result.path_length > 0.5 and result.collisions == 0  # it did drive to look


def test_goal_refinement_does_not_swing_round_the_object():
    """'at the cone' past a fenced-off cone: refinements on the way may correct the goal but never move
    it to the far side of the cone (three such swings made the robot clip it)."""
    import re

    world = load_world("fenced_cones")
    with SimEnv(world) as env:
        env.reset()
        start = env.pose
        oracle = make_grounder("oracle", world=world, start=start, frame_source=env.observe)
        # the scenario: the fenced cone is what the first view shows, and the goal is chosen from it
        first_view = NavConfig(max_time_s=90.0, refusal=RefusalPolicy(look_around_first=False))
        result = Navigator(env, oracle, first_view).run("go up to the traffic cone")
    assert result.outcome == REACHED and result.collisions == 0, result.reason
    region = evaluate(parse("go up to the traffic cone"), world, start)
    _, x, y, _ = result.trajectory[-1]
    assert region.contains(x, y) and np.hypot(x - 8.5, y - 3.6) < 1.0  # the free cone
    moves = [float(m) for e in result.events for m in re.findall(r"refined to .*?, ([0-9.]+) m from the last", e)]
    assert all(m < 0.6 for m in moves), result.events


def test_goto_cli_json_and_exit_codes(tmp_path):
    from rerun.chunk import RrdReader

    from mapnav import replay

    rrd = tmp_path / "goto.rrd"
    ok = subprocess.run([sys.executable, "-m", "mapnav.cli", "goto", "free space between the sweepers",
                         "--grounder", "oracle", "--json", "--max-time", "60", "--record", str(rrd)],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr[-2000:]
    out = json.loads(ok.stdout.strip().splitlines()[-1])
    # what it understood: printed before driving, in --json and in the recording
    assert out["understood"] == {"relation": "between", "objects": ["sweeper", "sweeper"], "confidence": 1.0}
    lines = ok.stderr.splitlines()
    said = [i for i, line in enumerate(lines) if line == "understood: between(sweeper, sweeper) 1.00"]
    assert said and not any("planned" in line for line in lines[: said[0]]), lines[:10]
    summary = [str(v) for c in RrdReader(str(rrd)).stream().to_chunks() if c.entity_path.lstrip("/") == replay.SUMMARY
               for row in c.to_record_batch().column("TextDocument:text").to_pylist() for v in (row or [])]
    assert any("**understood:** between(sweeper, sweeper) 1.00" in t for t in summary), summary
    for key in ("outcome", "reason", "grounder", "confidence", "goal_xy", "fallbacks", "path_length",
                "distance_to_region", "collisions", "decision_ms", "wall_s", "trajectory_sha256"):
        assert key in out, key
    assert out["outcome"] == "reached" and out["distance_to_region"] == 0.0 and out["grounder"] == "oracle"
    assert out["decision_ms"] > 0 and out["collisions"] == 0
    assert "nanobind" not in ok.stderr and "Traceback" not in ok.stderr

    refused = subprocess.run([sys.executable, "-m", "mapnav.cli", "goto", "go to the grand piano",
                              "--grounder", "oracle", "--json"], capture_output=True, text=True)
    assert refused.returncode == 3, refused.stderr[-2000:]
    doc = json.loads(refused.stdout.strip().splitlines()[-1])
    assert doc["outcome"] == "refused" and doc["understood"]["relation"] == "absent"


@pytest.mark.parametrize("args, needle", [
    (["goto", "   "], "instruction is empty"),
    (["goto", "go to the chair", "--world", "atlantis"], "unknown world"),
    (["goto", "go to the chair", "--planner", "astar9"], "unknown planner"),
    (["goto", "go to the chair", "--grounder", "magic"], "unknown grounder"),
    (["goto", "go to the chair", "--start", "nan,0,0"], "NaN"),
    (["goto", "go to the chair", "--start", "100,100,0"], "outside"),
])
def test_goto_bad_input_is_one_line_and_exit_2(args, needle):
    p = subprocess.run([sys.executable, "-m", "mapnav.cli", *args, "--grounder" if "--grounder" not in args else "--json",
                        *(["oracle"] if "--grounder" not in args else [])], capture_output=True, text=True)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = [ln for ln in p.stderr.strip().splitlines() if "pybullet build time" not in ln]
    assert len(lines) == 1 and needle in lines[0], p.stderr
    assert "Traceback" not in p.stderr


def test_a_plan_that_finds_nothing_to_a_connected_goal_is_searched_again_longer(monkeypatch):
    """rrtconnect's 5,000 iterations per restart can miss a narrow passage to a goal the map connects to
    the robot; the navigator then searches once more with `replan_iterations` (deterministic: iterations,
    not seconds). Here the planner finds nothing below 50,000 iterations."""
    import planners
    from planners.result import NO_SOLUTION, PlanResult

    real_plan = planners.plan
    asked: list[int | None] = []

    def stingy_plan(grid, start, goal, **kw):
        asked.append(kw.get("iterations"))
        if (kw.get("iterations") or 0) < 50_000:
            return PlanResult.failure(NO_SOLUTION, "no exact solution within 5000 iterations", 1.0, "rrtconnect")
        return real_plan(grid, start, goal, **kw)

    monkeypatch.setattr(planners, "plan", stingy_plan)
    world = load_world("sweepers")
    result, start = _run(world, "free space between the sweepers")
    assert result.outcome == REACHED, result.reason
    assert asked[:2] == [None, 50_000]
    asked.clear()
    result, _ = _run(world, "free space between the sweepers", config=NavConfig(max_time_s=60.0, replan_iterations=None))
    assert result.outcome != REACHED and set(asked) == {None}


def test_a_snapped_side_goal_falls_back_to_its_peaks_own_goal():
    """When the side box's cell a goal was snapped to cannot be planned to (it lies beyond what the map
    lets the robot reach), the navigator takes the same peak's own goal before giving the peak up."""
    from dataclasses import replace

    from mapnav.goals import select_goals

    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset()
        oracle = make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe)
        nav = Navigator(env, oracle, NavConfig(max_time_s=30.0))
        nav.begin("stop in front of the sweeper")
        nav.observe_and_ground()
        [peak, *_] = select_goals(nav.costmap, env.pose, nav.config.goals)
        snapped = replace(peak, x=peak.x + 0.3, y=peak.y + 0.2, source="side")
        plain = nav._unsnapped(snapped)
        assert plain is not None and plain.source == "peak" and (plain.x, plain.y) == (peak.x, peak.y)
        assert plain.rank == snapped.rank
        assert nav._unsnapped(peak) is None  # only a snapped candidate has another goal to fall back to
        far = replace(snapped, peak_xy=(peak.peak_xy[0] + 5.0, peak.peak_xy[1]))
        assert nav._unsnapped(far) is None  # no peak there on the map
