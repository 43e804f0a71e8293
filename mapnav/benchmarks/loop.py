"""The loop benchmark (`mapnav bench`): per-stage time of one decision on the standard worlds, and its ratios.

Why ratios: the machines are shared and noisy, so every target compares two things timed side by side
in the same run (stages alternate round by round, so a busy machine slows all of them alike):
- grounding (grounder.predict + predict_ground: the image model on one batch of the instruction and the
  objects it names and, for robomap, its ground stream; 2 threads) <= 1.0x the camera render
  (env.observe, 224 x 224);
- the image model's forward plus the ground stream's (batch 1, 2 threads) <= 1.0x the render, the three
  timed round by round;
- the AHD decoder <= 20 % of the whole model forward (timed side by side; the decoder should be light next
  to the backbone), reported beside AHD / bilinear on the same backbone features;
- the whole decision (render -> ground -> map update -> candidates -> reachability -> plan) <= 2.0x render;
- median planning time of the navigator's planner <= 50 ms, path length within 10 % of grid A*'s;
- peak RSS of a `mapnav goto` subprocess <= 1.5 GB (its real-time factor, simulated over wall seconds, beside it);
- `mapnav eval` on 2 workers >= 1.7x faster than on 1 (a small subset of the standard suite, each run in its
  own process: episodes per minute and the peak RSS of its process tree are reported for both).

Reference implementations timed in the same run: the vectorised projection vs a per-pixel Python loop
(kept here only), OMPL vs grid A* on the same costmap, AHD vs bilinear on the same features.

Without the shipped weights a freshly built sim-small model of the same architecture is timed (weight
values do not change timing) and the map stages are fed the oracle's heatmap (the oracle's own cost is
not counted), so they see realistic heat; the output says so (`model`).
"""

from __future__ import annotations

import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from mapnav.errors import MapnavError

STANDARD_WORLDS = ("sweepers", "office", "park", "plaza")  # two indoor, two outdoor shipped worlds
STANDARD_SUITE = "standard"
GOTO_RSS_LIMIT_BYTES = 1.5e9

# (figure key, comparison, limit, description); the figures are computed by `targets`.
TARGETS: tuple[tuple[str, str, float, str], ...] = (
    ("grounding_over_render", "<=", 1.0, "grounding forward / camera render"),
    ("forward_with_stream_over_render", "<=", 1.0, "image model + ground stream forward / camera render"),
    ("ahd_share_of_forward", "<=", 0.20, "AHD decoder / model forward (share)"),
    ("decision_over_render", "<=", 2.0, "decision (frame -> plan) / camera render"),
    ("planning_median_ms", "<=", 50.0, "median planning time (navigator's planner), ms"),
    ("planning_length_over_astar", "<=", 1.10, "worst path length / grid A* length"),
    ("goto_peak_rss_gb", "<=", GOTO_RSS_LIMIT_BYTES / 1e9, "`mapnav goto` peak RSS, GB"),
    ("eval_speedup_2_workers", ">=", 1.7, "eval wall time 1 worker / 2 workers"),
)


# --- reference: the per-pixel projection --------------------------------------------------------------

