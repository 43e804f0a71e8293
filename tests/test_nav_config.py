"""Nested, frozen, validated navigation configs: one file documents every field; bad files exit 2 with file:line."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from mapnav.control.follower import FollowerConfig
from mapnav.errors import MapnavError
from mapnav.goals import GoalSelectionConfig, RefusalPolicy
from mapnav.mapping.costmap import CostmapConfig
from mapnav.nav.config import NavConfig, load_nav_config
from test_reliability_support import run_cli

DEFAULT_FILE = Path(__file__).resolve().parents[1] / "configs" / "nav" / "default.yaml"


def _fields(cls, prefix=()):
    for f in dataclasses.fields(cls):
        tp = {"CostmapConfig": CostmapConfig, "FollowerConfig": FollowerConfig,
              "GoalSelectionConfig": GoalSelectionConfig, "RefusalPolicy": RefusalPolicy}.get(str(f.type))
        yield (*prefix, f.name)
        if tp is not None:
            yield from _fields(tp, (*prefix, f.name))


def test_the_shipped_file_is_the_defaults_and_documents_every_field():
    assert load_nav_config(DEFAULT_FILE) == NavConfig()
    lines = DEFAULT_FILE.read_text().splitlines()
    for path in _fields(NavConfig):
        indent = "  " * (len(path) - 1)
        hits = [ln for ln in lines if ln.startswith(f"{indent}{path[-1]}:")]
        assert len(hits) == 1, path
        assert "#" in hits[0], f"{'.'.join(path)} has no comment in {DEFAULT_FILE.name}"


def test_configs_nest_and_are_frozen_and_validated():
    cfg = NavConfig()
    assert isinstance(cfg.costmap, CostmapConfig) and isinstance(cfg.follower, FollowerConfig)
    assert isinstance(cfg.goals, GoalSelectionConfig) and isinstance(cfg.refusal, RefusalPolicy)
    assert cfg.planner == "rrtconnect" and cfg.refusal.threshold is None and cfg.goals.k == 8
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.seed = 3  # type: ignore[misc]
    with pytest.raises(MapnavError, match="unknown planner"):
        NavConfig(planner="teleport")
    with pytest.raises(MapnavError, match="max_time_s"):
        NavConfig(max_time_s=-1.0)
    with pytest.raises(MapnavError, match="threshold"):
        RefusalPolicy(threshold=1.5)


def test_a_file_gives_any_subset_and_keeps_the_rest(tmp_path):
    f = tmp_path / "nav.yaml"
    f.write_text("planner: rrtstar\ncostmap:\n  inflation_radius: 0.7\nrefusal:\n  threshold: 0.4\n  look_around_views: 4\n")
    cfg = load_nav_config(f)
    assert cfg.planner == "rrtstar" and cfg.costmap.inflation_radius == 0.7 and cfg.costmap.resolution == 0.05
    assert cfg.refusal == RefusalPolicy(threshold=0.4, look_around_views=4)
    assert cfg.follower == FollowerConfig() and cfg.max_time_s == 120.0


def test_cli_flags_override_the_file(tmp_path):
    from mapnav.commands.goto import nav_config_for

    f = tmp_path / "nav.yaml"
    f.write_text("planner: rrtstar\nmax_time_s: 30\nseed: 4\n")
    cfg = nav_config_for(f, planner="bitstar", max_time_s=None, seed=None)
    assert (cfg.planner, cfg.max_time_s, cfg.seed) == ("bitstar", 30.0, 4)
    assert nav_config_for(None, planner=None, max_time_s=12.0, seed=None) == NavConfig(max_time_s=12.0)


@pytest.mark.parametrize("text, line, words", [
    ("planner: rrtconnect\ncostmap:\n  resolution: 0.05\n  inflation_radiuss: 0.6\n", 4,
     "costmap.inflation_radiuss: unknown key"),
    ("max_time_s: 60\nfollower:\n  desired_v: fast\n", 3, "follower.desired_v: must be a number"),
    ("goals:\n  k: 2.5\n", 2, "goals.k: must be an integer"),
    ("refusal:\n  threshold: 2.0\n", 2, "refusal.threshold"),
    ("costmap: 3\n", 1, "costmap: must be a mapping"),
    ("planner: rrtconnect\nseed: [1\n", 3, "malformed YAML"),
])
def test_bad_config_lines_name_file_and_line(tmp_path, text, line, words):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(MapnavError) as exc:
        load_nav_config(f)
    msg = str(exc.value)
    assert msg.startswith(f"{f}:{line}: ") and words in msg and "\n" not in msg, msg


@pytest.mark.parametrize("command", [["goto", "go to the chair", "--grounder", "oracle"], ["eval", "smoke", "--grounder", "oracle"]])
def test_goto_and_eval_exit_2_with_one_line_on_a_bad_config(tmp_path, command):
    bad = tmp_path / "bad.yaml"
    bad.write_text("seed: 1\nfollower:\n  lookahed_time: 1.0\n")
    for path, expect in ((bad, f"{bad}:3: follower.lookahed_time: unknown key"),
                         (tmp_path / "missing.yaml", f"navigation config {tmp_path / 'missing.yaml'} does not exist")):
        p = run_cli([*command, "--config", path], cwd=tmp_path, timeout=120)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert p.returncode == 2 and len(lines) == 1 and expect in lines[0], p.stderr
        assert "Traceback" not in p.stderr and not list(tmp_path.glob("runs"))


def test_eval_resumes_only_rows_of_the_same_navigation_config(tmp_path):
    from mapnav.episodes.resume import episode_sha256, finished_keys, nav_sha256
    from mapnav.episodes.suite import load_suite

    suite = load_suite("smoke")
    ep = suite.episodes[0]
    tuned = NavConfig(goals=GoalSelectionConfig(k=4))
    assert nav_sha256(None) is None and nav_sha256(NavConfig()) is None and len(nav_sha256(tuned)) == 64
    row = {"grounder": "oracle", "id": ep.id, "weights_sha256": None,
           "episode_sha256": episode_sha256(ep, suite.time_limit(ep))}
    results = tmp_path / "episodes.jsonl"
    assert finished_keys([row], suite, {"oracle": None}, results) == {("oracle", ep.id)}
    assert finished_keys([{**row, "nav_sha256": nav_sha256(tuned)}], suite, {"oracle": None}, results,
                         nav_sha256(tuned)) == {("oracle", ep.id)}
    with pytest.raises(MapnavError, match="another navigation config"):
        finished_keys([row], suite, {"oracle": None}, results, nav_sha256(tuned))
