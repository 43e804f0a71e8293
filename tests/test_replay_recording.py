"""Recordings read back with rerun's own reader: each kind of run (reached, fallback, refusal, a goal
refined on the way) holds the entities that explain it, as the archetypes the saved layout shows, and
`rerun rrd verify` accepts the file."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from mapnav import replay
from mapnav.grounding import Grounder, Heatmap, make_grounder
from mapnav.navigator import NavConfig, Navigator
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world
from mapnav.sim.world import load_world_file
from test_navigator import _PreferRight  # the fenced-rug fallback grounder, shared

FIXTURES = Path(__file__).parent / "fixtures"
MAX_BYTES_PER_SIM_S = 120_000  # measured 58-95 kB per simulated second on these runs; 3x less than before


class _Unsure(Grounder):
    """The oracle's heatmap at a quarter: a match seen everywhere, never sure enough (refused)."""

    name = "oracle-unsure"

    def __init__(self, oracle) -> None:
        self.oracle = oracle

    def predict(self, view, instruction):
        return Heatmap(self.oracle.predict(view, instruction).values * 0.25)


RUNS = {
    # kind: (world, instruction, grounder wrapper, max_time_s)
    "reached": ("sweepers", "free space between the sweepers", None, 60.0),
    "fallback": (FIXTURES / "fenced_rugs.yaml", "free space on the rug", _PreferRight, 60.0),
    "refused": ("sweepers", "free space between the sweepers", _Unsure, 60.0),
    "absent": ("sweepers", "go to the grand piano", None, 60.0),
    "refined": ("fenced_cones", "go up to the traffic cone", None, 90.0),
}


def _record(kind: str, out: Path):
    world_name, instruction, wrap, max_time = RUNS[kind]
    world = load_world_file(world_name) if isinstance(world_name, Path) else load_world(world_name)
    path = out / f"{kind}.rrd"
    with SimEnv(world) as env:
        env.reset()
        oracle = make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe)
        grounder = wrap(oracle) if wrap else oracle
        with replay.Recorder(path, name=kind, instruction=instruction,
                             understood=grounder.understand(instruction).describe()) as rec:
            result = Navigator(env, grounder, NavConfig(max_time_s=max_time), observers=[rec]).run(instruction)
    return path, result


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("rrd")
    return {kind: _record(kind, out) for kind in RUNS}


def _read(path: Path) -> dict[str, list]:
    """entity -> [(sim_time or None, {column: value})] per row, in file order."""
    from rerun.chunk import RrdReader

    rows: dict[str, list] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for c in RrdReader(str(path)).stream().to_chunks():
            rb = c.to_record_batch()
            cols = [n for n in rb.schema.names if ":" in n]
            times = rb.column(replay.TIMELINE).to_pylist() if replay.TIMELINE in rb.schema.names else [None] * rb.num_rows
            for i in range(rb.num_rows):
                rows.setdefault(c.entity_path.lstrip("/"), []).append(
                    (times[i], {n: rb.column(n)[i].as_py() for n in cols}))
    return rows


def _archetypes(rows: list) -> set[str]:
    return {col.split(":")[0] for _, values in rows for col, v in values.items() if v is not None}


def _texts(rows: list, column: str) -> list[str]:
    return [t for _, values in rows for t in (values.get(column) or [])]


EXPECTED = {
    replay.SUMMARY: "TextDocument", replay.CAMERA_RGB: "EncodedImage", replay.CAMERA_OVERLAY: "EncodedImage",
    replay.CAMERA_DEPTH: "DepthImage", replay.CAMERA_HEATMAP: "DepthImage", replay.MAP_COSTMAP: "GridMap",
    replay.MAP_TRAJECTORY: "LineStrips3D",
    replay.MAP_ROBOT: "Transform3D", replay.MAP_ROBOT_BODY: "Boxes3D", replay.MAP_ROBOT_HEADING: "Arrows3D",
    replay.MAP_ROBOT_FOV: "LineStrips3D", replay.EVENTS: "TextLog", replay.SCALAR_CONFIDENCE: "Scalars",
    replay.SCALAR_THRESHOLD: "Scalars", replay.SCALAR_DECISION: "Scalars", replay.SCALAR_SPEED: "Scalars",
    replay.SCALAR_TURN_RATE: "Scalars",
}
# Where the grounder found something (the oracle finds nothing of an absent target).
FOUND = {replay.MAP_AFFORDANCE: "GridMap", replay.MAP_CANDIDATES: "Points3D", replay.MAP_PATH: "LineStrips3D"}
CHOSEN = {replay.MAP_GOAL: "Points3D"}  # where a goal was chosen (a refusal chooses none)


