"""Evaluation measures, one small class each, with the formula in the docstring (habitat's definitions).

Each per-episode measure reads an `EpisodeMeasurements` (what happened and the ground truth it is
scored against) and returns a number (None where it does not apply, e.g. SPL of a refuse episode).
`MEASURES` is the registry by name; `RefusalStats` aggregates over a suite. SPL and SoftSPL follow
Anderson et al. 2018, "On Evaluation of Embodied Navigation Agents", and habitat-lab's SoftSPL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar


@dataclass(frozen=True)
class EpisodeMeasurements:
    """Everything the measures need about one finished episode (metres, seconds)."""

    expect: str  # reach | refuse
    outcome: str  # reached | refused | failed (the navigator's)
    final_xy: tuple[float, float]  # robot centre where it stopped, world metres
    inside_region: bool  # final_xy inside the goal region (covers: the boundary counts)
    euclidean_to_region: float  # metres from final_xy to the region (0 inside; inf if empty)
    shortest_path_length: float  # l = d_0: geodesic metres start -> region on the true map (inf: none)
    geodesic_to_region: float  # d_T: geodesic metres final pose -> region on the true map
    path_length: float  # p: metres driven
    collisions: int
    fallbacks: int
    sim_time_s: float
    time_limit_s: float
    grounding_hit: bool | None
    decision_ms: float


class Measure:
    name: ClassVar[str]

    def measure(self, m: EpisodeMeasurements) -> float | int | bool | None:
        raise NotImplementedError


class Success(Measure):
    """S = 1 iff the robot stopped on its own (outcome reached) with its centre inside the goal
    region, within the time limit and without a collision. For `expect: refuse` episodes S = 1 iff
    it refused."""

    name = "success"

    def measure(self, m: EpisodeMeasurements) -> bool:
        if m.expect == "refuse":
            return m.outcome == "refused"
        return (m.outcome == "reached" and m.inside_region and m.collisions == 0
                and m.sim_time_s <= m.time_limit_s + 1e-6)


class SPL(Measure):
    """SPL = S * l / max(l, p): l the shortest collision-free path length from the start to the
    region on the true map, p the length driven. Reach episodes only (None otherwise)."""

    name = "spl"

    def measure(self, m: EpisodeMeasurements) -> float | None:
        if m.expect != "reach":
            return None
        s = Success().measure(m)
        l, p = m.shortest_path_length, m.path_length
        if not s or not math.isfinite(l):
            return 0.0
        return 1.0 if max(l, p) <= 0.0 else l / max(l, p)


class SoftSPL(Measure):
    """SoftSPL = max(0, 1 - d_T / d_0) * d_0 / max(d_0, p): d_0 = l the geodesic distance from the
    start to the region, d_T from where the robot stopped; no success needed (habitat's SoftSPL).
    d_0 = 0 (started inside) scores 1 if it is still inside, else 0. Reach episodes only."""

    name = "soft_spl"

    def measure(self, m: EpisodeMeasurements) -> float | None:
        if m.expect != "reach":
            return None
        d0, dt, p = m.shortest_path_length, m.geodesic_to_region, m.path_length
        if not math.isfinite(d0):
            return 0.0
        if d0 <= 0.0:
            return 1.0 if m.inside_region else 0.0
        soft = max(0.0, 1.0 - (dt if math.isfinite(dt) else d0) / d0)
        return soft * d0 / max(d0, p)


class DistanceToRegion(Measure):
    """Euclidean metres from the final robot centre to the region (0 inside). Reach episodes only."""

    name = "distance_to_region"

    def measure(self, m: EpisodeMeasurements) -> float | None:
        if m.expect != "reach" or not math.isfinite(m.euclidean_to_region):
            return None
        return m.euclidean_to_region


class Collisions(Measure):
    """Number of distinct contact episodes between the robot and an obstacle."""

    name = "collisions"

    def measure(self, m: EpisodeMeasurements) -> int:
        return m.collisions


class FallbacksUsed(Measure):
    """Number of candidate goals given up (multi-peak fallback) before the outcome."""

    name = "fallbacks"

    def measure(self, m: EpisodeMeasurements) -> int:
        return m.fallbacks


class GroundingHit(Measure):
    """1 iff the first decision's heatmap peak pixel lies inside the region's image mask of the
    start frame (ground pixels in the region, plus anchor-object pixels). Reach episodes only."""

    name = "grounding_hit"

    def measure(self, m: EpisodeMeasurements) -> bool | None:
        return None if m.expect != "reach" else m.grounding_hit


class DecisionLatency(Measure):
    """Wall milliseconds of the first decision: grounding + map update + candidates + first plan."""

    name = "decision_ms"

    def measure(self, m: EpisodeMeasurements) -> float:
        return m.decision_ms


MEASURES: dict[str, Measure] = {c.name: c() for c in
                                (Success, SPL, SoftSPL, DistanceToRegion, Collisions, FallbacksUsed,
                                 GroundingHit, DecisionLatency)}


def measure_all(m: EpisodeMeasurements) -> dict[str, float | int | bool | None]:
    return {name: measure.measure(m) for name, measure in MEASURES.items()}


@dataclass(frozen=True)
class RefusalStats:
    """Refusal as retrieval of the `expect: refuse` episodes.

    precision = TP / (TP + FP), recall = TP / (TP + FN), with TP = refused and expected to refuse,
    FP = refused but expected to reach (a false refusal), FN = expected to refuse but did not.
    false_refusal_rate = FP / (number of reach episodes). None where a denominator is 0."""

    tp: int
    fp: int
    fn: int
    n_reach: int

    @classmethod
    def of(cls, rows) -> "RefusalStats":
        rows = list(rows)
        tp = sum(r["expect"] == "refuse" and r["outcome"] == "refused" for r in rows)
        fp = sum(r["expect"] == "reach" and r["outcome"] == "refused" for r in rows)
        fn = sum(r["expect"] == "refuse" and r["outcome"] != "refused" for r in rows)
        return cls(tp, fp, fn, sum(r["expect"] == "reach" for r in rows))

    @property
    def precision(self) -> float | None:
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else None

    @property
    def recall(self) -> float | None:
        return self.tp / (self.tp + self.fn) if self.tp + self.fn else None

    @property
    def false_refusal_rate(self) -> float | None:
        return self.fp / self.n_reach if self.n_reach else None

    def to_json(self) -> dict:
        return {"tp": self.tp, "fp": self.fp, "fn": self.fn, "precision": self.precision,
                "recall": self.recall, "false_refusals": self.fp, "false_refusal_rate": self.false_refusal_rate}
