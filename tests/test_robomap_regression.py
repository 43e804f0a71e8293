"""Regression: the shipped RoboMAP model on 30 fixed held-out frames keeps its peak-in-region.

The bar is the shipped model's measured level less a margin: 0.333 on these frames, which since
relation-balanced generation take every relation in about equal shares (the frames before it were mostly
"near" and "at": 0.767). Raise it with each better model.

The frames are generated at test time (no data files): held-out world seeds (HELDOUT_SEED_BASE + 2000
on, apart from the benchmark set's + 1000 range), held-out phrasings, the first present sample of
each view, with mapnav.robomap.datagen.world_samples: deterministic per seed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mapnav.robomap.grounder import SHIPPED_WEIGHTS

FRAMES = 30
MIN_PEAK_IN_REGION = 0.26  # shipped model: 0.333 (robomap-sim-small, sim-small-tokens2, 10k steps), less 2 frames
SEED_OFFSET = 2000



def regression_set(out_dir: Path, frames: int = FRAMES) -> Path:
    """Write `frames` held-out frames, one present sample each, as one val shard in out_dir."""
    from mapnav.robomap.benchmark import ABSENT, heldout_config
    from mapnav.robomap.datagen import HELDOUT_SEED_BASE, world_samples
    from mapnav.robomap.dataset import Sample, write_shard

    cfg = heldout_config()
    rgbs, chosen = [], []
    seed = HELDOUT_SEED_BASE + SEED_OFFSET
    while len(chosen) < frames:
        for generator in ("random-indoor", "random-outdoor"):
            rgb, samples = world_samples(generator, seed, cfg)
            seen: set[int] = set()
            for s in samples:
                if s.relation == ABSENT or s.frame_index in seen or len(chosen) >= frames:
                    continue
                seen.add(s.frame_index)
                rgbs.append(rgb[s.frame_index])
                chosen.append(Sample(**{**s.__dict__, "frame_index": len(rgbs) - 1}))
        seed += 1
    write_shard(out_dir, 0, np.stack(rgbs), chosen, split="val")
    return out_dir


def test_shipped_model_keeps_peak_in_region(tmp_path):
    from mapnav.robomap.benchmark import evaluate_grounding
    from mapnav.robomap.grounder import RobomapGrounder

    assert SHIPPED_WEIGHTS.is_file(), f"the shipped model is missing: {SHIPPED_WEIGHTS}"
    m = evaluate_grounding(RobomapGrounder(), regression_set(tmp_path))
    assert m["overall"]["n"] == FRAMES and m["absent"]["n"] == 0
    hits = {rel: round(r["peak_in_region"], 2) for rel, r in m["per_relation"].items()}
    assert m["overall"]["peak_in_region"] >= MIN_PEAK_IN_REGION, (
        f"peak-in-region {m['overall']['peak_in_region']:.3f} < {MIN_PEAK_IN_REGION} on {FRAMES} held-out frames; "
        f"per relation {hits}")
