"""The decision before driving: accept the best candidate, look around, take a closer look, or refuse.

The rule is `goals.RefusalPolicy.decide` on the best view confidence; here are what it is fed and what
observers are told. Refusal compares the grounder's own peak confidence (what its threshold was
calibrated on) with the threshold; candidates (ranked by fused affordance) must exist for it to count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mapnav.goals import Decision, GoalCandidate
from mapnav.grounding import Grounder


@dataclass(frozen=True)
class NavDecision:
    """The refusal policy's verdict on the views so far (what `NavObserver.on_decision` gets)."""

    action: str  # goals.ACCEPT | LOOK_AROUND | LOOK_CLOSER | EXPLORE | FIND | REFUSE
    confidence: float  # the best view confidence it was made on, [0, 1]
    threshold: float
    candidates: tuple[GoalCandidate, ...]  # ranked, best first
    reason: str | None = None  # the refusal's reason

    @classmethod
    def of(cls, decision: Decision, threshold: float, cands: list[GoalCandidate]) -> "NavDecision":
        return cls(decision.action, float(decision.best_score), threshold, tuple(cands),
                   None if decision.refusal is None else decision.refusal.reason)


def best_view_score(views_peak: float, cands: list[GoalCandidate]) -> float | None:
    """What the policy decides on: the best view confidence, or None when no candidate exists."""
    return views_peak if cands else None


def closer_look_done(seen: float, threshold: float, distance_to_goal_m: float, closer_look_m: float) -> bool:
    """A closer look ends when a view cleared the threshold or the goal is `closer_look_m` away."""
    return seen >= threshold or distance_to_goal_m <= closer_look_m


def bearing(from_xy: tuple[float, float], to_xy: tuple[float, float]) -> float:
    return math.atan2(to_xy[1] - from_xy[1], to_xy[0] - from_xy[0])


def _read(grounder: Grounder, instruction: str) -> tuple[str | None, tuple[str, ...]]:
    """(relation, objects) as the grounder understood the words; a grounder that understands nothing
    (Understanding relation None) falls back to the task parser; (None, ()) when neither reads them."""
    from mapnav.tasks.phrasings import parse

    u = grounder.understand(instruction)
    if u.relation is not None:
        return u.relation, tuple(u.objects)
    spec = parse(instruction)
    return (spec.relation, tuple(spec.objects)) if spec is not None else (None, ())


def view_relative_relation(grounder: Grounder, instruction: str) -> str | None:
    """The instruction's relation if its meaning depends on the viewpoint (RelationInfo.view_relative):
    left/right of, in front of, behind, nearest, farthest, along. What the grounder understood
    decides; a grounder that understands nothing (Understanding relation None) falls back to the
    task parser. None: not view-relative, or not understood."""
    from mapnav.tasks.spec import RELATIONS

    relation, _ = _read(grounder, instruction)
    info = RELATIONS.get(relation) if relation is not None else None
    return relation if info is not None and info.view_relative else None


REFERENT_RELATIONS = ("between", "nearest", "farthest")  # relations whose goal the map's instances place
SIDE_RELATIONS = ("left_of", "right_of", "in_front_of", "behind")  # ... and these, with goals.side_from_map
OBJECT_RELATIONS = REFERENT_RELATIONS + SIDE_RELATIONS + ("near", "at")  # goals placed by a named object


def referent_relation(grounder: Grounder, instruction: str,
                      relations: tuple[str, ...] = REFERENT_RELATIONS) -> tuple[str, tuple[str, ...]] | None:
    """(relation, categories) of an instruction whose goal depends on which instances stand where:
    between A and B (A == B for "between the two crates"), the nearest / farthest C; as the grounder
    understood it (else the task parser). None for any other relation or an object outside the catalogue."""
    from mapnav.sim.categories import CATEGORIES
    from mapnav.tasks.spec import category_of

    relation, objects = _read(grounder, instruction)
    if relation not in relations or len(objects) != (2 if relation == "between" else 1):
        return None
    cats = tuple(category_of(o) for o in objects)
    return (relation, cats) if all(c in CATEGORIES for c in cats) else None
