"""Run one scripted episode and score it: a row of the results file (and a plot when it failed).

A run depends only on the episode (its world and seed, start, instruction, goal spec and time limit)
and the grounder's name, never on which process runs it or what ran before, so a suite gives the
same rows whatever the worker count. The ground truth (region, true-map geodesic, image mask of the
start frame) is computed here for scoring only; nothing of it reaches the navigator, except through
the `oracle` grounder, which is privileged by design and says so.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from mapnav.episodes.metrics import EpisodeMeasurements, measure_all
from mapnav.episodes.suite import Episode
from mapnav.navigator import Navigator
from mapnav.observers import NavObserver

# Fields of a results row whose values depend on wall-clock time (excluded when comparing runs).
WALL_CLOCK_FIELDS = ("wall_s", "decision_ms")


class EvalCapture(NavObserver):
    """Keeps what the failure plots draw: the first heatmap (float32 [H, W]) and every plan's path (xy [N, 2])."""

    def __init__(self) -> None:
        self.first_heatmap: np.ndarray | None = None
        self.planned_paths: list[np.ndarray] = []

    def on_frame(self, frame, heatmap) -> None:
        if self.first_heatmap is None:
            self.first_heatmap = np.asarray(heatmap.values, dtype=np.float32).copy()

    def on_plan(self, candidate, path) -> None:
        if path is not None:
            self.planned_paths.append(np.asarray(path)[:, :2].copy())


def _finite_or_none(x: float | None, digits: int = 4) -> float | None:
    return None if x is None or not math.isfinite(x) else round(float(x), digits)


def _understood_right(understood, spec) -> bool:
    """Whether the grounder's understanding names the episode's relation and slot categories."""
    from mapnav.tasks.spec import understanding_of

    want = understanding_of(spec)
    return understood.relation == want.relation and tuple(understood.objects) == want.objects


def _grounding_hit(peak_uv, region, frame, heat_shape) -> bool | None:
    """Whether the first heatmap's peak (pixels of a heat_shape image) falls in the region's mask."""
    from mapnav.tasks.masks import region_mask

    if peak_uv is None or not region.present:
        return None
    mask = region_mask(region, frame)  # bool [H, W] in the frame's pixels
    h, w = mask.shape
    hh, hw = heat_shape if heat_shape is not None else (h, w)
    u = min(w - 1, int((peak_uv[0] + 0.5) * w / hw))
    v = min(h - 1, int((peak_uv[1] + 0.5) * h / hh))
    return bool(mask[v, u])


def make_episode_grounder(name: str, episode: Episode, world, env, cache: dict[str, Any], threads: int,
                          weights: Path | None = None, text_model_dir: Path | None = None):
    """The grounder for one episode: the oracle is built per episode (it knows the goal spec);
    learned grounders are built once per process and reused (they hold no per-episode state).
    text_model_dir: the text encoder's model folder (None: the installed one)."""
    from mapnav.grounding import make_grounder

    if name == "oracle":
        return make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe, spec=episode.spec)
    key = f"{name}:{weights}" if weights is not None else name
    if key not in cache:
        kwargs: dict[str, Any] = {"weights": weights} if weights is not None else {}
        if text_model_dir is not None:
            from mapnav.robomap.text import TextEncoder

            kwargs["text_encoder"] = TextEncoder(model_dir=text_model_dir)
        cache[key] = make_grounder(name, threads=threads, **kwargs)
    return cache[key]


