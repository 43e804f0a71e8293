"""World-seed ranges per use: generated worlds for training never reappear in validation, the grounding
benchmark, the regression frames or the evaluation suites.

Each use owns one half-open range of `random-indoor` / `random-outdoor` seeds; the ranges are disjoint
(checked at import). A data set of `count` worlds starting at `first` must lie inside its use's range:
`check_seed_range` raises otherwise, so an `--seed-base` that reaches into another use's worlds is an
error, not a silent overlap.
"""

from __future__ import annotations

from mapnav.errors import MapnavError

SEED_RANGES: dict[str, range] = {
    "train": range(0, 1_000_000),
    "val": range(1_000_000, 1_001_000),  # threshold calibration and every model choice
    "benchmark": range(1_001_000, 1_002_000),  # `mapnav bench grounding` only
    "regression": range(1_002_000, 1_003_000),  # the fixed frames of the regression tests
    "eval": range(2_000_000, 3_000_000),  # the reporting episode suites (configs/eval: standard, fallback, ...)
    "dev": range(3_000_000, 4_000_000),  # the tuning suite (configs/eval/dev.yaml)
}
SEED_USES = tuple(SEED_RANGES)


def _check_disjoint() -> None:
    spans = sorted((r.start, r.stop, use) for use, r in SEED_RANGES.items())
    for (_, stop, a), (start, _, b) in zip(spans, spans[1:]):
        if start < stop:
            raise AssertionError(f"world-seed ranges of {a!r} and {b!r} overlap")


_check_disjoint()


def seed_range(use: str) -> range:
    if use not in SEED_RANGES:
        raise MapnavError(f"unknown seed use {use!r}; valid: {', '.join(SEED_USES)}")
    return SEED_RANGES[use]


def use_of_seed(seed: int) -> str | None:
    """The use whose range holds `seed` (None: no use claims it)."""
    return next((use for use, r in SEED_RANGES.items() if seed in r), None)


def check_seed_range(use: str, first: int, count: int) -> range:
    """The seeds first .. first + count - 1, which must all lie in `use`'s range (else MapnavError)."""
    allowed = seed_range(use)
    if count < 1:
        raise MapnavError(f"a data set needs at least one world, got {count}")
    seeds = range(int(first), int(first) + int(count))
    if seeds.start < allowed.start or seeds.stop > allowed.stop:
        others = sorted({u for u in (use_of_seed(seeds.start), use_of_seed(seeds.stop - 1)) if u and u != use})
        clash = f" (they reach into the {', '.join(others)} worlds)" if others else ""
        raise MapnavError(f"world seeds {seeds.start}..{seeds.stop - 1} are outside the {use} range "
                          f"{allowed.start}..{allowed.stop - 1}{clash}; choose another --seed-base or fewer --worlds")
    return seeds