def project_heatmap_loop(heatmap: np.ndarray, frame, min_value: float = 0.05, stride: int = 1,
                         max_range: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The rule of mapnav.mapping.projection.project_heatmap, one pixel at a time in Python.

    Only here, as the benchmark's reference: same inputs, same (xy_world [N, 2], weight [N]) in the same order.
    """
    from mapnav.mapping.projection import resize_to_frame

    vals = resize_to_frame(heatmap, frame)
    K, T = frame.K, frame.T_world_cam
    fx, fy, cx, cy = float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = T[:3, :3].tolist()
    tx, ty, tz = T[:3, 3].tolist()
    far = float(frame.far) * 0.999
    depth = frame.depth.tolist()
    rows = vals.tolist()
    s = max(1, int(stride))
    xy, wt = [], []
    for v in range(0, len(rows), s):
        row, drow = rows[v], depth[v]
        for u in range(0, len(row), s):
            value = row[u]
            if value < min_value:
                continue
            rx, ry = (u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy
            wx, wy, wz = r00 * rx + r01 * ry + r02, r10 * rx + r11 * ry + r12, r20 * rx + r21 * ry + r22
            d = drow[u]
            if d < far:
                x, y = tx + wx * d, ty + wy * d
            elif wz < -1e-6:
                k = -tz / wz
                x, y = tx + wx * k, ty + wy * k
            else:
                continue
            if max_range is not None and math.hypot(x - tx, y - ty) > max_range:
                continue
            xy.append((x, y))
            wt.append(value)
    return np.asarray(xy, dtype=np.float64).reshape(-1, 2), np.asarray(wt, dtype=np.float32)


# --- helpers --------------------------------------------------------------------------------------------

def _median(xs: list[float]) -> float | None:
    return float(statistics.median(xs)) if xs else None


def _timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t = time.perf_counter()
    out = fn()
    return out, (time.perf_counter() - t) * 1e3


def standard_cases(worlds: tuple[str, ...] = STANDARD_WORLDS) -> list:
    """The first standard-suite episode of each world (start, instruction, goal spec), in `worlds` order."""
    from mapnav.episodes.suite import load_suite

    suite = load_suite(STANDARD_SUITE)
    first: dict[str, Any] = {}
    for ep in suite.episodes:
        first.setdefault(ep.world, ep)
    missing = [w for w in worlds if w not in first]
    if missing:
        raise MapnavError(f"no standard-suite episode in world(s) {', '.join(missing)}; "
                          f"worlds with episodes: {', '.join(sorted(first))}")
    return [first[w] for w in worlds]


def make_grounder(workdir: Path, log: Callable[[str], None]) -> tuple[Any, Path, bool]:
    """(robomap grounder, its weights file, trained?): the shipped model, else a fresh sim-small one."""
    from mapnav.robomap.grounder import SHIPPED_WEIGHTS, RobomapGrounder

    if SHIPPED_WEIGHTS.is_file():
        return RobomapGrounder(SHIPPED_WEIGHTS, threads=2), SHIPPED_WEIGHTS, True
    from mapnav.fileio import shipped_dir
    from mapnav.robomap.model import build_model, save_model
    from mapnav.robomap.train import load_train_config

    arch = load_train_config(shipped_dir("configs") / "train" / "sim-small.yaml").model  # the shipped recipe's
    log(f"bench: no shipped weights at {SHIPPED_WEIGHTS}: timing a freshly built {arch} model (the shipped "
        "recipe's architecture; weights do not change timing), map stages fed the oracle's heatmap")
    path = workdir / "fresh-sim-small.safetensors"
    save_model(build_model(arch, pretrained_trunk=False), path, meta={"note": "untrained, benchmark only"})
    return RobomapGrounder(path, threads=2), path, False


# --- one world ------------------------------------------------------------------------------------------

def bench_world(case, grounder, trained: bool, frames: int, planner_names: list[str],
                projection_loop_rounds: int = 1) -> dict[str, Any]:
    """Every stage of `frames` decisions on one world (after one warm-up round), plus the planner table."""
    from mapnav.mapping.projection import project_heatmap
    from mapnav.navigator import NavConfig, Navigator
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world
    from mapnav.tasks.oracle import OracleGrounder
    from planners import GridCostmap, grid_astar, plan

    world = load_world(case.world, case.seed)
    stages: dict[str, list[float]] = {k: [] for k in (
        "render", "grounding", "projection", "costmap_update", "candidates", "reachable", "planning",
        "grid_build", "control_step", "decision")}
    loop_ms: list[float] = []
    loop_diff = 0.0
    n_points = 0
    with SimEnv(world) as env:
        env.reset(case.start_pose)
        cfg = NavConfig(seed=case.seed)
        nav = Navigator(env, grounder, cfg)
        nav.begin(case.instruction)  # what the episode reads in the words first (the named objects it maps)
        current: dict[str, Any] = {}
        oracle = None if trained else OracleGrounder(world, env.pose, lambda: current["frame"], spec=case.spec)
        straight = np.array([[env.pose.x, env.pose.y], [env.pose.x + 5 * math.cos(env.pose.yaw),
                                                          env.pose.y + 5 * math.sin(env.pose.yaw)]])
        path = straight
        plan_lengths: list[float] = []
        cand = None
        for rnd in range(frames + 1):  # round 0 warms up (text embedding, first allocations)
            frame, t_render = _timed(env.observe)
            current["frame"] = frame
            # what the navigator runs per frame: the image heatmap, and the grounder's own ground heatmap
            # (the learned model's relation stream) when it offers one
            (heat, ground), t_ground = _timed(lambda: (grounder.predict(frame, case.instruction),
                                                       grounder.predict_ground(frame, case.instruction)))
            map_heat = heat.values if trained else oracle.predict(frame, case.instruction).values
            ground = ground if trained else None
            (xy, _), t_proj = _timed(lambda: project_heatmap(map_heat, frame))
            if rnd >= 1 and rnd <= projection_loop_rounds:
                (xy_loop, _), t_loop = _timed(lambda: project_heatmap_loop(map_heat, frame))
                loop_ms.append(t_loop)
                if len(xy_loop) != len(xy):
                    raise AssertionError("per-pixel projection disagrees with the vectorised one on the point count")
                if len(xy):
                    loop_diff = max(loop_diff, float(np.abs(xy_loop - xy).max()))
                n_points = len(xy)
            _, t_update = _timed(lambda: nav.update_map(frame, map_heat, ground))
            cands, t_cands = _timed(nav.candidates)
            t_reach = t_plan = t_grid = 0.0
            if cands:
                cand = cands[0]
                _, t_reach = _timed(lambda: nav.reachable(cand))
                grid, t_grid = _timed(lambda: GridCostmap(nav.costmap.cost, nav.costmap.origin_xy,
                                                          nav.costmap.resolution))  # as the navigator builds it
                res, t_plan = _timed(lambda: nav.plan(cand))  # what the navigator runs: grid + plan()
                if res.success:
                    path = res.path
                    plan_lengths.append(float(res.length_m))
            pose = env.pose
            _, t_ctrl = _timed(lambda: env.step(*nav.follower.compute_command(
                pose, path, nav.costmap.obstacle_distance(pose.xy)), cfg.control_dt))
            if rnd == 0:
                continue
            for k, t in (("render", t_render), ("grounding", t_ground), ("projection", t_proj),
                         ("costmap_update", t_update), ("candidates", t_cands), ("control_step", t_ctrl)):
                stages[k].append(t)
            if cands:
                stages["reachable"].append(t_reach)
                stages["planning"].append(t_plan)
                stages["grid_build"].append(t_grid)
                stages["decision"].append(t_render + t_ground + t_update + t_cands + t_reach + t_plan)

        planners: list[dict[str, Any]] = []
        if cand is not None:
            grid = GridCostmap(*nav.costmap.planner_grid())
            p = env.pose
            ref = grid_astar(grid, (p.x, p.y), (cand.x, cand.y))
            for name in planner_names:
                r = plan(grid, (p.x, p.y, p.yaw), (cand.x, cand.y, None), planner=name,
                         time_budget_s=cfg.planning_budget_s, seed=cfg.seed)
                planners.append({
                    "planner": name, "success": bool(r.success), "length_m": float(r.length_m) if r.success else None,
                    "planning_ms": float(r.planning_ms),
                    "length_over_astar": (float(r.length_m) / ref.length_m) if r.success and ref.success
                    and ref.length_m > 0 else None})
            planners.append({"planner": "grid_astar", "success": bool(ref.success),
                             "length_m": float(ref.length_m) if ref.success else None,
                             "planning_ms": float(ref.planning_ms), "length_over_astar": 1.0 if ref.success else None})
    med = {k: _median(v) for k, v in stages.items()}
    return {
        "world": case.world, "kind": world.kind, "instruction": case.instruction, "frames": frames,
        "stages_ms": med, "samples_ms": stages,
        "projection_points": n_points, "projection_loop_ms": _median(loop_ms),
        "projection_loop_max_diff_m": loop_diff,
        "goal": None if cand is None else [round(cand.x, 3), round(cand.y, 3)],
        "navigator_plan_length_m": _median(plan_lengths), "planners": planners,
    }


# --- goto peak RSS and eval scaling ---------------------------------------------------------------------

def goto_peak_rss(case, weights: Path, trained: bool, max_time_s: float) -> dict[str, Any]:
    """Peak RSS of one `mapnav goto` run in a child process (getrusage of the children, Linux KiB)."""
    args = ["goto", case.instruction, "--world", case.world, "--seed", str(case.seed),
            "--start", ",".join(f"{v:.4f}" for v in case.start_pose.as_tuple()), "--json",
            "--max-time", f"{max_time_s:g}"]
    if not trained:  # the same command with the fresh sim-small checkpoint
        args += ["--weights", str(weights)]
    cmd = [sys.executable, "-m", "mapnav.cli", *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    wall = time.perf_counter() - t0
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if proc.returncode not in (0, 3, 4):
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["?"]
        raise MapnavError(f"bench: the goto run failed with exit {proc.returncode}: {tail[0]}")
    outcome = sim_s = episode_wall_s = None
    try:
        import json

        row = json.loads(proc.stdout.strip().splitlines()[-1])
        outcome, sim_s, episode_wall_s = row["outcome"], float(row["sim_time_s"]), float(row["wall_s"])
    except (ValueError, IndexError, KeyError, TypeError):
        pass
    rtf = sim_s / episode_wall_s if sim_s is not None and episode_wall_s else None
    return {"peak_rss_bytes": int(peak_kib) * 1024, "exact": peak_kib > before, "exit_code": proc.returncode,
            "outcome": outcome, "wall_s": round(wall, 2), "world": case.world, "max_time_s": max_time_s,
            "sim_time_s": sim_s, "episode_wall_s": episode_wall_s, "real_time_factor": rtf,
            "weights": "shipped" if trained else "fresh sim-small (untrained)"}


def _eval_subset(ids: list[str], grounder: str, out: Path, workers: int, max_time_s: float | None) -> None:
    """Child-process body of eval_scaling: run_suite over the standard episodes `ids` (summary.json has the wall)."""
    from mapnav.episodes.evaluate import run_suite
    from mapnav.episodes.suite import Suite, load_suite

    suite = load_suite(STANDARD_SUITE)
    eps = {e.id: e if max_time_s is None else e.model_copy(update={"max_time": max_time_s}) for e in suite.episodes}
    sub = Suite(name="bench-subset", path=suite.path, episodes=tuple(eps[i] for i in ids), max_time=suite.max_time)
    run_suite(sub, [grounder], out, workers=workers, progress=False, log=lambda m: None)


def _tree_rss_bytes(proc) -> int:
    """RSS of a psutil process and all its descendants (processes that exit meanwhile count as 0)."""
    import psutil

    total = 0
    for p in [proc, *proc.children(recursive=True)]:
        try:
            total += p.memory_info().rss
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
    return total


def eval_scaling(n_episodes: int, grounder: str, workdir: Path, sample_s: float = 0.1,
                 max_time_s: float | None = None) -> dict[str, Any]:
    """The same standard-suite subset (evenly spaced episodes) on 1 and on 2 workers, each run in its own
    spawned process: run_suite's wall time, episodes per minute, and the peak RSS of the process tree
    (the eval process plus its workers, sampled every `sample_s`). max_time_s: shorter episodes (tests)."""
    import json
    import multiprocessing as mp

    import psutil

    from mapnav.episodes.evaluate import SUMMARY_FILE
    from mapnav.episodes.suite import load_suite

    eps = load_suite(STANDARD_SUITE).episodes
    pick = np.unique(np.linspace(0, len(eps) - 1, min(n_episodes, len(eps))).round().astype(int))
    ids = [eps[i].id for i in pick]
    walls, rss = {}, {}
    for workers in (1, 2):
        out = workdir / f"eval-{workers}"
        child = mp.get_context("spawn").Process(target=_eval_subset, args=(ids, grounder, out, workers, max_time_s))
        child.start()
        peak = 0
        try:
            watched = psutil.Process(child.pid)
            while child.is_alive():
                peak = max(peak, _tree_rss_bytes(watched))
                child.join(sample_s)
        except psutil.NoSuchProcess:
            pass
        child.join()
        if child.exitcode != 0:
            raise MapnavError(f"bench: the {workers}-worker eval process failed with exit {child.exitcode}")
        walls[workers] = float(json.loads((out / SUMMARY_FILE).read_text())["wall_s"])
        rss[workers] = peak
    return {"episodes": ids, "grounder": grounder, "wall_1_worker_s": round(walls[1], 2),
            "wall_2_workers_s": round(walls[2], 2), "speedup": walls[1] / walls[2],
            "episodes_per_min_1_worker": 60.0 * len(ids) / walls[1],
            "episodes_per_min_2_workers": 60.0 * len(ids) / walls[2],
            "peak_rss_1_worker_bytes": rss[1], "peak_rss_2_workers_bytes": rss[2]}


# --- the whole benchmark --------------------------------------------------------------------------------

def _pooled(rows: list[dict], stage: str) -> float | None:
    return _median([t for r in rows for t in r["samples_ms"][stage]])


def targets(result: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per target: value, limit and pass / miss (None value = skipped)."""
    out = []
    for key, op, limit, what in TARGETS:
        value = result["figures"].get(key)
        status = "skipped" if value is None else (
            "pass" if (value <= limit if op == "<=" else value >= limit) else "miss")
        out.append({"figure": key, "what": what, "value": value, "op": op, "limit": limit, "status": status})
    return out


def run_loop_benchmark(frames: int = 10, worlds: tuple[str, ...] = STANDARD_WORLDS, eval_episodes: int = 4,
                       goto: bool = True, goto_max_time_s: float = 20.0, planner_names: list[str] | None = None,
                       log: Callable[[str], None] = lambda m: None) -> dict[str, Any]:
    """Every figure of `mapnav bench` as a JSON-ready dict (`figures`, `worlds`, `timing`, `targets`)."""
    from mapnav.robomap import benchmark as bm
    from planners import PLANNERS
    from planners.registry import DEFAULT_PLANNER

    if frames < 1:
        raise MapnavError(f"--frames must be at least 1, got {frames}")
    if eval_episodes < 0:
        raise MapnavError(f"--eval-episodes must be >= 0, got {eval_episodes}")
    names = list(planner_names or PLANNERS)
    unknown = [n for n in names if n not in PLANNERS]
    if unknown:
        raise MapnavError(f"unknown planner {unknown[0]!r}; valid planners: {', '.join(PLANNERS)}")
    cases = standard_cases(tuple(worlds))
    load_before = os.getloadavg()[0]
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mapnav-bench-") as tmp:
        tmp = Path(tmp)
        grounder, weights, trained = make_grounder(tmp, log)
        rows = []
        for case in cases:
            log(f"bench: {case.world}: {frames} decision(s)")
            rows.append(bench_world(case, grounder, trained, frames, names))
        log("bench: model forward vs render, AHD vs bilinear decoder")
        tm = bm.timing(grounder.model, repeats=max(5, 2 * frames), world=cases[0].world,
                       stream=getattr(grounder, "stream", None))
        goto_fig = None
        if goto:
            log(f"bench: peak RSS of `mapnav goto` ({cases[0].world}, <= {goto_max_time_s:g} s simulated)")
            goto_fig = goto_peak_rss(cases[0], weights, trained, goto_max_time_s)
        eval_fig = None
        if eval_episodes > 0:
            g = "robomap" if trained else "oracle"
            log(f"bench: eval of {eval_episodes} standard episode(s) with {g}, 1 worker then 2")
            eval_fig = eval_scaling(eval_episodes, g, tmp)

    stage_names = list(rows[0]["stages_ms"])
    stages = {k: _pooled(rows, k) for k in stage_names}
    default_rows = [p for r in rows for p in r["planners"] if p["planner"] == DEFAULT_PLANNER]
    plan_meds = [r["stages_ms"]["planning"] for r in rows if r["stages_ms"]["planning"] is not None]
    ratios = [p["length_over_astar"] for p in default_rows if p["length_over_astar"] is not None]
    loop = _median([r["projection_loop_ms"] for r in rows if r["projection_loop_ms"] is not None])

    def ratio(a, b):
        return None if a is None or b is None or b <= 0 else a / b

    figures = {
        **{f"{k}_ms": v for k, v in stages.items()},
        "projection_loop_ms": loop,
        "projection_loop_over_vectorised": ratio(loop, stages["projection"]),
        "model_forward_ms": tm["forward_ms"], "model_render_ms": tm["render_ms"],
        "backbone_ms": tm["backbone_ms"], "ahd_decoder_ms": tm["ahd_decoder_ms"],
        "bilinear_decoder_ms": tm["bilinear_decoder_ms"],
        "grounding_over_render": ratio(stages["grounding"], stages["render"]),
        "model_forward_over_render": tm["forward_over_render"],
        "stream_forward_ms": tm.get("stream_ms"),
        "forward_with_stream_over_render": tm.get("forward_with_stream_over_render"),
        "ahd_over_bilinear": tm["ahd_over_bilinear"],
        "ahd_share_of_forward": tm["ahd_share_of_forward"],
        "decision_over_render": ratio(stages["decision"], stages["render"]),
        "planning_median_ms": _median(plan_meds) if len(plan_meds) == len(rows) else None,
        "planning_length_over_astar": max(ratios) if len(ratios) == len(rows) else None,
        "goto_peak_rss_gb": None if goto_fig is None else goto_fig["peak_rss_bytes"] / 1e9,
        "goto_real_time_factor": None if goto_fig is None else goto_fig["real_time_factor"],
        "eval_speedup_2_workers": None if eval_fig is None else eval_fig["speedup"],
        "eval_episodes_per_min_1_worker": None if eval_fig is None else eval_fig["episodes_per_min_1_worker"],
        "eval_episodes_per_min_2_workers": None if eval_fig is None else eval_fig["episodes_per_min_2_workers"],
        "eval_peak_rss_gb": None if eval_fig is None else max(eval_fig["peak_rss_1_worker_bytes"],
                                                               eval_fig["peak_rss_2_workers_bytes"]) / 1e9,
    }
    result = {
        "model": "shipped robomap-sim-small" if trained else "fresh sim-small (untrained: shipped weights missing); "
                 "map stages fed the oracle heatmap",
        "frames": frames, "worlds": rows, "timing": tm, "goto": goto_fig, "eval": eval_fig, "figures": figures,
        "planner": DEFAULT_PLANNER, "threads": bm.THREADS, "cpu_count": os.cpu_count(),
        "load_avg_1m": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "seconds": round(time.perf_counter() - t_all, 1),
    }
    result["targets"] = targets(result)
    return result
