"""Regression: the shipped robomap (image model + ground stream) on fixed held-out views keeps where on
the floor it puts the goal, and refuses what is not there.

The views are generated at test time (no data files) from the regression world seeds
(`mapnav.tasks.seeds`, use "regression", REGRESSION_SEED_OFFSET into its range), in TEST phrasings, with the
datagen's relation balance (absent samples included): deterministic per seed. The bars are the shipped
model's measured level less a stated margin; raise them with each better model. The test fails, not
skips, when the shipped weights are missing.
"""

from __future__ import annotations

from pathlib import Path

import pytest

WORLDS = 4  # per generator
VIEWS = 6
SAMPLES_PER_VIEW = 4
REGRESSION_SEED_OFFSET = 100  # from the start of the regression seed range (the image regression uses 0..)
MIN_SAMPLES = 100
# Measured on these 149 samples (122 present, 27 absent) with the shipped model (the stream reading the
# floor's colours) and its confidence calibration (the text side's absent reading refusing): peak-in-region
# 0.951 (116 of 122), refusal accuracy 0.963 (26 of 27), false refusals 0.041 (5 of 122). Margins: 6 present
# samples (0.049), 3 absent (0.111).
MIN_PEAK_IN_REGION = 0.902
MIN_REFUSAL_ACC = 0.85
MAX_FALSE_REFUSAL = 0.090


@pytest.fixture(scope="module")
def regression_views(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ground-regression")
    write_regression_views(out)
    return out


def write_regression_views(out: Path) -> dict:
    from mapnav.robomap.datagen import DatagenConfig, generate
    from mapnav.tasks.seeds import SEED_RANGES

    cfg = DatagenConfig(worlds=WORLDS, views_per_world=VIEWS, samples_per_view=SAMPLES_PER_VIEW, split="val",
                        use="regression", seed_base=SEED_RANGES["regression"].start + REGRESSION_SEED_OFFSET,
                        phrasing_split="test")
    return generate(out, cfg, workers=1, progress=False)


def test_shipped_robomap_keeps_its_ground_peak_in_region_and_refusals(regression_views):
    from mapnav.benchmarks.ground import evaluate_ground, robomap_rows
    from mapnav.grounding import make_grounder
    from mapnav.robomap.ground_stream import SHIPPED_STREAM
    from mapnav.robomap.grounder import SHIPPED_WEIGHTS

    assert SHIPPED_WEIGHTS.is_file(), f"the shipped image model is missing: {SHIPPED_WEIGHTS}"
    assert SHIPPED_STREAM.is_file(), f"the shipped ground stream is missing: {SHIPPED_STREAM}"
    base = make_grounder("robomap")
    rows = robomap_rows(base)
    m = evaluate_ground({"robomap": rows["robomap"]}, regression_views, split="val", oracle=False)
    r = m["grounders"]["robomap"]
    per = {rel: round(v["peak_in_region"], 2) for rel, v in r["per_relation"].items()}
    assert r["overall"]["n"] + r["absent"]["n"] >= MIN_SAMPLES and r["absent"]["n"] >= 10
    assert r["overall"]["peak_in_region"] >= MIN_PEAK_IN_REGION, (
        f"ground peak-in-region {r['overall']['peak_in_region']:.3f} < {MIN_PEAK_IN_REGION}; per relation {per}")
    assert r["absent"]["refusal_acc"] >= MIN_REFUSAL_ACC
    assert r["overall"]["false_refusal"] <= MAX_FALSE_REFUSAL
