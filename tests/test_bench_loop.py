"""`mapnav bench` (the loop benchmark): every figure present and positive, ratios and targets computed.

One real run in a subprocess (PyBullet, torch, OMPL, a `mapnav goto` child), kept small: 2 frames on one
indoor and one outdoor world, a short goto, no eval scaling (`--eval-episodes 0`, reported as skipped).
No timing assertions: only that the numbers exist, are positive and agree with each other.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from mapnav.benchmarks.loop import TARGETS, project_heatmap_loop
from mapnav.mapping.projection import project_heatmap
from mapnav.sim.env import SimEnv
from mapnav.sim.catalogue import load_world

STAGES = ("render", "grounding", "projection", "costmap_update", "candidates", "reachable", "grid_build",
          "planning", "control_step", "decision")


@pytest.fixture(scope="module")
def bench() -> dict:
    cmd = [sys.executable, "-m", "mapnav.cli", "bench", "--frames", "2", "--worlds", "sweepers,park",
           "--eval-episodes", "0", "--goto-max-time", "3", "--planners", "rrtconnect,bitstar", "--json"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_every_stage_figure_is_present_and_positive(bench):
    f = bench["figures"]
    for stage in STAGES:
        assert f[f"{stage}_ms"] > 0, stage
        for w in bench["worlds"]:
            assert w["stages_ms"][stage] > 0, (w["world"], stage)
            assert len(w["samples_ms"][stage]) == 2
    for key in ("projection_loop_ms", "model_forward_ms", "model_render_ms", "backbone_ms", "ahd_decoder_ms",
                "bilinear_decoder_ms", "goto_peak_rss_gb"):
        assert f[key] > 0, key
    assert [w["world"] for w in bench["worlds"]] == ["sweepers", "park"]


@pytest.mark.slow
def test_ratios_are_computed_from_the_stage_figures(bench):
    f = bench["figures"]
    assert f["grounding_over_render"] == pytest.approx(f["grounding_ms"] / f["render_ms"])
    assert f["decision_over_render"] == pytest.approx(f["decision_ms"] / f["render_ms"])
    assert f["ahd_over_bilinear"] == pytest.approx(f["ahd_decoder_ms"] / f["bilinear_decoder_ms"])
    assert 0 < f["ahd_share_of_forward"] < 1  # the decoder is part of the forward it is compared with
    assert f["forward_with_stream_over_render"] == pytest.approx(
        (f["model_forward_ms"] + f["stream_forward_ms"]) / f["model_render_ms"])  # the shipped stream timed too
    assert f["projection_loop_over_vectorised"] == pytest.approx(f["projection_loop_ms"] / f["projection_ms"])
    # the decision contains its parts
    for w in bench["worlds"]:
        s = w["samples_ms"]
        for k in range(2):
            assert s["decision"][k] >= s["render"][k] + s["grounding"][k] + s["planning"][k] - 1e-9
    assert f["planning_median_ms"] == pytest.approx(float(np.median([w["stages_ms"]["planning"]
                                                                     for w in bench["worlds"]])))


@pytest.mark.slow
def test_targets_have_a_status_and_eval_is_reported_skipped(bench):
    rows = {t["figure"]: t for t in bench["targets"]}
    assert list(rows) == [t[0] for t in TARGETS]
    for key, row in rows.items():
        if key == "eval_speedup_2_workers":
            assert row["value"] is None and row["status"] == "skipped"
            continue
        assert row["value"] > 0 and row["status"] in ("pass", "miss"), key
        ok = row["value"] <= row["limit"] if row["op"] == "<=" else row["value"] >= row["limit"]
        assert row["status"] == ("pass" if ok else "miss")


@pytest.mark.slow
def test_planner_table_compares_with_grid_astar_on_the_same_costmap(bench):
    for w in bench["worlds"]:
        names = [p["planner"] for p in w["planners"]]
        assert names[-1] == "grid_astar" and "rrtconnect" in names
        astar = w["planners"][-1]
        assert astar["success"] and astar["length_m"] > 0
        for p in w["planners"][:-1]:
            assert p["planning_ms"] > 0
            if p["success"]:
                assert p["length_over_astar"] == pytest.approx(p["length_m"] / astar["length_m"])
                # a continuous path is never much longer than the grid optimum's polyline, nor far shorter
                assert 0.7 < p["length_over_astar"] < 2.0
    g = bench["goto"]
    assert g["exit_code"] in (0, 3, 4) and g["peak_rss_bytes"] > 100e6  # torch + pybullet are loaded
    assert g["sim_time_s"] > 0 and g["real_time_factor"] == pytest.approx(g["sim_time_s"] / g["episode_wall_s"])
    assert bench["figures"]["goto_real_time_factor"] == g["real_time_factor"]


def test_per_pixel_reference_projection_equals_the_vectorised_one():
    with SimEnv(load_world("sweepers")) as env:
        frame = env.observe()
    rng = np.random.default_rng(0)
    heat = rng.random(frame.shape).astype(np.float32)
    for kwargs in ({}, {"stride": 3, "max_range": 4.0, "min_value": 0.5}):
        xy, w = project_heatmap(heat, frame, **kwargs)
        xy_loop, w_loop = project_heatmap_loop(heat, frame, **kwargs)
        assert len(xy) > 100 and xy.shape == xy_loop.shape
        assert np.allclose(xy, xy_loop, atol=1e-9) and np.array_equal(w, w_loop)
    assert not math.isnan(float(xy.sum()))


@pytest.mark.slow
def test_eval_scaling_reports_throughput_and_the_peak_rss_of_the_whole_process_tree(tmp_path):
    from mapnav.benchmarks.loop import eval_scaling

    e = eval_scaling(2, "oracle", tmp_path, max_time_s=1.0)
    assert len(e["episodes"]) == 2
    for w, key in ((1, "1_worker"), (2, "2_workers")):
        assert e[f"wall_{key}_s"] > 0
        assert e[f"episodes_per_min_{key}"] == pytest.approx(60 * 2 / e[f"wall_{key}_s"], rel=0.01)
        assert e[f"peak_rss_{key}_bytes"] > 100e6  # pybullet, numpy and cv2 in each simulating process
        rows = (tmp_path / f"eval-{w}" / "episodes.jsonl").read_text().splitlines()
        assert len(rows) == 2
    # two simulating workers beside the parent weigh more than one process simulating alone
    assert e["peak_rss_2_workers_bytes"] > e["peak_rss_1_worker_bytes"]
    assert e["speedup"] == pytest.approx(e["wall_1_worker_s"] / e["wall_2_workers_s"], rel=0.01)


@pytest.mark.parametrize("given, load, expected", [({}, 0.0, "GOMP_SPINCOUNT = '1000'"),
                                                   ({}, 64.0, "GOMP_SPINCOUNT = '0'"),
                                                   ({"OMP_WAIT_POLICY": "PASSIVE"}, 0.0, "GOMP_SPINCOUNT = '0'"),
                                                   ({"GOMP_SPINCOUNT": "5000"}, 64.0, "GOMP_SPINCOUNT = '5000'")])
def test_the_cli_makes_torch_threads_spin_briefly_on_an_idle_cpu_unless_told_otherwise(given, load, expected):
    """The OpenMP runtime torch loads after a command started reads the wait the CLI set (OMP_DISPLAY_ENV=VERBOSE
    prints the runtime's own settings; PASSIVE shows as a spin count of 0): brief spins while the load average
    is below the cores, none at or above it; a policy or count the user set is kept."""
    import os

    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env.update(OMP_DISPLAY_ENV="VERBOSE", **given)
    code = (f"import os; os.getloadavg = lambda: ({load}, {load}, {load}); from mapnav import cli; cli.main(['worlds']); "
            "import torch; torch.set_num_threads(2); torch.ones(8).sum()")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    assert expected in p.stderr, p.stderr[-2000:]


def test_without_shipped_weights_the_shipped_recipes_architecture_is_timed(tmp_path, monkeypatch):
    import mapnav.robomap.grounder as grounder_module
    from mapnav.benchmarks.loop import make_grounder
    from mapnav.robomap.model import MODEL_CONFIGS
    from mapnav.robomap.train import load_train_config

    monkeypatch.setattr(grounder_module, "SHIPPED_WEIGHTS", tmp_path / "missing.safetensors")
    g, weights, trained = make_grounder(tmp_path, lambda m: None)
    assert not trained and weights.parent == tmp_path
    assert g.model.config == MODEL_CONFIGS[load_train_config("configs/train/sim-small.yaml").model]