def run_episode(episode: Episode, grounder: str, time_limit_s: float, *, cache: dict[str, Any] | None = None,
                threads: int = 2, record_path: Path | None = None, plot_path: Path | None = None,
                world_kind_of=None, weights: Path | None = None, text_model_dir: Path | None = None,
                nav=None) -> dict:
    """Run `episode` with the named grounder; returns the JSON-ready results row. `nav`: the
    navigation config (mapnav.nav.config.NavConfig; None: the defaults) under the episode's time limit and seed."""
    from mapnav.episodes.truemap import region_field
    from mapnav.nav.config import NavConfig
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world
    from mapnav.tasks.regions import evaluate

    cache = {} if cache is None else cache
    t0 = time.perf_counter()
    world = load_world(episode.world, episode.seed)
    spec = episode.spec
    recorder = None
    with SimEnv(world) as env:
        env.reset(episode.start_pose)
        start = env.pose
        region = evaluate(spec, world, start)
        start_frame = env.observe()
        g = make_episode_grounder(grounder, episode, world, env, cache, threads, weights, text_model_dir)
        understood = g.understand(episode.instruction)
        capture = EvalCapture()
        observers: list[NavObserver] = [capture]
        if record_path is not None:
            from mapnav.replay import Recorder

            recorder = Recorder(record_path, name=f"{episode.id} ({grounder}): {episode.instruction!r}",
                                instruction=episode.instruction, understood=understood.describe())
            observers.append(recorder)
        cfg = replace(nav or NavConfig(), max_time_s=time_limit_s, seed=episode.seed)
        nav = Navigator(env, g, cfg, observers=observers)
        try:
            result = nav.run(episode.instruction)
        except BaseException:
            if recorder is not None:
                recorder.close(keep=False)
            raise
        if recorder is not None:
            recorder.close()
    _, fx, fy, _ = result.trajectory[-1]
    if region.present and not region.empty:
        field = region_field(world, region)
        l = field.distance_from(start.x, start.y)
        d_t = 0.0 if region.contains(fx, fy) else field.distance_from(fx, fy)
    else:
        field, l, d_t = None, math.inf, math.inf
    first = capture.first_heatmap
    hit = _grounding_hit(result.first_peak_uv, region, start_frame, None if first is None else first.shape)
    m = EpisodeMeasurements(
        expect=episode.expect, outcome=result.outcome, final_xy=(fx, fy),
        inside_region=region.present and region.contains(fx, fy), euclidean_to_region=region.distance_to(fx, fy),
        shortest_path_length=l, geodesic_to_region=d_t, path_length=result.path_length,
        collisions=result.collisions, fallbacks=len(result.fallbacks), sim_time_s=result.sim_time_s,
        time_limit_s=time_limit_s, grounding_hit=hit, decision_ms=result.decision_ms)
    scores = measure_all(m)
    row = {
        "id": episode.id, "grounder": grounder, "world": world.name, "world_kind": world.kind,
        "seed": episode.seed, "relation": spec.relation, "instruction": episode.instruction,
        "expect": episode.expect, "outcome": result.outcome, "reason": result.reason,
        "success": bool(scores["success"]), "spl": _finite_or_none(scores["spl"]),
        "soft_spl": _finite_or_none(scores["soft_spl"]),
        "distance_to_region": _finite_or_none(scores["distance_to_region"]),
        "path_length": round(result.path_length, 4), "shortest_path_length": _finite_or_none(l),
        "collisions": result.collisions, "fallbacks": len(result.fallbacks),
        "confidence": result.confidence, "grounding_hit": scores["grounding_hit"],
        "looked_around": result.looked_around, "looked_closer": result.looked_closer,
        "explored": result.explored,
        "understood": understood.to_dict(), "understood_right": _understood_right(understood, spec),
        "sim_time_s": result.sim_time_s,
        "final_xy": [round(fx, 4), round(fy, 4)], "goal_xy": list(result.goal_xy) if result.goal_xy else None,
        "trajectory_sha256": result.trajectory_sha256,
        "decision_ms": result.decision_ms, "wall_s": round(time.perf_counter() - t0, 3),
    }
    if record_path is not None:
        row["record"] = str(record_path)
    if plot_path is not None and not row["success"]:
        from mapnav.episodes.plots import plot_episode

        plot_episode(plot_path, world, region, start, np.asarray(result.trajectory)[:, 1:3], capture.planned_paths,
                     start_frame, first, row)
        row["plot"] = str(plot_path)
    return row
