"""The ground benchmark: where on the floor each grounder puts the goal, scored against the spec's region.

For every held-out view of the benchmark set (shards with view geometry and ground labels, see
mapnav.robomap.dataset) and every grounder, the ground heatmap on the view's ground grid
(`mapnav.mapping.ground.GROUND_GRID`) is:
- `predict_ground(view, instruction)` when the grounder offers one (a ground-plane grounder);
- else its image heatmap lifted as the navigator's affordance layer does (floor cells look their
  centre up in the image, object pixels land on the surface they show: `mapping.ground.Lifter`).
The oracle row lifts the label's own image mask (the spec's visible region and anchor-object pixels):
the ceiling of any grounder that only projects what the image shows.

Scores, per relation and overall:
    peak_in_region = mean_i [ argmax G_i lies within one cell (3 x 3) of a region cell ]
The region is where the robot's centre may stand (clear of obstacles by the robot's radius); one cell
(0.2 m) of tolerance lets a peak on the surface of the object an "at" names count, as the navigator
then stands off it by its radius. The region is the whole region, seen or not: the floor behind an
object counts even though the camera cannot see it.
    refusal_acc (absent samples) = mean_i [ max G_i < threshold ];  false_refusal (present) likewise.
"""

from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable

import numpy as np

from mapnav.mapping.ground import peak_in_region
from mapnav.robomap.grounder import object_text

ABSENT = "absent"
ROBOMAP_ROWS = ("robomap", "robomap-image", "point", "composed")  # the rows `robomap_rows` builds
ORACLE_ROW = "oracle (projected)"  # the label's own image mask, lifted
ORACLE_ROW_THRESHOLD = 0.5  # that heatmap peaks at 1 where the region is in view, 0 where none is: halfway
GroundFn = Callable[[Any, str], np.ndarray]  # (view sample, instruction) -> float32 [rows, cols]


class ViewSample:
    """One benchmark view: rgb, geometry, its lifter (built once, shared by every grounder) and label mask."""

    def __init__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray) -> None:
        from mapnav.mapping.ground import Lifter, ViewGeometry

        self.rgb = rgb
        self.geometry = ViewGeometry(np.asarray(depth, dtype=np.float32), np.asarray(K, dtype=np.float64),
                                     np.asarray(T_world_cam, dtype=np.float64))
        self.lifter = Lifter(self.geometry)
        self.heatmaps: dict[str, Any] = {}  # text -> this view's Heatmap (robomap_rows shares them)

    def view(self):
        """The grounding contract's View of this sample (rgb with depth, K and pose)."""
        from mapnav.grounding import View

        g = self.geometry
        return View(rgb=self.rgb, depth=g.depth, K=g.K, T_world_cam=g.T_world_cam)


def projected(grounder) -> GroundFn:
    """A grounder's ground heatmap as the navigator gets it: predict_ground if offered, else the lifted
    image heatmap."""

    def run(sample: ViewSample, text: str) -> np.ndarray:
        ground = grounder.predict_ground(sample.view(), text)
        if ground is not None:
            return np.asarray(ground.values, dtype=np.float32)
        return sample.lifter.lift(np.asarray(grounder.predict(sample.view(), text).values, dtype=np.float32))

    return run


def robomap_rows(base, composed=None) -> dict[str, tuple[GroundFn, float]]:
    """The robomap, robomap-image, point and composed rows over one image model (`base`, a
    RobomapGrounder): each (view, text) heatmap is computed once and shared by the rows, which build
    their ground heatmaps exactly as their grounders' predict_ground does (`ground_from_heatmaps`);
    robomap is base's ground stream (its image heatmap lifted when it has none)."""
    from mapnav.tasks.synthesis import point_heatmap

    def predicted(sample: ViewSample, text: str):
        if text not in sample.heatmaps:
            sample.heatmaps[text] = base.predict(sample.view(), text)
        return sample.heatmaps[text]

    def heat(sample: ViewSample, text: str) -> np.ndarray:
        return np.asarray(predicted(sample, text).values, dtype=np.float32)

    def lifted(sample, text):
        return sample.lifter.lift(heat(sample, text))

    def point(sample, text):
        h = heat(sample, text)
        v, u = np.unravel_index(int(np.argmax(h)), h.shape)
        return sample.lifter.lift(point_heatmap(np.array([[u + 0.5, v + 0.5]]), h.shape) * float(h.max()))

    def reasoned(g):
        def run(sample, text):
            return g.ground_from_heatmaps(sample.lifter, heat(sample, text), g.spec_for(text),
                                          lambda cat: heat(sample, object_text(cat)), predicted(sample, text).confidence,
                                          rgb=sample.rgb)
        return run

    peak_threshold = base.peak_refuse_threshold  # the rows whose height is the image heatmap's peak
    rows = {"robomap": (reasoned(base), base.refuse_threshold) if base.offers_ground else (lifted, peak_threshold),
            "robomap-image": (lifted, peak_threshold), "point": (point, peak_threshold)}
    if composed is not None:
        rows["composed"] = (reasoned(composed), composed.refuse_threshold)  # its height is always its own peak
    return rows