@pytest.mark.parametrize("kind", list(RUNS))
def test_each_kind_holds_its_entities_and_summary(runs, kind):
    path, result = runs[kind]
    assert path.is_file() and not list(path.parent.glob(".*.tmp"))
    rows = _read(path)
    expected = dict(EXPECTED, **(FOUND if kind != "absent" else {}), **(CHOSEN if result.goal_xy else {}))
    for entity, archetype in expected.items():
        assert entity in rows, (kind, entity)
        assert archetype in _archetypes(rows[entity]), (kind, entity, _archetypes(rows[entity]))

    summary = _texts(rows[replay.SUMMARY], "TextDocument:text")[-1]
    instruction = RUNS[kind][1]
    assert instruction in summary and "understood:" in summary
    assert f"outcome: {result.outcome}" in summary and result.reason in summary  # the full reason, uncut
    for fb in result.fallbacks:
        assert fb["reason"] in summary
    events = _texts(rows[replay.EVENTS], "TextLog:text")
    assert events == [e.split(" ", 1)[1] for e in result.events]  # the whole story, in order ("t=1.0s text")
    # Per-view confidence and the motion are series over time, not one sample.
    assert len(rows[replay.SCALAR_CONFIDENCE]) >= 2 and len(rows[replay.SCALAR_TURN_RATE]) >= 10
    assert len({t for t, _ in rows[replay.MAP_ROBOT]}) >= 10

    size = path.stat().st_size
    assert size / max(result.sim_time_s, 1.0) < MAX_BYTES_PER_SIM_S, (kind, size, result.sim_time_s)


def _labels(rows: list) -> list[list[str]]:
    return [values.get("Points3D:labels") or [] for _, values in rows]


def test_candidate_fates_stay_drawn(runs):
    fallback = _read(runs["fallback"][0])
    last = _labels(fallback[replay.MAP_CANDIDATES])[-1]
    assert any(lab.endswith("unreachable") for lab in last), last  # the dropped candidate is still there
    assert any(lab.endswith("reached") for lab in last), last
    assert replay.MAP_EARLIER_PATHS in fallback  # the first plan stays drawn beside the one driven

    path, result = runs["refused"]
    assert result.outcome == "refused" and result.looked_closer
    last = _labels(_read(path)[replay.MAP_CANDIDATES])[-1]
    assert any(lab.endswith("refused") for lab in last), last
    assert not any(lab.endswith(("chosen", "refined")) for lab in last), last  # nothing is left being driven to


def test_the_goal_moves_when_it_is_refined(runs):
    path, result = runs["refined"]
    assert any("refined" in e or "re-placed" in e for e in result.events), result.events
    goals = [(t, tuple(np.round(v["Points3D:positions"][0][:2], 3)))
             for t, v in _read(path)[replay.MAP_GOAL] if v.get("Points3D:positions")]
    times = [t for t, _ in goals]
    assert times == sorted(times) and len({xy for _, xy in goals}) >= 2, goals
    assert np.allclose(goals[-1][1], result.goal_xy, atol=1e-3)
    # The refined goal stays one candidate: at the end it is drawn once, as reached.
    for kind in ("refined", "reached"):
        last = _labels(_read(runs[kind][0])[replay.MAP_CANDIDATES])[-1]
        assert sum(lab.endswith("reached") for lab in last) == 1 and not any(lab.endswith("refined") for lab in last), last


def test_the_layout_looks_down_on_the_map_and_opens_at_the_end(runs):
    from rerun.chunk import RrdReader

    path, _ = runs["reached"]
    reader = RrdReader(str(path))
    eyes, play = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for bp in reader.blueprints():
            for c in reader.stream(store=bp).to_chunks():
                rb = c.to_record_batch()
                if "EyeControls3D:position" in rb.schema.names:
                    eyes.append((rb.column("EyeControls3D:position")[0].as_py()[0],
                                 rb.column("EyeControls3D:look_target")[0].as_py()[0]))
                if "TimePanelBlueprint:play_state" in rb.schema.names:
                    play.append(rb.column("TimePanelBlueprint:play_state")[0].as_py())
    assert len(eyes) == 1 and play, (eyes, play)
    (px, py, pz), (tx, ty, tz) = eyes[0]
    assert pz - tz > 5 * (abs(px - tx) + abs(py - ty) + 1e-3)  # straight down


def test_rerun_verifies_every_recording(runs):
    rerun = Path(sys.executable).with_name("rerun")
    for kind, (path, _) in runs.items():
        r = subprocess.run([str(rerun), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, (kind, r.stderr[-2000:])