def _summary(rows: dict[str, list[tuple[float, float]]], threshold: float) -> dict[str, Any]:
    """rows: relation -> [(hit, peak value)] -> per-relation and overall figures."""
    per: dict[str, dict[str, float]] = {}
    present: list[tuple[float, float]] = []
    for rel in sorted(r for r in rows if r != ABSENT):
        a = np.asarray(rows[rel], dtype=np.float64)
        present += rows[rel]
        per[rel] = {"n": int(len(a)), "peak_in_region": float(a[:, 0].mean()),
                    "false_refusal": float((a[:, 1] < threshold).mean())}
    p = np.asarray(present, dtype=np.float64).reshape(-1, 2)
    ab = np.asarray(rows.get(ABSENT, []), dtype=np.float64).reshape(-1, 2)
    nan = float("nan")
    return {
        "threshold": float(threshold),
        "overall": {"n": int(len(p)), "peak_in_region": float(p[:, 0].mean()) if len(p) else nan,
                    "false_refusal": float((p[:, 1] < threshold).mean()) if len(p) else nan,
                    "relation_min_peak_in_region": min((v["peak_in_region"] for v in per.values()), default=nan)},
        "absent": {"n": int(len(ab)), "refusal_acc": float((ab[:, 1] < threshold).mean()) if len(ab) else nan},
        "per_relation": per,
    }


def evaluate_ground(grounders: dict[str, tuple[GroundFn, float]], data_dir: str | Path, split: str = "val",
                    max_samples: int | None = None, oracle: bool = True, progress: bool = False) -> dict[str, Any]:
    """Score every grounder (name -> (ground fn, refusal threshold)) on the shards in data_dir.

    `oracle` adds the ORACLE_ROW ("oracle (projected)"): the label's image mask lifted like any image heatmap.
    Returns {"grounders": {name: summary}, "samples", "views", "seconds", "data", "split"}.
    """
    from mapnav.robomap.benchmark import progress_bar
    from mapnav.robomap.dataset import GroundingDataset, unpack_ground, unpack_mask
    from mapnav.tasks.oracle import ORACLE_SIGMA
    from mapnav.tasks.synthesis import mask_heatmap

    ds = GroundingDataset(Path(data_dir), split)
    chosen = ds.evenly_spaced(max_samples)
    names = list(grounders) + ([ORACLE_ROW] if oracle else [])
    rows: dict[str, dict[str, list]] = {n: defaultdict(list) for n in names}
    views = 0
    t0 = time.perf_counter()
    bar = progress_bar(progress, len(chosen))
    try:
        for _, d, local in ds.by_shard(chosen, ground=True):
            cache: dict[int, ViewSample] = {}
            for j in local:
                f = int(d["frame_index"][j])
                if f not in cache:
                    cache = {f: ViewSample(d["rgb"][f], d["depth"][f], d["K"][f], d["T_world_cam"][f])}
                    views += 1
                sample = cache[f]
                rel, text = str(d["relation"][j]), str(d["text"][j])
                region = unpack_ground(d["ground_bits"][j])
                scored = {name: fn(sample, text) for name, (fn, _) in grounders.items()}
                if oracle:
                    scored[ORACLE_ROW] = sample.lifter.lift(mask_heatmap(unpack_mask(d["eval_bits"][j]), ORACLE_SIGMA))
                for name, values in scored.items():
                    rows[name][rel].append((peak_in_region(values, region) if rel != ABSENT else 0.0,
                                            float(values.max())))
                if bar is not None:
                    bar[0].advance(bar[1], 1)
    finally:
        if bar is not None:
            bar[0].stop()
    thresholds = {n: grounders[n][1] for n in grounders} | ({ORACLE_ROW: ORACLE_ROW_THRESHOLD} if oracle else {})
    return {"grounders": {n: _summary(rows[n], thresholds[n]) for n in names}, "samples": int(len(chosen)),
            "views": views, "seconds": round(time.perf_counter() - t0, 2), "data": str(data_dir), "split": split}
